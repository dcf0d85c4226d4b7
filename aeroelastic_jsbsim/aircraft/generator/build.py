"""Build an aircraft folder from a spec: modal models (one ``.npz`` per Mach) and the aircraft TOML.

Steps (docs/generator.md): read the JSBSim aircraft and trim it (the loading to match); lay out
the planforms; build the stick model and calibrate its mass groups to JSBSim's mass, CG and
inertia; compute free-free modes; build the doublet-lattice grid, its splines and controls; at
each Mach number compute the AICs and the generalized aerodynamic forces (motion, control,
vertical and lateral gust referenced at the nose); write the files. Deterministic: the same spec
gives the same files.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.aircraft.generator.geometry import Geometry, build_geometry
from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import JsbsimAircraft, read_jsbsim_aircraft
from aeroelastic_jsbsim.aircraft.generator.loads import GustZones, Monitors, build_monitors, gust_zones
from aeroelastic_jsbsim.aircraft.generator.modes import ModeSet, build_modes
from aeroelastic_jsbsim.aircraft.generator.panels import (
    CONTROLS,
    build_panels,
    control_fields,
    control_mass_matrix,
    spline_matrices,
)
from aeroelastic_jsbsim.aircraft.generator.spec import DEFAULT_MASS_CASE, AircraftSpec, MassCaseSpec
from aeroelastic_jsbsim.aircraft.generator.structure import Structure, build_structure, fuel_tank_locations
from aeroelastic_jsbsim.model.modal import ModalModel
from aeroelastic_jsbsim.sources import beam, dlm
from aeroelastic_jsbsim.units import IN_PER_FT

GUST_DIRECTIONS = {"vertical": (0.0, 0.0, 1.0), "lateral": (0.0, 1.0, 0.0)}
GUST_REFERENCE_X_FT = 0.0
"""The gust reference point x0 of generated aircraft: the nose (docs/method.md §11)."""


@dataclass(frozen=True)
class BuildResult:
    """What :func:`build_aircraft` made (for reports and tests)."""

    jsbsim: JsbsimAircraft
    geometry: Geometry
    structure: Structure
    modes: ModeSet
    grid: dlm.PanelGrid
    files: tuple[tuple[float, str], ...]
    toml_path: Path
    zones: GustZones | None = None
    monitors: Monitors | None = None
    mass_cases: tuple = ()  # (MassCaseSpec, JsbsimAircraft, Structure, ModeSet, files) of each mass case


def station_points(jsb: JsbsimAircraft, geo: Geometry) -> dict:
    """Name -> (position ft, component): JSBSim's eyepoint, the CG, tips of wing, tail and fin.

    Parameters
    ----------
    jsb : JsbsimAircraft
        JSBSim's aircraft data (eyepoint and trimmed CG, ft, structural frame).
    geo : Geometry
        The planforms (their tips).

    Returns
    -------
    dict of str to (numpy.ndarray, str)
        Station name -> (position (3,), ft, structural frame x aft, y right, z up; the component
        carrying it).
    """
    return {
        "pilot": (jsb.eyepoint_ft, "fuselage"),
        "cg": (jsb.cg_ft, "fuselage"),
        "left_wing_tip": (geo.wing_l.point(1.0, geo.wing_l.ea_fraction), "wing_left"),
        "right_wing_tip": (geo.wing_r.point(1.0, geo.wing_r.ea_fraction), "wing_right"),
        "left_htail_tip": (geo.htail_l.point(1.0, geo.htail_l.ea_fraction), "htail_left"),
        "right_htail_tip": (geo.htail_r.point(1.0, geo.htail_r.ea_fraction), "htail_right"),
        "fin_tip": (geo.fin.point(1.0, geo.fin.ea_fraction), "fin"),
    }


def station_motions(st: Structure, stations: dict, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Translations and rotations of the stations per unit modal coordinate.

    (n_stations, 3, N) translations and (n_stations, 3, N) rotations (rad, about the
    paper's X, Y, Z) of each station per unit modal coordinate. A station moves rigidly with
    the nearest node of its component (:func:`~.beam.point_motion_matrix`): its rotation is the
    node's, the mode slope a rate gyro there feels (docs/ase.md). ``docs/method.md §1``.

    Parameters
    ----------
    st : Structure
        The stick model (its nodes, fuselage nodes and component chains).
    stations : dict of str to (numpy.ndarray, str)
        Station name -> (position (3,), ft, structural frame; the component carrying it), as
        :func:`station_points` gives.
    phi : numpy.ndarray, shape (n_dof, N)
        Mode shapes on the stick model's degrees of freedom (:class:`~.modes.ModeSet`'s
        ``phi``).

    Returns
    -------
    translations : numpy.ndarray, shape (n_stations, 3, N)
        Station translations per unit modal coordinate (ft), in the order of ``stations``.
    rotations : numpy.ndarray, shape (n_stations, 3, N)
        Station rotations per unit modal coordinate (rad, about X, Y, Z).
    """
    xyz = st.model.xyz
    nd = st.model.n_dof
    out = []
    for _name, (p, comp) in stations.items():
        nodes = st.fus_nodes if comp == "fuselage" else st.chains[comp]
        node = int(nodes[np.argmin(np.linalg.norm(xyz[nodes] - p, axis=1))])
        out.append(beam.point_motion_matrix(xyz, node, p, nd) @ phi)
    out = np.array(out).reshape(len(stations), 6, phi.shape[1])
    return out[:, :3], out[:, 3:]


