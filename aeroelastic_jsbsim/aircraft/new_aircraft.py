"""An aircraft folder from the user's own modal model files (``aeroelastic-jsbsim new-aircraft``).

Given a JSBSim aircraft name and one model file per Mach number (docs/method.md §1), write the
aircraft TOML (``aircraft.py`` schema 1) and copy the model files beside it. What the files say
is taken from them: the Mach table (each file's ``mach``), the controls, gusts and stations
(their names), the station positions (from the rigid columns of ``station_modes``: a unit
rotation about the reference point moves a point at r by omega x r). What they cannot say is
inferred where a rule exists, else written as ``"TO FILL"`` with a ``# TO FILL`` comment, and
a folder holding such an entry is refused (:func:`~.unfilled_entries`):

* controls named ``elevator``, ``aileron``, ``rudder`` get JSBSim's usual properties
  (``DEFAULT_CONTROLS``) when the JSBSim aircraft has them, and their sign from the model's
  own steady moment per radian (Re Q_c at the smallest k on theta, phi, psi) against the
  moment of JSBSim's positive deflection (elevator trailing edge down: nose down; left aileron
  trailing edge down: right wing down; rudder trailing edge left: nose left). Every other
  control is to fill;
* gusts named ``vertical``/``lateral`` (or whose GAF at the smallest k acts ten times more on
  h than on g, or the reverse) get their direction;
* the reference point is ``--reference-point-ft`` or, by default, JSBSim's CG at its default
  loading (the rigid modes must then be about the CG: the check below sees an offset through
  the translation-rotation coupling of the rigid block).

Nastran's 0 Hz modes (``import-nastran`` labels them ``rigid1, ...``) are rigid-body motions of
unknown direction, mass-normalised about no particular point; ``unit_rigid_modes`` turns
them into the unit rigid-body modes about the CG a free-flying model needs, from their
eigenvectors at the grid points (an exact change of the modal basis: no new Nastran run).

The folder is checked as every run is (:func:`~.compare_models`): the models'
rigid-body mass, CG and inertia against JSBSim's at its default loading (after ``run_ic``;
the loading does not depend on the flight condition), refused beyond 2 % unless allowed.
"""

from __future__ import annotations

import dataclasses
import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import TO_FILL
from aeroelastic_jsbsim.aircraft.mass_check import (
    DEFAULT_TOLERANCE,
    MassMismatchError,
    compare_models,
    jsbsim_rigid_properties,
    model_rigid_properties,
)
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.model.modal import RIGID_LABELS, UNKNOWN_RIGID, ModalModel, load_model
from aeroelastic_jsbsim.outputs import write_text, written

DEFAULT_CONTROLS = {
    # name: (position property, command property, rigid mode of its moment, the sign of that
    #        moment for JSBSim's positive deflection in the paper's axes, the positive sense)
    "elevator": (
        "fcs/elevator-pos-rad",
        "fcs/elevator-cmd-norm",
        "theta",
        -1.0,
        "trailing edge down, both halves: nose-down pitching moment",
    ),
    "aileron": (
        "fcs/left-aileron-pos-rad",
        "fcs/aileron-cmd-norm",
        "phi",
        -1.0,
        "left trailing edge down, right trailing edge up: right-wing-down rolling moment",
    ),
    "rudder": (
        "fcs/rudder-pos-rad",
        "fcs/rudder-cmd-norm",
        "psi",
        1.0,
        "trailing edge to port (left): nose-left yawing moment",
    ),
}
"""JSBSim's usual surface properties for controls of these names, and the steady moment of
JSBSim's positive deflection (paper axes: theta nose up, phi right wing up, psi nose left)."""

SIGN_RATIO = 1e-3
"""A control's moment on its rigid mode must be at least this fraction of its largest rigid
generalized force for its sign to be inferred."""


class NewAircraftError(InputError):
    """The model files cannot make an aircraft folder (one-line message naming the file)."""


@dataclass(frozen=True)
class NewAircraftResult:
    """What :func:`~.new_aircraft` wrote.

    The TOML, the copied model files (Mach, name), the dotted keys left to fill, the largest
    difference of each quantity in the mass check, and its warnings (allowed mismatches).
    """

    toml_path: Path
    files: tuple[tuple[float, str], ...]
    to_fill: tuple[str, ...]
    largest_difference: dict[str, float]
    warnings: tuple[str, ...]


