"""A modal model from a Nastran aeroelastic deck, with the package's own doublet lattice.

Nastran computes the generalized aerodynamic forces of a SOL 145 deck itself; this module
builds them from the same deck with :mod:`aeroelastic_jsbsim.sources.dlm` (PanelAero), so that a deck
can be turned into a :class:`~aeroelastic_jsbsim.model.modal.ModalModel` (docs/method.md §1) without
a Nastran run, and so that the chain can be checked against Nastran's own flutter tables.

What is read (with :func:`aeroelastic_jsbsim.sources.nastran.read_bulk`):

* CAERO1 panels (equal divisions, or AEFACT lists through LSPAN/LCHORD) in the basic system,
  and the AERO card (REFC, RHOREF, symmetry flags; symmetric or antisymmetric half models
  are refused: the grids here are full span);
* MKAERO1/MKAERO2 for the reduced frequencies, FLUTTER/FLFACT for the flutter points;
* the structure of a **rigid lifting surface on spring supports**: GRIDs (basic system), the
  lumped mass of CQUAD4/CTRIA3 shells (PSHELL T and NSM, MAT1 RHO; a quarter, or a third, of
  each element's mass at each of its grids, as Nastran's default lumped mass), an RBE2 that
  ties every grid with mass rigidly (CM = 123456) to its independent grid, SPC1 on that grid,
  and a CELAS2 spring on each component left free. The modal coordinates are those free
  components (``T1 T2 T3 R1 R2 R3`` labelled ``fore_aft lateral plunge roll pitch yaw``):
  unit rigid motions of the whole surface about the independent grid, in the deck's basic
  axes, which are the paper's (X aft, Y starboard, Z up).

The generalized mass is ``sum_p m_p u_i(p) . u_j(p)`` over the lumped grid masses, the
stiffness the CELAS2 constants. Mode shapes reach the boxes as exact rigid motions (a
surface spline of a rigid structure reproduces it): translations at each box's 1/4-chord
load point and 3/4-chord downwash point, rotations (:mod:`aeroelastic_jsbsim.sources.dlm`). Anything
else that carries mass or stiffness raises :class:`~aeroelastic_jsbsim.sources.nastran.NastranError`
naming the card.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.model.modal import ModalModel
from aeroelastic_jsbsim.sources import dlm
from aeroelastic_jsbsim.sources.nastran import (
    BulkCard,
    BulkData,
    NastranError,
    flutter_entries,
    mkaero1_pairs,
    read_bulk,
)

__all__ = [
    "COMPONENT_LABELS",
    "AeroReference",
    "FlutterPoints",
    "RigidSupport",
    "aero_reference",
    "caero1_panels",
    "flutter_points",
    "rigid_support",
    "dlm_model",
]

COMPONENT_LABELS = {1: "fore_aft", 2: "lateral", 3: "plunge", 4: "roll", 5: "pitch", 6: "yaw"}
"""Mode label of each free component of the support grid (Nastran components 1-6)."""

_MASS_CARDS = ("CONM1", "CONM2", "CMASS1", "CMASS2", "CMASS3", "CMASS4", "PMASS")
_STRUCT_CARDS = (
    "CBAR", "CBEAM", "CROD", "CONROD", "CTUBE", "CQUAD8", "CTRIA6", "CHEXA", "CPENTA", "CTETRA",
    "CSHEAR", "CELAS1", "CELAS3", "CELAS4", "CBUSH", "CDAMP1", "CDAMP2", "CVISC", "RBAR", "RBE3",
)  # fmt: skip


# =============================================================================== aero cards
@dataclass(frozen=True)
class AeroReference:
    """The AERO card: reference chord ``refc`` (b = refc / 2) and reference density ``rhoref``.

    Attributes
    ----------
    refc : float
        Reference chord (the deck's length unit).
    rhoref : float
        Reference density (the deck's mass/length^3).
    where : str
        The card's file and line, for messages.
    """

    refc: float
    rhoref: float
    where: str

    @property
    def semichord(self) -> float:
        """Reference semi-chord b = REFC / 2."""
        return 0.5 * self.refc


def aero_reference(bulk: BulkData) -> AeroReference:
    """REFC and RHOREF of the (last) AERO card.

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`~.nastran.read_bulk`).

    Returns
    -------
    AeroReference
        ``refc`` (length), ``rhoref`` (mass/length^3, default 1).

    Raises
    ------
    NastranError
        no AERO card, a non-basic ACSID, REFC or RHOREF not positive, SYMXZ or SYMXY not 0.
    """
    cards = bulk.named("AERO")
    if not cards:
        raise NastranError(f"{bulk.path}: no AERO card (REFC and RHOREF of the flutter analysis)")
    c = cards[-1]
    _basic(c, 2, "ACSID")
    refc, rhoref = c.real(4), c.real(5, 1.0)
    if not refc > 0:
        raise NastranError(f"{c.where}: REFC (field 4) must be positive, is {refc:g}")
    if not rhoref > 0:
        raise NastranError(f"{c.where}: RHOREF (field 5) must be positive, is {rhoref:g}")
    for i, name in ((6, "SYMXZ"), (7, "SYMXY")):
        if c.integer(i, 0) != 0:
            raise NastranError(
                f"{c.where}: {name} (field {i}) = {c.integer(i)}: symmetric/antisymmetric half models are "
                "not supported (the panels are built full span); model both halves with SYMXZ = 0"
            )
    return AeroReference(refc, rhoref, c.where)


def _basic(card: BulkCard, i: int, name: str) -> None:
    if card.integer(i, 0) != 0:
        raise NastranError(
            f"{card.where}: {name} (field {i}) = {card.integer(i)}: "
            "only the basic coordinate system is supported"
        )


def _divisions(bulk: BulkData, card: BulkCard, n_field: int, l_field: int, what: str) -> np.ndarray:
    """Box edge fractions 0..1 from NSPAN/NCHORD (equal) or an AEFACT list (LSPAN/LCHORD)."""
    n = card.integer(n_field, 0)
    lid = card.integer(l_field, 0)
    if n > 0:
        return np.linspace(0.0, 1.0, n + 1)
    if lid <= 0:
        raise NastranError(
            f"{card.where}: {what}: neither a box count nor an AEFACT list (fields {n_field}, {l_field})"
        )
    fac = [a for a in bulk.named("AEFACT") if a.integer(2) == lid]
    if not fac:
        raise NastranError(f"{card.where}: AEFACT {lid} ({what} divisions) is not in the deck")
    f = np.array([fac[-1].real(i) for i in range(3, 2 + len(fac[-1].fields)) if fac[-1].field(i)])
    if f.size < 2 or abs(f[0]) > 1e-9 or abs(f[-1] - 1.0) > 1e-9 or np.any(np.diff(f) <= 0):
        raise NastranError(f"{fac[-1].where}: {what} divisions must increase from 0 to 1, got {f.tolist()}")
    return f


def caero1_panels(bulk: BulkData) -> tuple[dlm.PanelGrid, np.ndarray]:
    """The boxes of every CAERO1 card, in Nastran's box order, and their box ids.

    Boxes are numbered from the card's EID, chordwise first (leading edge first), then
    spanwise from side 1-2 to side 4-3, as Nastran numbers them.

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`~.nastran.read_bulk`).

    Returns
    -------
    grid : PanelGrid
        n boxes, surface names ``caero<EID>``, corners in the deck's length unit.
    ids : (n,) int
        Nastran box ids.

    Raises
    ------
    NastranError
        no CAERO1, a non-basic CP, a missing or malformed AEFACT, non-positive edge chords.
    """
    cards = bulk.named("CAERO1")
    if not cards:
        raise NastranError(f"{bulk.path}: no CAERO1 card (the doublet-lattice panels)")
    grids, ids = [], []
    for c in cards:
        _basic(c, 4, "CP")
        eid = c.integer(2)
        span = _divisions(bulk, c, 5, 7, "spanwise")
        chord = _divisions(bulk, c, 6, 8, "chordwise")
        p1 = np.array([c.real(10), c.real(11), c.real(12)])
        p4 = np.array([c.real(14), c.real(15), c.real(16)])
        x12, x43 = c.real(13), c.real(17)
        if not (x12 > 0 and x43 >= 0):
            raise NastranError(f"{c.where}: edge chords X12 = {x12:g}, X43 = {x43:g} must be positive")
        grids.append(dlm.surface_panels(p1, p4, x12, x43, span, chord, f"caero{eid}"))
        ids.append(eid + np.arange(grids[-1].n))
    grid = dlm.concat_grids(grids)
    return grid, np.concatenate(ids)


# =============================================================================== flutter cards
@dataclass(frozen=True)
class FlutterPoints:
    """The flight conditions of a FLUTTER card, one entry per point.

    ``density`` in the deck's mass/length^3 (FLFACT density ratio times AERO RHOREF),
    ``velocity`` positive (a negative FLFACT velocity only asks Nastran to print eigenvectors),
    ``mach``. PKNL pairs the i-th entries of the three lists (in their order); PK takes every
    combination, listed here Mach outermost, then density, then velocity.

    Attributes
    ----------
    sid : int
        The FLUTTER card's set id.
    method : str
        ``"PK"`` or ``"PKNL"``.
    density : numpy.ndarray, shape (n,)
        Density (the deck's mass/length^3: FLFACT density ratio times AERO RHOREF).
    mach : numpy.ndarray, shape (n,)
        Mach number.
    velocity : numpy.ndarray, shape (n,)
        True airspeed (the deck's length/s), positive.
    imeth : str
        Interpolation in k (``"L"`` linear, ``"S"`` spline).
    """

    sid: int
    method: str
    density: np.ndarray
    mach: np.ndarray
    velocity: np.ndarray
    imeth: str


def flutter_points(bulk: BulkData, sid: int | None = None) -> FlutterPoints:
    """The flight conditions of a FLUTTER card (PK or PKNL).

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`~.nastran.read_bulk`).
    sid : int, optional
        FLUTTER SID; default the case control's FMETHOD, else the only FLUTTER card.

    Returns
    -------
    FlutterPoints
        (npoints,) density (FLFACT ratio times RHOREF), Mach, velocity (absolute value).

    Raises
    ------
    NastranError
        no such FLUTTER card, another method than PK/PKNL, PKNL lists of unequal length.
    """
    entries = flutter_entries(bulk)
    if not entries:
        raise NastranError(f"{bulk.path}: no FLUTTER card")
    if sid is None:
        fm = [t for t in bulk.case_control if t.replace(" ", "").startswith("FMETHOD=")]
        if fm:
            sid = int(fm[-1].split("=", 1)[1].split()[0])
        elif len(entries) == 1:
            sid = next(iter(entries))
        else:
            raise NastranError(f"{bulk.path}: {len(entries)} FLUTTER cards and no FMETHOD: give the SID")
    if sid not in entries:
        raise NastranError(f"{bulk.path}: no FLUTTER card with SID {sid} (have {sorted(entries)})")
    e = entries[sid]
    rhoref = aero_reference(bulk).rhoref
    rho, mach, vel = (np.asarray(e[k], float) for k in ("density", "mach", "velocity"))
    method = e["method"]
    if method == "PKNL":
        if not rho.size == mach.size == vel.size:
            raise NastranError(
                f"{bulk.path}: FLUTTER {sid} ({method}) pairs its lists, but they hold {rho.size} densities, "
                f"{mach.size} Mach numbers and {vel.size} velocities"
            )
    elif method == "PK":
        mach, rho, vel = (np.array(t) for t in zip(*itertools.product(mach, rho, vel), strict=True))
    else:
        raise NastranError(f"{bulk.path}: FLUTTER {sid} method {method!r}: only PK and PKNL points are read")
    return FlutterPoints(sid, method, rho * rhoref, mach, np.abs(vel), e["imeth"])


# =============================================================================== structure
@dataclass(frozen=True)
class RigidSupport:
    """A rigid surface on springs.

    The support grid, its free components, generalized mass (N, N) and stiffness (N, N) in
    those components, and the grid masses.

    Attributes
    ----------
    grid : int
        The support grid's id.
    origin : numpy.ndarray, shape (3,)
        The support grid's position (the deck's length unit).
    components : tuple of int
        The N Nastran components 1-6 of ``grid`` left free by the SPC.
    mass, stiffness : numpy.ndarray, shape (N, N)
        Generalized mass and stiffness in those components (the deck's units).
    points : numpy.ndarray, shape (np, 3)
        Positions of the lumped grid masses.
    masses : numpy.ndarray, shape (np,)
        The lumped grid masses.
    """

    grid: int
    origin: np.ndarray
    components: tuple[int, ...]
    mass: np.ndarray
    stiffness: np.ndarray
    points: np.ndarray
    masses: np.ndarray

    @property
    def labels(self) -> tuple[str, ...]:
        """Mode labels of the free components."""
        return tuple(COMPONENT_LABELS[c] for c in self.components)

    def motions(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Translations and rotations of points in each unit mode of the support.

        Parameters
        ----------
        points : numpy.ndarray, shape (np, 3)
            Positions (the deck's length unit).

        Returns
        -------
        translations, rotations : numpy.ndarray, shape (np, 3, N)
            Per unit value of each free component (length unit, or rad).
        """
        return rigid_motions(points, self.origin, self.components)


def rigid_motions(points: np.ndarray, origin: np.ndarray, components: Sequence[int]):
    """Translations and rotations (np, 3, N) of points moving rigidly with ``origin``.

    One column per unit value of each Nastran component (1-3 translations, 4-6 rotations).

    Parameters
    ----------
    points : numpy.ndarray, shape (np, 3)
        Positions (any length unit).
    origin : numpy.ndarray, shape (3,)
        The point the rigid motion is referred to (same unit).
    components : sequence of int
        The N Nastran components (1-6).

    Returns
    -------
    translations, rotations : numpy.ndarray, shape (np, 3, N)
        Translations (length unit per unit component) and rotations (rad per unit component).

    Examples
    --------
    A unit roll (component 4) about the origin moves a point at y = 2 by z = +2:

    >>> t, r = rigid_motions([[0.0, 2.0, 0.0]], [0.0, 0.0, 0.0], [4])
    >>> t[0, :, 0].tolist(), r[0, :, 0].tolist()
    ([0.0, 0.0, 2.0], [1.0, 0.0, 0.0])
    """
    r = np.asarray(points, float) - np.asarray(origin, float)[None, :]
    t = np.zeros(r.shape + (len(components),))
    rot = np.zeros_like(t)
    for i, c in enumerate(components):
        e = np.eye(3)[(c - 1) % 3]
        if c <= 3:
            t[:, :, i] = e
        else:
            rot[:, :, i] = e
            t[:, :, i] = np.cross(e[None, :], r)
    return t, rot


def _grids(bulk: BulkData) -> dict[int, np.ndarray]:
    out = {}
    for g in bulk.named("GRID"):
        _basic(g, 3, "CP")
        out[g.integer(2)] = np.array([g.real(4, 0.0), g.real(5, 0.0), g.real(6, 0.0)])
    return out


def _components(card: BulkCard, i: int) -> set[int]:
    s = card.field(i)
    if not s or not s.isdigit() or any(ch not in "123456" for ch in s):
        raise NastranError(f"{card.where}: field {i} = {s!r} is not a list of components 1-6")
    return {int(ch) for ch in s}


def _int_list(card: BulkCard, start: int) -> list[int]:
    """Integers from field ``start`` on, with ``THRU`` ranges."""
    vals = [card.field(i) for i in range(start, 2 + len(card.fields))]
    out: list[int] = []
    j = 0
    while j < len(vals):
        v = vals[j]
        if v == "THRU":
            out.extend(range(out[-1] + 1, int(vals[j + 1]) + 1))
            j += 2
            continue
        if v:
            try:
                out.append(int(v))
            except ValueError:
                raise NastranError(f"{card.where}: field {start + j} = {v!r} is not a grid id") from None
        j += 1
    return out


def _lumped_masses(bulk: BulkData, grids: dict[int, np.ndarray]) -> dict[int, float]:
    """Nastran's lumped shell mass: rho t A + NSM A shared equally by the element's grids."""
    mats = {m.integer(2): m.real(6, 0.0) for m in bulk.named("MAT1")}
    props = {}
    for p in bulk.named("PSHELL"):
        mid = p.integer(3, 0)
        if mid and mid not in mats:
            raise NastranError(f"{p.where}: MAT1 {mid} is not in the deck (only MAT1 materials are read)")
        props[p.integer(2)] = (p.real(4, 0.0), mats.get(mid, 0.0), p.real(9, 0.0))
    out: dict[int, float] = {}
    for name, nn in (("CQUAD4", 4), ("CTRIA3", 3)):
        for e in bulk.named(name):
            pid = e.integer(3)
            if pid not in props:
                raise NastranError(f"{e.where}: PSHELL {pid} is not in the deck")
            ids = [e.integer(i) for i in range(4, 4 + nn)]
            missing = [g for g in ids if g not in grids]
            if missing:
                raise NastranError(f"{e.where}: GRID {missing[0]} is not in the deck")
            p = np.array([grids[g] for g in ids])
            if nn == 4:
                area = 0.5 * np.linalg.norm(np.cross(p[2] - p[0], p[3] - p[1]))
            else:
                area = 0.5 * np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0]))
            t, rho, nsm = props[pid]
            m = (rho * t + nsm) * area
            for g in ids:
                out[g] = out.get(g, 0.0) + m / nn
    if not out:
        raise NastranError(f"{bulk.path}: no CQUAD4 or CTRIA3 shell carries mass (PSHELL/MAT1)")
    return out


