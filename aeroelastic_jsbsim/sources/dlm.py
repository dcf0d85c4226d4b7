"""Doublet-lattice generalized aerodynamic forces with PanelAero (docs/method.md §1).

This module lays out lifting-surface panels, computes PanelAero's aerodynamic influence
matrices and turns them into the GAFs of a :class:`~aeroelastic_jsbsim.model.modal.ModalModel`:
motion GAF Q(k), control GAF Qc(k) and gust GAF Qg(k), in Nastran's QHH convention (per unit
dynamic pressure, time factor exp(+i omega t), k = omega b / U).

PanelAero is needed only here (the generator's dependency): it is imported lazily.

PanelAero facts this module relies on (checked against its source, panelaero 2025.8):

- ``VLM.calc_Ajj(grid, Ma)`` + ``DLM.calc_Ajj(grid, Ma, k)`` is the total downwash-from-pressure
  influence matrix; ``Qjj = -inv(Ajj)`` gives the panel pressure coefficients
  ``cp = Qjj @ w`` of a normalwash ``w`` (one value per panel, at its 3/4-chord point ``j``).
  ``w = +alpha`` (the flow angle that produces lift along the panel normal ``N``: a flat wing
  at ``w = 1`` gets ``cp > 0`` and a force ``cp A N`` along +N; checked in the tests).
- Its ``k`` is omega / U in 1/length, not Nastran's reduced frequency: we pass ``k / b``.
- Both ``calc_Ajj`` functions modify the grid passed to them (the VLM scales x by the
  Prandtl-Glauert factor in place): they always get a fresh copy here.
- Its ``xz_symmetry`` option is not used (it gives wrong unsteady results): grids are full span.

Sign conventions (derived here; the tests check the docs/method.md §5 identities)
-------------------------------------------------------------------------------------
Axes X aft, Y starboard, Z up; the air flows along +X at speed U relative to the aircraft.
A panel of normal n moves rigidly with translation d(P) and small rotation theta. Linearising
the flow-tangency condition (U X + w_ind) . n_deformed = d_dot . n with n_deformed = n +
theta x n gives the normalwash the panel must cancel; as a flow angle (PanelAero's w):

    w_j = theta . (n x X) - (1/U) d_dot(P_j) . n     ->  w_j = theta . (n x X) - i (k/b) d(P_j) . n

For a horizontal panel (n = +Z), n x X = +Y: w = theta_Y - i (k/b) d_Z. A nose-up rotation
(theta_Y > 0) raises the angle of attack; an upward plunge velocity lowers it. (Written with
the opposite sign of the heave term, as some texts do, the docs/method.md §5 identity
Re Q[:,theta] + b Im Q[:,h] / k -> 0 fails; with this sign it holds.) A rotating control
surface contributes both terms: its rotation delta e_h about its hinge line and the
displacement delta e_h x (P - P_hinge) of each of its panels (the "heave term").
A gust of velocity v_g (air moving) adds w_j = v_g . n / U with the penetration phase
exp(-i k (x_j - x0) / b), x0 the gust reference point (the nose).

Panel forces act at the 1/4-chord point ``l`` of each box (the doublet line): F_j = qbar cp_j A_j
n_j. The generalized force on mode i is sum_j u_i(l_j) . F_j, so per unit qbar

    Q = H^T diag(A) Qjj W,   H_ji = u_i(l_j) . n_j,   W = the normalwash of each column.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

X_AXIS = np.array([1.0, 0.0, 0.0])


# ---------------------------------------------------------------------------- panel grid
@dataclass(frozen=True)
class PanelGrid:
    """Quadrilateral lifting-surface boxes in PanelAero's corner order.

    ``corners[j]`` holds points 1, 2, 3, 4: 1 and 4 on the leading edge, 2 and 3 on the
    trailing edge, 1-2 and 4-3 the side edges (streamwise), ordered "from left to right" so
    that the normal N = (P2 - P1) x (P4 - P1) points up on horizontal surfaces. ``surface``
    names the surface of each box (e.g. 'wing_right', 'fin').
    """

    corners: np.ndarray
    surface: np.ndarray

    @property
    def n(self) -> int:
        """Number of boxes."""
        return int(self.corners.shape[0])

    def _parts(self):
        p1, p2, p3, p4 = (self.corners[:, i] for i in range(4))
        l1, l2 = p2 - p1, p3 - p4
        b1, b2 = p4 - p1, p3 - p2
        lm, bm = 0.5 * (l1 + l2), 0.5 * (b1 + b2)
        return p1, p4, l1, l2, b1, lm, bm

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of each box, (n, 3)."""
        _, _, l1, _, b1, _, _ = self._parts()
        N = np.cross(l1, b1)
        return N / np.linalg.norm(N, axis=1)[:, None]

    @property
    def area(self) -> np.ndarray:
        """Area of each box, (n,)."""
        _, _, _, _, _, lm, bm = self._parts()
        return np.linalg.norm(np.cross(lm, bm), axis=1)

    @property
    def chord(self) -> np.ndarray:
        """Mean streamwise chord of each box, (n,)."""
        _, _, _, _, _, lm, _ = self._parts()
        return lm[:, 0]

    def point(self, chord_fraction: float) -> np.ndarray:
        """Mid-span point at a fraction of the box chord (0.25: load point l, 0.75: j).

        Parameters
        ----------
        chord_fraction : float
            Fraction of the box chord aft of its leading edge.

        Returns
        -------
        numpy.ndarray, shape (n, 3)
            The point of every box (the grid's length unit).
        """
        p1, _, _, _, b1, lm, _ = self._parts()
        return p1 + chord_fraction * lm + 0.5 * b1

    @property
    def load_point(self) -> np.ndarray:
        """The 1/4-chord point l of each box, (n, 3), where its force acts."""
        return self.point(0.25)

    @property
    def downwash_point(self) -> np.ndarray:
        """The 3/4-chord point j of each box, (n, 3), where its normalwash is imposed."""
        return self.point(0.75)

    def select(self, mask) -> PanelGrid:
        """The boxes where ``mask`` (boolean or index array) selects.

        Parameters
        ----------
        mask : numpy.ndarray
            Boolean (n,) or an index array.

        Returns
        -------
        PanelGrid
            The selected boxes, in order.
        """
        return PanelGrid(self.corners[mask], self.surface[mask])

    def to_panelaero(self) -> dict:
        """A fresh PanelAero ``aerogrid`` dict (new arrays every call).

        Returns
        -------
        dict
            PanelAero's keys (``l``, ``A``, ``N``, ``offset_l``, ``offset_j``, ...), the boxes in
            this grid's order.
        """
        p1, p4, l1, l2, b1, lm, bm = self._parts()
        return {
            "l": lm[:, 0].copy(),
            "A": self.area,
            "N": self.normal,
            "offset_l": p1 + 0.25 * lm + 0.5 * b1,
            "offset_k": p1 + 0.50 * lm + 0.5 * b1,
            "offset_j": p1 + 0.75 * lm + 0.5 * b1,
            "offset_P1": p1 + 0.25 * l1,
            "offset_P3": p4 + 0.25 * l2,
            "n": self.n,
        }