def _names(names) -> str:
    return "[" + ", ".join(f'"{n}"' for n in names) + "]"


def _toml_string(s: str) -> str:
    """A TOML basic string (backslashes and quotes escaped)."""
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _toml_value(v) -> str:
    """A TOML value: string, bool, number, list or (inline) table."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_toml_string(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"no TOML form for {v!r}")


def _ase_lines(spec: AircraftSpec) -> list[str]:
    """The spec's ``[[sensors]]`` and ``[loops.<name>]`` tables for the aircraft TOML."""
    lines = []
    for t in spec.sensors:
        lines += ["[[sensors]]", *(f"{k} = {_toml_value(v)}" for k, v in t.items()), ""]
    for name, t in spec.loops:
        lines += [f"[loops.{name}]", *(f"{k} = {_toml_value(v)}" for k, v in t.items()), ""]
    return lines


def _vec(v, nd=4) -> str:
    return "[" + ", ".join(f"{x:.{nd}f}" for x in v) + "]"


def _mass_case_lines(case: MassCaseSpec, jsb: JsbsimAircraft, ms: ModeSet, files, locations) -> list[str]:
    """The ``[[mass_cases]]`` table of one mass case in the aircraft TOML."""
    j = jsb.inertia_slugft2
    lines = [
        "[[mass_cases]]",
        f"name = {_toml_string(case.name)}",
        f"description = {_toml_string(case.description)}",
        f"source = {_toml_string(case.source)}",
        f"tank_contents_lbf = {_toml_value([float(c) for c in case.tank_contents_lbf])}  # JSBSim's order",
        "tank_locations_ft = [" + ", ".join(_vec(p, 4) for p in locations) + "]  # the structure's fuel",
        f"mass_slug = {jsb.mass_slug:.4f}",
        f"cg_ft = {_vec(jsb.cg_ft, 6)}  # JSBSim at this loading, as trimmed; the rigid modes' point",
        f"cg_in = {_vec(jsb.cg_ft * IN_PER_FT, 3)}",
        f"inertia_about_cg_slugft2 = {{ xx = {j[0, 0]:.1f}, yy = {j[1, 1]:.1f}, zz = {j[2, 2]:.1f}, "
        f"xz = {j[0, 2]:.1f} }}",
        "labels = [" + ", ".join(f'"{x}"' for x in ms.labels) + "]",
        "elastic_frequency_hz = " + _vec(ms.frequency_hz, 3),
        "models = [" + ", ".join(f'{{ mach = {m:.3f}, file = "{f}" }}' for m, f in files) + "]",
        "",
    ]
    for p in case.payload:
        lines += [
            "[[mass_cases.payload]]",
            f"name = {_toml_string(p.name)}",
            f"weight_lbf = {p.weight_lbf!r}",
            f"x_range_ft = {_toml_value([float(v) for v in p.x_range_ft])}",
            f"z_ft = {p.z_ft!r}",
            f"radius_ft = {p.radius_ft!r}",
            "",
        ]
    return lines