def rigid_support(bulk: BulkData) -> RigidSupport:
    """The rigid surface on springs of the deck (module docstring).

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`~.nastran.read_bulk`).

    Returns
    -------
    RigidSupport
        Support grid, free components, generalized mass (N, N) and stiffness (N, N) in the
        deck's units (e.g. kg, kg m, kg m^2; N/m, N m/rad), the lumped grid masses.

    Raises
    ------
    NastranError
        naming the card, for any structure outside that pattern: other mass or structural
        elements, not exactly one RBE2, a grid with mass not on it, CM other than 123456, a
        free component without a grounded CELAS2, a spring on a constrained component, GE.
    """
    for name in _MASS_CARDS + _STRUCT_CARDS:
        if bulk.named(name):
            raise NastranError(
                f"{bulk.named(name)[0].where}: not read here; only a rigid surface of CQUAD4/CTRIA3 shells "
                "tied by an RBE2 to a grid on CELAS2 springs is supported"
            )
    grids = _grids(bulk)
    masses = _lumped_masses(bulk, grids)
    rbe2 = bulk.named("RBE2")
    if len(rbe2) != 1:
        raise NastranError(
            f"{bulk.path}: {len(rbe2)} RBE2 cards; one RBE2 tying the surface to its support grid is needed"
        )
    r = rbe2[0]
    gn = r.integer(3)
    if _components(r, 4) != set(range(1, 7)):
        raise NastranError(f"{r.where}: CM (field 4) must be 123456 (a rigid surface), is {r.field(4)!r}")
    dependent = set(_int_list(r, 5))
    loose = sorted(set(masses) - dependent - {gn})
    if loose:
        raise NastranError(
            f"{r.where}: GRID {loose[0]} carries mass but is not tied to grid {gn}: not a rigid surface"
        )
    if gn not in grids:
        raise NastranError(f"{r.where}: independent GRID {gn} is not in the deck")
    spc_ids = [t for t in bulk.case_control if t.replace(" ", "").startswith("SPC=")]
    sid = int(spc_ids[-1].split("=", 1)[1].split()[0]) if spc_ids else None
    fixed: set[int] = set()
    for s in bulk.named("SPC1"):
        if sid is not None and s.integer(2) != sid:
            continue
        if gn in _int_list(s, 4):
            fixed |= _components(s, 3)
    free = tuple(c for c in range(1, 7) if c not in fixed)
    if not free:
        raise NastranError(f"{r.where}: every component of the support grid {gn} is constrained (SPC1)")
    k = np.zeros(len(free))
    for s in bulk.named("CELAS2"):
        if s.integer(4) != gn or s.integer(6, 0) != 0:
            raise NastranError(f"{s.where}: only grounded springs on the support grid {gn} are read")
        c = s.integer(5)
        if c not in free:
            raise NastranError(f"{s.where}: spring on component {c} of grid {gn}, which the SPC removes")
        if s.real(8, 0.0) != 0.0:
            raise NastranError(f"{s.where}: structural damping GE (field 8) is not supported")
        k[free.index(c)] += s.real(3)
    if np.any(k <= 0):
        c = free[int(np.argmax(k <= 0))]
        raise NastranError(
            f"{bulk.path}: component {c} of the support grid {gn} is free but has no positive CELAS2 spring "
            "(free rigid-body motion is not supported here)"
        )
    ids = sorted(masses)
    pts = np.array([grids[g] for g in ids])
    m = np.array([masses[g] for g in ids])
    t, _ = rigid_motions(pts, grids[gn], free)
    mass = np.einsum("p,pci,pcj->ij", m, t, t)
    return RigidSupport(gn, grids[gn], free, mass, np.diag(k), pts, m)


