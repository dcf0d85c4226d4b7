"""Nastran splines: the motion of the aerodynamic boxes from the structural grids.

SPLINE1 and SPLINE4 (METH = IPS: the infinite plate spline of Harder and Desmarais) and
SPLINE2 and SPLINE5 (the beam spline), with their SET1 grid lists and AELIST box lists, as
MSC Nastran defines them (docs/nastran.md). Each spline is a linear map from the basic-axis
motion of its grids (translation and rotation, 6 per grid) to the motion of points on its
boxes; :func:`box_motion_maps` assembles them for every box.

Beam spline (SPLINE2/5), in the spline frame: axis e_y = the CID system's y axis projected
on the panel plane (through the CID origin), e_z = the panel normal, e_x = e_y x e_z. The
deflection of the axis w(y) is an infinite beam (EI = 1) under point forces P_i and moments
M_i at the grids, plus a0 + a1 y; the twist theta(y) a rod (GJ = 1 / DTOR) under torques:

    w(y) = a0 + a1 y + sum P_i |y - y_i|^3 / 12 + sum M_i (y - y_i)|y - y_i| / 4,
    theta(y) = c0 - DTOR sum T_i |y - y_i| / 2,

with the attachment conditions w(y_j) + DZ P_j = w_j, -w'(y_j) + DTHX M_j = -s_j (slope
s_j = rotation about e_x; DTHX < 0: no slope attachment), theta(y_j) + DTHY T_j = theta_j
(DTHY < 0: no torsion), and equilibrium (sum P = 0, sum P_i y_i - sum M_i = 0, sum T = 0).
With zero flexibilities this interpolates exactly: cubic Hermite in bending, linear in twist
between grids, straight beyond the ends. A point at chordwise offset x moves by
w(y) - theta(y) x along e_z and rotates by theta e_y + w' e_x (a rigid chord).

Plate spline (SPLINE1/4), in the panel plane (e_x the aerodynamic x axis projected, e_z the
normal): w(x, y) = a0 + a1 x + a2 y + sum P_i r_i^2 ln r_i^2 / (16 pi), w(p_j) + DZ P_j = w_j,
sum P = sum P x = sum P y = 0; a point moves by w along e_z and rotates by
dw/dy e_x - dw/dx e_y.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.sources.nastran import BulkCard, BulkData, NastranError
from aeroelastic_jsbsim.sources.nastran_grids import CoordSystem, Grids, int_list

__all__ = ["SplineBoxes", "beam_spline_matrix", "plate_spline_matrix", "box_motion_maps"]


@dataclass(frozen=True)
class SplineBoxes:
    """Linear maps from the grids' basic motion (6 ng) to the motion of points on the boxes.

    Attributes
    ----------
    translation : numpy.ndarray, shape (np, 3, 6 ng)
        Basic translation of each point per unit grid DOF (grid order, basic axes).
    rotation : numpy.ndarray, shape (np, 3, 6 ng)
        Basic rotation of each point.
    splined : numpy.ndarray of bool, shape (np,)
        Whether a spline covers the point's box.
    notes : tuple of str
        One line per thing read approximately.
    """

    translation: np.ndarray
    rotation: np.ndarray
    splined: np.ndarray
    notes: tuple[str, ...] = ()


def _solve(A: np.ndarray, B: np.ndarray, where: str) -> np.ndarray:
    """A^-1 B; for grids that share a station (a singular A) the least-squares solution."""
    if np.linalg.cond(A) < 1e12:
        return np.linalg.solve(A, B)
    X, _, rank, _ = np.linalg.lstsq(A, B, rcond=1e-12)
    if rank < 3:
        raise NastranError(f"{where}: the spline's grids do not define it (too few, or all at one point)")
    return X


def beam_spline_matrix(
    y_grid: np.ndarray,
    y_eval: np.ndarray,
    dz: float = 0.0,
    dthx: float = 0.0,
    dthy: float = 0.0,
    dtor: float = 1.0,
    where: str = "beam spline",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Beam-spline interpolation matrices (module docstring).

    Parameters
    ----------
    y_grid : numpy.ndarray, shape (n,)
        Grid positions along the spline axis.
    y_eval : numpy.ndarray, shape (m,)
        Evaluation positions.
    dz, dthx, dthy : float
        Attachment flexibilities (DTHX, DTHY < 0: that rotation is not attached).
    dtor : float
        EI/GJ.
    where : str
        The card, for messages.

    Returns
    -------
    W, WP : numpy.ndarray, shape (m, 2 n)
        Deflection w and slope w' at ``y_eval`` per unit grid deflection (first n columns)
        and grid slope (last n).
    TH : numpy.ndarray, shape (m, n)
        Twist per unit grid twist.

    Examples
    --------
    Two grids, deflection only: a straight line through them, extended beyond.

    >>> W, WP, TH = beam_spline_matrix(np.array([0.0, 1.0]), np.array([0.5, 2.0]), dthx=-1.0)
    >>> W[:, :2].round(12).tolist()
    [[0.5, 0.5], [-1.0, 2.0]]
    """
    y = np.asarray(y_grid, float)
    ye = np.asarray(y_eval, float)
    n = y.size
    d = y[:, None] - y[None, :]
    g, gp, gpp = np.abs(d) ** 3 / 12, d * np.abs(d) / 4, np.abs(d) / 2
    slope = dthx >= 0
    ns = n if slope else 0
    N = n + ns + 2
    A = np.zeros((N, N))
    A[:n, :n] = g + dz * np.eye(n)
    A[:n, n + ns] = 1.0
    A[:n, n + ns + 1] = y
    A[n + ns, :n] = 1.0
    A[n + ns + 1, :n] = y
    if slope:
        A[:n, n : n + ns] = gp  # w_j from M_i: h(y_j - y_i) = g'(y_j - y_i)
        A[n : n + ns, :n] = -gp  # -w'_j from P_i: -g'(y_j - y_i)
        A[n : n + ns, n : n + ns] = -gpp + dthx * np.eye(n)
        A[n : n + ns, n + ns + 1] = -1.0
        A[n + ns + 1, n : n + ns] = -1.0
    B = np.zeros((N, 2 * n))
    B[:n, :n] = np.eye(n)
    if slope:
        B[n : n + ns, n:] = -np.eye(n)
    C = _solve(A, B, where)
    de = ye[:, None] - y[None, :]
    Ew = np.zeros((ye.size, N))
    Ep = np.zeros((ye.size, N))
    Ew[:, :n] = np.abs(de) ** 3 / 12
    Ep[:, :n] = de * np.abs(de) / 4
    if slope:
        Ew[:, n : n + ns] = de * np.abs(de) / 4
        Ep[:, n : n + ns] = np.abs(de) / 2
    Ew[:, n + ns], Ew[:, n + ns + 1] = 1.0, ye
    Ep[:, n + ns + 1] = 1.0
    W, WP = Ew @ C, Ep @ C
    if dthy < 0:
        return W, WP, np.zeros((ye.size, n))
    At = np.zeros((n + 1, n + 1))
    At[:n, :n] = -dtor * np.abs(d) / 2 + dthy * np.eye(n)
    At[:n, n] = 1.0
    At[n, :n] = 1.0
    Bt = np.zeros((n + 1, n))
    Bt[:n] = np.eye(n)
    Ct = _solve(At, Bt, where)
    Et = np.zeros((ye.size, n + 1))
    Et[:, :n] = -dtor * np.abs(de) / 2
    Et[:, n] = 1.0
    return W, WP, Et @ Ct