def aircraft_toml(
    spec: AircraftSpec, jsb: JsbsimAircraft, ms: ModeSet, files, stations, ref_length, mass_cases=()
) -> str:
    """Text of the aircraft folder's TOML (schema 1; docs/reference/aircraft-toml.md gives the keys).

    Parameters
    ----------
    spec : AircraftSpec
        The spec file (name, description, certification, controls).
    jsb : JsbsimAircraft
        JSBSim's aircraft data (name, loading, reference chord, areas).
    ms : ModeSet
        The modes (labels, elastic frequencies, damping).
    files : sequence of (float, str)
        (Mach, model file name) of each model file.
    stations : dict of str to (numpy.ndarray, str)
        From :func:`station_points`.
    ref_length : float
        Reference semi-chord b (ft).
    mass_cases : sequence of (MassCaseSpec, JsbsimAircraft, ModeSet, files, tank locations)
        The mass cases besides the default loading (``[[mass_cases]]``).

    Returns
    -------
    str
        The TOML text.
    """
    j = jsb.inertia_slugft2
    lines = [
        f"# {spec.name}: generated by `aeroelastic-jsbsim build-aircraft` from {spec.path.name};",
        "# do not edit by hand. Keys are documented in README.md.",
        "schema_version = 1",
        f'name = "{spec.name}"',
        f'description = "{spec.description}"',
        "",
        "[jsbsim]",
        f'aircraft = "{jsb.name}"  # JSBSim base aircraft (in jsbsim.get_default_root_dir()/aircraft)',
        "",
        "[loading]",
        f'description = "JSBSim {jsb.name} default loading: empty weight {jsb.empty_weight_lbf:.0f} lbf '
        f"plus tank contents {sum(c for _, c in jsb.tanks):.0f} lbf, as trimmed at "
        f'{spec.trim_altitude_ft:.0f} ft, {spec.trim_kcas:.0f} KCAS"',
        f"mass_slug = {jsb.mass_slug:.4f}",
        f"cg_ft = {_vec(jsb.cg_ft, 6)}  # structural frame (x aft, y right, z up), JSBSim origin",
        f"cg_in = {_vec(jsb.cg_ft * IN_PER_FT, 3)}",
        f"inertia_about_cg_slugft2 = {{ xx = {j[0, 0]:.1f}, yy = {j[1, 1]:.1f}, zz = {j[2, 2]:.1f}, "
        f"xz = {j[0, 2]:.1f} }}  # tensor, paper axes",
        "",
        "[conventions]",
        'units = "US"  # slug, ft, s, rad, lbf',
        'axes = "paper MFP axes: X aft, Y starboard, Z up (directions of the JSBSim structural frame)"',
        'rigid_modes = "f g h phi theta psi: unit translations along and rotations about X, Y, Z through the '
        'reference point"',
        'gaf = "Nastran QHH: generalized force = qbar * Q(k) @ e for e = e0 exp(+i omega t); '
        'k = omega b / U"',
        'control_gaf = "per radian of surface rotation (positive as in [controls])"',
        'gust_gaf = "per unit gust angle v_g/U along +Z (vertical) or +Y (lateral); penetration phase '
        'exp(-i k (x - x0)/b) inside, x0 = gust_reference_x_ft"',
        'elastic_mode_scaling = "largest translation of each elastic mode = 1 ft"',
        f"modal_damping_ratio = {spec.modal_damping_ratio}",
        "",
        "[reference]",
        'point = "cg"',
        f"point_ft = {_vec(jsb.cg_ft, 6)}",
        f"ref_length_ft = {ref_length:.4f}  # b = half of JSBSim's mean chord",
        f"ref_chord_ft = {jsb.chord_ft:.4f}",
        f"wing_area_ft2 = {jsb.wing_area_ft2:.2f}",
        f"wing_span_ft = {jsb.wing_span_ft:.3f}",
        "gust_reference_x_ft = 0.0  # the nose",
        "",
    ]
    if spec.certification:
        c = spec.certification
        lines += [
            "[certification]  # CS-25.341 design weights (F_g) and maximum operating altitude",
            f"mtow_lb = {c['mtow_lb']:.1f}",
            f"mlw_lb = {c['mlw_lb']:.1f}",
            f"mzfw_lb = {c['mzfw_lb']:.1f}",
            f"zmo_ft = {c['zmo_ft']:.1f}",
            *(f"{k} = {c[k]:g}" for k in ("vc_keas", "mc", "vd_keas", "md") if k in c),
            f"source = {_toml_string(c.get('source', ''))}",
            "",
        ]
    for mach, fname in files:
        lines += ["[[models]]", f"mach = {mach:.3f}", f'file = "{fname}"', ""]
    for name in CONTROLS:
        c = spec.controls[name]
        lines += [
            f"[controls.{name}]",
            f'jsbsim_property = "{c.jsbsim_property}"',
            f'command_property = "{c.command_property}"',
            f"sign = {c.sign!r}",
            f'positive = "{c.positive}"',
            "",
        ]
    for name, d in GUST_DIRECTIONS.items():
        lines += [f"[gusts.{name}]", f"direction = {list(d)}", ""]
    for name, (p, comp) in stations.items():
        lines += [
            f"[stations.{name}]",
            f"position_ft = {_vec(p, 6)}",
            f"position_in = {_vec(p * IN_PER_FT, 2)}",
            f'attached_to = "{comp}"',
            "",
        ]
    lines += [
        "[outputs]",
        f"load_factor_stations = {_names(spec.load_factor_stations)}  # n_z printed (min, max) and "
        "plotted by `maneuver`",
        f"acceleration_stations = {_names(spec.acceleration_stations)}  # vertical acceleration plotted by "
        "`maneuver --plot`",
        "",
        "[modes]",
        "labels = [" + ", ".join(f'"{s}"' for s in ms.labels) + "]",
        "elastic_frequency_hz = " + _vec(ms.frequency_hz, 3),
        "",
    ]
    lines += _ase_lines(spec)
    for case, cj, cms, cfiles, locs in mass_cases:
        lines += _mass_case_lines(case, cj, cms, cfiles, locs)
    return "\n".join(lines)


