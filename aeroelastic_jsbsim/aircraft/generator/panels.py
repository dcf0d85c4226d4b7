"""Doublet-lattice boxes of the generated aircraft, their splines to the beams, and the controls.

Full-span grid (wing, horizontal tail, fin) for :mod:`aeroelastic_jsbsim.sources.dlm`; each box's chord
is rigid and streamwise, attached to its surface's beam at the same span station
(docs/method.md §1). Controls: elevator, aileron, rudder as rotations of the boxes aft of the
hinge line, with JSBSim's signs (elevator trailing edge down; aileron left trailing edge down
and right trailing edge up; rudder trailing edge to port).
"""

from __future__ import annotations

import numpy as np

from aeroelastic_jsbsim.aircraft.generator.geometry import Geometry, Surface
from aeroelastic_jsbsim.aircraft.generator.spec import PanelSpec
from aeroelastic_jsbsim.aircraft.generator.structure import Structure
from aeroelastic_jsbsim.sources import beam, dlm

CONTROLS = ("elevator", "aileron", "rudder")


def _fractions(breaks, counts):
    out = [breaks[0]]
    for a, b, n in zip(breaks[:-1], breaks[1:], counts, strict=True):
        out.extend(np.linspace(a, b, n + 1)[1:])
    return np.array(out)


def build_panels(geo: Geometry, ps: PanelSpec) -> dlm.PanelGrid:
    """Full-span panel grid (left wing, right wing, left and right tail, fin).

    Parameters
    ----------
    geo : Geometry
        The planforms (ft).
    ps : PanelSpec
        The spec's panel counts (spanwise and chordwise per surface).

    Returns
    -------
    dlm.PanelGrid
        The doublet-lattice boxes of every surface, one grid.
    """
    semi_w = geo.wing_r.tip_le[1]
    eta_f = geo.fuselage.radius_ft / semi_w
    a0, a1 = geo.wing_r.control_span
    span_w = _fractions([0.0, eta_f, a0, a1, 1.0], ps.wing_strips)
    chord_w = _fractions([0.0, geo.wing_r.hinge_fraction, 1.0], ps.wing_chord)
    span_h = _fractions([0.0, geo.htail_r.control_span[0], 1.0], ps.htail_strips)
    chord_h = _fractions([0.0, geo.htail_r.hinge_fraction, 1.0], ps.htail_chord)
    span_f = np.linspace(0.0, 1.0, ps.fin_strips + 1)
    chord_f = _fractions([0.0, geo.fin.hinge_fraction, 1.0], ps.fin_chord)

    def side(surf: Surface, span, chord):
        # PanelAero wants boxes "from left to right": the left side starts at the tip.
        if surf.name.endswith("left"):
            return dlm.surface_panels(
                surf.tip_le, surf.root_le, surf.tip_chord, surf.root_chord, 1 - span[::-1], chord, surf.name
            )
        return dlm.surface_panels(
            surf.root_le, surf.tip_le, surf.root_chord, surf.tip_chord, span, chord, surf.name
        )

    grids = [
        side(surf, sp, ch)
        for surf, sp, ch in (
            (geo.wing_l, span_w, chord_w),
            (geo.wing_r, span_w, chord_w),
            (geo.htail_l, span_h, chord_h),
            (geo.htail_r, span_h, chord_h),
            (geo.fin, span_f, chord_f),
        )
    ]
    return dlm.concat_grids(grids)


def panel_eta(surf: Surface, pts: np.ndarray) -> np.ndarray:
    """Span fraction (root 0, tip 1) of points on a surface.

    Parameters
    ----------
    surf : Surface
        The surface (along y; the fin along z).
    pts : numpy.ndarray, shape (n, 3)
        Points (ft, structural frame).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Span fraction of each point.
    """
    if surf.name == "fin":
        return (pts[:, 2] - surf.root_le[2]) / (surf.tip_le[2] - surf.root_le[2])
    return (pts[:, 1] - surf.root_le[1]) / (surf.tip_le[1] - surf.root_le[1])


def panel_chord_fraction(surf: Surface, pts: np.ndarray) -> np.ndarray:
    """Chord fraction (leading edge 0, trailing edge 1) of points on a surface.

    Parameters
    ----------
    surf : Surface
        The surface.
    pts : numpy.ndarray, shape (n, 3)
        Points (ft, structural frame).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Chord fraction of each point at its span station.
    """
    le, c = surf.at(panel_eta(surf, pts))
    return (pts[:, 0] - le[:, 0]) / c


