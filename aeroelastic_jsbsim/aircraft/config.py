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

import dataclasses
import os
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import JSBSimInputError, Loading, PayloadMass, apply_loading
from aeroelastic_jsbsim.units import IN_PER_FT


@dataclass(frozen=True)
class ControlSpec:
    """A ROM control input: the JSBSim property (rad) and the sign from it to the ROM's sense.

    ``command`` is the JSBSim normalised command property that moves it (for input signals).
    """

    prop: str
    sign: float = 1.0
    command: str | None = None


class AircraftConfigError(InputError):
    """Missing or inconsistent aircraft folder (one-line message)."""


SENSOR_KINDS = {"rate_gyro": "rad/s", "accelerometer": "ft/s^2"}
"""Sensor kinds of ``[[sensors]]`` and the unit of their signal (docs/ase.md)."""
SENSOR_PREFIX = "aeroelastic/sensors"
"""JSBSim property root of the sensor signals: ``aeroelastic/sensors/<name>``."""


@dataclass(frozen=True)
class SensorSpec:
    """A sensor on the structure (``[[sensors]]``, docs/ase.md).

    ``kind`` 'rate_gyro' (rad/s) or 'accelerometer' (specific force, ft/s^2); ``station`` a
    ``[stations]`` name; ``axis`` the JSBSim body axis 'x', 'y' or 'z' (x forward, y right, z
    down), '-' in front to reverse it; ``replaces`` JSBSim properties that the aircraft's flight
    control system reads and that this sensor's signal replaces; ``lag_per_s`` an optional
    first-order sensor filter C/(s + C) (JSBSim's ``lag_filter``, C in 1/s).
    """

    name: str
    kind: str
    station: str
    axis: str
    replaces: tuple[str, ...] = ()
    lag_per_s: float | None = None

    @property
    def prop(self) -> str:
        """The signal's JSBSim property."""
        return f"{SENSOR_PREFIX}/{self.name}"

    @property
    def axis_index(self) -> int:
        """Index 0, 1, 2 of the sensed axis x, y, z (its sign is :attr:`axis_sign`)."""
        return "xyz".index(self.axis[-1])

    @property
    def axis_sign(self) -> float:
        """-1.0 for a negated axis (``-z``), else +1.0."""
        return -1.0 if self.axis.startswith("-") else 1.0


@dataclass(frozen=True)
class LoopSpec:
    """A feedback loop of JSBSim's flight control system through sensors (``[loops.<name>]``).

    ``system``: a JSBSim ``<system>`` file of the aircraft folder added to the aircraft at run
    time (None: a loop of the stock aircraft); ``sum_into``: the aircraft's FCS component
    (its name) that takes ``output`` (the system's output property) as one more ``<input>``;
    ``break_component`` / ``break_input``: the loop is broken, and its gain factor applied, at
    that ``<input>`` of that component (default its only input); ``reroute``: JSBSim property ->
    sensor name, the FCS inputs reading the property read the sensor while the loop is engaged;
    ``engaged``: patched in without being asked for (``maneuver --loop``, ``ase --loop``).
    docs/ase.md.
    """

    name: str
    break_component: str
    break_input: str | None = None
    system: Path | None = None
    sum_into: str | None = None
    output: str | None = None
    reroute: dict[str, str] = field(default_factory=dict)
    engaged: bool = False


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

    Examples
    --------
    >>> unfilled_entries({"controls": {"spoiler": {"jsbsim_property": "TO FILL", "sign": 1}}})
    ['controls.spoiler.jsbsim_property']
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
    sensors: tuple[SensorSpec, ...] = ()
    loops: dict[str, LoopSpec] = field(default_factory=dict)
    raw: dict = field(repr=False, default_factory=dict)
    mass_case: str = "default"
    loading: Loading | None = None  # JSBSim's tank contents and payload of a mass case (None: JSBSim's)


TOP_LEVEL_KEYS = (
    "schema_version",
    "name",
    "description",
    "jsbsim",
    "loading",
    "conventions",
    "reference",
    "certification",
    "models",
    "controls",
    "gusts",
    "stations",
    "outputs",
    "modes",
    "monitors",
    "gust_zones",
    "sensors",
    "loops",
    "mass_cases",
)
"""The aircraft TOML's top-level keys; any other is refused (a misspelt table would be ignored)."""

MACH_TOLERANCE = 1e-6
"""|[[models]] mach - the model file's own Mach| beyond which the folder is refused."""