def concat_grids(grids: Sequence[PanelGrid]) -> PanelGrid:
    """One grid holding the boxes of ``grids`` in order.

    Parameters
    ----------
    grids : sequence of PanelGrid
        The grids to join.

    Returns
    -------
    PanelGrid
        Their boxes, one after the other.
    """
    return PanelGrid(np.concatenate([g.corners for g in grids]), np.concatenate([g.surface for g in grids]))


def surface_panels(
    le_a: Sequence[float],
    le_b: Sequence[float],
    chord_a: float,
    chord_b: float,
    span_fractions: Sequence[float],
    chord_fractions: Sequence[float],
    name: str,
) -> PanelGrid:
    """Boxes of a trapezoidal surface with streamwise side edges.

    The surface runs from side a to side b. Side a must be the "left" side in PanelAero's sense
    (smaller y for a horizontal surface whose normal should point up). Boxes are ordered strip by
    strip, leading edge first within a strip.

    Parameters
    ----------
    le_a, le_b : sequence of float, shape (3,)
        Leading-edge points of sides a and b (length unit of the model).
    chord_a, chord_b : float
        Chords of sides a and b.
    span_fractions : sequence of float
        Strip edges from a (0) to b (1), increasing.
    chord_fractions : sequence of float
        Box edges along the local chord, 0 (leading edge) to 1 (trailing edge).
    name : str
        The surface's name, kept per box (``PanelGrid.surface``).

    Returns
    -------
    PanelGrid
        (n_strips x n_chordwise) boxes.
    """
    le_a, le_b = np.asarray(le_a, float), np.asarray(le_b, float)
    s = np.asarray(span_fractions, float)
    c = np.asarray(chord_fractions, float)
    le = le_a[None, :] + s[:, None] * (le_b - le_a)[None, :]
    ch = chord_a + s * (chord_b - chord_a)
    pts = le[:, None, :] + (c[None, :, None] * ch[:, None, None]) * X_AXIS[None, None, :]
    corners = []
    for i in range(len(s) - 1):
        for j in range(len(c) - 1):
            corners.append([pts[i, j], pts[i, j + 1], pts[i + 1, j + 1], pts[i + 1, j]])
    corners = np.array(corners)
    return PanelGrid(corners, np.full(corners.shape[0], name, dtype=object))


