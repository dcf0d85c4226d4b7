"""Gust zones and monitor stations of the generated aircraft (docs/method.md §11, §12).

Gust zones: each group of surfaces of the spec is split into equal bands along the flight path
(x), each box belonging to the band of its 3/4-chord (downwash) point; a zone's reference x_z is
its band's front edge (its leading edge), so that the phase left inside its gust GAF,
exp(-i k (x_j - x_z)/b), spans at most one band length.

Monitor stations: force summation over the part of the aircraft outboard of a cut. Each
station has a point P and three unit axes (shear direction a_s, bending axis a_b, torque axis
a_t); a force F at r outboard contributes a_s . F to the shear and a_b . ((r - P) x F),
a_t . ((r - P) x F) to the bending and torque moments. The box forces F_j = qbar cp_j A_j n_j
at the 1/4-chord points give the box weights of :func:`aeroelastic_jsbsim.sources.dlm.generalized_aero_forces`
(load GAF rows); the inertial forces -m_p u_p(e_ddot) and moments -J_p theta_p(e_ddot) of the
lumped masses outboard give the inertia matrix (per unit modal acceleration).

Axes (paper axes X aft, Y starboard, Z up): on a horizontal surface side s = sign(y), shear
along +Z, bending about s X (positive tip up on both sides), torque about +Y (positive leading
edge up); on the fin shear along +Y, bending about -X (positive tip to starboard), torque about
+Z; on the fuselage shear along +Z, bending about +Y (forward part) or -Y (aft part), positive
for an upward load on the part, torque about +X.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.aircraft.generator.geometry import Geometry, Surface
from aeroelastic_jsbsim.aircraft.generator.panels import panel_eta
from aeroelastic_jsbsim.aircraft.generator.spec import GustZoneSpec, MonitorSpec, SpecError
from aeroelastic_jsbsim.aircraft.generator.structure import Structure
from aeroelastic_jsbsim.sources import beam, dlm

X, Y, Z = np.eye(3)


@dataclass(frozen=True)
class GustZones:
    """Gust zones of the panel grid.

    names (nz,), x (nz,) leading edges, length (nz,) band lengths, zone_of_box (n,) int.
    """

    names: tuple[str, ...]
    x: np.ndarray
    length: np.ndarray
    zone_of_box: np.ndarray


def gust_zones(grid: dlm.PanelGrid, specs: tuple[GustZoneSpec, ...], where: str = "spec") -> GustZones:
    """Split the boxes of each spec group into bands along x (module docstring).

    Parameters
    ----------
    grid : dlm.PanelGrid
        The aircraft's doublet-lattice boxes (ft, paper axes X aft, Y starboard, Z up).
    specs : tuple of GustZoneSpec
        The spec's ``[[gust_zones]]`` groups: surfaces, longest band (ft), fewest bands.
    where : str
        What to name in an error (the spec file).

    Returns
    -------
    GustZones
        Zone names ``<group>_<i>``, leading edges x (ft), band lengths (ft), and the zone of
        each box (n,).

    Raises
    ------
    SpecError
        A group names no box, or a box is in no group.
    """
    xj = grid.downwash_point[:, 0]
    zone = np.full(grid.n, -1, int)
    names, xs, lengths = [], [], []
    for zs in specs:
        on = np.isin(grid.surface, zs.surfaces)
        if not np.any(on):
            raise SpecError(f"{where}: gust_zones {zs.name!r} has no panel on {', '.join(zs.surfaces)}")
        x0, x1 = float(xj[on].min()), float(xj[on].max())
        n = max(zs.min_zones, math.ceil((x1 - x0) / zs.max_length_ft - 1e-9), 1)
        dx = max(x1 - x0, 1e-9) / n
        band = np.clip(np.floor((xj[on] - x0) / dx).astype(int), 0, n - 1)
        zone[on] = len(names) + band
        for i in range(n):
            names.append(f"{zs.name}_{i + 1}")
            xs.append(x0 + i * dx)
            lengths.append(dx)
    if specs and np.any(zone < 0):
        missing = sorted(set(grid.surface[zone < 0]))
        raise SpecError(f"{where}: gust_zones cover no group for the surface(s) {', '.join(missing)}")
    return GustZones(tuple(names), np.array(xs), np.array(lengths), zone)


@dataclass(frozen=True)
class Monitors:
    """Monitor stations for section loads.

    names (nm,), points (nm, 3), axes (nm, 3, 3), box_weights (n, 3 nm) (load per unit cp A
    of each box, columns station by station, shear/bending/torque),
    inertia (nm, 3, N) (load per unit modal acceleration, inertial sign: -inertia @ e_ddot),
    outboard_boxes (nm, n) bool, outboard_masses (nm, n_items) bool.
    """

    names: tuple[str, ...]
    points: np.ndarray
    axes: np.ndarray
    box_weights: np.ndarray
    inertia: np.ndarray
    outboard_boxes: np.ndarray
    outboard_masses: np.ndarray


def _surface_cut(surf: Surface, span_ft: float, where: str):
    axis = 2 if surf.name == "fin" else 1
    semi = abs(surf.tip_le[axis] - surf.root_le[axis])
    eta = span_ft / semi
    if not 0.0 <= eta < 1.0:
        raise SpecError(
            f"{where}: monitor on {surf.name} at span_ft {span_ft:g} is off the surface ({semi:.2f} ft)"
        )
    point = surf.point(eta, surf.ea_fraction)
    if surf.name == "fin":
        axes = np.array([Y, -X, Z])
    else:
        axes = np.array([Z, np.sign(surf.tip_le[1]) * X, Y])

    def outboard(pts, comps, surfs):
        same = np.array([s == surf.name for s in surfs]) if surfs is not None else None
        mine = np.array([c == surf.name.split("_")[0] for c in comps]) if comps is not None else same
        return mine & (panel_eta(surf, pts) > eta)

    return point, axes, outboard


def build_monitors(
    specs: tuple[MonitorSpec, ...],
    geo: Geometry,
    st: Structure,
    grid: dlm.PanelGrid,
    phi: np.ndarray,
    where: str = "spec",
) -> Monitors:
    """Points, axes, box weights and inertia matrices of the spec's monitor stations.

    Force summation outboard of each cut (module docstring; docs/method.md §12).

    Parameters
    ----------
    specs : tuple of MonitorSpec
        The spec's ``[[monitors]]``: surface and span station (ft), or a fuselage cut at x (ft)
        with its side.
    geo : Geometry
        The planforms (ft).
    st : Structure
        The stick model: nodes and lumped masses.
    grid : dlm.PanelGrid
        The doublet-lattice boxes.
    phi : numpy.ndarray, shape (n_dof, N)
        Mode shapes at the structural DOFs (rigid then elastic).
    where : str
        What to name in an error (the spec file).

    Returns
    -------
    Monitors
        Per station: the point (ft), the unit shear, bending and torque axes (paper axes), the box
        weights of the aerodynamic load rows and the inertia matrix (shear lbf, moments lbf ft per
        unit modal acceleration).
    """
    surfs = {s.name: s for s in geo.surfaces}
    xyz = st.model.xyz
    nd = st.model.n_dof
    items = st.model.masses
    item_pos = np.array([xyz[m.node] + np.asarray(m.offset) for m in items])
    item_comp = [st.model.node_component[m.node] for m in items]
    load_pt = grid.load_point
    normal = grid.normal
    names, points, axes_all, weights, inertia, ob_boxes, ob_items = [], [], [], [], [], [], []
    motion = [
        beam.point_motion_matrix(xyz, m.node, p, nd) @ phi for m, p in zip(items, item_pos, strict=True)
    ]
    for ms in specs:
        if ms.surface == "fuselage":
            x_cut = float(ms.x_ft)
            point = np.array([x_cut, 0.0, geo.fuselage.axis_z_ft])
            fwd = ms.side == "forward"
            axes = np.array([Z, Y if fwd else -Y, X])
            comps = ("fuselage",) if fwd else ("fuselage", "htail", "fin")
            box_surfs = () if fwd else ("htail_left", "htail_right", "fin")

            def side_of(x, fwd=fwd, x_cut=x_cut):
                return x < x_cut if fwd else x > x_cut

            boxes = np.isin(grid.surface, box_surfs) & side_of(grid.point(0.5)[:, 0])
            masses = np.array([c in comps for c in item_comp]) & side_of(item_pos[:, 0])
        else:
            point, axes, outboard = _surface_cut(surfs[ms.surface], float(ms.span_ft), f"{where}: {ms.name}")
            boxes = outboard(grid.point(0.5), None, grid.surface)
            masses = outboard(item_pos, item_comp, None)
        arm = load_pt - point
        w = np.column_stack(
            [normal @ axes[0], np.cross(arm, normal) @ axes[1], np.cross(arm, normal) @ axes[2]]
        )
        weights.append(np.where(boxes[:, None], w, 0.0))
        inr = np.zeros((3, phi.shape[1]))
        for i in np.flatnonzero(masses):
            m = items[i]
            u, th = motion[i][:3], motion[i][3:]
            f = m.mass * u  # (3, N): force per unit modal acceleration (inertial sign taken out)
            mom = np.cross((item_pos[i] - point)[:, None], f, axis=0) + np.asarray(m.inertia) @ th
            inr += np.vstack([axes[0] @ f, axes[1] @ mom, axes[2] @ mom])
        names.append(ms.name)
        points.append(point)
        axes_all.append(axes)
        inertia.append(inr)
        ob_boxes.append(boxes)
        ob_items.append(masses)
    n = grid.n
    return Monitors(
        tuple(names),
        np.array(points).reshape(-1, 3),
        np.array(axes_all).reshape(-1, 3, 3),
        np.hstack(weights) if weights else np.zeros((n, 0)),
        np.array(inertia).reshape(-1, 3, phi.shape[1]),
        np.array(ob_boxes).reshape(-1, n),
        np.array(ob_items).reshape(-1, len(items)),
    )