def plate_spline_matrix(
    xy_grid: np.ndarray, xy_eval: np.ndarray, dz: float = 0.0, where: str = "plate spline"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Infinite-plate-spline matrices (module docstring).

    Parameters
    ----------
    xy_grid : numpy.ndarray, shape (n, 2)
        Grid positions in the spline plane.
    xy_eval : numpy.ndarray, shape (m, 2)
        Evaluation positions.
    dz : float
        Attachment flexibility.
    where : str
        The card, for messages.

    Returns
    -------
    W, WX, WY : numpy.ndarray, shape (m, n)
        w, dw/dx and dw/dy at the evaluation points per unit grid deflection.

    Examples
    --------
    Three grids reproduce a plane exactly:

    >>> xy = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    >>> W, WX, WY = plate_spline_matrix(xy, np.array([[0.3, 0.6]]))
    >>> float(np.round(W @ (2 + 3 * xy[:, 0] - xy[:, 1]), 12)[0]), float(np.round(WX @ (3 * xy[:, 0]), 12)[0])
    (2.3, 3.0)
    """
    p = np.asarray(xy_grid, float)
    q = np.asarray(xy_eval, float)
    n = p.shape[0]

    def kern(a, b):
        dx = a[:, None, 0] - b[None, :, 0]
        dy = a[:, None, 1] - b[None, :, 1]
        r2 = dx**2 + dy**2
        lr = np.log(np.where(r2 > 0, r2, 1.0))
        return (
            r2 * lr / (16 * np.pi),
            2 * dx * (lr + 1) / (16 * np.pi) * (r2 > 0),
            2 * dy * (lr + 1) / (16 * np.pi) * (r2 > 0),
        )

    K, _, _ = kern(p, p)
    A = np.zeros((n + 3, n + 3))
    A[:n, :n] = K + dz * np.eye(n)
    A[:n, n], A[:n, n + 1], A[:n, n + 2] = 1.0, p[:, 0], p[:, 1]
    A[n:, :n] = A[:n, n:].T
    B = np.zeros((n + 3, n))
    B[:n] = np.eye(n)
    C = _solve(A, B, where)
    Kq, Kx, Ky = kern(q, p)
    m = q.shape[0]
    Ew = np.hstack([Kq, np.ones((m, 1)), q])
    Ex = np.hstack([Kx, np.zeros((m, 1)), np.ones((m, 1)), np.zeros((m, 1))])
    Ey = np.hstack([Ky, np.zeros((m, 2)), np.ones((m, 1))])
    return Ew @ C, Ex @ C, Ey @ C


def _set1(bulk: BulkData, sid: int, card: BulkCard) -> list[int]:
    out: list[int] = []
    for s in bulk.named("SET1"):
        if s.integer(2) == sid:
            out.extend(int_list(s, 3))
    if not out:
        raise NastranError(f"{card.where}: SET1 {sid} (the spline's grids) is not in the deck")
    return out


def _aelist(bulk: BulkData, sid: int, card: BulkCard) -> list[int]:
    out: list[int] = []
    for s in bulk.named("AELIST"):
        if s.integer(2) == sid:
            out.extend(int_list(s, 3))
    if not out:
        raise NastranError(f"{card.where}: AELIST {sid} (the spline's boxes) is not in the deck")
    return out


def box_motion_maps(
    bulk: BulkData,
    grids: Grids,
    systems: dict[int, CoordSystem],
    box_ids: np.ndarray,
    box_caero: np.ndarray,
    box_normal: np.ndarray,
    box_xaxis: np.ndarray,
    points: np.ndarray,
) -> SplineBoxes:
    """Every spline of the deck: the motion of points on the boxes from the grids' motion.

    Parameters
    ----------
    bulk : BulkData
        The deck.
    grids : Grids
        The structural grids (basic coordinates).
    systems : dict of int to CoordSystem
        The coordinate systems.
    box_ids, box_caero : numpy.ndarray of int, shape (nb,)
        Each box's Nastran id and its CAERO card's EID.
    box_normal, box_xaxis : numpy.ndarray, shape (nb, 3)
        Each box's unit normal and the aerodynamic x axis (basic components).
    points : numpy.ndarray, shape (nb, k, 3)
        k points of each box (basic coordinates) whose motion is wanted.

    Returns
    -------
    SplineBoxes
        Maps of shape (nb * k, 3, 6 ng), points in box order, k per box.

    Raises
    ------
    NastranError
        Naming the card: a box in two splines, a missing SET1/AELIST/CAERO/grid, an
        unsupported method (SPLINE4/5 METH other than IPS/TPS/BEAM), USAGE other than BOTH.
    """
    nb, kp = points.shape[:2]
    ng6 = 6 * grids.ids.size
    T = np.zeros((nb, kp, 3, ng6))
    R = np.zeros((nb, kp, 3, ng6))
    owner = np.full(nb, -1)
    notes: list[str] = []
    box_pos = {int(b): i for i, b in enumerate(box_ids)}
    for card in sorted(
        bulk.named("SPLINE1") + bulk.named("SPLINE2") + bulk.named("SPLINE4") + bulk.named("SPLINE5"),
        key=lambda c: c.integer(2),
    ):
        caero = card.integer(3)
        if caero not in set(box_caero.tolist()):
            raise NastranError(f"{card.where}: CAERO (field 3) = {caero}: no such CAERO1 panel")
        if card.name in ("SPLINE1", "SPLINE2"):
            b1, b2 = card.integer(4), card.integer(5)
            boxes = [b for b in range(b1, b2 + 1)]
        else:
            boxes = _aelist(bulk, card.integer(4), card)
        usage = card.field(9 if card.name in ("SPLINE1", "SPLINE4") else 13 if card.name == "SPLINE5" else 12)
        if card.name == "SPLINE2":
            usage = card.field(12)
        if usage and usage != "BOTH":
            raise NastranError(f"{card.where}: USAGE = {usage!r}: only BOTH (the default) is read")
        idx = []
        for b in boxes:
            if b not in box_pos or box_caero[box_pos[b]] != caero:
                raise NastranError(f"{card.where}: box {b} is not a box of CAERO {caero}")
            i = box_pos[b]
            if owner[i] >= 0:
                raise NastranError(f"{card.where}: box {b} is already interpolated by spline {owner[i]}")
            owner[i] = card.integer(2)
            idx.append(i)
        idx = np.array(idx, int)
        gl = _set1(bulk, card.integer(6), card)
        gi = np.array([grids.index(g, card) for g in gl], int)
        n = box_normal[idx[0]]
        pts = points[idx].reshape(-1, 3)
        if card.name in ("SPLINE2", "SPLINE5"):
            meth = card.field(14) if card.name == "SPLINE5" else ""
            if meth not in ("", "BEAM"):
                raise NastranError(f"{card.where}: METH = {meth!r}: only BEAM is read for SPLINE5")
            t, r = _beam(card, grids, systems, gi, n, pts, notes)
        else:
            meth = card.field(8) or "IPS"
            if meth == "TPS":
                notes.append(f"{card.where}: METH = TPS read as the infinite plate spline (IPS)")
            elif meth != "IPS":
                raise NastranError(f"{card.where}: METH = {meth!r}: only IPS (and TPS as IPS) is read")
            t, r = _plate(card, grids, gi, n, box_xaxis[idx[0]], pts)
        T[idx] = t.reshape(idx.size, kp, 3, ng6)
        R[idx] = r.reshape(idx.size, kp, 3, ng6)
    if np.any(owner < 0):
        notes.append(
            f"{bulk.path}: {int(np.sum(owner < 0))} boxes on no spline "
            f"(boxes {box_ids[owner < 0][:5].tolist()}...): "
            "they do not move"
        )
    return SplineBoxes(
        T.reshape(nb * kp, 3, ng6), R.reshape(nb * kp, 3, ng6), np.repeat(owner >= 0, kp), tuple(notes)
    )


def _beam(card, grids, systems, gi, normal, pts, notes):
    """SPLINE2/SPLINE5 maps (np, 3, 6 ng) for points ``pts`` (np, 3) in basic axes."""
    cid = card.integer(9, 0)
    if cid not in systems or systems[cid].kind != "R":
        raise NastranError(f"{card.where}: CID (field 9) = {cid}: a rectangular coordinate system is needed")
    cs = systems[cid]
    ez = normal / np.linalg.norm(normal)
    ey = cs.axes[:, 1] - (cs.axes[:, 1] @ ez) * ez
    if np.linalg.norm(ey) < 1e-6:
        raise NastranError(f"{card.where}: the y axis of CID {cid} is normal to the panel")
    ey /= np.linalg.norm(ey)
    ex = np.cross(ey, ez)
    o = cs.origin
    yg = (grids.xyz[gi] - o) @ ey
    xg = (grids.xyz[gi] - o) @ ex
    yp = (pts - o) @ ey
    xp = (pts - o) @ ex
    dz, dtor = card.real(7, 0.0), card.real(8, 1.0)
    dthx, dthy = card.real(10, 0.0), card.real(11, 0.0)
    if np.unique(np.round(yg / max(np.ptp(yg), 1e-30), 9)).size < yg.size:
        notes.append(f"{card.where}: grids share a station along the spline axis: least-squares fit there")
    W, WP, TH = beam_spline_matrix(yg, yp, dz, dthx, dthy, dtor, card.where)
    n = gi.size
    ng6 = 6 * grids.ids.size
    # grid data from the grids' basic motion: w (axis), slope, twist
    Dw = np.zeros((n, ng6))
    Ds = np.zeros((n, ng6))
    Dt = np.zeros((n, ng6))
    for j, g in enumerate(gi):
        Dw[j, 6 * g : 6 * g + 3] = ez
        Dw[j, 6 * g + 3 : 6 * g + 6] = xg[j] * ey  # to the axis: w_axis = w + theta x
        Ds[j, 6 * g + 3 : 6 * g + 6] = ex
        Dt[j, 6 * g + 3 : 6 * g + 6] = ey
    w = W @ np.vstack([Dw, Ds])
    wp = WP @ np.vstack([Dw, Ds])
    th = TH @ Dt
    surf = w - xp[:, None] * th
    t = ez[None, :, None] * surf[:, None, :]
    r = ey[None, :, None] * th[:, None, :] + ex[None, :, None] * wp[:, None, :]
    return t, r


def _plate(card, grids, gi, normal, xaxis, pts):
    """SPLINE1/SPLINE4 maps (np, 3, 6 ng) for points ``pts`` (np, 3) in basic axes."""
    ez = normal / np.linalg.norm(normal)
    ex = xaxis - (xaxis @ ez) * ez
    ex /= np.linalg.norm(ex)
    ey = np.cross(ez, ex)
    o = grids.xyz[gi[0]]
    xy = np.column_stack([(grids.xyz[gi] - o) @ ex, (grids.xyz[gi] - o) @ ey])
    q = np.column_stack([(pts - o) @ ex, (pts - o) @ ey])
    W, WX, WY = plate_spline_matrix(xy, q, card.real(7, 0.0), card.where)
    n = gi.size
    ng6 = 6 * grids.ids.size
    Dw = np.zeros((n, ng6))
    for j, g in enumerate(gi):
        Dw[j, 6 * g : 6 * g + 3] = ez
    w, wx, wy = W @ Dw, WX @ Dw, WY @ Dw
    t = ez[None, :, None] * w[:, None, :]
    r = ex[None, :, None] * wy[:, None, :] - ey[None, :, None] * wx[:, None, :]
    return t, r
