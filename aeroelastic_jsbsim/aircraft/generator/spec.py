"""The aircraft spec file (TOML) that drives the generator: its keys, defaults and checks.

A spec names the JSBSim base aircraft and gives the planform, structure and mass layout of a
stick-model-plus-doublet-lattice flexible model of it. Every key is documented in
``docs/generator.md``. Lengths are ft in JSBSim's structural frame (x aft, y right, z up, the
directions of the paper's axes, docs/method.md §9), weights lbf, stiffnesses lbf ft^2.
Areas, span, chord and tail arms default to the JSBSim aircraft's own ``<metrics>``; a spec
may override each (some JSBSim files carry placeholders, e.g. the B747's vtailarm of 0).

Unknown keys, wrong types and out-of-range values are refused with a message naming the spec
file and the key.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import Loading, PayloadMass

STATION_NAMES = (
    "pilot",
    "cg",
    "left_wing_tip",
    "right_wing_tip",
    "left_htail_tip",
    "right_htail_tip",
    "fin_tip",
)
"""The stations every generated aircraft has (JSBSim's eyepoint, the CG, the tips)."""


class SpecError(InputError):
    """A spec file that cannot be used (the message names the file and the key)."""


@dataclass(frozen=True)
class SurfaceSpec:
    """One trapezoidal lifting surface (the wing and horizontal tail: both sides alike).

    ``span_ft`` is tip to tip (the fin: its height). ``area_ft2`` and ``arm_ft`` (x of the
    MAC quarter chord aft of JSBSim's AERORP; 0 for the wing) default to JSBSim's metrics.
    """

    taper: float
    sweep_c4_deg: float
    dihedral_deg: float
    root_z_ft: float
    elastic_axis: float
    hinge: float
    control_span: tuple[float, float]
    ei_root_lbfft2: float
    gj_root_lbfft2: float
    chord_ei_ratio: float
    elements: int
    span_ft: float | None = None
    area_ft2: float | None = None
    arm_ft: float | None = None
    stiff_root_span_ft: float = 0.0
    extra_node_etas: tuple[float, ...] = ()
    structure_lbf: float = 0.0
    control_lbf: float = 0.0


@dataclass(frozen=True)
class FuselageMassGroup:
    """Mass spread along the fuselage nodes, scaled to ``weight_lbf`` before calibration.

    kind: "ring" (a shell of the local radius), "cabin" (density proportional to the local
    radius, spread ``spread_y_ft`` laterally at ``z_offset_ft``), "flat" (uniform density);
    ``pair_dz_ft`` splits it into two equal masses at z_offset +- pair_dz.
    """

    name: str
    weight_lbf: float
    kind: str
    x_range_ft: tuple[float, float] | None = None
    z_offset_ft: float = 0.0
    spread_y_ft: float = 0.0
    pair_dz_ft: float = 0.0


@dataclass(frozen=True)
class FuselageSpec:
    """The fuselage: shape, beam stiffness and mass groups (docs/generator.md)."""

    length_ft: float
    radius_ft: float
    axis_z_ft: float
    nose_length_ft: float
    tail_cone_start_ft: float
    tail_radius_ft: float
    node_spacing_ft: float
    ei_lbfft2: float
    gj_ratio: float
    mass_groups: tuple[FuselageMassGroup, ...]
    section_inertia_slug: float
    section_radius_ft: float


@dataclass(frozen=True)
class PanelSpec:
    """Boxes of the doublet-lattice grid (full span)."""

    wing_strips: tuple[int, int, int, int]  # fuselage, inboard, aileron, tip
    wing_chord: tuple[int, int]  # ahead of the hinge, on the surface
    htail_strips: tuple[int, int]  # inboard of the elevator, on it
    htail_chord: tuple[int, int]
    fin_strips: int
    fin_chord: tuple[int, int]


@dataclass(frozen=True)
class ControlSpec:
    """A control surface's JSBSim position property (rad), its sign and what positive means."""

    jsbsim_property: str
    command_property: str
    sign: float
    positive: str


@dataclass(frozen=True)
class GustZoneSpec:
    """A group of surfaces split into gust zones along the flight path (docs/method.md §11).

    The group's boxes (by their 3/4-chord x) are split into ``max(min_zones, ceil(extent /
    max_length_ft))`` equal bands in x, named ``<name>_1`` (front) to ``<name>_n``.
    """

    name: str
    surfaces: tuple[str, ...]
    max_length_ft: float
    min_zones: int = 1


@dataclass(frozen=True)
class MonitorSpec:
    """A monitor station for section loads (docs/method.md §12).

    On a lifting surface (``surface`` one of wing_left, wing_right, htail_left, htail_right,
    fin): the cut at ``span_ft`` from the surface's root along its span (y; z for the fin),
    on its elastic axis; the outboard part is that side of the surface (and what hangs on it,
    e.g. the engines) beyond the cut. On the fuselage (``surface = "fuselage"``): the cut at
    ``x_ft``; the outboard part is the fuselage ahead of it (``side = "forward"``) or the
    fuselage and tail surfaces aft of it (``side = "aft"``).
    """

    name: str
    surface: str
    span_ft: float | None = None
    x_ft: float | None = None
    side: str = ""


MONITOR_SURFACES = ("wing_left", "wing_right", "htail_left", "htail_right", "fin", "fuselage")


CERTIFICATION_KEYS = ("mtow_lb", "mlw_lb", "mzfw_lb", "zmo_ft")
"""The numeric keys of the optional ``[certification]`` table (lb, lb, lb, ft; CS-25.341 F_g)."""

CERTIFICATION_SPEED_KEYS = ("vc_keas", "mc", "vd_keas", "md")
"""Optional design speeds of ``[certification]`` (kt EAS, Mach; CS-25.335): the envelope of a
``gust-loads`` campaign (V_C/M_C, and V_D/M_D for the half-amplitude gusts)."""


DEFAULT_MASS_CASE = "default"
"""The name of the spec's own loading (JSBSim's default tank contents, no payload): the
``[loading]`` and ``[[models]]`` of the aircraft TOML."""

MASS_CASE_NAME_CHARS = frozenset("abcdefghijklmnopqrstuvwxyz0123456789_")


@dataclass(frozen=True)
class MassCaseSpec:
    """One ``[[mass_cases]]`` table of the spec: a named loading with its own model files.

    Attributes
    ----------
    name : str
        Lower-case letters, digits and ``_`` (it names the files ``<aircraft>_<name>_M<Mach>.npz``).
    tank_contents_lbf : tuple of float
        Contents of every JSBSim ``<tank>``, in JSBSim's order (lbf).
    payload : tuple of PayloadMass
        Payload items (JSBSim point masses; spread along the fuselage in the structure).
    machs : tuple of float
        The Mach numbers of its model files (default the spec's ``aero.machs``).
    description, source : str
        What the loading is and where its weights come from.
    """

    name: str
    tank_contents_lbf: tuple[float, ...]
    payload: tuple[PayloadMass, ...] = ()
    machs: tuple[float, ...] = ()
    description: str = ""
    source: str = ""

    @property
    def loading(self) -> Loading:
        """The JSBSim loading (:class:`~aeroelastic_jsbsim.jsbsim_io.aircraft_xml.Loading`)."""
        return Loading(self.name, self.tank_contents_lbf, self.payload)


@dataclass(frozen=True)
class AircraftSpec:
    """A whole spec file (see ``docs/generator.md`` for every key)."""

    path: Path
    name: str
    description: str
    jsbsim_aircraft: str
    trim_altitude_ft: float
    trim_kcas: float
    machs: tuple[float, ...]
    coarse_machs: tuple[float, ...]
    k: tuple[float, ...]
    max_frequency_hz: float
    min_elastic_modes: int
    modal_damping_ratio: float
    fuselage: FuselageSpec
    wing: SurfaceSpec
    htail: SurfaceSpec
    fin: SurfaceSpec
    engine_lbf: float
    nose_gear_lbf: float
    main_gear_lbf: float
    gear_z_ft: float
    fuel_outboard_eta: float
    panels_full: PanelSpec
    panels_coarse: PanelSpec
    controls: dict[str, ControlSpec] = field(default_factory=dict)
    tank_locations_ft: tuple[tuple[float, float, float], ...] | None = None
    load_factor_stations: tuple[str, ...] = ("cg", "pilot")
    acceleration_stations: tuple[str, ...] = ("right_wing_tip",)
    gust_k: tuple[float, ...] = ()
    gust_zones: tuple[GustZoneSpec, ...] = ()
    monitors: tuple[MonitorSpec, ...] = ()
    certification: dict | None = None  # [certification]: mtow_lb, mlw_lb, mzfw_lb, zmo_ft, source
    sensors: tuple = ()  # [[sensors]] tables, copied into the aircraft TOML (docs/ase.md)
    loops: tuple = ()  # [loops.<name>] as (name, table), copied into the aircraft TOML
    mass_cases: tuple[MassCaseSpec, ...] = ()  # [[mass_cases]] besides the default loading


def _fail(path: Path, key: str, what: str):
    raise SpecError(f"{path}: key '{key}' {what}")


def _take(path: Path, table: dict, prefix: str, cls, convert: dict[str, Any] | None = None):
    """Build dataclass ``cls`` from ``table``: unknown keys, missing keys and types refused."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    convert = convert or {}
    unknown = sorted(set(table) - set(fields) - set(convert))
    if unknown:
        _fail(path, f"{prefix}{unknown[0]}", f"is not a known key (known: {', '.join(sorted(fields))})")
    kw = {}
    for name, f in fields.items():
        key = f"{prefix}{name}"
        if name in convert:
            if name in table:
                kw[name] = convert[name](table[name], key)
            continue
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                _fail(path, key, "is missing")
            continue
        kw[name] = _value(path, key, table[name], f.type)
    return cls(**kw)


def _value(path: Path, key: str, v, typ: str):
    t = str(typ)
    if t in ("float", "float | None"):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(float(v)):
            _fail(path, key, f"must be a finite number, got {v!r}")
        return float(v)
    if t == "int":
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            _fail(path, key, f"must be a positive integer, got {v!r}")
        return v
    if t == "str":
        if not isinstance(v, str):
            _fail(path, key, f"must be a string, got {v!r}")
        return v
    if t.startswith("tuple"):
        if not isinstance(v, list) or not v:
            _fail(path, key, f"must be a non-empty array, got {v!r}")
        item = "int" if "int" in t else "float"
        out = tuple(_value(path, f"{key}[{i}]", x, item) for i, x in enumerate(v))
        n_expected = t.count(",") + 1 if "..." not in t else None
        if n_expected is not None and len(out) != n_expected:
            _fail(path, key, f"must have {n_expected} values, got {len(out)}")
        return out
    raise AssertionError(f"unhandled type {t} for {key}")  # pragma: no cover


def load_spec(path: str | Path) -> AircraftSpec:
    """Read and check a spec file.

    Parameters
    ----------
    path : str or Path
        The spec TOML (e.g. ``aircraft/flex737/spec.toml``).

    Returns
    -------
    AircraftSpec

    Raises
    ------
    SpecError
        Naming the file and the key at fault.

    Examples
    --------
    >>> from pathlib import Path
    >>> spec = load_spec(Path(__file__).parents[3] / "aircraft" / "flex737" / "spec.toml")
    >>> spec.jsbsim_aircraft, spec.fuselage.length_ft
    ('737', 110.0)
    """
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SpecError(f"{path}: no such spec file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"{path}: cannot read the spec file ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML ({exc})") from None
    known = {
        "schema_version",
        "name",
        "description",
        "jsbsim",
        "trim",
        "aero",
        "modes",
        "fuselage",
        "wing",
        "htail",
        "fin",
        "masses",
        "panels",
        "controls",
        "outputs",
        "gust_zones",
        "monitors",
        "certification",
        "sensors",
        "loops",
        "mass_cases",
    }
    unknown = sorted(set(raw) - known)
    if unknown:
        _fail(path, unknown[0], f"is not a known top-level key (known: {', '.join(sorted(known))})")
    if raw.get("schema_version") != 1:
        _fail(path, "schema_version", f"must be 1, got {raw.get('schema_version')!r}")

    def table(name):
        t = raw.get(name)
        if not isinstance(t, dict):
            _fail(path, name, "must be a table")
        return t

    def sub(t, name, key, typ, default=dataclasses.MISSING):
        label = f"{name}.{key}" if name else key
        if key not in t:
            if default is dataclasses.MISSING:
                _fail(path, label, "is missing")
            return default
        return _value(path, label, t[key], typ)

    js, trim, aero, modes, masses = (table(n) for n in ("jsbsim", "trim", "aero", "modes", "masses"))
    for name, t, keys in (
        ("jsbsim", js, {"aircraft"}),
        ("trim", trim, {"altitude_ft", "kcas"}),
        ("aero", aero, {"machs", "coarse_machs", "k", "gust_k"}),
        ("modes", modes, {"max_frequency_hz", "min_elastic", "damping_ratio"}),
        (
            "masses",
            masses,
            {
                "engine_lbf",
                "nose_gear_lbf",
                "main_gear_lbf",
                "gear_z_ft",
                "fuel_outboard_eta",
                "tank_locations_ft",
            },
        ),
    ):
        extra = sorted(set(t) - keys)
        if extra:
            _fail(path, f"{name}.{extra[0]}", f"is not a known key (known: {', '.join(sorted(keys))})")

    fus_raw = dict(table("fuselage"))
    groups_raw = fus_raw.pop("mass_groups", None)
    if not isinstance(groups_raw, list) or not groups_raw:
        _fail(path, "fuselage.mass_groups", "must be a non-empty array of tables")
    groups = []
    for i, g in enumerate(groups_raw):
        grp = _take(path, g, f"fuselage.mass_groups[{i}].", FuselageMassGroup)
        if grp.kind not in ("ring", "cabin", "flat"):
            _fail(path, f"fuselage.mass_groups[{i}].kind", f"must be ring, cabin or flat, got {grp.kind!r}")
        groups.append(grp)
    fus_raw["mass_groups"] = tuple(groups)
    fuselage = _take(path, fus_raw, "fuselage.", FuselageSpec, {"mass_groups": lambda v, k: v})

    surfaces = {n: _take(path, table(n), f"{n}.", SurfaceSpec) for n in ("wing", "htail", "fin")}
    for n, s in surfaces.items():
        if not 0.0 < s.taper <= 1.0:
            _fail(path, f"{n}.taper", f"must be in (0, 1], got {s.taper}")
        if not 0.0 < s.elastic_axis < s.hinge < 1.0:
            _fail(path, f"{n}.hinge", "must lie aft of the elastic axis, both chord fractions in (0, 1)")
        if not 0.0 <= s.control_span[0] < s.control_span[1] <= 1.0:
            _fail(
                path,
                f"{n}.control_span",
                f"must be increasing span fractions in [0, 1], got {s.control_span}",
            )

    panels = table("panels")
    pf = _take(path, panels.get("full", {}), "panels.full.", PanelSpec)
    pc = _take(path, panels.get("coarse", {}), "panels.coarse.", PanelSpec)
    controls = {c: _take(path, t, f"controls.{c}.", ControlSpec) for c, t in table("controls").items()}
    missing = sorted({"elevator", "aileron", "rudder"} - set(controls))
    if missing:
        _fail(path, f"controls.{missing[0]}", "is missing (the generator models elevator, aileron, rudder)")

    tank_locations = None
    if "tank_locations_ft" in masses:
        raw_tanks = masses["tank_locations_ft"]
        if not isinstance(raw_tanks, list) or not raw_tanks:
            _fail(
                path,
                "masses.tank_locations_ft",
                f"must be a non-empty array of [x, y, z] arrays, got {raw_tanks!r}",
            )
        tank_locations = tuple(
            _value(path, f"masses.tank_locations_ft[{i}]", t, "tuple[float, float, float]")
            for i, t in enumerate(raw_tanks)
        )
    outputs = raw.get("outputs", {})
    if not isinstance(outputs, dict):
        _fail(path, "outputs", "must be a table")
    extra = sorted(set(outputs) - {"load_factor_stations", "acceleration_stations"})
    if extra:
        _fail(
            path,
            f"outputs.{extra[0]}",
            "is not a known key (known: acceleration_stations, load_factor_stations)",
        )
    station_lists = {}
    for key in ("load_factor_stations", "acceleration_stations"):
        if key in outputs:
            v = outputs[key]
            if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
                _fail(path, f"outputs.{key}", f"must be an array of station names, got {v!r}")
            unknown = sorted(set(v) - set(STATION_NAMES))
            if unknown:
                _fail(
                    path,
                    f"outputs.{key}",
                    f"names no station {unknown[0]!r} (stations: {', '.join(STATION_NAMES)})",
                )
            station_lists[key] = tuple(v)

    gust_zones = _gust_zones(path, raw.get("gust_zones", []))
    monitors = _monitors(path, raw.get("monitors", []))
    cert = raw.get("certification")
    if cert is not None:
        if not isinstance(cert, dict):
            _fail(path, "certification", "must be a table")
        known = (*CERTIFICATION_KEYS, *CERTIFICATION_SPEED_KEYS, "source")
        extra = sorted(set(cert) - set(known))
        if extra:
            _fail(
                path,
                f"certification.{extra[0]}",
                f"is not a known key (known: {', '.join(known)})",
            )
        speeds = [k for k in CERTIFICATION_SPEED_KEYS if k in cert]
        vals = {key: sub(cert, "certification", key, "float") for key in (*CERTIFICATION_KEYS, *speeds)}
        for key, v in vals.items():
            if v <= 0:
                _fail(path, f"certification.{key}", f"must be positive, got {v}")
        for key in ("mlw_lb", "mzfw_lb"):
            if vals[key] > vals["mtow_lb"]:
                _fail(
                    path,
                    f"certification.{key}",
                    f"must not exceed mtow_lb ({vals['mtow_lb']:g}), got {vals[key]:g}",
                )
        cert = {**vals, "source": sub(cert, "certification", "source", "str", "")}
    k = sub(aero, "aero", "k", "tuple[float, ...]")
    if any(b <= a for a, b in zip(k[:-1], k[1:], strict=False)) or k[0] <= 0:
        _fail(path, "aero.k", "must be positive and strictly increasing")
    gust_k = sub(aero, "aero", "gust_k", "tuple[float, ...]", ())
    if any(b <= a for a, b in zip(gust_k[:-1], gust_k[1:], strict=False)) or (gust_k and gust_k[0] <= 0):
        _fail(path, "aero.gust_k", "must be positive and strictly increasing")
    machs = sub(aero, "aero", "machs", "tuple[float, ...]")
    for m in machs:
        if not 0.0 < m < 1.0:
            _fail(path, "aero.machs", f"must be subsonic Mach numbers in (0, 1), got {m}")
    return AircraftSpec(
        path=path,
        name=sub(raw, "", "name", "str"),
        description=sub(raw, "", "description", "str", ""),
        jsbsim_aircraft=sub(js, "jsbsim", "aircraft", "str"),
        trim_altitude_ft=sub(trim, "trim", "altitude_ft", "float"),
        trim_kcas=sub(trim, "trim", "kcas", "float"),
        machs=machs,
        coarse_machs=sub(aero, "aero", "coarse_machs", "tuple[float, ...]"),
        k=k,
        max_frequency_hz=sub(modes, "modes", "max_frequency_hz", "float"),
        min_elastic_modes=sub(modes, "modes", "min_elastic", "int"),
        modal_damping_ratio=sub(modes, "modes", "damping_ratio", "float"),
        fuselage=fuselage,
        wing=surfaces["wing"],
        htail=surfaces["htail"],
        fin=surfaces["fin"],
        engine_lbf=sub(masses, "masses", "engine_lbf", "float"),
        nose_gear_lbf=sub(masses, "masses", "nose_gear_lbf", "float"),
        main_gear_lbf=sub(masses, "masses", "main_gear_lbf", "float"),
        gear_z_ft=sub(masses, "masses", "gear_z_ft", "float"),
        fuel_outboard_eta=sub(masses, "masses", "fuel_outboard_eta", "float"),
        panels_full=pf,
        panels_coarse=pc,
        controls=controls,
        tank_locations_ft=tank_locations,
        **station_lists,
        gust_k=gust_k,
        gust_zones=gust_zones,
        monitors=monitors,
        certification=cert,
        **_ase_tables(path, raw),
        mass_cases=_mass_cases(path, raw.get("mass_cases", []), machs),
    )


def _ase_tables(path: Path, raw: dict) -> dict:
    """The spec's ``[[sensors]]`` and ``[loops.<name>]``, kept for the aircraft TOML.

    Checked as the aircraft TOML checks them (:mod:`aircraft.config`), against the generator's
    stations.
    """
    from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, parse_loops, parse_sensors

    sensors, loops = raw.get("sensors", []), raw.get("loops", {})
    try:
        parse_sensors(path, sensors, STATION_NAMES)
        parse_loops(path, path.parent, loops)
    except AircraftConfigError as exc:
        raise SpecError(str(exc)) from None
    return {
        "sensors": tuple(dict(t) for t in sensors),
        "loops": tuple((str(k), dict(v)) for k, v in loops.items()),
    }


def _strings(path: Path, key: str, v) -> tuple[str, ...]:
    if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
        _fail(path, key, f"must be a non-empty array of strings, got {v!r}")
    return tuple(v)


def _gust_zones(path: Path, raw) -> tuple[GustZoneSpec, ...]:
    if not isinstance(raw, list):
        _fail(path, "gust_zones", "must be an array of tables ([[gust_zones]])")
    out, seen = [], set()
    for i, t in enumerate(raw):
        key = f"gust_zones[{i}]."
        z = _take(path, t, key, GustZoneSpec, {"surfaces": lambda v, k: _strings(path, k, v)})
        if "surfaces" not in t:
            _fail(path, key + "surfaces", "is missing")
        bad = [s for s in z.surfaces if s not in MONITOR_SURFACES[:-1] or s in seen]
        if bad:
            _fail(path, key + "surfaces", f"has {bad[0]!r}: not a lifting surface, or in two groups")
        seen.update(z.surfaces)
        if z.max_length_ft <= 0:
            _fail(path, key + "max_length_ft", f"must be positive, got {z.max_length_ft}")
        out.append(z)
    if len({z.name for z in out}) != len(out):
        _fail(path, "gust_zones", "has a duplicated name")
    return tuple(out)


def _monitors(path: Path, raw) -> tuple[MonitorSpec, ...]:
    if not isinstance(raw, list):
        _fail(path, "monitors", "must be an array of tables ([[monitors]])")
    out = []
    for i, t in enumerate(raw):
        key = f"monitors[{i}]."
        m = _take(path, t, key, MonitorSpec)
        if m.surface not in MONITOR_SURFACES:
            _fail(path, key + "surface", f"must be one of {', '.join(MONITOR_SURFACES)}, got {m.surface!r}")
        if m.surface == "fuselage":
            if m.x_ft is None or m.side not in ("forward", "aft") or m.span_ft is not None:
                _fail(path, key + "side", "a fuselage monitor takes x_ft and side = 'forward' or 'aft'")
        elif m.span_ft is None or m.span_ft < 0 or m.x_ft is not None or m.side:
            _fail(path, key + "span_ft", "a surface monitor takes span_ft >= 0 (and no x_ft or side)")
        out.append(m)
    if len({m.name for m in out}) != len(out):
        _fail(path, "monitors", "has a duplicated name")
    return tuple(out)


def _payload(path: Path, key: str, t) -> PayloadMass:
    if not isinstance(t, dict):
        _fail(path, key, "must be a table")
    known = ("name", "weight_lbf", "x_range_ft", "z_ft", "radius_ft")
    extra = sorted(set(t) - set(known))
    if extra:
        _fail(path, f"{key}.{extra[0]}", f"is not a known key (known: {', '.join(known)})")
    for k in ("name", "weight_lbf", "x_range_ft"):
        if k not in t:
            _fail(path, f"{key}.{k}", "is missing")
    p = PayloadMass(
        name=_value(path, f"{key}.name", t["name"], "str"),
        weight_lbf=_value(path, f"{key}.weight_lbf", t["weight_lbf"], "float"),
        x_range_ft=_value(path, f"{key}.x_range_ft", t["x_range_ft"], "tuple[float, float]"),
        z_ft=_value(path, f"{key}.z_ft", t.get("z_ft", 0.0), "float"),
        radius_ft=_value(path, f"{key}.radius_ft", t.get("radius_ft", 0.0), "float"),
    )
    if p.weight_lbf <= 0:
        _fail(path, f"{key}.weight_lbf", f"must be positive, got {p.weight_lbf:g}")
    if not p.x_range_ft[0] < p.x_range_ft[1]:
        _fail(path, f"{key}.x_range_ft", f"must be [start, end] with start < end, got {list(p.x_range_ft)}")
    if p.radius_ft < 0:
        _fail(path, f"{key}.radius_ft", f"must be >= 0, got {p.radius_ft:g}")
    return p


def _mass_cases(path: Path, raw, machs: tuple[float, ...]) -> tuple[MassCaseSpec, ...]:
    """The spec's ``[[mass_cases]]`` (docs/generator.md): names, loadings and Mach subsets checked.

    The tank contents are checked against JSBSim's capacities when the generator reads the
    JSBSim aircraft (:func:`~aeroelastic_jsbsim.jsbsim_io.aircraft_xml.apply_loading`).
    """
    if not isinstance(raw, list):
        _fail(path, "mass_cases", "must be an array of tables ([[mass_cases]])")
    out = []
    for i, t in enumerate(raw):
        key = f"mass_cases[{i}]"
        if not isinstance(t, dict):
            _fail(path, key, "must be a table")
        known = ("name", "description", "source", "tank_contents_lbf", "payload", "machs")
        extra = sorted(set(t) - set(known))
        if extra:
            _fail(path, f"{key}.{extra[0]}", f"is not a known key (known: {', '.join(known)})")
        if "name" not in t or "tank_contents_lbf" not in t:
            _fail(path, f"{key}.{'name' if 'name' not in t else 'tank_contents_lbf'}", "is missing")
        name = _value(path, f"{key}.name", t["name"], "str")
        if not name or set(name) - MASS_CASE_NAME_CHARS or name == DEFAULT_MASS_CASE:
            _fail(
                path,
                f"{key}.name",
                f"must be lower-case letters, digits and _ (not {DEFAULT_MASS_CASE!r}), got {name!r}",
            )
        tanks = _value(path, f"{key}.tank_contents_lbf", t["tank_contents_lbf"], "tuple[float, ...]")
        if any(c < 0 for c in tanks):
            _fail(path, f"{key}.tank_contents_lbf", f"must be >= 0, got {list(tanks)}")
        payload = t.get("payload", [])
        if not isinstance(payload, list):
            _fail(path, f"{key}.payload", "must be an array of tables ([[mass_cases.payload]])")
        items = tuple(_payload(path, f"{key}.payload[{j}]", p) for j, p in enumerate(payload))
        if len({p.name for p in items}) != len(items):
            _fail(path, f"{key}.payload", "has a duplicated name")
        case_machs = _value(path, f"{key}.machs", t["machs"], "tuple[float, ...]") if "machs" in t else machs
        for m in case_machs:
            if not 0.0 < m < 1.0:
                _fail(path, f"{key}.machs", f"must be subsonic Mach numbers in (0, 1), got {m}")
        out.append(
            MassCaseSpec(
                name=name,
                tank_contents_lbf=tanks,
                payload=items,
                machs=tuple(sorted(case_machs)),
                description=_value(path, f"{key}.description", t.get("description", ""), "str"),
                source=_value(path, f"{key}.source", t.get("source", ""), "str"),
            )
        )
    if len({c.name for c in out}) != len(out):
        _fail(path, "mass_cases", "has a duplicated name")
    return tuple(out)