# =============================================================================== the model
def dlm_model(
    deck: str | Path | BulkData,
    mach: float | None = None,
    k: Sequence[float] | None = None,
    units: str = "SI",
) -> ModalModel:
    """Build the model of a rigid surface on springs from its Nastran deck.

    A :class:`~aeroelastic_jsbsim.model.modal.ModalModel` with GAFs from the package's doublet lattice
    (module docstring).

    Parameters
    ----------
    deck : str, Path or BulkData
        The input deck (INCLUDEs followed), or its bulk data from
        :func:`~aeroelastic_jsbsim.sources.nastran.read_bulk`.
    mach : float, optional
        Mach number of the GAFs; default the Mach number of the FLUTTER card's points (one
        value required then).
    k : sequence of float, optional
        Reduced frequencies k = omega b / U (b = REFC / 2); default the deck's MKAERO1/MKAERO2
        list at ``mach`` (or at every Mach, when ``mach`` is not on the cards).
    units : str
        ``"SI"`` or ``"US"``: the deck's unit system (the deck cannot say).

    Returns
    -------
    ModalModel
        Modes: the free components of the support grid (labels :data:`COMPONENT_LABELS`),
        mass and stiffness from :func:`rigid_support`, ``gaf`` (nk, N, N) per unit dynamic
        pressure, ``ref_length`` = REFC / 2, no structural damping.

    Examples
    --------
    >>> model = dlm_model("tests/data/two_mode_plate/0012_flutter.bdf")  # doctest: +SKIP
    >>> model.mode_labels                                               # doctest: +SKIP
    ('plunge', 'pitch')
    """
    bulk = deck if isinstance(deck, BulkData) else read_bulk(deck)
    ref = aero_reference(bulk)
    if mach is None:
        pts = flutter_points(bulk)
        machs = np.unique(pts.mach)
        if machs.size != 1:
            raise NastranError(
                f"{bulk.path}: the FLUTTER points span Mach {machs.tolist()}: give the Mach number"
            )
        mach = float(machs[0])
    if not 0.0 <= mach < 1.0:
        raise NastranError(f"{bulk.path}: Mach {mach:g}: the doublet lattice is subsonic (0 <= Mach < 1)")
    if k is None:
        pairs = mkaero1_pairs(bulk)
        if not pairs:
            raise NastranError(f"{bulk.path}: no MKAERO1/MKAERO2 card and no k list given")
        at = [kk for m, kk in pairs if abs(m - mach) <= 1e-6] or [kk for _, kk in pairs]
        k = sorted(set(at))
    kk = np.asarray(k, float)
    if kk.ndim != 1 or kk.size < 2 or np.any(kk <= 0) or np.any(np.diff(kk) <= 0):
        raise NastranError(
            f"k: need at least two positive, strictly increasing reduced frequencies, got {kk}"
        )
    grid, _ = caero1_panels(bulk)
    sup = rigid_support(bulk)
    b = ref.semichord
    qjj = dlm.aic_matrices(grid, mach, kk, b)
    tl, _ = sup.motions(grid.load_point)
    tj, rj = sup.motions(grid.downwash_point)
    none = np.zeros((grid.n, 3, 0))
    gaf = dlm.generalized_aero_forces(grid, qjj, kk, b, tl, tj, rj, none, none, np.zeros((0, 3)), 0.0)
    n = len(sup.components)
    return ModalModel(
        mass=sup.mass,
        stiffness=sup.stiffness,
        k=kk,
        gaf=gaf.motion,
        ref_length=b,
        mach=float(mach),
        damping=np.zeros((n, n)),
        mode_labels=sup.labels,
        units=units,
        source=f"{bulk.path} (doublet lattice, Mach {mach:g})",
    )