def _numbers(value, n: int | None, where: str) -> np.ndarray:
    """``value`` as floats (``n`` of them, or one when n is None), or AircraftConfigError."""
    ok = (
        isinstance(value, int | float) and not isinstance(value, bool)
        if n is None
        else (
            isinstance(value, list)
            and len(value) == n
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in value)
        )
    )
    if not ok or not np.all(np.isfinite(np.asarray(value, float))):
        want = "a number" if n is None else f"a list of {n} numbers"
        raise AircraftConfigError(f"{where}: expected {want}, got {value!r}")
    return np.asarray(value, float)


def _check_tables(cfg: dict, toml: Path) -> None:
    """Types and shapes of the tables read later (``[loading]``, ``[stations]``), unknown keys."""
    unknown = sorted(set(cfg) - set(TOP_LEVEL_KEYS))
    if unknown:
        raise AircraftConfigError(
            f"{toml}: unknown key(s) {', '.join(unknown)}; expected {', '.join(TOP_LEVEL_KEYS)}"
        )
    loading = cfg.get("loading", {})
    if not isinstance(loading, dict):
        raise AircraftConfigError(f"{toml}: [loading] must be a table")
    if "mass_slug" in loading:
        m = _numbers(loading["mass_slug"], None, f"{toml}: [loading] mass_slug")
        if m <= 0:
            raise AircraftConfigError(f"{toml}: [loading] mass_slug must be positive, got {float(m):g}")
    for key in ("cg_ft", "cg_in"):
        if key in loading:
            _numbers(loading[key], 3, f"{toml}: [loading] {key}")
    for k, v in dict(loading.get("inertia_about_cg_slugft2", {})).items():
        _numbers(v, None, f"{toml}: [loading] inertia_about_cg_slugft2.{k}")
    stations = cfg.get("stations", {})
    if not isinstance(stations, dict):
        raise AircraftConfigError(f"{toml}: [stations] must be a table")
    for name, st in stations.items():
        if not isinstance(st, dict) or "position_in" not in st:
            raise AircraftConfigError(f"{toml}: [stations.{name}] needs position_in = [x, y, z]")
        for key in ("position_in", "position_ft"):
            if key in st:
                _numbers(st[key], 3, f"{toml}: [stations.{name}] {key}")
    for i, m in enumerate(cfg.get("models", []), 1):
        if not isinstance(m, dict) or not isinstance(m.get("file"), str) or "mach" not in m:
            raise AircraftConfigError(
                f'{toml}: [[models]] entry {i} needs mach = NUMBER and file = "NAME.npz"'
            )
        _numbers(m["mach"], None, f"{toml}: [[models]] entry {i} mach")


def _check_model_files(where, toml: Path, models, folder: Path, none: str) -> None:
    """Check that every ``(mach, path)`` of a models list exists and holds that Mach.

    ``where`` is the messages' subject; ``none`` the message when the list is empty.
    """
    if not models:
        raise AircraftConfigError(f"{where}: {none}")
    for mach, p in models:
        if not p.is_file():
            raise AircraftConfigError(f"{where}: model file {p.name} not found in {folder}")
        _check_model_mach(toml, mach, p)