@dataclass(frozen=True)
class JsbsimDefaults:
    """A stock JSBSim aircraft at its default loading.

    Its mass properties (:func:`~.read_mass_properties`), mean chord (ft) and a
    test for the properties it has.
    """

    name: str
    mass_properties: object
    chord_ft: float
    has_property: object  # callable: name -> bool


def read_jsbsim_defaults(name: str) -> JsbsimDefaults:
    """Load JSBSim's ``name`` (its own data folder), ``run_ic`` and read its default loading.

    Parameters
    ----------
    name : str
        A folder of ``jsbsim.get_default_root_dir()/aircraft`` (``737``, ``B747``).

    Returns
    -------
    JsbsimDefaults
        Its mass properties at the default loading, mean chord (ft) and a test for the
        properties it has.
    """
    import jsbsim

    from aeroelastic_jsbsim.jsbsim_io.link import read_mass_properties, silenced_output

    root = Path(jsbsim.get_default_root_dir())
    if not (root / "aircraft" / name / f"{name}.xml").is_file():
        raise NewAircraftError(f"--jsbsim {name}: JSBSim has no aircraft {name!r} in {root / 'aircraft'}")
    with silenced_output(stderr=True):
        fdm = jsbsim.FGFDMExec(str(root))
        fdm.set_debug_level(0)
        ok = fdm.load_model(name)
        if ok:
            fdm["ic/h-sl-ft"] = 20000.0
            fdm["ic/vc-kts"] = 280.0
            fdm.run_ic()
    if not ok:
        raise NewAircraftError(f"--jsbsim {name}: JSBSim could not load the aircraft")
    pm = fdm.get_property_manager()
    return JsbsimDefaults(name, read_mass_properties(fdm), float(fdm["metrics/cbarw-ft"]), pm.hasNode)


def _load_models(paths) -> list[tuple[Path, ModalModel]]:
    if not paths:
        raise NewAircraftError("new-aircraft needs at least one --model file")
    models = [(Path(p), load_model(p)) for p in paths]
    p0, m0 = models[0]
    for p, m in models[1:]:
        for what in ("units", "mode_labels", "control_names", "gust_names", "station_names"):
            if getattr(m, what) != getattr(m0, what):
                raise NewAircraftError(
                    f"{p}: {what} {getattr(m, what)!r} differ from {p0.name}'s {getattr(m0, what)!r}: "
                    "the models of one aircraft share their modes, controls, gusts and stations"
                )
    machs = [m.mach for _, m in models]
    if len(set(machs)) != len(machs):
        raise NewAircraftError(f"two --model files have the same Mach number ({sorted(machs)})")
    names = [p.name for p, _ in models]
    if len(set(names)) != len(names):
        raise NewAircraftError(f"two --model files have the same file name ({sorted(names)})")
    return sorted(models, key=lambda pm: pm[1].mach)


def _idx(model: ModalModel, label: str) -> int | None:
    return model.mode_labels.index(label) if label in model.mode_labels else None


def control_sign(model: ModalModel, name: str) -> float | None:
    """The sign of a usual control: the model's steady moment against JSBSim's convention.

    Parameters
    ----------
    model : ModalModel
        The modal model (its control GAF and rigid-body modes).
    name : str
        The control (``elevator``, ``aileron``, ``rudder``: ``DEFAULT_CONTROLS``).

    Returns
    -------
    float or None
        +1 when the model's positive rotation of ``name`` gives the moment of JSBSim's positive
        deflection at the smallest tabulated k, -1 when the opposite; None when it cannot be told
        (another name, no such rigid mode, a negligible moment).
    """
    if name not in DEFAULT_CONTROLS or name not in model.control_names:
        return None
    _, _, mode, expected, _ = DEFAULT_CONTROLS[name]
    i = _idx(model, mode)
    if i is None:
        return None
    q = np.real(model.control_gaf[0, :, model.control_names.index(name)])
    rigid = [j for j in (_idx(model, c) for c in ("f", "g", "h", "phi", "theta", "psi")) if j is not None]
    scale = float(np.max(np.abs(q[rigid]))) if rigid else 0.0
    if not scale > 0 or abs(q[i]) < SIGN_RATIO * scale:
        return None
    return 1.0 if np.sign(q[i]) == np.sign(expected) else -1.0


