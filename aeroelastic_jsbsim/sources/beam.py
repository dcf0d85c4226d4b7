"""Free-free 3-D beam stick models: the structural input of a modal model (docs/method.md §1).

A :class:`StickModel` is a set of nodes (6 degrees of freedom each: 3 translations, 3 small
rotations, in a global Cartesian frame), Euler-Bernoulli beam elements with axial (EA),
torsional (GJ) and two bending stiffnesses (EI), and lumped masses with an offset from their
node and their own inertia tensor. From it this module builds the stiffness and mass matrices,
the free-free modes, the six rigid-body unit motions about a reference point (the CG), the
mean-axes (mass-orthogonal) elastic modes, and the motion of any point rigidly attached to the
structure (stations, aerodynamic panels: rigid chords).

Units are whatever the caller uses consistently; the flex737 generator uses slug, ft, s, lbf
(stiffness in lbf ft^2, masses in slug, inertias in slug ft^2). Axes: the paper's axes
(X aft, Y starboard, Z up, docs/method.md §1) when rigid-body modes are labelled f g h phi
theta psi: unit translations along X, Y, Z and unit rotations about X, Y, Z, in that order.

DOF numbering: node i owns DOFs 6 i .. 6 i + 5 = (ux, uy, uz, rx, ry, rz).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.model.rigid import MassProperties, skew


# ---------------------------------------------------------------------------- data
@dataclass(frozen=True)
class BeamElement:
    """A two-node Euler-Bernoulli beam element.

    Attributes
    ----------
    n1, n2 : int
        Node indices.
    EA : float
        Axial stiffness (force). ``0`` is replaced by a stiff default (1e3 x max(EI)/L^2).
    EIy, EIz : float
        Bending stiffnesses (force length^2) about the element's local y and z axes: EIy
        resists displacement along local z, EIz along local y.
    GJ : float
        Torsional stiffness (force length^2) about the element axis.
    yref : (3,) float
        A global vector that fixes the local y axis: local x runs n1 -> n2, local y is the part
        of ``yref`` normal to x, local z = x cross y (like Nastran's orientation vector).
    component : str
        Name of the component the element belongs to (for energy bookkeeping).
    """

    n1: int
    n2: int
    EA: float
    EIy: float
    EIz: float
    GJ: float
    yref: tuple[float, float, float] = (1.0, 0.0, 0.0)
    component: str = ""


@dataclass(frozen=True)
class LumpedMass:
    """A rigid mass attached to a node.

    Attributes
    ----------
    node : int
        Index of the node it is attached to.
    mass : float
        Mass (slug, or the caller's mass unit).
    offset : (3,) float
        Position of the mass's centre relative to the node, global axes (length).
    inertia : (3, 3) float
        Inertia tensor about the mass's own centre, global axes (mass length^2).
    group : str
        Mass group name (fuel, engine, ...): bookkeeping and calibration.
    """

    node: int
    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: tuple[tuple[float, ...], ...] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    group: str = ""


@dataclass(frozen=True)
class StickModel:
    """Nodes, beam elements and lumped masses of a free-free stick model.

    Attributes
    ----------
    xyz : (nn, 3) float
        Node positions (length), global axes.
    elements : tuple of BeamElement
        The beam elements.
    masses : tuple of LumpedMass
        The lumped masses.
    node_component : tuple of str
        Component name of each node.

    Examples
    --------
    A free-free beam of two elements along Y: its rigid-body motions store no strain energy,
    and its elastic modes come out mass-normalised.

    >>> import numpy as np
    >>> xyz = np.array([[0.0, y, 0.0] for y in (0.0, 1.0, 2.0)])
    >>> inertia = ((0.01, 0, 0), (0, 0.01, 0), (0, 0, 0.01))
    >>> elements = tuple(BeamElement(i, i + 1, 0.0, 1e4, 1e5, 1e4) for i in range(2))
    >>> model = StickModel(xyz, elements, tuple(LumpedMass(i, 1.0, inertia=inertia) for i in range(3)))
    >>> K, M = stiffness_matrix(model), mass_matrix(model)
    >>> cg = mass_properties(model.masses, xyz).cg
    >>> from aeroelastic_jsbsim.model.rigid import rigid_body_modes
    >>> bool(np.allclose(K @ rigid_body_modes(xyz, cg), 0.0))
    True
    >>> modes = free_free_modes(K, M, n_elastic=2)
    >>> bool(np.allclose(modes.shapes.T @ M @ modes.shapes, np.eye(2)))
    True
    """

    xyz: np.ndarray
    elements: tuple[BeamElement, ...]
    masses: tuple[LumpedMass, ...]
    node_component: tuple[str, ...] = ()

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(np.shape(self.xyz)[0])

    @property
    def n_dof(self) -> int:
        """Number of structural degrees of freedom (6 per node)."""
        return 6 * self.n_nodes


@dataclass(frozen=True)
class Modes:
    """Free-free normal modes.

    Attributes
    ----------
    frequency_hz : (n,) float
        Natural frequencies (Hz).
    shapes : (ndof, n) float
        Mode shapes (columns), scaled as requested.
    generalized_mass : (n,) float
        phi^T M phi of each column.
    """

    frequency_hz: np.ndarray
    shapes: np.ndarray
    generalized_mass: np.ndarray


# ---------------------------------------------------------------------------- helpers
def element_frame(xyz: np.ndarray, el: BeamElement) -> tuple[np.ndarray, float]:
    """Rotation matrix and length of an element.

    Parameters
    ----------
    xyz : numpy.ndarray, shape (nn, 3)
        Node positions (length).
    el : BeamElement
        The element.

    Returns
    -------
    R : numpy.ndarray, shape (3, 3)
        Rows = local x, y, z in global axes.
    L : float
        Element length (length unit).

    Raises
    ------
    ValueError
        Naming the element, when it has zero length or ``yref`` is parallel to it.
    """
    d = xyz[el.n2] - xyz[el.n1]
    L = float(np.linalg.norm(d))
    if L <= 0:
        raise InputError(f"element {el.n1}-{el.n2} has zero length")
    ex = d / L
    v = np.asarray(el.yref, float)
    ey = v - (v @ ex) * ex
    if np.linalg.norm(ey) < 1e-8 * np.linalg.norm(v):
        raise InputError(f"element {el.n1}-{el.n2}: yref is parallel to the element axis")
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    return np.vstack([ex, ey, ez]), L


def element_stiffness_local(L: float, EA: float, EIy: float, EIz: float, GJ: float) -> np.ndarray:
    """12 x 12 stiffness of a 3-D Euler-Bernoulli beam in local axes.

    Local DOF order: (u1, v1, w1, rx1, ry1, rz1, u2, v2, w2, rx2, ry2, rz2).

    Parameters
    ----------
    L : float
        Length (length unit).
    EA : float
        Axial stiffness (force).
    EIy, EIz : float
        Bending stiffnesses about local y and z (force length^2).
    GJ : float
        Torsional stiffness (force length^2).

    Returns
    -------
    numpy.ndarray, shape (12, 12)
        The symmetric element stiffness (force per length, force, force length per rad).
    """
    k = np.zeros((12, 12))
    a = EA / L
    k[np.ix_([0, 6], [0, 6])] = a * np.array([[1, -1], [-1, 1]])
    t = GJ / L
    k[np.ix_([3, 9], [3, 9])] = t * np.array([[1, -1], [-1, 1]])
    # bending in the local x-y plane (displacement v, rotation rz), stiffness EIz
    c = EIz / L**3
    kv = c * np.array(
        [
            [12, 6 * L, -12, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12, -6 * L, 12, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )
    k[np.ix_([1, 5, 7, 11], [1, 5, 7, 11])] = kv
    # bending in the local x-z plane (displacement w, rotation ry), stiffness EIy
    c = EIy / L**3
    kw = c * np.array(
        [
            [12, -6 * L, -12, -6 * L],
            [-6 * L, 4 * L**2, 6 * L, 2 * L**2],
            [-12, 6 * L, 12, 6 * L],
            [-6 * L, 2 * L**2, 6 * L, 4 * L**2],
        ]
    )
    k[np.ix_([2, 4, 8, 10], [2, 4, 8, 10])] = kw
    return k


_LOCAL_PARTS = {
    "axial": [0, 6],
    "torsion": [3, 9],
    "bend_v": [1, 5, 7, 11],
    "bend_w": [2, 4, 8, 10],
}


def _element_transform(R: np.ndarray) -> np.ndarray:
    return scipy.linalg.block_diag(R, R, R, R)


def _element_dofs(el: BeamElement) -> np.ndarray:
    return np.r_[6 * el.n1 : 6 * el.n1 + 6, 6 * el.n2 : 6 * el.n2 + 6]


def _ea(el: BeamElement, L: float) -> float:
    if el.EA > 0:
        return el.EA
    return 1e3 * max(el.EIy, el.EIz, el.GJ) / L**2


# ---------------------------------------------------------------------------- assembly
def stiffness_matrix(model: StickModel) -> np.ndarray:
    """Global stiffness matrix of the free-free structure.

    Parameters
    ----------
    model : StickModel
        The stick model.

    Returns
    -------
    numpy.ndarray, shape (ndof, ndof)
        The symmetric stiffness in global axes (singular: six rigid-body motions).
    """
    K = np.zeros((model.n_dof, model.n_dof))
    for el in model.elements:
        R, L = element_frame(model.xyz, el)
        T = _element_transform(R)
        kl = element_stiffness_local(L, _ea(el, L), el.EIy, el.EIz, el.GJ)
        dofs = _element_dofs(el)
        K[np.ix_(dofs, dofs)] += T.T @ kl @ T
    return 0.5 * (K + K.T)


def lumped_mass_matrix(node_offset: np.ndarray, mass: float, inertia: np.ndarray) -> np.ndarray:
    """6 x 6 mass matrix at a node of a rigid mass whose centre is at ``node_offset``.

    The mass point moves by u + theta x rho = u - skew(rho) theta, so
    M = [[m I, -m S], [m S, J_c - m S S]] with S = skew(rho).

    Parameters
    ----------
    node_offset : array_like, shape (3,)
        rho, the mass centre relative to the node (length, global axes).
    mass : float
        The mass (slug, or the caller's unit).
    inertia : array_like, shape (3, 3)
        Inertia about the mass's own centre (mass length^2).

    Returns
    -------
    numpy.ndarray, shape (6, 6)
        The mass matrix on the node's (ux, uy, uz, rx, ry, rz).
    """
    S = skew(np.asarray(node_offset, float))
    m = float(mass)
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * S
    M[3:, :3] = m * S
    M[3:, 3:] = np.asarray(inertia, float) - m * S @ S
    return M


def mass_matrix(model: StickModel) -> np.ndarray:
    """Global (block-diagonal) mass matrix of the lumped masses.

    Parameters
    ----------
    model : StickModel
        The stick model.

    Returns
    -------
    numpy.ndarray, shape (ndof, ndof)
        The symmetric mass matrix (mass, mass length, mass length^2 blocks).
    """
    M = np.zeros((model.n_dof, model.n_dof))
    for lm in model.masses:
        d = slice(6 * lm.node, 6 * lm.node + 6)
        M[d, d] += lumped_mass_matrix(lm.offset, lm.mass, lm.inertia)
    return 0.5 * (M + M.T)


def mass_properties(masses, xyz: np.ndarray) -> MassProperties:
    """Mass, CG and inertia tensor about the CG of a set of lumped masses (direct sums).

    Parameters
    ----------
    masses : iterable of LumpedMass
        The masses.
    xyz : numpy.ndarray, shape (nn, 3)
        Node positions (length).

    Returns
    -------
    MassProperties
        Total mass, CG and inertia tensor about the CG.
    """
    masses = list(masses)
    m = np.array([lm.mass for lm in masses])
    pos = np.array([xyz[lm.node] + np.asarray(lm.offset, float) for lm in masses])
    total = float(m.sum())
    cg = (m[:, None] * pos).sum(axis=0) / total
    rel = pos - cg
    J = np.zeros((3, 3))
    for mi, r, lm in zip(m, rel, masses, strict=True):
        J += np.asarray(lm.inertia, float) + mi * ((r @ r) * np.eye(3) - np.outer(r, r))
    return MassProperties(total, cg, J)


# ---------------------------------------------------------------------------- kinematics
def point_motion_matrix(xyz: np.ndarray, node: int, point: np.ndarray, n_dof: int) -> np.ndarray:
    """Map (6, ndof) from structural DOFs to the motion of a point attached to ``node``.

    The point moves rigidly with the node: (translation, rotation) with translation =
    u + theta x (point - node).

    Parameters
    ----------
    xyz : numpy.ndarray, shape (nn, 3)
        Node positions (length).
    node : int
        The node the point is attached to.
    point : array_like, shape (3,)
        The point (length, global axes).
    n_dof : int
        Number of structural DOFs (6 nn).

    Returns
    -------
    numpy.ndarray, shape (6, n_dof)
        Rows: the point's translation (length) and rotation (rad) per unit DOF.
    """
    G = np.zeros((6, n_dof))
    rho = np.asarray(point, float) - xyz[node]
    d = 6 * node
    G[:3, d : d + 3] = np.eye(3)
    G[:3, d + 3 : d + 6] = -skew(rho)
    G[3:, d + 3 : d + 6] = np.eye(3)
    return G


def beam_point_motion_matrix(
    xyz: np.ndarray, node_a: int, node_b: int, point: np.ndarray, n_dof: int
) -> np.ndarray:
    """(6, ndof) map to the motion of a point rigidly attached to the beam segment a-b.

    The point is projected onto the segment (parameter t clipped to [0, 1]); the translation
    and rotation of the projection are interpolated linearly between the nodes; the point then
    follows as on a rigid arm (a rigid chord, for aerodynamic panels):
    u_P = u(t) + theta(t) x (P - r(t)),  theta_P = theta(t).

    Parameters
    ----------
    xyz : numpy.ndarray, shape (nn, 3)
        Node positions (length).
    node_a, node_b : int
        The segment's end nodes.
    point : array_like, shape (3,)
        The point (length, global axes).
    n_dof : int
        Number of structural DOFs (6 nn).

    Returns
    -------
    numpy.ndarray, shape (6, n_dof)
        Rows: the point's translation (length) and rotation (rad) per unit DOF.
    """
    ra, rb = xyz[node_a], xyz[node_b]
    d = rb - ra
    t = float(np.clip((np.asarray(point) - ra) @ d / (d @ d), 0.0, 1.0))
    return segment_point_motion_matrix(xyz, node_a, node_b, t, point, n_dof)


def segment_point_motion_matrix(
    xyz: np.ndarray, node_a: int, node_b: int, t: float, point: np.ndarray, n_dof: int
) -> np.ndarray:
    """Map (6, ndof) to the motion of a point attached to the beam segment a-b at ``t``.

    ``t`` is 0 at a, 1 at b: the nodal translations and rotations are interpolated linearly
    to r(t) = r_a + t (r_b - r_a), then a rigid arm goes to the point (see
    :func:`beam_point_motion_matrix`).

    Parameters
    ----------
    xyz : numpy.ndarray, shape (nn, 3)
        Node positions (length).
    node_a, node_b : int
        The segment's end nodes.
    t : float
        Position along the segment (0 at a, 1 at b).
    point : array_like, shape (3,)
        The point (length, global axes).
    n_dof : int
        Number of structural DOFs (6 nn).

    Returns
    -------
    numpy.ndarray, shape (6, n_dof)
        Rows: the point's translation (length) and rotation (rad) per unit DOF.
    """
    ra, rb = xyz[node_a], xyz[node_b]
    r_t = ra + t * (rb - ra)
    rho = np.asarray(point, float) - r_t
    G = np.zeros((6, n_dof))
    for node, w in ((node_a, 1.0 - t), (node_b, t)):
        j = 6 * node
        G[:3, j : j + 3] += w * np.eye(3)
        G[:3, j + 3 : j + 6] += -w * skew(rho)
        G[3:, j + 3 : j + 6] += w * np.eye(3)
    return G


def rigid_link_transformation(xyz: np.ndarray, links, n_dof: int) -> tuple[np.ndarray, np.ndarray]:
    """The transformation u = T q that ties nodes rigidly to others (rigid joints as constraints).

    Each link (a, b) makes node b move rigidly with node a: u_b = u_a + theta_a x (r_b - r_a),
    theta_b = theta_a. Chains are resolved (a node tied to a tied node follows its master).
    Used instead of very stiff joint elements, which make K ill-conditioned next to small
    rotary inertias.

    Parameters
    ----------
    xyz : numpy.ndarray, shape (nn, 3)
        Node positions (length).
    links : sequence of (int, int)
        (independent node, dependent node) pairs.
    n_dof : int
        Number of DOFs (6 nn).

    Returns
    -------
    T : numpy.ndarray, shape (n_dof, n_kept)
        The transformation.
    kept : numpy.ndarray of int, shape (n_kept,)
        The DOFs kept (those of the nodes not dependent), in order; ``T[kept]`` is the identity.

    Raises
    ------
    ValueError
        A node dependent on two links, or a cycle.

    Examples
    --------
    >>> xyz = np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    >>> T, kept = rigid_link_transformation(xyz, [(0, 1)], 12)
    >>> (T[6:9, 3:6] @ [1.0, 0.0, 0.0]).tolist()  # a unit roll of node 0 lifts node 1 by 2
    [0.0, 0.0, 2.0]
    """
    master = {}
    for a, b in links:
        if b in master:
            raise ValueError(f"rigid links: node {b} is tied twice")
        master[int(b)] = int(a)
    dep_nodes = set(master)
    kept_nodes = [i for i in range(n_dof // 6) if i not in dep_nodes]
    col = {n: j for j, n in enumerate(kept_nodes)}
    T = np.zeros((n_dof, 6 * len(kept_nodes)))
    for n in kept_nodes:
        T[6 * n : 6 * n + 6, 6 * col[n] : 6 * col[n] + 6] = np.eye(6)
    for b in master:
        root, seen = master[b], {b}
        while root in master:
            if root in seen:
                raise ValueError(f"rigid links: a cycle through node {root}")
            seen.add(root)
            root = master[root]
        j = 6 * col[root]
        T[6 * b : 6 * b + 3, j : j + 3] = np.eye(3)
        T[6 * b : 6 * b + 3, j + 3 : j + 6] = -skew(xyz[b] - xyz[root])
        T[6 * b + 3 : 6 * b + 6, j + 3 : j + 6] = np.eye(3)
    kept = (
        np.concatenate([np.arange(6 * n, 6 * n + 6) for n in kept_nodes]) if kept_nodes else np.zeros(0, int)
    )
    return T, kept


# ---------------------------------------------------------------------------- modes
def free_free_modes(
    K: np.ndarray, M: np.ndarray, n_elastic: int, n_rigid: int = 6, max_frequency_hz: float | None = None
) -> Modes:
    """Lowest elastic modes of a free-free structure, mass-normalised (phi^T M phi = 1).

    The ``n_rigid`` zero-frequency modes are dropped. ``n_elastic`` modes are returned, or all
    up to ``max_frequency_hz`` if that is larger.

    Parameters
    ----------
    K, M : numpy.ndarray, shape (ndof, ndof)
        Stiffness and mass matrices (:func:`stiffness_matrix`, :func:`mass_matrix`).
    n_elastic : int
        Number of elastic modes to return (at least).
    n_rigid : int
        Number of zero-frequency (rigid-body) modes to drop.
    max_frequency_hz : float, optional
        Return every elastic mode up to this frequency (Hz), if more than ``n_elastic``.

    Returns
    -------
    Modes
        Frequencies (Hz) and mass-normalised shapes (ndof, n).

    Raises
    ------
    ValueError
        If the rigid-body modes are not (numerically) at zero frequency or the structure
        has a mechanism.
    """
    n = n_rigid + n_elastic
    ntot = K.shape[0]
    n_ask = min(ntot, max(n + 20, 2 * n))
    # Shift-invert: M v = mu (K + sigma M) v, mu = 1 / (omega^2 + sigma), with sigma the first
    # elastic eigenvalue of a first pass. The Cholesky factor is then that of K + sigma M, not
    # of a mass matrix whose small rotary inertias sit next to large masses, and both sides are
    # scaled to a unit diagonal of K + sigma M: the low modes come out independent of the BLAS
    # thread count to ~1e-10 instead of ~1e-7 (docs/generator.md).
    first = scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, min(n_rigid, ntot - 1)])
    sigma = max(float(first[-1]), 1e-12 * float(np.max(np.abs(np.diag(K))) / np.max(np.diag(M))))
    sigma = float(f"{sigma:.2g}")  # the same shift whatever the first pass's round-off
    Ks = K + sigma * M
    d = 1.0 / np.sqrt(np.abs(np.diag(Ks)))  # symmetric diagonal scaling: unit diagonal of K + sigma M
    mu, vec = scipy.linalg.eigh(
        d[:, None] * M * d[None, :], d[:, None] * Ks * d[None, :], subset_by_index=[ntot - n_ask, ntot - 1]
    )
    vec = d[:, None] * vec
    mu, vec = mu[::-1], vec[:, ::-1]
    w2 = 1.0 / mu - sigma
    f = np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)
    # The rigid-body eigenvalues are zero only to the round-off of K (stiff joints make it
    # ~1e-2 rad^2/s^2, of either sign): judge their size by |w2|, against the first elastic mode.
    f_rigid = np.sqrt(np.abs(w2[n_rigid - 1])) / (2 * np.pi) if n_rigid else 0.0
    if n_rigid and f_rigid > 1e-2 * f[n_rigid]:
        raise InputError(
            f"free_free_modes: expected {n_rigid} zero-frequency modes, found frequencies {f[: n_rigid + 1]}"
        )
    keep = np.arange(n_rigid, n)
    if max_frequency_hz is not None:
        more = np.nonzero((f <= max_frequency_hz) & (np.arange(f.size) >= n_rigid))[0]
        if more.size and more[-1] >= keep[-1]:
            keep = np.arange(n_rigid, more[-1] + 1)
    shapes = vec[:, keep]
    gm = np.einsum("ij,ik,kj->j", shapes, M, shapes)
    shapes = shapes / np.sqrt(gm)
    return Modes(f[keep], shapes, np.ones(keep.size))


def mean_axes(Phi_e: np.ndarray, Phi_r: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Elastic modes made mass-orthogonal to the rigid-body modes (mean axes).

    phi_e <- phi_e - Phi_r (Phi_r^T M Phi_r)^-1 Phi_r^T M phi_e. Free-free eigenvectors are
    already orthogonal in exact arithmetic; this removes the round-off.

    Parameters
    ----------
    Phi_e : numpy.ndarray, shape (ndof, n)
        Elastic mode shapes.
    Phi_r : numpy.ndarray, shape (ndof, 6)
        Rigid-body unit motions (:func:`~.rigid.rigid_body_modes`).
    M : numpy.ndarray, shape (ndof, ndof)
        Mass matrix.

    Returns
    -------
    numpy.ndarray, shape (ndof, n)
        The elastic shapes with Phi_r^T M phi_e = 0.
    """
    Mrr = Phi_r.T @ M @ Phi_r
    return Phi_e - Phi_r @ np.linalg.solve(Mrr, Phi_r.T @ M @ Phi_e)


def scale_to_max_translation(Phi: np.ndarray) -> np.ndarray:
    """Scale each column so its largest translation component is +1 (unit: length).

    Sign: the largest-magnitude translation is made positive; of translations equal to it
    within 1e-9 (mirror images), the first in DOF order, so the sign cannot tie.

    Parameters
    ----------
    Phi : numpy.ndarray, shape (ndof, n)
        Mode shapes (6 DOFs per node).

    Returns
    -------
    numpy.ndarray, shape (ndof, n)
        The scaled shapes.
    """
    nd = Phi.shape[0]
    trans = np.zeros(nd, bool)
    for i in range(0, nd, 6):
        trans[i : i + 3] = True
    T = Phi[trans]
    a = np.abs(T)
    # the first translation within 1e-9 of the largest: mirror-image peaks (the two wing tips
    # of an antisymmetric mode) tie exactly, and round-off must not choose between them
    idx = np.argmax(a >= a.max(axis=0) * (1.0 - 1e-9), axis=0)
    peak = T[idx, np.arange(T.shape[1])]
    return Phi / peak


# ---------------------------------------------------------------------------- energy
@dataclass(frozen=True)
class ModeEnergy:
    """Where a mode keeps its strain and kinetic energy (fractions summing to 1).

    Attributes
    ----------
    strain : dict
        Component -> part -> fraction; parts: axial, torsion, bend_v, bend_w.
    kinetic : dict
        Component -> fraction (by node component).
    """

    strain: dict = field(default_factory=dict)
    kinetic: dict = field(default_factory=dict)


def mode_energy(model: StickModel, M: np.ndarray, phi: np.ndarray) -> ModeEnergy:
    """Split a mode's strain and kinetic energy by where it is kept.

    Strain energy by element component and deformation kind, kinetic energy by node
    component.

    Parameters
    ----------
    model : StickModel
        The stick model.
    M : numpy.ndarray, shape (ndof, ndof)
        Its mass matrix.
    phi : numpy.ndarray, shape (ndof,)
        The mode shape.

    Returns
    -------
    ModeEnergy
        The fractions (each kind sums to 1).
    """
    strain: dict = {}
    total = 0.0
    for el in model.elements:
        R, L = element_frame(model.xyz, el)
        T = _element_transform(R)
        kl = element_stiffness_local(L, _ea(el, L), el.EIy, el.EIz, el.GJ)
        ul = T @ phi[_element_dofs(el)]
        comp = strain.setdefault(el.component, dict.fromkeys(_LOCAL_PARTS, 0.0))
        for part, idx in _LOCAL_PARTS.items():
            e = 0.5 * ul[idx] @ kl[np.ix_(idx, idx)] @ ul[idx]
            comp[part] += e
            total += e
    for comp in strain.values():
        for part in comp:
            comp[part] /= max(total, 1e-300)
    kin: dict = {}
    Mphi = M @ phi
    tk = phi @ Mphi
    for i, name in enumerate(model.node_component or ("",) * model.n_nodes):
        d = slice(6 * i, 6 * i + 6)
        kin[name] = kin.get(name, 0.0) + float(phi[d] @ Mphi[d]) / tk
    return ModeEnergy(strain, kin)


def mirror_dofs(model: StickModel, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Index map and sign of the y-mirror image (XZ plane symmetry) of every DOF.

    For node i with mirror node j (same x, z, opposite y), the mirror image of a field has
    ux, uz, ry unchanged and uy, rx, rz negated.

    Parameters
    ----------
    model : StickModel
        A model symmetric about the XZ plane.
    tol : float
        Largest distance of a mirror node from the mirrored position, relative to the
        model's size.

    Returns
    -------
    index : numpy.ndarray of int, shape (ndof,)
        The mirror DOF of every DOF.
    sign : numpy.ndarray, shape (ndof,)
        +1 or -1 per DOF.

    Raises
    ------
    ValueError
        Naming the node, when a node has no mirror node.
    """
    xyz = model.xyz
    mirrored = xyz * np.array([1.0, -1.0, 1.0])
    idx = np.zeros(model.n_dof, int)
    sign = np.tile([1.0, -1.0, 1.0, -1.0, 1.0, -1.0], model.n_nodes)
    scale = max(np.ptp(xyz), 1.0)
    for i in range(model.n_nodes):
        dist = np.linalg.norm(xyz - mirrored[i], axis=1)
        j = int(np.argmin(dist))
        if dist[j] > tol * scale:
            raise InputError(f"node {i} at {xyz[i]} has no mirror node")
        idx[6 * i : 6 * i + 6] = np.arange(6 * j, 6 * j + 6)
    return idx, sign


def symmetry_of(phi: np.ndarray, mirror: tuple[np.ndarray, np.ndarray], M: np.ndarray) -> float:
    """Mass-weighted correlation of a mode with its mirror image.

    Parameters
    ----------
    phi : numpy.ndarray, shape (ndof,)
        The mode shape.
    mirror : (numpy.ndarray, numpy.ndarray)
        The (index, sign) of :func:`mirror_dofs`.
    M : numpy.ndarray, shape (ndof, ndof)
        The mass matrix.

    Returns
    -------
    float
        +1 for a symmetric mode, -1 for an antisymmetric one.
    """
    idx, sign = mirror
    img = sign * phi[idx]
    return float((phi @ M @ img) / (phi @ M @ phi))