def spline_matrices(grid: dlm.PanelGrid, geo: Geometry, st: Structure, frac: float) -> np.ndarray:
    """Rigid-chord spline (n, 6, ndof): motion of each box's point at chord fraction ``frac``.

    Interpolated linearly between the two beam nodes around the box's span station.

    Parameters
    ----------
    grid : dlm.PanelGrid
        The boxes.
    geo : Geometry
        The planforms (which surface each box is on).
    st : Structure
        The stick model (its nodes along each surface).
    frac : float
        Chord fraction of the box point moved (0.25: load point, 0.75: downwash point).

    Returns
    -------
    numpy.ndarray, shape (n_boxes, 6, n_dof)
        Translation and rotation of each box's point per unit structural DOF.
    """
    xyz = st.model.xyz
    nd = st.model.n_dof
    pts = grid.point(frac)
    centers = grid.point(0.5)
    out = np.zeros((grid.n, 6, nd))
    surfs = {s.name: s for s in geo.surfaces}
    for j in range(grid.n):
        surf = surfs[grid.surface[j]]
        chain = st.chains[surf.name]
        eta_nodes = panel_eta(surf, xyz[chain])
        eta = float(panel_eta(surf, centers[j : j + 1])[0])
        i = int(np.clip(np.searchsorted(eta_nodes, eta) - 1, 0, len(chain) - 2))
        t = float(np.clip((eta - eta_nodes[i]) / (eta_nodes[i + 1] - eta_nodes[i]), 0.0, 1.0))
        out[j] = beam.segment_point_motion_matrix(xyz, int(chain[i]), int(chain[i + 1]), t, pts[j], nd)
    return out


def control_fields(grid: dlm.PanelGrid, geo: Geometry):
    """Unit control rotations at the boxes' downwash points.

    Parameters
    ----------
    grid : dlm.PanelGrid
        The boxes.
    geo : Geometry
        The planforms and their control surfaces (hinge lines, gains).

    Returns
    -------
    trans : numpy.ndarray, shape (n_boxes, 3, nc)
        Translation (ft per rad) of each box's downwash point per unit control rotation.
    rot : numpy.ndarray, shape (n_boxes, 3, nc)
        Rotation (rad per rad) of each box.
    hinges : dict of str to list
        Control name -> list of (surface, hinge point a, hinge point b, gain) of each side.
    """
    pj = grid.downwash_point
    pc = grid.point(0.5)
    trans = np.zeros((grid.n, 3, len(CONTROLS)))
    rot = np.zeros((grid.n, 3, len(CONTROLS)))
    hinges = {c: [] for c in CONTROLS}
    sides = (
        ("elevator", geo.htail_r, +1.0),
        ("elevator", geo.htail_l, +1.0),
        ("aileron", geo.wing_l, +1.0),
        ("aileron", geo.wing_r, -1.0),
        ("rudder", geo.fin, +1.0),
    )
    for name, surf, gain in sides:
        e0, e1 = surf.control_span
        pa = surf.point(e0, surf.hinge_fraction)
        pb = surf.point(e1, surf.hinge_fraction)
        if surf.name == "fin":
            a, b = pb, pa  # axis pointing down: positive = trailing edge to port
        elif pa[1] < pb[1]:
            a, b = pa, pb  # axis pointing to starboard: positive = trailing edge down
        else:
            a, b = pb, pa
        eta = panel_eta(surf, pc)
        cf = panel_chord_fraction(surf, pc)
        on = (grid.surface == surf.name) & (eta > e0 - 1e-9) & (eta < e1 + 1e-9) & (cf > surf.hinge_fraction)
        t, r = dlm.hinge_rotation_field(pj, on, a, b, np.full(grid.n, gain))
        c = CONTROLS.index(name)
        trans[:, :, c] += t
        rot[:, :, c] += r
        hinges[name].append((surf, a, b, gain))
    return trans, rot, hinges


def control_mass_matrix(st: Structure, control_items, hinges, phi) -> np.ndarray:
    """Inertial coupling mu_c (N, nc) of unit control-surface accelerations with the modes.

    The sum over the surfaces' mass items of m u_i(r_p) . d_p + theta_i^T J_p omega_p.

    Parameters
    ----------
    st : Structure
        The stick model and its lumped mass items.
    control_items : list of (str, int, str, float)
        (control name, mass item index, surface, gain) of every control-surface mass item
        (:func:`~aeroelastic_jsbsim.aircraft.generator.structure.build_structure`).
    hinges : dict of str to list
        From :func:`control_fields`.
    phi : numpy.ndarray, shape (n_dof, N)
        Mode shapes at the structural DOFs.

    Returns
    -------
    numpy.ndarray, shape (N, nc)
        mu_c (slug ft per rad), in the model's control order.
    """
    xyz = st.model.xyz
    nd = st.model.n_dof
    out = np.zeros((phi.shape[1], len(CONTROLS)))
    lumped = [lm for _, lm in st.mass_items]
    for name, idx, surf, gain in control_items:
        lm = lumped[idx]
        a, b = next((h[1], h[2]) for h in hinges[name] if h[0] is surf)
        e = (b - a) / np.linalg.norm(b - a)
        p = xyz[lm.node] + np.asarray(lm.offset)
        d = gain * np.cross(e, p - a)
        om = gain * e
        mot = beam.point_motion_matrix(xyz, lm.node, p, nd) @ phi  # (6, N)
        c = CONTROLS.index(name)
        out[:, c] += lm.mass * (mot[:3].T @ d) + mot[3:].T @ (np.asarray(lm.inertia) @ om)
    return out