def gust_direction(model: ModalModel, name: str) -> tuple[float, float, float] | None:
    """(0, 0, 1) vertical or (0, 1, 0) lateral, from the name or the gust GAF; None if unclear.

    Parameters
    ----------
    model : ModalModel
        The modal model (its gust GAF on the rigid-body modes).
    name : str
        The gust input (``vertical``, ``lateral`` or another name).

    Returns
    -------
    tuple of float or None
        The unit gust direction in paper axes; None when neither the name nor the GAF (ten times
        more force on h than on g, or the reverse) tells.
    """
    low = name.lower()
    if "vert" in low:
        return (0.0, 0.0, 1.0)
    if "lat" in low:
        return (0.0, 1.0, 0.0)
    ig, ih = _idx(model, "g"), _idx(model, "h")
    if ig is None or ih is None:
        return None
    q = np.abs(np.real(model.gust_gaf[0, :, model.gust_names.index(name)]))
    if q[ih] > 10 * q[ig]:
        return (0.0, 0.0, 1.0)
    if q[ig] > 10 * q[ih]:
        return (0.0, 1.0, 0.0)
    return None


def station_offsets_ft(model: ModalModel) -> np.ndarray:
    """Station positions relative to the reference point, from the rigid columns.

    A unit rotation omega about the reference point moves a point at r by omega x r, so the
    rotation columns of ``station_modes`` give r. A station's f, g, h columns must be unit
    translations, else its rigid columns are taken as not filled in.

    Parameters
    ----------
    model : ModalModel
        A US-unit model with rigid-body modes and stations.

    Returns
    -------
    ndarray, shape (ns, 3)
        ft, structural frame (x aft, y right, z up); NaN where the columns do not tell.
    """
    s = np.asarray(model.station_modes, float)
    ns = s.shape[0]
    out = np.full((ns, 3), np.nan)
    scale = units.FT_PER_M if model.units == "SI" else 1.0
    # (coordinate, rotation, translation component, sign): e_Y x r = (r_z, 0, -r_x),
    # e_Z x r = (-r_y, r_x, 0), e_X x r = (0, -r_z, r_y)
    rules = (
        (0, "theta", 2, -1.0),
        (0, "psi", 1, 1.0),
        (1, "psi", 0, -1.0),
        (1, "phi", 2, 1.0),
        (2, "theta", 0, 1.0),
        (2, "phi", 1, -1.0),
    )
    trans = [(_idx(model, c), a) for a, c in enumerate(("f", "g", "h"))]
    for j in range(ns):
        unit = all(i is None or np.allclose(s[j, :, i], np.eye(3)[a], atol=1e-6) for i, a in trans)
        if not unit or all(i is None for i, _ in trans):
            continue
        for coord, rot, comp, sign in rules:
            i = _idx(model, rot)
            if i is not None and np.isnan(out[j, coord]):
                out[j, coord] = sign * s[j, comp, i] * scale
    return out