def _write_text_atomic(path: Path, text: str) -> None:
    from aeroelastic_jsbsim.outputs import write_text

    write_text(path, text, option="-o/--output")


def build_aircraft(
    spec: AircraftSpec,
    out_dir: str | Path,
    coarse: bool = False,
    machs: tuple[float, ...] | None = None,
    log: Callable[[str], None] = lambda s: None,
    mass_cases_only: bool = False,
) -> BuildResult:
    """Build the aircraft folder ``out_dir`` from ``spec`` (docs/generator.md).

    Parameters
    ----------
    spec : AircraftSpec
        From :func:`~aeroelastic_jsbsim.aircraft.generator.spec.load_spec`.
    out_dir : str or Path
        Folder to write (created); the model files are ``<name>_M<100 Mach>.npz``.
    coarse : bool
        The spec's coarse panel grid and coarse Mach list (a few seconds; for tests).
    machs : tuple of float, optional
        Override the Mach numbers (of every loading).
    log : callable
        Receives progress lines.
    mass_cases_only : bool
        Write only the mass cases' model files (``<name>_<case>_M<100 Mach>.npz``) and the TOML;
        the default loading's model files are left as they are (its structure and modes are
        still built: the mass cases start from them).

    Each ``[[mass_cases]]`` of the spec gets its own structure (the default's structure groups,
    its fuel and payload), modes and GAFs at its Mach numbers; the doublet-lattice AICs
    depend only on the geometry, Mach and k, so each Mach's are computed once for every
    loading.

    Returns
    -------
    BuildResult
    """
    t0 = time.time()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    log(
        f"reading JSBSim {spec.jsbsim_aircraft} and trimming at {spec.trim_altitude_ft:g} ft, "
        f"{spec.trim_kcas:g} KCAS"
    )
    jsb = read_jsbsim_aircraft(spec)
    log(
        f"  JSBSim loading: mass {jsb.mass_slug:.1f} slug, CG {np.round(jsb.cg_ft * IN_PER_FT, 2)} in, "
        f"Ixx {jsb.inertia_slugft2[0, 0]:.0f} Iyy {jsb.inertia_slugft2[1, 1]:.0f} "
        f"Izz {jsb.inertia_slugft2[2, 2]:.0f} Ixz {jsb.inertia_slugft2[0, 2]:.0f}"
    )
    geo = build_geometry(spec, jsb)
    st, control_items = build_structure(spec, jsb, geo)
    log("  mass calibration factors: " + ", ".join(f"{g} {s:.3f}" for g, s in st.calibration.items()))
    grid = build_panels(geo, spec.panels_coarse if coarse else spec.panels_full)
    log(f"panels: {grid.n} boxes (full span)")
    b = jsb.chord_ft / 2
    zones = gust_zones(grid, spec.gust_zones, str(spec.path)) if spec.gust_zones else None
    if zones is not None:
        log(
            f"gust zones: {len(zones.names)} ("
            + ", ".join(f"{n} x {x:.1f} ft" for n, x in zip(zones.names, zones.x, strict=True))
            + f"), longest {zones.length.max():.2f} ft"
        )

    def loading_model(j: JsbsimAircraft, s: Structure, items, n_elastic: int | None = None):
        if n_elastic is None:
            ms = build_modes(
                s, j.cg_ft, spec.max_frequency_hz, spec.min_elastic_modes, spec.modal_damping_ratio
            )
        else:  # a mass case: as many elastic modes as the default loading (the same state size)
            ms = build_modes(s, j.cg_ft, 0.0, n_elastic, spec.modal_damping_ratio)
        log(
            f"[{j.mass_case}] structure: {s.model.n_nodes} nodes, {len(s.model.elements)} elements; "
            f"{len(ms.frequency_hz)} elastic modes up to {ms.frequency_hz[-1]:.2f} Hz"
        )
        for lab, f in zip(ms.labels[6:], ms.frequency_hz, strict=True):
            log(f"    {f:7.3f} Hz  {lab}")
        stations = station_points(j, geo)
        mons = build_monitors(spec.monitors, geo, s, grid, ms.phi, str(spec.path)) if spec.monitors else None
        if mons is not None:
            log(f"monitor stations: {', '.join(mons.names)}")
        return {
            "jsb": j,
            "st": s,
            "ms": ms,
            "mot_l": np.einsum("jad,dm->jam", spline_matrices(grid, geo, s, 0.25), ms.phi),
            "mot_j": np.einsum("jad,dm->jam", spline_matrices(grid, geo, s, 0.75), ms.phi),
            "mu_c": control_mass_matrix(s, items, hinges, ms.phi),
            "stations": stations,
            "station_motion": station_motions(s, stations, ms.phi),
            "mons": mons,
            "files": [],
        }

    c_trans, c_rot, hinges = control_fields(grid, geo)
    default = loading_model(jsb, st, control_items)
    default_machs = machs or (spec.coarse_machs if coarse else spec.machs)
    plan = [] if mass_cases_only else [(default, default_machs, f"{spec.name}_M")]
    locations = fuel_tank_locations(st, jsb) if spec.mass_cases else ()
    cases = []
    for case in spec.mass_cases:
        loading = dataclasses.replace(case.loading, tank_locations_ft=locations)
        cj = read_jsbsim_aircraft(spec, loading)
        log(
            f"mass case {case.name}: JSBSim mass {cj.mass_slug:.1f} slug, "
            f"CG {np.round(cj.cg_ft * IN_PER_FT, 2)} in, "
            f"Ixx {cj.inertia_slugft2[0, 0]:.0f} Iyy {cj.inertia_slugft2[1, 1]:.0f} "
            f"Izz {cj.inertia_slugft2[2, 2]:.0f}"
        )
        cst, citems = build_structure(spec, cj, geo, scales=st.calibration)
        variant = loading_model(cj, cst, citems, len(default["ms"].frequency_hz))
        cases.append((case, variant))
        case_machs = machs or (spec.coarse_machs if coarse else case.machs)
        plan.append((variant, case_machs, f"{spec.name}_{case.name}_M"))
    gust_dirs = np.array(list(GUST_DIRECTIONS.values()))
    zone_arg = None if zones is None else (zones.zone_of_box, zones.x, np.array(GUST_DIRECTIONS["vertical"]))
    k_all = np.union1d(spec.k, spec.gust_k)
    for mach in sorted({m for _, ms_, _ in plan for m in ms_}):
        log(f"Mach {mach}: doublet-lattice AICs at {len(k_all)} reduced frequencies")
        qjj = dlm.aic_matrices(grid, mach, k_all, b, progress=lambda s: log("  " + s))
        for v, v_machs, prefix in plan:
            if mach in v_machs:
                fname = f"{prefix}{round(mach * 100):03d}.npz"
                _loading_file(
                    spec, v, qjj, k_all, mach, grid, b, c_trans, c_rot, gust_dirs, zones, zone_arg
                ).save(out / fname)
                v["files"].append((mach, fname))
                log(f"  wrote {fname}")
    if mass_cases_only:  # the default loading's files as they are in the folder
        default["files"] = [(m, f"{spec.name}_M{round(m * 100):03d}.npz") for m in default_machs]
    toml_path = out / f"{spec.name}.toml"
    extra = [(c, v["jsb"], v["ms"], v["files"], locations) for c, v in cases]
    text = aircraft_toml(spec, jsb, default["ms"], default["files"], default["stations"], b, extra)
    _write_text_atomic(toml_path, text)
    log(f"wrote {toml_path.name}; total {time.time() - t0:.1f} s")
    return BuildResult(
        jsb,
        geo,
        st,
        default["ms"],
        grid,
        tuple(default["files"]),
        toml_path,
        zones,
        default["mons"],
        tuple((c, v["jsb"], v["st"], v["ms"], tuple(v["files"])) for c, v in cases),
    )


