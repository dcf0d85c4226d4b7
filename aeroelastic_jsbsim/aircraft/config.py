"""The aircraft folder: its TOML definition and the Mach table of modal models (``rom_at``).

An aircraft folder (``aircraft/flex737/``) holds ``<name>.toml`` (schema 1: ``[jsbsim] aircraft``,
``[conventions] units``, ``[[models]] mach/file``, ``[controls.<c>] jsbsim_property, sign,
command_property``, ``[gusts.<g>] direction``, ``[stations.<s>] position_in``, ``[outputs]
load_factor_stations, acceleration_stations``, ``[reference] point_ft, ref_chord_ft`` and
``[loading]`` for the rigid-body check of :func:`~.check_mass`; docs/reference/aircraft-toml.md
documents every key) and one modal model per Mach number. An entry still :data:`TO_FILL` (written by
``new-aircraft``) is refused. Everything aircraft-specific the simulation needs (JSBSim property
names, station names) comes from there.

Flight condition -> ROM (the Mach table): JSBSim trims first (the rigid aircraft: the
increments vanish at trim, ``docs/method.md §7``, so the trim is the stock aircraft's), then the
ROM is built at JSBSim's trimmed density and true airspeed from the modal models of the
two tabulated Mach numbers around the trim Mach, and A, B, C, D are interpolated linearly
in Mach. That is legitimate because A, B are in physical coordinates (``docs/method.md §6``: the
same state vector u..theta, elastic rates and displacements in every model); eigenvalues
of the interpolated A are *not* exactly converged p-transform roots, and they are what the
coupled simulation and the linearization check are compared with (``rom.roots`` is reset
to them). ``mach_policy='nearest'`` picks the nearest tabulated model instead (exact roots,
Mach error up to half a table step). Outside the table: the end model, with a note.

RFA models (``aero='roger'`` or ``'minimum-state'``, docs/method.md §13) always take the
nearest tabulated Mach: their lag states are not physical coordinates. Each Mach's fit has its
own lag roots (optimised per table), so the lag state x_l of one model is not the x_l of the
next, and blending their A matrices would mix two different state definitions (the blend of
two lag equations with different decays is neither model's aerodynamics). Holding the lag
roots fixed across the aircraft's Mach table would make the blend legitimate, but costs fit
quality at every Mach (the roots are those that suit one table) and a refit of the whole table;
the nearest Mach keeps each fit as good as it is, with a Mach error up to half a table step.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class ControlSpec:
    """A ROM control input: the JSBSim property (rad) and the sign from it to the ROM's sense.

    ``command`` is the JSBSim normalised command property that moves it (for input signals).
    """

    prop: str
    sign: float = 1.0
    command: str | None = None


class AircraftConfigError(ValueError):
    """Missing or inconsistent aircraft folder (one-line message)."""


TO_FILL = "TO FILL"
"""The value ``aeroelastic-jsbsim new-aircraft`` writes where it cannot infer an entry (a JSBSim
property, a sign, a station position); the line also ends in ``# TO FILL``. A folder holding
one is refused (:func:`unfilled_entries`)."""


def unfilled_entries(table, prefix: str = "") -> list[str]:
    """Dotted keys of a parsed TOML whose value is still :data:`TO_FILL`.

    Parameters
    ----------
    table : dict
        The parsed TOML (or a table of it).
    prefix : str
        Dotted key of ``table`` itself (``""`` at the top).

    Returns
    -------
    list of str
        Dotted keys (``controls.spoiler.jsbsim_property``), in the file's order.
    """
    out: list[str] = []
    if isinstance(table, dict):
        for k, v in table.items():
            out += unfilled_entries(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(table, list):
        for i, v in enumerate(table):
            out += unfilled_entries(v, f"{prefix}[{i}]")
    elif isinstance(table, str) and table.strip().upper() == TO_FILL:
        out.append(prefix)
    return out


@dataclass(frozen=True)
class AircraftConfig:
    """What the aircraft folder's TOML says (paths resolved, checked).

    ``controls``: ROM control name -> :class:`ControlSpec` (JSBSim position property in
    rad, sign to the ROM's sense, normalised command property for input signals).
    ``load_factor_stations`` / ``acceleration_stations``: stations whose n_z, and whose
    vertical acceleration, a manoeuvre summarises and plots.
    """

    folder: Path
    name: str
    jsbsim_aircraft: str
    units: str
    models: tuple[tuple[float, Path], ...]  # (mach, file), increasing Mach
    controls: dict[str, ControlSpec]
    gust_axes: dict[str, str]  # gust name -> 'w' (vertical) or 'v' (lateral)
    stations_in: dict[str, np.ndarray]  # structural frame, inches
    load_factor_stations: tuple[str, ...] = ()
    acceleration_stations: tuple[str, ...] = ()
    raw: dict = field(repr=False, default_factory=dict)


def builtin_aircraft_root() -> Path | None:
    """The folder of the built-in aircraft (``flex737``, ``flex747``), or None.

    In an installed wheel they are package data, ``aeroelastic_jsbsim/data/aircraft/`` (mapped
    from the repository's top-level ``aircraft/`` when the wheel is built); in a checkout, that
    top-level ``aircraft/`` folder itself.

    Returns
    -------
    pathlib.Path or None
        The folder holding one sub-folder per built-in aircraft; None when neither exists.
    """
    package = Path(__file__).resolve().parents[1]
    shipped = package / "data" / "aircraft"
    if shipped.is_dir():
        return shipped
    checkout = package.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / "aircraft").is_dir():
        return checkout / "aircraft"
    return None


def builtin_aircraft() -> tuple[str, ...]:
    """Names of the built-in aircraft, sorted (``("flex737", "flex747")``).

    Returns
    -------
    tuple of str
        The sub-folders of :func:`builtin_aircraft_root` that hold an aircraft TOML.
    """
    root = builtin_aircraft_root()
    if root is None:
        return ()
    return tuple(sorted(d.name for d in root.iterdir() if d.is_dir() and (d / f"{d.name}.toml").is_file()))


def resolve_aircraft_dir(folder: str | os.PathLike) -> Path:
    """The aircraft folder a user names: a folder path, or a built-in aircraft's name.

    Parameters
    ----------
    folder : str or path-like
        A folder (``aircraft/flex737``, ``./my737``); or a bare name (``flex737``) that is not a
        folder in the working directory, looked up among :func:`builtin_aircraft`.

    Returns
    -------
    pathlib.Path
        The folder.

    Raises
    ------
    AircraftConfigError
        Neither a folder nor a built-in aircraft (the message lists the built-in ones).

    Examples
    --------
    >>> resolve_aircraft_dir("flex737").name
    'flex737'
    """
    d = Path(folder)
    if d.is_dir():
        return d
    name = os.fspath(folder)
    if name in builtin_aircraft():
        return builtin_aircraft_root() / name
    known = ", ".join(builtin_aircraft()) or "none installed"
    raise AircraftConfigError(f"aircraft folder {d} does not exist (built-in aircraft: {known})")


def load_aircraft_dir(folder: str | os.PathLike) -> AircraftConfig:
    """Read and check ``folder/<name>.toml``.

    The single ``*.toml`` of the folder besides the generator's ``spec.toml``.

    Parameters
    ----------
    folder : str or path-like
        The aircraft folder, or a built-in aircraft's name (``flex737``):
        :func:`resolve_aircraft_dir`.

    Returns
    -------
    AircraftConfig
        The folder's JSBSim aircraft, units, Mach table of model files, controls, gusts, stations
        and outputs.

    Raises
    ------
    AircraftConfigError
        A missing folder or file, a bad or missing entry, or an entry still ``TO FILL``
        (one line naming the file and the entry).

    Examples
    --------
    >>> cfg = load_aircraft_dir("flex737")
    >>> cfg.jsbsim_aircraft, [m for m, _ in cfg.models]
    ('737', [0.3, 0.5, 0.6, 0.7, 0.78])
    """
    d = resolve_aircraft_dir(folder)
    tomls = sorted(p for p in d.glob("*.toml") if p.name != "spec.toml")
    if len(tomls) != 1:
        raise AircraftConfigError(
            f"aircraft folder {d} must hold exactly one .toml file besides spec.toml, has {len(tomls)}"
        )
    try:
        cfg = tomllib.loads(tomls[0].read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise AircraftConfigError(f"{tomls[0]}: {exc}") from exc
    todo = unfilled_entries(cfg)
    if todo:
        more = f" (and {len(todo) - 4} more)" if len(todo) > 4 else ""
        raise AircraftConfigError(
            f"{tomls[0]}: {len(todo)} entr{'y' if len(todo) == 1 else 'ies'} still {TO_FILL!r} (marked "
            f"# TO FILL by new-aircraft): {', '.join(todo[:4])}{more}; fill them in "
            "(docs/tutorials/own-aircraft.md)"
        )
    try:
        jsb = cfg["jsbsim"]["aircraft"]
        model_units = cfg.get("conventions", {}).get("units", "US")
        models = sorted((float(m["mach"]), d / m["file"]) for m in cfg["models"])
        controls = {
            k: ControlSpec(
                str(v["jsbsim_property"]),
                float(v.get("sign", 1.0)),
                str(v["command_property"]) if "command_property" in v else None,
            )
            for k, v in cfg.get("controls", {}).items()
        }
        gusts = {}
        for k, v in cfg.get("gusts", {}).items():
            dvec = np.asarray(v["direction"], float)
            gusts[f"gust_{k}"] = "w" if abs(dvec[2]) >= abs(dvec[1]) else "v"
        stations = {k: np.asarray(v["position_in"], float) for k, v in cfg.get("stations", {}).items()}
        outputs = cfg.get("outputs", {})
        nz_st = tuple(str(s) for s in outputs.get("load_factor_stations", ()))
        acc_st = tuple(str(s) for s in outputs.get("acceleration_stations", ()))
    except (KeyError, TypeError, ValueError) as exc:
        raise AircraftConfigError(f"{tomls[0]}: missing or bad entry {exc}") from exc
    if not models:
        raise AircraftConfigError(f"{tomls[0]}: no [[models]]")
    for _, p in models:
        if not p.is_file():
            raise AircraftConfigError(f"{tomls[0]}: model file {p.name} not found in {d}")
    unknown = [s for s in nz_st + acc_st if s not in stations]
    if unknown:
        raise AircraftConfigError(f"{tomls[0]}: [outputs] stations {unknown} are not in [stations]")
    if model_units.upper() not in ("US", "SI"):
        raise AircraftConfigError(f"{tomls[0]}: units must be 'US' or 'SI', not {model_units!r}")
    return AircraftConfig(
        folder=d.resolve(),
        name=str(cfg.get("name", d.name)),
        jsbsim_aircraft=str(jsb),
        units=model_units.upper(),
        models=tuple(models),
        controls=controls,
        gust_axes=gusts,
        stations_in=stations,
        load_factor_stations=nz_st,
        acceleration_stations=acc_st,
        raw=cfg,
    )


AERO_METHODS = ("ptransform", "roger", "minimum-state")
"""The aerodynamic models a simulation can run with (``maneuver --aero``)."""


def mach_weights(
    config: AircraftConfig, mach: float, mach_policy: str = "interpolate"
) -> list[tuple[int, float]]:
    """Which models of the Mach table :func:`rom_at` uses at ``mach``, with their weights.

    Parameters
    ----------
    config : AircraftConfig
        The aircraft (its Mach table).
    mach : float
        The flight Mach number.
    mach_policy : {"interpolate", "nearest"}
        Blend the two neighbouring models linearly in Mach, or take the nearest one.

    Returns
    -------
    list of (int, float)
        [(index, 1.0)] for the nearest model (a tie midway takes the lower Mach; the 'nearest'
        policy, one model, or ``mach`` at or beyond the table's ends), else
        [(i, 1 - w), (i + 1, w)] with w = (mach - M_i) / (M_i+1 - M_i).

    Examples
    --------
    >>> mach_weights(load_aircraft_dir("flex737"), 0.65)
    [(2, 0.5), (3, 0.5)]
    """
    machs = np.array([m for m, _ in config.models])
    if mach_policy not in ("interpolate", "nearest"):
        raise AircraftConfigError(f"unknown mach_policy {mach_policy!r}")
    if mach_policy == "nearest" or len(machs) == 1 or mach <= machs[0] or mach >= machs[-1]:
        dist = np.abs(machs - mach)
        return [(int(np.flatnonzero(dist <= dist.min() + 1e-6)[0]), 1.0)]
    i = int(np.searchsorted(machs, mach)) - 1
    w = float((mach - machs[i]) / (machs[i + 1] - machs[i]))
    return [(i, 1.0 - w), (i + 1, w)]


def rom_at(
    config: AircraftConfig,
    mach: float,
    density: float,
    velocity: float,
    mach_policy: str = "interpolate",
    aero: str = "ptransform",
    n_lags: int | None = None,
    gust_forces: bool = False,
):
    """Body-axis ROM at (density, velocity) in the model's units, from the Mach table.

    Parameters
    ----------
    config : AircraftConfig
    mach : float
        Flight Mach number.
    density, velocity : float
        Model units (US: slug/ft^3, ft/s).
    mach_policy : str
        'interpolate' or 'nearest' (the p-transform; RFA models always use the nearest Mach).
    aero : str
        One of :data:`AERO_METHODS`: the p-transform or an RFA model (docs/method.md §13).
    n_lags : int, optional
        Lag roots of an RFA (:func:`~.build_rfa_rom`'s default when None).
    gust_forces : bool
        The p-transform ROM of each model's fine table with unit generalized-force inputs
        ``gust_force_<label>`` instead of its gust columns
        (:func:`~.force_input_model`: the coupled loop's force path for a known
        gust, docs/method.md §11); the models need gust zones.

    Returns
    -------
    (rom, modal model of the nearest Mach, note). See the module docstring for the
    interpolation and why RFA models are not interpolated.
    """
    from aeroelastic_jsbsim.method.ptransform import build_rom
    from aeroelastic_jsbsim.method.statespace import interpolate
    from aeroelastic_jsbsim.model.modal import load_model

    machs = np.array([m for m, _ in config.models])
    if mach_policy not in ("interpolate", "nearest"):
        raise AircraftConfigError(f"unknown mach_policy {mach_policy!r}")
    if aero not in AERO_METHODS:
        raise AircraftConfigError(f"aero model must be one of {AERO_METHODS}, not {aero!r}")
    if n_lags is not None and aero == "ptransform":
        raise AircraftConfigError("lags apply to the RFA models (roger, minimum-state), not the p-transform")
    if gust_forces and aero != "ptransform":
        raise AircraftConfigError(f"the gust force path needs the p-transform, not {aero!r}")
    weights = mach_weights(config, mach, mach_policy if aero == "ptransform" else "nearest")
    dist = np.abs(machs - mach)
    j = int(np.flatnonzero(dist <= dist.min() + 1e-6)[0])  # a tie (midway) takes the lower Mach
    nearest = load_model(config.models[j][1])

    def rom_model(i):
        if not gust_forces:
            return nearest if i == j else load_model(config.models[i][1])
        from aeroelastic_jsbsim.gusts.response import force_input_model

        m = nearest if i == j else load_model(config.models[i][1])
        if not m.n_gust_zones:
            raise AircraftConfigError(
                f"{config.models[i][1]}: the gust force path needs gust zones (gust_zone_names)"
            )
        return force_input_model(m)

    if aero != "ptransform":
        from aeroelastic_jsbsim.method.rfa import build_rfa_rom

        rom, fit = build_rfa_rom(nearest, density, velocity, aero, n_lags, axes="body")
        note = (
            f"{aero} RFA ({fit.n_lags} lag roots, {fit.n_lag_states} lag states, fit error "
            f"{fit.fit_error:.1%}) of the model of Mach {machs[j]:g} (nearest to {mach:.3f}; RFAs "
            "are not interpolated in Mach)"
        )
        return rom, nearest, note
    if len(weights) == 1:
        rom = build_rom(rom_model(j), density, velocity, axes="body")
        note = f"model of Mach {machs[j]:g} (nearest to {mach:.3f})"
        return rom, nearest, note
    (i, _), (i1, w) = weights
    m0, m1 = machs[i], machs[i1]
    r0 = build_rom(rom_model(i), density, velocity, axes="body")
    r1 = build_rom(rom_model(i1), density, velocity, axes="body")
    if r0.state_names != r1.state_names or r0.input_names != r1.input_names:
        raise AircraftConfigError(f"models of Mach {m0:g} and {m1:g} have different states or inputs")
    rom = interpolate(r0, r1, w)  # consistent: roots of the interpolated A, no p-transform fields
    return rom, nearest, f"A, B, C, D interpolated between Mach {m0:g} and {m1:g} (weight {w:.3f})"