def _check_model_mach(toml: Path, mach: float, path: Path) -> None:
    """The TOML's Mach of a model file against the file's own ``mach`` array."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            own = float(np.asarray(npz["mach"]).reshape(()))
    except Exception:  # not readable here: load_model names the problem when the file is used
        return
    if abs(own - mach) > MACH_TOLERANCE:
        raise AircraftConfigError(
            f"{toml}: [[models]] mach = {mach:g} but {path.name} is a model of Mach {own:g}; "
            "the Mach table must give each file's own Mach"
        )


def builtin_aircraft_root() -> Path | None:
    """The folder of the built-in aircraft (``flex737``, ``flex747``), or None.

    In an installed wheel they are package data, ``aeroelastic_jsbsim/data/aircraft/`` (mapped
    from the repository's top-level ``aircraft/`` when the wheel is built); in a checkout, that
    top-level ``aircraft/`` folder itself.

    Returns
    -------
    pathlib.Path or None
        The folder holding one sub-folder per built-in aircraft; None when neither exists.

    Examples
    --------
    >>> (builtin_aircraft_root() / "flex737" / "flex737.toml").is_file()
    True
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

    Examples
    --------
    >>> "flex737" in builtin_aircraft()
    True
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

    The single ``*.toml`` of the folder besides the generator's ``spec.toml``. Checked: the
    top-level keys (:data:`TOP_LEVEL_KEYS`), the types and shapes of ``[loading]`` and
    ``[stations]``, and each ``[[models]]`` Mach against the model file's own.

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
    if not str(os.fspath(folder)).strip():
        raise AircraftConfigError("aircraft folder '': give the folder's path (e.g. aircraft/flex737)")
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
    if not todo:
        _check_tables(cfg, tomls[0])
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
    _check_model_files(tomls[0], tomls[0], models, d, "no [[models]]")
    unknown = [s for s in nz_st + acc_st if s not in stations]
    if unknown:
        raise AircraftConfigError(f"{tomls[0]}: [outputs] stations {unknown} are not in [stations]")
    if model_units.upper() not in ("US", "SI"):
        raise AircraftConfigError(f"{tomls[0]}: units must be 'US' or 'SI', not {model_units!r}")
    sensors = parse_sensors(tomls[0], cfg.get("sensors", []), None)
    loops = parse_loops(tomls[0], d, cfg.get("loops", {}))
    names = {s.name for s in sensors}
    for lp in loops.values():
        bad = [v for v in lp.reroute.values() if v not in names]
        if bad:
            raise AircraftConfigError(f"{tomls[0]}: loops.{lp.name}.reroute names no sensor {bad[0]!r}")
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
        sensors=sensors,
        loops=loops,
        raw=cfg,
    )


def parse_sensors(path: Path, raw, stations) -> tuple[SensorSpec, ...]:
    """The ``[[sensors]]`` array of tables, checked (docs/ase.md).

    Parameters
    ----------
    path : Path
        The TOML file (for messages).
    raw : list
        The parsed array of tables.
    stations : collection of str or None
        Station names a sensor's station must be among (the generator's); None: checked later,
        against ``[stations]`` and the model, by the simulation that uses the sensor.

    Returns
    -------
    tuple of SensorSpec

    Raises
    ------
    AircraftConfigError
        Naming the file, the entry and the key.

    Examples
    --------
    >>> gyro = {"name": "q_gyro", "kind": "rate_gyro", "station": "pilot", "axis": "y"}
    >>> s = parse_sensors(Path("a.toml"), [gyro], None)
    >>> s[0].prop, s[0].axis_index
    ('aeroelastic/sensors/q_gyro', 1)
    >>> parse_sensors(Path("a.toml"), [{**gyro, "kind": "gyro"}], None)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    aeroelastic_jsbsim.aircraft.config.AircraftConfigError: a.toml: sensors[0]: kind must be one of ...
    """
    if not isinstance(raw, list):
        raise AircraftConfigError(f"{path}: sensors must be an array of tables ([[sensors]])")
    out, seen = [], set()
    for i, t in enumerate(raw):
        where = f"{path}: sensors[{i}]"
        if not isinstance(t, dict):
            raise AircraftConfigError(f"{where} must be a table")
        extra = sorted(set(t) - {"name", "kind", "station", "axis", "replaces", "lag_per_s"})
        if extra:
            raise AircraftConfigError(f"{where}: unknown key {extra[0]!r}")
        for key in ("name", "kind", "station", "axis"):
            if not isinstance(t.get(key), str) or not t[key]:
                raise AircraftConfigError(f"{where}: {key} must be a non-empty string")
        name = t["name"]
        if name in seen or "/" in name or name.strip() != name or " " in name:
            raise AircraftConfigError(f"{where}: name {name!r} is repeated or not a plain word")
        seen.add(name)
        if t["kind"] not in SENSOR_KINDS:
            raise AircraftConfigError(
                f"{where}: kind must be one of {', '.join(SENSOR_KINDS)}, not {t['kind']!r}"
            )
        if stations is not None and t["station"] not in stations:
            raise AircraftConfigError(
                f"{where}: station {t['station']!r} is not one of {', '.join(stations)}"
            )
        if t["axis"] not in ("x", "y", "z", "-x", "-y", "-z"):
            raise AircraftConfigError(f"{where}: axis must be x, y or z (JSBSim body axes, '-' to reverse)")
        rep = t.get("replaces", ())
        rep = (rep,) if isinstance(rep, str) else tuple(rep)
        if not all(isinstance(r, str) and r for r in rep):
            raise AircraftConfigError(f"{where}: replaces must be a JSBSim property name or a list of them")
        lag = t.get("lag_per_s")
        if lag is not None and not (isinstance(lag, (int, float)) and lag > 0):
            raise AircraftConfigError(f"{where}: lag_per_s must be a positive number (1/s)")
        out.append(
            SensorSpec(name, t["kind"], t["station"], t["axis"], rep, None if lag is None else float(lag))
        )
    return tuple(out)