def unit_rigid_modes(model: ModalModel, grid_modes, grid_xyz, cg, tol: float = 1e-4) -> ModalModel:
    """Replace the zero-frequency modes ``rigid1, ...`` by unit rigid-body modes about the CG.

    Nastran's 0 Hz Lanczos modes span the rigid-body motions but are arbitrary (mass-
    normalised) combinations of them. With Phi0 their eigenvectors at some grid points and
    Phi_R the unit rigid-body motions of those points about ``cg`` (:func:`~.rigid.rigid_body_modes`:
    translations along X, Y, Z, rotations about X, Y, Z through the CG), Phi_R = Phi0 T
    (least squares; each direction must be reproduced to ``tol``). The model is then taken to
    the basis e = S e' with S = blockdiag(T, I): mass, stiffness and damping S^T (.) S, every
    GAF S^T Q(k) S, control and gust GAFs and control mass S^T (.), station modes (.) S. The
    elastic modes are unchanged; the rigid rows and columns of the stiffness are set to zero
    (Nastran's near-zero eigenvalues are round-off).

    Parameters
    ----------
    model : ModalModel
        With ``n_r`` modes labelled ``rigid1, ...`` (``import-nastran``).
    grid_modes : array_like, shape (n_grid, 6, n_r) or (6 n_grid, n_r)
        The 0 Hz eigenvectors at the grid points, in the order of ``rigid1, ...``: T1, T2,
        T3 (model length units) and R1, R2, R3 (rad) per grid, paper axes (X aft, Y
        starboard, Z up: Nastran's basic frame when it is x aft, y right, z up).
    grid_xyz : array_like, shape (n_grid, 3)
        Those grid points, model length units, the same frame.
    cg : array_like, shape (3,)
        The CG, model length units, the same frame (the TOML's ``[reference] point_ft``).
    tol : float
        Largest relative residual of a reproduced rigid direction.

    Returns
    -------
    ModalModel
        Rigid modes first, labelled from ``f g h phi theta psi`` (the directions the 0 Hz
        modes span), then the elastic modes as they were.

    Raises
    ------
    NewAircraftError
        No ``rigid<j>`` modes, shapes that do not fit, or 0 Hz modes that do not span
        exactly ``n_r`` rigid directions (a mechanism, or too few grid points).

    Examples
    --------
    >>> free = unit_rigid_modes(imported, phi0_at_grids, grid_xyz_ft, cg_ft)  # doctest: +SKIP
    >>> free.mode_labels[:6]  # doctest: +SKIP
    ('f', 'g', 'h', 'phi', 'theta', 'psi')
    """
    from aeroelastic_jsbsim.model.rigid import rigid_body_modes

    r_idx = [i for i, lab in enumerate(model.mode_labels) if UNKNOWN_RIGID.fullmatch(lab)]
    e_idx = [i for i, lab in enumerate(model.mode_labels) if not UNKNOWN_RIGID.fullmatch(lab)]
    if not r_idx:
        raise NewAircraftError(f"{model.source}: no zero-frequency modes rigid1, rigid2, ... to replace")
    xyz = np.asarray(grid_xyz, float)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise NewAircraftError(f"grid_xyz: expected shape (n_grid, 3), got {xyz.shape}")
    phi0 = np.asarray(grid_modes, float).reshape(6 * xyz.shape[0], -1)
    if phi0.shape[1] != len(r_idx):
        raise NewAircraftError(f"grid_modes: {phi0.shape[1]} columns for {len(r_idx)} modes rigid1, ...")
    phi_r = rigid_body_modes(xyz, np.asarray(cg, float))
    t, *_ = np.linalg.lstsq(phi0, phi_r, rcond=None)
    resid = np.linalg.norm(phi0 @ t - phi_r, axis=0) / np.linalg.norm(phi_r, axis=0)
    keep = [j for j in range(6) if resid[j] <= tol]
    if len(keep) != len(r_idx):
        raise NewAircraftError(
            f"{model.source}: the {len(r_idx)} zero-frequency modes reproduce the rigid directions "
            f"{[RIGID_LABELS[j] for j in keep]} (residuals {np.round(resid, 6).tolist()}): they must span "
            "exactly that many unit rigid-body motions (check the grids, the CG and the frame)"
        )
    n, nr = model.n_modes, len(r_idx)
    s = np.zeros((n, n))
    s[np.ix_(r_idx, range(nr))] = t[:, keep]
    s[e_idx, range(nr, n)] = 1.0

    def congruent(a):
        return s.T @ a @ s

    stiffness = congruent(model.stiffness)
    stiffness[:nr, :] = 0.0
    stiffness[:, :nr] = 0.0
    return dataclasses.replace(
        model,
        mass=congruent(model.mass),
        stiffness=stiffness,
        damping=congruent(model.damping),
        gaf=np.einsum("im,kij,jn->kmn", s, model.gaf, s),
        mode_labels=tuple(RIGID_LABELS[j] for j in keep) + tuple(model.mode_labels[i] for i in e_idx),
        control_gaf=np.einsum("im,kic->kmc", s, model.control_gaf),
        control_mass=s.T @ model.control_mass,
        gust_gaf=np.einsum("im,kig->kmg", s, model.gust_gaf),
        station_modes=np.asarray(model.station_modes) @ s,
    )


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _vec(v, nd: int) -> str:
    return "[" + ", ".join(f"{x:.{nd}f}" for x in v) + "]"


_FILL = f'"{TO_FILL}"'