# ---------------------------------------------------------------------------- AIC
def aic_matrices(
    grid: PanelGrid,
    mach: float,
    k_reduced: Sequence[float],
    ref_length: float,
    progress: Callable[[str], None] | None = None,
) -> np.ndarray:
    """PanelAero pressure-from-normalwash matrices Qjj (nk, n, n), cp = Qjj @ w.

    PanelAero receives omega / U = k / b. The steady (VLM) part is computed once per Mach number;
    the DLM increment once per k (k = 0: none). Every call gets a fresh grid copy.

    Parameters
    ----------
    grid : PanelGrid
        The boxes.
    mach : float
        Mach number.
    k_reduced : sequence of float
        Nastran reduced frequencies k = omega b / U.
    ref_length : float
        The reference semi-chord b (the grid's length unit).
    progress : callable, optional
        Called with a short message per k (a progress line).

    Returns
    -------
    numpy.ndarray of complex, shape (nk, n, n)
        Qjj at each k.
    """
    from panelaero import DLM, VLM

    base = grid.to_panelaero()
    ajj_vlm, _ = VLM.calc_Ajj(aerogrid=copy.deepcopy(base), Ma=float(mach))
    out = np.zeros((len(k_reduced), grid.n, grid.n), complex)
    for i, k in enumerate(k_reduced):
        if k == 0.0:
            ajj = ajj_vlm.astype(complex)
        else:
            ajj = ajj_vlm + DLM.calc_Ajj(
                aerogrid=copy.deepcopy(base), Ma=float(mach), k=float(k) / ref_length, method="parabolic"
            )
        out[i] = -np.linalg.inv(ajj)
        if progress is not None:
            progress(f"Mach {mach:.3f}: AIC {i + 1}/{len(k_reduced)} (k = {k:g})")
    return out


# ---------------------------------------------------------------------------- normalwash
def motion_normalwash(
    normal: np.ndarray, trans_j: np.ndarray, rot_j: np.ndarray, k: float, ref_length: float
) -> np.ndarray:
    """Normalwash (flow angle, PanelAero's w) of rigid-chord panel motions, (n, ncol) complex.

    w = theta . (n x X) - i (k/b) d . n (module docstring).

    Parameters
    ----------
    normal : numpy.ndarray, shape (n, 3)
        Box normals.
    trans_j : numpy.ndarray, shape (n, 3, ncol)
        Translation at each box's 3/4-chord point per unit motion.
    rot_j : numpy.ndarray, shape (n, 3, ncol)
        Its rotation (rad).
    k : float
        Reduced frequency.
    ref_length : float
        Reference semi-chord b.

    Returns
    -------
    numpy.ndarray of complex, shape (n, ncol)
        The normalwash of each motion.
    """
    nxX = np.cross(normal, X_AXIS)
    slope = np.einsum("jc,jcm->jm", nxX, rot_j)
    heave = np.einsum("jc,jcm->jm", normal, trans_j)
    return slope - 1j * (k / ref_length) * heave


def gust_normalwash(
    normal: np.ndarray, x_j: np.ndarray, directions: np.ndarray, k: float, ref_length: float, x0: float
) -> np.ndarray:
    """Normalwash (n, ng) complex of unit gust angles v_g/U along ``directions`` (ng, 3).

    With the penetration phase exp(-i k (x_j - x0)/b): the gust is met first at x0
    (docs/method.md §11).

    Parameters
    ----------
    normal : numpy.ndarray, shape (n, 3)
        Box normals.
    x_j : numpy.ndarray, shape (n,)
        x of each box's 3/4-chord point.
    directions : numpy.ndarray, shape (ng, 3)
        Unit gust-velocity directions (paper axes).
    k : float
        Reduced frequency.
    ref_length : float
        Reference semi-chord b.
    x0 : float
        x of the gust reference point.

    Returns
    -------
    numpy.ndarray of complex, shape (n, ng)
        The normalwash of each gust.
    """
    phase = np.exp(-1j * k * (x_j - x0) / ref_length)
    return (normal @ np.asarray(directions, float).T) * phase[:, None]