def _loading_file(
    spec, v, qjj, k_all, mach, grid, b, c_trans, c_rot, gust_dirs, zones, zone_arg
) -> ModalModel:
    """The modal model of one loading ``v`` at one Mach from that Mach's AICs ``qjj``."""
    mot_l, mot_j, ms, mons = v["mot_l"], v["mot_j"], v["ms"], v["mons"]
    modes = (mot_l[:, :3], mot_j[:, :3], mot_j[:, 3:], c_trans, c_rot, gust_dirs)

    def gafs_at(k, **kw):  # the GAFs at the reduced frequencies k (a subset of k_all)
        q = qjj[np.searchsorted(k_all, k)]
        return dlm.generalized_aero_forces(grid, q, k, b, *modes, GUST_REFERENCE_X_FT, **kw)

    base = gafs_at(spec.k)
    load_k = spec.gust_k or spec.k
    weights = None if mons is None else mons.box_weights
    gafs = gafs_at(load_k, gust_zones=zone_arg, load_weights=weights)
    extra = {}
    if spec.gust_k:
        extra.update(
            fine_k=np.array(spec.gust_k),
            fine_gaf=gafs.motion,
            fine_control_gaf=gafs.control,
            fine_gust_gaf=gafs.gust,
        )
    if zones is not None:
        extra.update(gust_zone_names=zones.names, gust_zone_x=zones.x, gust_zone_gaf=gafs.gust_zone)
    if mons is not None:

        def per_monitor(a):
            return a.reshape(a.shape[0], len(mons.names), 3, a.shape[2])

        extra.update(
            monitor_names=mons.names,
            monitor_points=mons.points,
            monitor_axes=mons.axes,
            monitor_inertia=mons.inertia,
            monitor_gaf=per_monitor(gafs.load_motion),
            monitor_control_gaf=per_monitor(gafs.load_control),
            monitor_gust_gaf=per_monitor(gafs.load_gust),
        )
        if zones is not None:
            extra["monitor_gust_zone_gaf"] = per_monitor(gafs.load_gust_zone)
    s_modes, s_rot = v["station_motion"]
    return ModalModel(
        mass=ms.mass,
        stiffness=ms.stiffness,
        damping=ms.damping,
        k=np.array(spec.k),
        gaf=base.motion,
        ref_length=b,
        mach=mach,
        mode_labels=ms.labels,
        control_gaf=base.control,
        control_names=CONTROLS,
        control_mass=v["mu_c"],
        gust_gaf=base.gust,
        gust_names=tuple(GUST_DIRECTIONS),
        station_names=tuple(v["stations"]),
        station_modes=s_modes,
        station_rotations=s_rot,
        units="US",
        source=f"build-aircraft {spec.path.name}"
        + ("" if v["jsb"].mass_case == DEFAULT_MASS_CASE else f" mass case {v['jsb'].mass_case}"),
        **extra,
    )