def parse_loops(path: Path, folder: Path, raw) -> dict[str, LoopSpec]:
    """The ``[loops.<name>]`` tables, checked (docs/ase.md).

    Parameters
    ----------
    path : Path
        The TOML file (for messages).
    folder : Path
        The aircraft folder (a loop's system file is relative to it).
    raw : dict
        The parsed table of tables.

    Returns
    -------
    dict of str to LoopSpec

    Raises
    ------
    AircraftConfigError
        Naming the file, the loop and the key.

    Examples
    --------
    >>> loops = parse_loops(Path("a.toml"), Path("."), {"yaw_damper": {"break_component": "Rudder Sum"}})
    >>> loops["yaw_damper"].system is None, loops["yaw_damper"].engaged
    (True, False)
    """
    if not isinstance(raw, dict):
        raise AircraftConfigError(f"{path}: loops must be a table of tables ([loops.<name>])")
    out = {}
    keys = {"system", "sum_into", "output", "break_component", "break_input", "engaged", "reroute"}
    for name, t in raw.items():
        where = f"{path}: loops.{name}"
        if not isinstance(t, dict):
            raise AircraftConfigError(f"{where} must be a table")
        extra = sorted(set(t) - keys)
        if extra:
            raise AircraftConfigError(f"{where}: unknown key {extra[0]!r}")
        if not isinstance(t.get("break_component"), str):
            raise AircraftConfigError(f"{where}: break_component (an FCS component name) is required")
        system = None
        if "system" in t:
            system = folder / str(t["system"])  # checked when the loop is engaged
            if not (isinstance(t.get("sum_into"), str) and isinstance(t.get("output"), str)):
                raise AircraftConfigError(f"{where}: a loop with a system needs sum_into and output")
        out[name] = LoopSpec(
            name=name,
            break_component=t["break_component"],
            break_input=t.get("break_input"),
            system=system,
            sum_into=t.get("sum_into"),
            output=t.get("output"),
            reroute={str(k): str(v) for k, v in dict(t.get("reroute", {})).items()},
            engaged=bool(t.get("engaged", False)),
        )
    return out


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

    Raises
    ------
    AircraftConfigError
        An unknown ``mach_policy``.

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


def model_at_mach(config: AircraftConfig, mach: float, mach_policy: str = "interpolate"):
    """The modal model at ``mach`` from the Mach table, blended or the nearest.

    The aerodynamic tables of the two neighbours blended linearly in Mach
    (:func:`~aeroelastic_jsbsim.model.modal.blend_mach`, the weights of :func:`mach_weights`),
    or one table model (``'nearest'``, a one-model table, or ``mach`` at or beyond the table's
    ends). A p-transform ROM of it has the p-k roots of that aerodynamics (the ROM schedule,
    :mod:`~aeroelastic_jsbsim.coupling.schedule`, docs/method.md §16).

    Parameters
    ----------
    config : AircraftConfig
        The aircraft (its Mach table of model files).
    mach : float
        The flight Mach number.
    mach_policy : {"interpolate", "nearest"}
        Blend the two neighbouring models linearly in Mach, or take the nearest one.

    Returns
    -------
    model : ModalModel
        The modal model (the table's units; the structure is the same in every table model).
    note : str
        What was taken: the nearest model's Mach, or the two Machs and the weight.

    Raises
    ------
    AircraftConfigError
        An unknown ``mach_policy``.
    ModelError
        A model file that does not load, or two table models that cannot be blended.

    Examples
    --------
    >>> cfg = load_aircraft_dir("flex737")
    >>> model_at_mach(cfg, 0.65)[1]
    'GAFs blended between Mach 0.6 and 0.7 (weight 0.500)'
    >>> model_at_mach(cfg, 0.65, "nearest")[1]
    'model of Mach 0.6 (nearest to 0.650)'
    """
    from aeroelastic_jsbsim.model.modal import blend_mach, load_model

    weights = mach_weights(config, mach, mach_policy)
    machs = [m for m, _ in config.models]
    if len(weights) == 1:
        i = weights[0][0]
        return load_model(config.models[i][1]), f"model of Mach {machs[i]:g} (nearest to {mach:.3f})"
    (i, _), (i1, w) = weights
    m = blend_mach(load_model(config.models[i][1]), load_model(config.models[i1][1]), w)
    return m, f"GAFs blended between Mach {machs[i]:g} and {machs[i1]:g} (weight {w:.3f})"