def new_aircraft(
    jsbsim_name: str,
    model_paths,
    out_dir: str | os.PathLike,
    name: str | None = None,
    reference_point_ft=None,
    allow_mass_mismatch: bool = False,
    tolerance: float = DEFAULT_TOLERANCE,
) -> NewAircraftResult:
    """Write an aircraft folder on JSBSim's ``jsbsim_name`` from the user's model files.

    Parameters
    ----------
    jsbsim_name : str
        A stock JSBSim aircraft (``jsbsim.get_default_root_dir()/aircraft/<name>``).
    model_paths : sequence of path
        One model file (.npz, docs/method.md §1) per Mach number, free-free: unit rigid-body
        modes ``f g h phi theta psi`` about the reference point (docs/tutorials/own-aircraft.md).
    out_dir : path
        The folder to write (created; must not hold an aircraft TOML already).
    name : str, optional
        The aircraft's name and TOML file name (default: the folder's name).
    reference_point_ft : array_like, shape (3,), optional
        The point the rigid modes are about, ft, JSBSim's structural frame (x aft, y right,
        z up); default JSBSim's CG at its default loading.
    allow_mass_mismatch : bool
        Write the folder although the models' rigid-body properties differ from JSBSim's
        beyond ``tolerance`` (the mismatch is returned as a warning and noted in the TOML).
    tolerance : float
        Mass and Ixx, Iyy, Izz relative; CG relative to JSBSim's mean chord.

    Returns
    -------
    NewAircraftResult

    Raises
    ------
    NewAircraftError
        Bad files or folder; :class:`~.MassMismatchError` for the mass check.

    Examples
    --------
    >>> new_aircraft("737", ["M060.npz"], "my737")  # doctest: +SKIP
    """
    out = Path(out_dir)
    name = name or out.resolve().name
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", name):
        raise NewAircraftError(f"--name {name!r}: letters, digits, '.', '_' or '-' (it names the TOML file)")
    if out.exists() and not out.is_dir():
        raise NewAircraftError(f"-o {out}: exists and is not a folder")
    if out.is_dir() and [p for p in out.glob("*.toml") if p.name != "spec.toml"]:
        raise NewAircraftError(f"-o {out}: already holds an aircraft TOML; give a new folder")
    models = _load_models(model_paths)
    m0 = models[0][1]
    jsb = read_jsbsim_defaults(jsbsim_name)
    jsb_props = jsbsim_rigid_properties(jsb.mass_properties)
    if reference_point_ft is None:
        ref = jsb_props.cg_ft.copy()
        ref_note = f"JSBSim {jsbsim_name}'s CG at its default loading: the rigid modes are about the CG"
    else:
        ref = np.asarray(reference_point_ft, float)
        if ref.shape != (3,) or not np.all(np.isfinite(ref)):
            raise NewAircraftError(f"--reference-point-ft: 3 finite numbers, got {reference_point_ft!r}")
        ref_note = "given by --reference-point-ft"
    check = compare_models(
        [(p.name, m) for p, m in models],
        ref,
        jsb_props,
        jsb.chord_ft,
        f"{name} ({{sides}}) on JSBSim's {jsbsim_name}",
        tolerance,
    )
    if check.messages and not allow_mass_mismatch:
        raise MassMismatchError(check.messages[0] + " (--allow-mass-mismatch writes it anyway)")
    warnings = tuple(f"{m} (allowed by --allow-mass-mismatch)" for m in check.messages)
    rb = model_rigid_properties(m0, ref)
    l_scale = units.FT_PER_M if m0.units == "SI" else 1.0
    b_ft = m0.ref_length * l_scale

    to_fill: list[str] = []
    lines = [
        f"# {name}: made by `aeroelastic-jsbsim new-aircraft --jsbsim {jsbsim_name}` from "
        + ", ".join(p.name for p, _ in models)
        + ".",
        f"# Entries it could not infer are {_FILL} (marked # TO FILL): a run refuses the folder until",
        "# they are filled in. Keys: README 'An aircraft folder from your own model files'.",
        "schema_version = 1",
        f"name = {_q(name)}",
        f'description = "modal models {", ".join(p.name for p, _ in models)} on JSBSim\'s {jsbsim_name}"',
        "",
        "[jsbsim]",
        f"aircraft = {_q(jsbsim_name)}  # JSBSim base aircraft (jsbsim.get_default_root_dir()/aircraft)",
        "",
        "[loading]",
        f'description = "the rigid-body block of {models[0][0].name} about the reference point; '
        f"checked against JSBSim {jsbsim_name}'s at every run\"",
        f"mass_slug = {rb.mass_slug:.4f}",
        f"cg_ft = {_vec(rb.cg_ft, 6)}  # structural frame (x aft, y right, z up), JSBSim origin",
        f"cg_in = {_vec(rb.cg_ft * units.IN_PER_FT, 3)}",
        "inertia_about_cg_slugft2 = { "
        + ", ".join(
            f"{k} = {v:.1f}"
            for k, v in zip(("xx", "yy", "zz"), rb.inertia_slugft2, strict=True)
            if np.isfinite(v)
        )
        + " }  # moments, paper axes",
        "",
        "[conventions]",
        f"units = {_q(m0.units)}  # of the model files",
        'axes = "paper MFP axes: X aft, Y starboard, Z up (directions of the JSBSim structural frame)"',
        'rigid_modes = "f g h phi theta psi: unit translations along and rotations about X, Y, Z through the '
        'reference point"',
        "",
        "[reference]",
        f'point = "{ref_note}"',
        f"point_ft = {_vec(ref, 6)}",
        f"ref_length_ft = {b_ft:.4f}  # b of the model files",
        f"ref_chord_ft = {jsb.chord_ft:.4f}  # JSBSim's mean chord (the CG tolerance's chord)",
        "",
    ]
    for w in warnings:
        lines.insert(3, f"# WARNING (--allow-mass-mismatch): {w}")
    files = []
    for p, m in models:
        lines += ["[[models]]", f"mach = {m.mach:.4g}", f"file = {_q(p.name)}", ""]
        files.append((float(m.mach), p.name))
    for c in m0.control_names:
        lines.append(f"[controls.{c}]")
        dflt = DEFAULT_CONTROLS.get(c)
        if dflt and jsb.has_property(dflt[0]):
            lines.append(f"jsbsim_property = {_q(dflt[0])}  # JSBSim's usual name")
        else:
            lines.append(f"jsbsim_property = {_FILL}  # TO FILL: the surface position property, rad")
            to_fill.append(f"controls.{c}.jsbsim_property")
        if dflt and jsb.has_property(dflt[1]):
            lines.append(f"command_property = {_q(dflt[1])}  # the normalised pilot command")
        else:
            lines.append(
                f"command_property = {_FILL}  # TO FILL: the normalised command property "
                "(or delete the line: no input signals on this control)"
            )
            to_fill.append(f"controls.{c}.command_property")
        sign = control_sign(m0, c) if dflt else None
        if sign is None:
            lines.append(
                f"sign = {_FILL}  # TO FILL: 1.0 or -1.0, the model's positive rotation per "
                "JSBSim's positive position"
            )
            to_fill.append(f"controls.{c}.sign")
        else:
            lines.append(f"sign = {sign!r}  # from the model's steady {dflt[2]} moment per radian")
            lines.append(f"positive = {_q('JSBSim: ' + dflt[4])}")
        lines.append("")
    for g in m0.gust_names:
        d = gust_direction(m0, g)
        lines.append(f"[gusts.{g}]")
        if d is None:
            lines.append(
                f"direction = {_FILL}  # TO FILL: [0.0, 0.0, 1.0] vertical or [0.0, 1.0, 0.0] lateral"
            )
            to_fill.append(f"gusts.{g}.direction")
        else:
            lines.append(f"direction = {list(d)}")
        lines.append("")
    offsets = station_offsets_ft(m0)
    filled = []
    for s, r in zip(m0.station_names, offsets, strict=True):
        lines.append(f"[stations.{s}]")
        if np.all(np.isfinite(r)):
            pos = ref + r
            lines.append(f"position_ft = {_vec(pos, 6)}  # from the rigid columns of station_modes")
            lines.append(f"position_in = {_vec(pos * units.IN_PER_FT, 2)}")
            filled.append(s)
        else:
            lines.append(
                f"position_in = {_FILL}  # TO FILL: [x, y, z] in, structural frame (x aft, y right, "
                "z up): station_modes has no unit rigid columns for it"
            )
            to_fill.append(f"stations.{s}.position_in")
        lines.append("")
    nz = [s for s in ("cg", "pilot") if s in filled]
    acc = [s for s in filled if "wing_tip" in s][-1:]
    lines += [
        "[outputs]",
        "load_factor_stations = [" + ", ".join(_q(s) for s in nz) + "]  # n_z printed, plotted by `maneuver`",
        "acceleration_stations = [" + ", ".join(_q(s) for s in acc) + "]  # vertical acceleration plotted",
        "",
    ]
    out.mkdir(parents=True, exist_ok=True)
    for p, _ in models:
        target = out / p.name
        if target.resolve() != p.resolve():
            with written(target, "-o/--output") as tmp:
                shutil.copyfile(p, tmp)
    toml_path = out / f"{name}.toml"
    write_text(toml_path, "\n".join(lines), option="-o/--output")
    return NewAircraftResult(toml_path, tuple(files), tuple(to_fill), check.largest(), warnings)
