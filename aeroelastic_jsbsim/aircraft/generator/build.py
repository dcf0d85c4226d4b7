"""Build an aircraft folder from a spec: modal models (one ``.npz`` per Mach) and the aircraft TOML.

Steps (docs/generator.md): read the JSBSim aircraft and trim it (the loading to match); lay out
the planforms; build the stick model and calibrate its mass groups to JSBSim's mass, CG and
inertia; compute free-free modes; build the doublet-lattice grid, its splines and controls; at
each Mach number compute the AICs and the generalized aerodynamic forces (motion, control,
vertical and lateral gust referenced at the nose); write the files. Deterministic: the same spec
gives the same files.
"""

from __future__ import annotations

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
from aeroelastic_jsbsim.aircraft.generator.spec import AircraftSpec
from aeroelastic_jsbsim.aircraft.generator.structure import Structure, build_structure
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
    the nearest node of its component (:func:`beam.point_motion_matrix`): its rotation is the
    node's, the mode slope a rate gyro there feels (docs/ase.md).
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


def aircraft_toml(spec: AircraftSpec, jsb: JsbsimAircraft, ms: ModeSet, files, stations, ref_length) -> str:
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
        Override the Mach numbers.
    log : callable
        Receives progress lines.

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
    ms = build_modes(st, jsb.cg_ft, spec.max_frequency_hz, spec.min_elastic_modes, spec.modal_damping_ratio)
    log(
        f"structure: {st.model.n_nodes} nodes, {len(st.model.elements)} elements; "
        f"{len(ms.frequency_hz)} elastic modes up to {ms.frequency_hz[-1]:.2f} Hz"
    )
    for lab, f in zip(ms.labels[6:], ms.frequency_hz, strict=True):
        log(f"    {f:7.3f} Hz  {lab}")
    grid = build_panels(geo, spec.panels_coarse if coarse else spec.panels_full)
    log(f"panels: {grid.n} boxes (full span)")
    mot_l = np.einsum("jad,dm->jam", spline_matrices(grid, geo, st, 0.25), ms.phi)
    mot_j = np.einsum("jad,dm->jam", spline_matrices(grid, geo, st, 0.75), ms.phi)
    c_trans, c_rot, hinges = control_fields(grid, geo)
    mu_c = control_mass_matrix(st, control_items, hinges, ms.phi)
    stations = station_points(jsb, geo)
    s_modes, s_rot = station_motions(st, stations, ms.phi)
    b = jsb.chord_ft / 2
    gust_dirs = np.array(list(GUST_DIRECTIONS.values()))
    zones = gust_zones(grid, spec.gust_zones, str(spec.path)) if spec.gust_zones else None
    if zones is not None:
        log(
            f"gust zones: {len(zones.names)} ("
            + ", ".join(f"{n} x {x:.1f} ft" for n, x in zip(zones.names, zones.x, strict=True))
            + f"), longest {zones.length.max():.2f} ft"
        )
    mons = build_monitors(spec.monitors, geo, st, grid, ms.phi, str(spec.path)) if spec.monitors else None
    if mons is not None:
        log(f"monitor stations: {', '.join(mons.names)}")
    zone_arg = None if zones is None else (zones.zone_of_box, zones.x, np.array(GUST_DIRECTIONS["vertical"]))
    machs = machs or (spec.coarse_machs if coarse else spec.machs)
    modes = (mot_l[:, :3], mot_j[:, :3], mot_j[:, 3:], c_trans, c_rot, gust_dirs)

    def gafs_at(qjj, k_all, k, **kw):  # the GAFs at the reduced frequencies k (a subset of k_all)
        q = qjj[np.searchsorted(k_all, k)]
        return dlm.generalized_aero_forces(grid, q, k, b, *modes, GUST_REFERENCE_X_FT, **kw)

    files = []
    for mach in machs:
        k_all = np.union1d(spec.k, spec.gust_k)
        log(f"Mach {mach}: doublet-lattice AICs at {len(k_all)} reduced frequencies")
        qjj = dlm.aic_matrices(grid, mach, k_all, b, progress=lambda s: log("  " + s))
        base = gafs_at(qjj, k_all, spec.k)
        load_k = spec.gust_k or spec.k
        weights = None if mons is None else mons.box_weights
        gafs = gafs_at(qjj, k_all, load_k, gust_zones=zone_arg, load_weights=weights)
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
        model = ModalModel(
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
            control_mass=mu_c,
            gust_gaf=base.gust,
            gust_names=tuple(GUST_DIRECTIONS),
            station_names=tuple(stations),
            station_modes=s_modes,
            station_rotations=s_rot,
            units="US",
            source=f"build-aircraft {spec.path.name}",
            **extra,
        )
        fname = f"{spec.name}_M{round(mach * 100):03d}.npz"
        model.save(out / fname)
        files.append((mach, fname))
        log(f"  wrote {fname}")
    toml_path = out / f"{spec.name}.toml"
    _write_text_atomic(toml_path, aircraft_toml(spec, jsb, ms, files, stations, b))
    log(f"wrote {toml_path.name}; total {time.time() - t0:.1f} s")
    return BuildResult(jsb, geo, st, ms, grid, tuple(files), toml_path, zones, mons)