def rom_at(
    config: AircraftConfig,
    mach: float,
    density: float,
    velocity: float,
    mach_policy: str = "interpolate",
    aero: str = "ptransform",
    n_lags: int | None = None,
    gust_forces: bool = False,
    static_correction: bool = True,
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
        One of :data:`~aeroelastic_jsbsim.method.methods.AERO_METHODS`: the p-transform or an
        RFA model (docs/method.md §13), built by
        :func:`~aeroelastic_jsbsim.method.methods.build_by_method`.
    n_lags : int, optional
        Lag roots of an RFA (:func:`~.build_rfa_rom`'s default when None).
    gust_forces : bool
        The ROM (p-transform or RFA) of each model's fine table with unit generalized-force inputs
        ``gust_force_<label>`` instead of its gust columns
        (:func:`~.force_input_model`: the coupled loop's force path for a known
        gust, docs/method.md §11); the models need gust zones.
    static_correction : bool
        The p-transform ROMs with the 0 Hz correction of docs/method.md §10 (default); False:
        the paper's pure form. An RFA has none (no effect there).

    Returns
    -------
    (rom, modal model of the nearest Mach, note). See the module docstring for the
    interpolation and why RFA models are not interpolated.

    Raises
    ------
    AircraftConfigError
        An unknown ``mach_policy`` or ``aero`` model, or lags given for the p-transform.

    Examples
    --------
    A p-transform ROM of flex737 at 25,000 ft, Mach 0.7 (a few seconds of work):

    >>> cfg = load_aircraft_dir("flex737")
    >>> rom, model, note = rom_at(cfg, 0.7, 1.066e-3, 0.7 * 1016.1)  # doctest: +SKIP
    >>> note  # doctest: +SKIP
    'A, B, C, D interpolated between Mach 0.6 and 0.7 (weight 1.000)'
    """
    from aeroelastic_jsbsim.method.methods import AERO_METHODS, build_by_method
    from aeroelastic_jsbsim.method.statespace import interpolate
    from aeroelastic_jsbsim.model.modal import load_model

    machs = np.array([m for m, _ in config.models])
    if mach_policy not in ("interpolate", "nearest"):
        raise AircraftConfigError(f"unknown mach_policy {mach_policy!r}")
    if aero not in AERO_METHODS:
        raise AircraftConfigError(f"aero model must be one of {AERO_METHODS}, not {aero!r}")
    if n_lags is not None and aero == "ptransform":
        raise AircraftConfigError("lags apply to the RFA models (roger, minimum-state), not the p-transform")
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

    def build(m):
        return build_by_method(
            m, density, velocity, aero, axes="body", n_lags=n_lags, static_correction=static_correction
        )

    if aero != "ptransform":
        rom, fit = build(rom_model(j))
        note = (
            f"{aero} RFA ({fit.n_lags} lag roots, {fit.n_lag_states} lag states, fit error "
            f"{fit.fit_error:.1%}) of the model of Mach {machs[j]:g} (nearest to {mach:.3f}; RFAs "
            "are not interpolated in Mach)"
        )
        return rom, nearest, note
    if len(weights) == 1:
        rom, _ = build(rom_model(j))
        note = f"model of Mach {machs[j]:g} (nearest to {mach:.3f})"
        return rom, nearest, note
    (i, _), (i1, w) = weights
    m0, m1 = machs[i], machs[i1]
    (r0, _), (r1, _) = build(rom_model(i)), build(rom_model(i1))
    if r0.state_names != r1.state_names or r0.input_names != r1.input_names:
        raise AircraftConfigError(f"models of Mach {m0:g} and {m1:g} have different states or inputs")
    rom = interpolate(r0, r1, w)  # consistent: roots of the interpolated A, no p-transform fields
    return rom, nearest, f"A, B, C, D interpolated between Mach {m0:g} and {m1:g} (weight {w:.3f})"


DEFAULT_MASS_CASE = "default"
"""The aircraft TOML's own ``[loading]`` and ``[[models]]`` (JSBSim's default tank contents)."""


def mass_case_names(config: AircraftConfig) -> tuple[str, ...]:
    """The mass cases of an aircraft folder: ``default`` and each ``[[mass_cases]]`` name.

    Parameters
    ----------
    config : AircraftConfig

    Returns
    -------
    tuple of str
    """
    return (DEFAULT_MASS_CASE, *(str(c.get("name")) for c in config.raw.get("mass_cases", [])))


def _toml_path(config: AircraftConfig) -> Path:
    tomls = sorted(p for p in config.folder.glob("*.toml") if p.name != "spec.toml")
    return tomls[0] if tomls else config.folder / f"{config.name}.toml"


def with_mass_case(config: AircraftConfig, name: str | None) -> AircraftConfig:
    """The aircraft folder at one of its mass cases (docs/campaigns.md, mass cases).

    The case's model files (its ``models``), its loading as the ``[loading]`` the mass check
    compares (:func:`~aeroelastic_jsbsim.aircraft.mass_check.check_mass`), its CG as the rigid
    modes' reference point and the ``cg`` station, and the JSBSim loading (tank contents and
    locations, payload point masses) a simulation sets before the trim.

    Parameters
    ----------
    config : AircraftConfig
        From :func:`load_aircraft_dir`.
    name : str or None
        ``default`` (or None: the folder as it is) or a ``[[mass_cases]]`` name.

    Returns
    -------
    AircraftConfig

    Raises
    ------
    AircraftConfigError
        An unknown name (the message names the TOML and the known names), or a case whose
        entries, files or tank contents (against JSBSim's capacities) are wrong.

    Examples
    --------
    >>> cfg = with_mass_case(load_aircraft_dir("flex737"), "heavy")  # doctest: +SKIP
    >>> cfg.mass_case, [m for m, _ in cfg.models]  # doctest: +SKIP
    ('heavy', [0.6, 0.7, 0.78])
    """
    if name is None or name == DEFAULT_MASS_CASE:
        return config
    toml = _toml_path(config)
    cases = {str(c.get("name")): c for c in config.raw.get("mass_cases", []) if isinstance(c, dict)}
    if name not in cases:
        raise AircraftConfigError(
            f"{toml}: no mass case {name!r}; known mass cases: {', '.join(mass_case_names(config))}"
        )
    c = cases[name]
    where = f"{toml}: [[mass_cases]] {name!r}"
    try:
        models = sorted((float(m["mach"]), config.folder / str(m["file"])) for m in c["models"])
        contents = tuple(
            float(v) for v in _numbers(c["tank_contents_lbf"], len(c["tank_contents_lbf"]), where)
        )
        locs = c.get("tank_locations_ft")
        locations = (
            None if locs is None else tuple(tuple(_numbers(p, 3, f"{where} tank_locations_ft")) for p in locs)
        )
        payload = tuple(
            PayloadMass(
                str(p["name"]),
                float(p["weight_lbf"]),
                tuple(_numbers(p["x_range_ft"], 2, f"{where} payload x_range_ft")),
                float(p.get("z_ft", 0.0)),
                float(p.get("radius_ft", 0.0)),
            )
            for p in c.get("payload", [])
        )
        cg_ft = _numbers(c["cg_ft"], 3, f"{where} cg_ft")
        loading_table = {
            k: c[k] for k in ("mass_slug", "cg_ft", "cg_in", "inertia_about_cg_slugft2") if k in c
        }
        _numbers(c["mass_slug"], None, f"{where} mass_slug")
    except (KeyError, TypeError, ValueError) as exc:
        raise AircraftConfigError(f"{where}: missing or bad entry {exc}") from exc
    _check_model_files(where, toml, models, config.folder, "no models")
    loading = Loading(name, contents, payload, locations)
    import jsbsim

    xml = (
        Path(jsbsim.get_default_root_dir())
        / "aircraft"
        / config.jsbsim_aircraft
        / f"{config.jsbsim_aircraft}.xml"
    )
    try:
        apply_loading(ET.parse(xml).getroot(), loading, str(toml))
    except (OSError, ET.ParseError) as exc:
        raise AircraftConfigError(f"{where}: cannot read JSBSim's {xml} ({exc})") from exc
    except JSBSimInputError as exc:
        raise AircraftConfigError(str(exc)) from None
    raw = dict(config.raw)
    raw["loading"] = loading_table
    raw["reference"] = {**config.raw.get("reference", {}), "point_ft": [float(v) for v in cg_ft]}
    stations = dict(config.stations_in)
    if "cg" in stations:
        stations["cg"] = cg_ft * IN_PER_FT
    return dataclasses.replace(
        config, models=tuple(models), raw=raw, stations_in=stations, mass_case=name, loading=loading
    )