def hinge_rotation_field(
    points: np.ndarray, on_surface: np.ndarray, hinge_a: np.ndarray, hinge_b: np.ndarray, gain: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Translation (n, 3) and rotation (n, 3) of points for a unit rotation about a hinge.

    The hinge axis runs a -> b (right-hand rule); only the boxes where ``on_surface`` move.

    Parameters
    ----------
    points : numpy.ndarray, shape (n, 3)
        The points moved (box 3/4-chord points).
    on_surface : numpy.ndarray of bool, shape (n,)
        Which points are on the control surface.
    hinge_a, hinge_b : numpy.ndarray, shape (3,)
        Two points of the hinge line.
    gain : numpy.ndarray, shape (n,)
        Scale of each box (e.g. -1 on the right aileron of an antisymmetric aileron pair).

    Returns
    -------
    trans : numpy.ndarray, shape (n, 3)
        Translation of each point per radian.
    rot : numpy.ndarray, shape (n, 3)
        Rotation of each point (rad per rad).
    """
    e = np.asarray(hinge_b, float) - np.asarray(hinge_a, float)
    e /= np.linalg.norm(e)
    g = np.where(on_surface, gain, 0.0)
    rot = g[:, None] * e[None, :]
    trans = g[:, None] * np.cross(e[None, :], points - np.asarray(hinge_a, float)[None, :])
    return trans, rot


# ---------------------------------------------------------------------------- GAF
def gust_zone_normalwash(
    normal: np.ndarray,
    x_j: np.ndarray,
    zone_of_box: np.ndarray,
    zone_x: np.ndarray,
    direction: np.ndarray,
    k: float,
    ref_length: float,
) -> np.ndarray:
    """Normalwash (n, nz) of a unit gust angle along ``direction`` (3,) on each gust zone alone.

    Column z is the gust on the boxes of zone z with the phase exp(-i k (x_j - x_z)/b) referenced
    at the zone's own leading edge x_z, docs/method.md §11. With the zone delays put back,
    sum_z column_z exp(-i k (x_z - x0)/b) is :func:`gust_normalwash` on the zoned boxes.

    Parameters
    ----------
    normal : numpy.ndarray, shape (n, 3)
        Box normals.
    x_j : numpy.ndarray, shape (n,)
        x of each box's 3/4-chord point.
    zone_of_box : numpy.ndarray of int, shape (n,)
        The zone of each box, -1 for none.
    zone_x : numpy.ndarray, shape (nz,)
        Each zone's leading edge x_z.
    direction : numpy.ndarray, shape (3,)
        Unit gust-velocity direction.
    k : float
        Reduced frequency.
    ref_length : float
        Reference semi-chord b.

    Returns
    -------
    numpy.ndarray of complex, shape (n, nz)
        The normalwash of the gust on each zone.
    """
    zone_x = np.asarray(zone_x, float)
    zone_of_box = np.asarray(zone_of_box, int)
    on = zone_of_box[:, None] == np.arange(zone_x.size)[None, :]
    x_ref = zone_x[np.clip(zone_of_box, 0, None)]
    w = (normal @ np.asarray(direction, float)) * np.exp(-1j * k * (x_j - x_ref) / ref_length)
    return np.where(on, w[:, None], 0.0)


@dataclass(frozen=True)
class GafSet:
    """GAFs at one Mach number (QHH convention, per unit dynamic pressure).

    motion (nk, N, N), control (nk, N, nc), gust (nk, N, ng) complex. With gust zones:
    gust_zone (nk, N, nz). With load rows (monitor stations, docs/method.md §12): the same
    forces projected on the load weights instead of the modes, load_motion (nk, nl, N),
    load_control (nk, nl, nc), load_gust (nk, nl, ng), load_gust_zone (nk, nl, nz).
    """

    k: np.ndarray
    motion: np.ndarray
    control: np.ndarray
    gust: np.ndarray
    gust_zone: np.ndarray | None = None
    load_motion: np.ndarray | None = None
    load_control: np.ndarray | None = None
    load_gust: np.ndarray | None = None
    load_gust_zone: np.ndarray | None = None


def generalized_aero_forces(
    grid: PanelGrid,
    qjj: np.ndarray,
    k_reduced: Sequence[float],
    ref_length: float,
    mode_trans_l: np.ndarray,
    mode_trans_j: np.ndarray,
    mode_rot_j: np.ndarray,
    control_trans_j: np.ndarray,
    control_rot_j: np.ndarray,
    gust_directions: np.ndarray,
    gust_x0: float,
    gust_zones: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    load_weights: np.ndarray | None = None,
) -> GafSet:
    """Motion, control and gust GAFs from the AICs ``qjj`` (nk, n, n).

    Q = H^T diag(A) Qjj W; load GAF rows G^T diag(A) Qjj W.

    Parameters
    ----------
    grid : PanelGrid
        The boxes.
    qjj : numpy.ndarray of complex, shape (nk, n, n)
        From :func:`aic_matrices`.
    k_reduced : sequence of float
        The reduced frequencies of ``qjj``.
    ref_length : float
        Reference semi-chord b.
    mode_trans_l : numpy.ndarray, shape (n, 3, N)
        Mode translations at the boxes' load points (1/4 chord).
    mode_trans_j, mode_rot_j : numpy.ndarray, shape (n, 3, N)
        Mode translations and rotations at the downwash points (3/4 chord).
    control_trans_j, control_rot_j : numpy.ndarray, shape (n, 3, nc)
        Unit control-surface rotations (:func:`hinge_rotation_field`).
    gust_directions : numpy.ndarray, shape (ng, 3)
        Unit gust-velocity directions.
    gust_x0 : float
        x of the gust reference point.
    gust_zones : tuple of (numpy.ndarray, numpy.ndarray, numpy.ndarray), optional
        (zone_of_box (n,) int, zone_x (nz,), direction (3,)): one gust column per zone
        (:func:`gust_zone_normalwash`).
    load_weights : numpy.ndarray, shape (n, nl), optional
        Force weights G (load = sum_j G_jl cp_j A_j per unit qbar, e.g. a monitor station's
        shear, bending and torque of the box forces outboard of it).

    Returns
    -------
    GafSet
        The GAFs per unit dynamic pressure (QHH convention), with the load rows when
        ``load_weights`` is given.
    """
    normal = grid.normal
    area = grid.area
    H = np.einsum("jc,jcm->jm", normal, mode_trans_l) * area[:, None]
    x_j = grid.downwash_point[:, 0]
    nk = len(k_reduced)
    N = mode_trans_l.shape[2]
    nc = control_trans_j.shape[2]
    ng = len(gust_directions)
    nz = 0 if gust_zones is None else len(gust_zones[1])
    G = None if load_weights is None else np.asarray(load_weights, float) * area[:, None]
    nl = 0 if G is None else G.shape[1]
    Q = np.zeros((nk, N, N), complex)
    Qc = np.zeros((nk, N, nc), complex)
    Qg = np.zeros((nk, N, ng), complex)
    Qz = np.zeros((nk, N, nz), complex)
    L = [np.zeros((nk, nl, m), complex) for m in (N, nc, ng, nz)]
    for i, k in enumerate(k_reduced):
        rows = [H.T @ qjj[i]] + ([] if G is None else [G.T @ qjj[i]])
        cols = [motion_normalwash(normal, mode_trans_j, mode_rot_j, k, ref_length)]
        cols.append(motion_normalwash(normal, control_trans_j, control_rot_j, k, ref_length) if nc else None)
        cols.append(gust_normalwash(normal, x_j, gust_directions, k, ref_length, gust_x0) if ng else None)
        cols.append(
            gust_zone_normalwash(normal, x_j, *gust_zones[:2], gust_zones[2], k, ref_length) if nz else None
        )
        for out, w in zip((Q, Qc, Qg, Qz), cols, strict=True):
            if w is not None:
                out[i] = rows[0] @ w
        if G is not None:
            for out, w in zip(L, cols, strict=True):
                if w is not None:
                    out[i] = rows[1] @ w
    if G is None:
        return GafSet(np.asarray(k_reduced, float), Q, Qc, Qg, Qz if nz else None)
    return GafSet(np.asarray(k_reduced, float), Q, Qc, Qg, Qz if nz else None, *L)


def panel_forces(grid: PanelGrid, qjj_k: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Panel forces per unit dynamic pressure (n, 3, ncol) of normalwash ``w`` (n, ncol).

    Parameters
    ----------
    grid : PanelGrid
        The boxes.
    qjj_k : numpy.ndarray of complex, shape (n, n)
        Qjj at one k.
    w : numpy.ndarray of complex, shape (n, ncol)
        Normalwash columns.

    Returns
    -------
    numpy.ndarray of complex, shape (n, 3, ncol)
        cp A n of each box.
    """
    cp = qjj_k @ w
    return grid.normal[:, :, None] * (grid.area[:, None] * cp)[:, None, :]
