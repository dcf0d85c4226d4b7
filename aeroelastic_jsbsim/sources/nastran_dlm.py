"""A modal model from a Nastran aeroelastic deck, with the package's own doublet lattice.

Nastran computes the generalized aerodynamic forces of a SOL 145 deck itself; this module
builds them from the same deck with :mod:`aeroelastic_jsbsim.sources.dlm` (PanelAero), so that a deck
can be turned into a :class:`~aeroelastic_jsbsim.model.modal.ModalModel` (docs/method.md §1) without
a Nastran run, and so that the chain can be checked against Nastran's own flutter tables.

What is read (with :func:`aeroelastic_jsbsim.sources.nastran.read_bulk`), docs/nastran.md:

* CAERO1 boxes (equal divisions or AEFACT lists) with P1/P4 in the card's CP system and the
  edge chords along the x axis of the aerodynamic system; AERO (or AEROS) with its ACSID
  frame (everything aerodynamic is expressed in it: x along the flow), REFC, RHOREF and SYMXZ:
  a half model's mirror image about the x-z plane moves with the (anti)symmetric image of each
  mode in the doublet lattice (:func:`half_model_gaf`); SYMXY is refused;
* MKAERO1/MKAERO2 for the reduced frequencies, FLUTTER (PK, PKNL, K, KE: the package solves
  p-k for all) with FLFACT for the flight conditions, SDAMP/TABDMP1 modal damping;
* the structure: for bars, beams, rods, masses, springs and rigid elements, the deck's own
  finite element model and modes (:mod:`~aeroelastic_jsbsim.sources.nastran_fe`), carried to
  the boxes by SPLINE1/2/4/5 (:mod:`~aeroelastic_jsbsim.sources.nastran_spline`):
  :func:`deck_model`. For a deck of shells (which are not read as an elastic structure), a
  **rigid lifting surface on spring supports**: the lumped mass of CQUAD4/CTRIA3 shells
  (PSHELL T and NSM, MAT1 RHO; a quarter, or a third, of each element's mass at each of its
  grids, as Nastran's default lumped mass), one RBE2 that ties every grid with mass rigidly
  (CM = 123456) to its independent grid, SPC1 on that grid, and a CELAS2 spring on each
  component left free. Its modal coordinates are those free components (``T1 T2 T3 R1 R2
  R3`` labelled ``fore_aft lateral plunge roll pitch yaw``): unit rigid motions of the whole
  surface about the independent grid in the basic axes (:func:`rigid_support`).

Mode motions reach the GAFs as translations at each box's 1/4-chord load point and 3/4-chord
downwash point and rotations (:mod:`aeroelastic_jsbsim.sources.dlm`). Anything that cannot be
read raises :class:`~aeroelastic_jsbsim.sources.nastran.NastranError` naming the file, line,
card and field.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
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
    modal_damping,
    read_bulk,
    skipped_notes,
)
from aeroelastic_jsbsim.sources.nastran_grids import case_set, coordinate_systems, read_grids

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
    "deck_model",
    "DeckModel",
    "Boxes",
    "caero1_boxes",
    "deck_notes",
    "refined_k",
    "half_model_gaf",
    "mirror_grid",
    "modal_damping",
    "READ_CARDS",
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
    """The AERO (or AEROS) card: reference chord, density, aerodynamic frame and symmetry.

    Attributes
    ----------
    refc : float
        Reference chord (the deck's length unit); b = refc / 2.
    rhoref : float
        Reference density (the deck's mass/length^3).
    where : str
        The card's file and line, for messages.
    origin : numpy.ndarray, shape (3,)
        Origin of the aerodynamic coordinate system ACSID (basic coordinates).
    axes : numpy.ndarray, shape (3, 3)
        Its x (the flow direction), y, z axes as columns (basic components).
    symxz : int
        0 (full model), +1 (symmetric half model: the mirror image about the x-z plane of
        ACSID moves with it) or -1 (antisymmetric half model).
    """

    refc: float
    rhoref: float
    where: str
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    axes: np.ndarray = field(default_factory=lambda: np.eye(3))
    symxz: int = 0

    @property
    def semichord(self) -> float:
        """Reference semi-chord b = REFC / 2."""
        return 0.5 * self.refc

    def to_aero(self, points: np.ndarray) -> np.ndarray:
        """Basic points in the aerodynamic system (x along the flow).

        Parameters
        ----------
        points : numpy.ndarray, shape (..., 3)
            Basic coordinates.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            Aerodynamic-system coordinates.
        """
        return (np.asarray(points, float) - self.origin) @ self.axes

    def to_basic(self, points: np.ndarray) -> np.ndarray:
        """Aerodynamic-system points in basic coordinates.

        Parameters
        ----------
        points : numpy.ndarray, shape (..., 3)
            Aerodynamic-system coordinates.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            Basic coordinates.
        """
        return self.origin + np.asarray(points, float) @ self.axes.T


def aero_reference(bulk: BulkData) -> AeroReference:
    """REFC, RHOREF, the ACSID frame and SYMXZ of the (last) AERO card, else of AEROS.

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`~.nastran.read_bulk`).

    Returns
    -------
    AeroReference
        ``refc`` (length), ``rhoref`` (mass/length^3, default 1; AEROS has none: 1), the
        aerodynamic frame (a rectangular ACSID), ``symxz``.

    Raises
    ------
    NastranError
        no AERO/AEROS card, ACSID not a rectangular system, REFC or RHOREF not positive,
        SYMXZ not -1, 0 or 1, SYMXY not 0 (ground effect is not modelled).
    """
    cards = bulk.named("AERO")
    aeros = bulk.named("AEROS")
    if not cards and not aeros:
        raise NastranError(f"{bulk.path}: no AERO or AEROS card (REFC and RHOREF of the flutter analysis)")
    if cards:
        c = cards[-1]
        acsid, refc, rhoref, fxz, fxy = c.integer(2, 0), c.real(4), c.real(5, 1.0), 6, 7
    else:
        c = aeros[-1]
        acsid, refc, rhoref, fxz, fxy = c.integer(2, 0), c.real(4), 1.0, 7, 8
    systems = coordinate_systems(bulk)
    if acsid not in systems or systems[acsid].kind != "R":
        raise NastranError(f"{c.where}: ACSID (field 2) = {acsid}: a rectangular coordinate system is needed")
    if not refc > 0:
        raise NastranError(f"{c.where}: REFC (field 4) must be positive, is {refc:g}")
    if not rhoref > 0:
        raise NastranError(f"{c.where}: RHOREF (field 5) must be positive, is {rhoref:g}")
    sym = c.integer(fxz, 0)
    if sym not in (-1, 0, 1):
        raise NastranError(f"{c.where}: SYMXZ (field {fxz}) = {sym}: must be -1, 0 or 1")
    if c.integer(fxy, 0) != 0:
        raise NastranError(
            f"{c.where}: SYMXY (field {fxy}) = {c.integer(fxy)}: ground effect / x-y symmetry is not modelled"
        )
    cs = systems[acsid]
    return AeroReference(refc, rhoref, c.where, cs.origin, cs.axes, sym)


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


@dataclass(frozen=True)
class Boxes:
    """The CAERO1 boxes of a deck in the aerodynamic frame.

    Attributes
    ----------
    grid : dlm.PanelGrid
        The boxes, corners in the aerodynamic system (x along the flow, the deck's length
        unit), surface names ``caero<EID>``.
    ids : numpy.ndarray of int, shape (n,)
        Nastran box ids.
    caero : numpy.ndarray of int, shape (n,)
        The EID of each box's CAERO1 card.
    """

    grid: dlm.PanelGrid
    ids: np.ndarray
    caero: np.ndarray


def caero1_boxes(bulk: BulkData, ref: AeroReference | None = None) -> Boxes:
    """The boxes of every CAERO1 card in Nastran's box order, in the aerodynamic frame.

    Corners P1 and P4 are in the card's CP system; the edge chords X12 and X43 run along the
    x axis of the aerodynamic system ACSID. Boxes are numbered from the card's EID,
    chordwise first (leading edge first), then spanwise from side 1-2 to side 4-3.

    Parameters
    ----------
    bulk : BulkData
        The deck.
    ref : AeroReference, optional
        :func:`aero_reference` (read when not given).

    Returns
    -------
    Boxes
        The panel grid (aerodynamic frame), box ids and CAERO ids.

    Raises
    ------
    NastranError
        no CAERO1, a missing CP system or AEFACT, non-positive edge chords.
    """
    ref = aero_reference(bulk) if ref is None else ref
    cards = bulk.named("CAERO1")
    if not cards:
        raise NastranError(f"{bulk.path}: no CAERO1 card (the doublet-lattice panels)")
    systems = coordinate_systems(bulk)
    grids, ids, owner = [], [], []
    for c in cards:
        cp = c.integer(4, 0)
        if cp not in systems:
            raise NastranError(f"{c.where}: CP (field 4) = {cp}: no such coordinate system")
        eid = c.integer(2)
        span = _divisions(bulk, c, 5, 7, "spanwise")
        chord = _divisions(bulk, c, 6, 8, "chordwise")
        p1 = ref.to_aero(systems[cp].to_basic([c.real(10), c.real(11), c.real(12)]))
        p4 = ref.to_aero(systems[cp].to_basic([c.real(14), c.real(15), c.real(16)]))
        x12, x43 = c.real(13), c.real(17)
        if not (x12 > 0 and x43 >= 0):
            raise NastranError(f"{c.where}: edge chords X12 = {x12:g}, X43 = {x43:g} must be positive")
        grids.append(dlm.surface_panels(p1, p4, x12, x43, span, chord, f"caero{eid}"))
        ids.append(eid + np.arange(grids[-1].n))
        owner.append(np.full(grids[-1].n, eid))
    return Boxes(dlm.concat_grids(grids), np.concatenate(ids), np.concatenate(owner))


def caero1_panels(bulk: BulkData) -> tuple[dlm.PanelGrid, np.ndarray]:
    """The boxes of every CAERO1 card and their box ids (:func:`caero1_boxes`).

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`~.nastran.read_bulk`).

    Returns
    -------
    grid : PanelGrid
        n boxes in the aerodynamic frame, surface names ``caero<EID>``.
    ids : (n,) int
        Nastran box ids.
    """
    b = caero1_boxes(bulk)
    return b.grid, b.ids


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
    reduced_frequency : numpy.ndarray, shape (nk,)
        For the K and KE methods: the card's reduced frequencies (their points have no
        velocity: ``velocity`` is NaN; the package solves p-k over velocities it is given).
    """

    sid: int
    method: str
    density: np.ndarray
    mach: np.ndarray
    velocity: np.ndarray
    imeth: str
    reduced_frequency: np.ndarray = field(default_factory=lambda: np.zeros(0))


def flutter_points(bulk: BulkData, sid: int | None = None) -> FlutterPoints:
    """The flight conditions of a FLUTTER card (PK, PKNL, K or KE).

    Whatever the card's method, the package solves the p-k problem (docs/nastran.md): the
    K and KE cards give densities and Mach numbers (their third list, reduced frequencies,
    is kept in ``reduced_frequency``).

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
        no such FLUTTER card, another method than PK/PKNL/K/KE, PKNL lists of unequal length.
    """
    entries = flutter_entries(bulk)
    if not entries:
        raise NastranError(f"{bulk.path}: no FLUTTER card")
    if sid is None:
        sid = case_set(bulk, "FMETHOD")
        if sid is not None:
            pass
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
    elif method in ("K", "KE"):
        mach, rho = (np.array(t) for t in zip(*itertools.product(mach, rho), strict=True))
        kred = np.sort(np.abs(vel))
        return FlutterPoints(sid, method, rho * rhoref, mach, np.full(rho.size, np.nan), e["imeth"], kred)
    else:
        raise NastranError(
            f"{bulk.path}: FLUTTER {sid} method {method!r}: the methods read are PK, PKNL, K and KE"
        )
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
    g = read_grids(bulk)
    return {int(i): x for i, x in zip(g.ids, g.xyz, strict=True)}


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
def mirror_grid(grid: dlm.PanelGrid) -> dlm.PanelGrid:
    """The mirror image of boxes about the x-z plane (y -> -y).

    Corners are reordered so that box i of the image is the image of box i and its normal is
    the image of box i's normal.

    Parameters
    ----------
    grid : PanelGrid
        The boxes (aerodynamic frame).

    Returns
    -------
    PanelGrid
        The image, surface names with ``_image`` appended.
    """
    c = np.array(grid.corners, float)
    c[..., 1] *= -1.0
    names = np.array([f"{n}_image" for n in grid.surface], dtype=object)
    return dlm.PanelGrid(c[:, [3, 2, 1, 0]], names)


_POLAR = np.array([1.0, -1.0, 1.0])  # reflection of a translation about the x-z plane


def half_model_gaf(
    grid: dlm.PanelGrid,
    mach: float,
    k: np.ndarray,
    b: float,
    trans_l: np.ndarray,
    trans_j: np.ndarray,
    rot_j: np.ndarray,
    symxz: int,
) -> np.ndarray:
    """Motion GAF (nk, N, N) of boxes with their mirror image moving (anti)symmetrically.

    ``symxz`` = 0: the boxes alone. +1 / -1: the image about the x-z plane moves with the
    mirror (anti-mirror) image of each mode, translations (x, -y, z), rotations (-x, y, -z),
    times +1 / -1; the forces are those on the modelled half (Nastran's SYMXZ half model:
    docs/nastran.md).

    Parameters
    ----------
    grid : PanelGrid
        The modelled boxes (aerodynamic frame).
    mach : float
        Mach number.
    k : numpy.ndarray, shape (nk,)
        Reduced frequencies (b = ``b``).
    b : float
        Reference semi-chord.
    trans_l, trans_j, rot_j : numpy.ndarray, shape (n, 3, N)
        Mode translations at the load and downwash points, rotations at the downwash points.
    symxz : int
        -1, 0 or +1.

    Returns
    -------
    numpy.ndarray, shape (nk, N, N)
        Q(k) per unit dynamic pressure (the modelled half).
    """
    none = np.zeros((grid.n, 3, 0))
    if symxz:
        s = float(symxz)
        full = dlm.concat_grids([grid, mirror_grid(grid)])
        tl = np.concatenate([trans_l, np.zeros_like(trans_l)])
        tj = np.concatenate([trans_j, s * _POLAR[None, :, None] * trans_j])
        rj = np.concatenate([rot_j, -s * _POLAR[None, :, None] * rot_j])
        grid, none = full, np.zeros((full.n, 3, 0))
    else:
        tl, tj, rj = trans_l, trans_j, rot_j
    qjj = dlm.aic_matrices(grid, mach, k, b)
    gaf = dlm.generalized_aero_forces(grid, qjj, k, b, tl, tj, rj, none, none, np.zeros((0, 3)), 0.0)
    return gaf.motion


def _to_aero(ref: AeroReference, v: np.ndarray) -> np.ndarray:
    """Basic vectors (np, 3, N) in aerodynamic-frame components."""
    return np.einsum("ba,pbn->pan", ref.axes, v)


@dataclass(frozen=True)
class DeckModel:
    """A model built from a deck's structure, splines and boxes, and what went into it.

    Attributes
    ----------
    model : ModalModel
        The modal model.
    modes : nastran_fe.StructureModes
        The structure's modes (frequencies, shapes at the grids).
    boxes : Boxes
        The boxes.
    notes : tuple of str
        Everything read approximately or skipped (one line each).
    """

    model: ModalModel
    modes: object
    boxes: Boxes
    notes: tuple[str, ...]


def deck_model(
    deck: str | Path | BulkData,
    mach: float | None = None,
    k: Sequence[float] | None = None,
    units: str = "SI",
    n_modes: int | None = None,
) -> DeckModel:
    """A modal model from a deck's structure (its own modes) and boxes (the package's DLM).

    The structure's modes from :func:`~.nastran_fe.structure_modes`, carried to the boxes by
    the deck's splines (:mod:`~.nastran_spline`), GAFs with the doublet lattice on the
    CAERO1 boxes in the aerodynamic frame (ACSID), the SYMXZ image included
    (:func:`half_model_gaf`), structural damping from SDAMP/TABDMP1.

    Parameters
    ----------
    deck : str, Path or BulkData
        The input deck (INCLUDEs followed) or its bulk data.
    mach : float, optional
        Mach number; default the FLUTTER card's (one value required).
    k : sequence of float, optional
        Reduced frequencies; default the MKAERO list at ``mach`` with the geometric midpoint
        of each interval added (:func:`refined_k`: Nastran's PK tables follow the
        doublet-lattice curve between its tabulated k, docs/nastran.md).
    units : str
        ``"SI"`` or ``"US"``: the deck's unit system.
    n_modes : int, optional
        Number of modes (default: the EIGR/EIGRL selection, capped by PARAM LMODES).

    Returns
    -------
    DeckModel
        The model (generalized mass and stiffness diagonal, labels ``rigid<j>``/``mode<i>``),
        the modes, the boxes and the notes.

    Raises
    ------
    NastranError
        Naming the file, line, card and field of what cannot be read.
    """
    from aeroelastic_jsbsim.sources.nastran import _mode_labels
    from aeroelastic_jsbsim.sources.nastran_fe import structure_modes
    from aeroelastic_jsbsim.sources.nastran_spline import box_motion_maps

    bulk = deck if isinstance(deck, BulkData) else read_bulk(deck)
    ref = aero_reference(bulk)
    mach, kk = _mach_and_k(bulk, mach, k)
    if k is None:
        kk = refined_k(kk)
    boxes = caero1_boxes(bulk, ref)
    modes = structure_modes(bulk, n_modes)
    grid = boxes.grid
    pts = ref.to_basic(np.stack([grid.load_point, grid.downwash_point], axis=1))
    normal = grid.normal @ ref.axes.T
    xaxis = np.repeat(ref.axes[:, 0][None, :], grid.n, axis=0)
    maps = box_motion_maps(
        bulk, modes.grids, coordinate_systems(bulk), boxes.ids, boxes.caero, normal, xaxis, pts
    )
    phi = modes.shapes.reshape(-1, modes.shapes.shape[-1])
    t = _to_aero(ref, maps.translation @ phi)
    r = _to_aero(ref, maps.rotation @ phi)
    b = ref.semichord
    gaf = half_model_gaf(grid, mach, kk, b, t[0::2], t[1::2], r[1::2], ref.symxz)
    mass = np.diag(modes.generalized_mass)
    stiff = np.diag(modes.generalized_stiffness)
    model = ModalModel(
        mass=mass,
        stiffness=stiff,
        k=kk,
        gaf=gaf,
        ref_length=b,
        mach=float(mach),
        damping=modal_damping(bulk, modes.frequency_hz, modes.generalized_mass),
        mode_labels=_mode_labels(modes.generalized_mass, modes.generalized_stiffness),
        units=units,
        source=f"{bulk.path} (structure and doublet lattice, Mach {mach:g})",
    )
    return DeckModel(model, modes, boxes, modes.notes + maps.notes)


def refined_k(k: np.ndarray) -> np.ndarray:
    """A k table with the geometric midpoint of each interval added (2 n - 1 values).

    Parameters
    ----------
    k : numpy.ndarray, shape (n,)
        Positive, increasing reduced frequencies.

    Returns
    -------
    numpy.ndarray, shape (2 n - 1,)
        The table and the midpoints sqrt(k_i k_i+1), increasing.

    Examples
    --------
    >>> refined_k(np.array([0.1, 0.4, 1.6])).round(6).tolist()
    [0.1, 0.2, 0.4, 0.8, 1.6]
    """
    k = np.asarray(k, float)
    return np.sort(np.concatenate([k, np.sqrt(k[:-1] * k[1:])]))


def _mach_and_k(bulk: BulkData, mach, k) -> tuple[float, np.ndarray]:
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
    return float(mach), kk


READ_CARDS = frozenset(
    """AERO AEROS CAERO1 AEFACT PAERO1 MKAERO1 MKAERO2 FLUTTER FLFACT TABDMP1 SPLINE1 SPLINE2 SPLINE4
    SPLINE5 SET1 AELIST GRID GRDSET CORD1R CORD1C CORD1S CORD2R CORD2C CORD2S MAT1 PBAR PBARL PBEAM
    PBEAML PROD CBAR CBEAM CROD CONROD BAROR BEAMOR CONM2 CMASS1 CMASS2 PMASS CELAS1 CELAS2 PELAS
    RBE2 RBAR RBE3 SPC SPC1 SPCADD SUPORT SUPORT1 EIGR EIGRL PARAM CQUAD4 CTRIA3 PSHELL""".split()
)
"""The cards the deck route reads (shells only for the rigid surface on springs)."""


def deck_notes(bulk: BulkData) -> list[str]:
    """One note per card name the deck route skips (:func:`~.nastran.skipped_notes`).

    Parameters
    ----------
    bulk : BulkData
        The deck.

    Returns
    -------
    list of str
        The notes, in deck order.
    """
    return skipped_notes(bulk, READ_CARDS)


def dlm_model(
    deck: str | Path | BulkData,
    mach: float | None = None,
    k: Sequence[float] | None = None,
    units: str = "SI",
    notes: list[str] | None = None,
) -> ModalModel:
    """Build a modal model from a Nastran deck alone, with the package's doublet lattice.

    A deck whose structure is bars, beams, rods, masses, springs and rigid elements goes
    through :func:`deck_model` (its own modes and splines). A deck of shells that is a rigid
    surface on springs (module docstring) gives the modes of the springs: the shells are not
    read as an elastic structure.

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
    notes : list of str, optional
        When given, what was skipped or read approximately is appended (one line each).

    Returns
    -------
    ModalModel
        ``gaf`` (nk, N, N) per unit dynamic pressure, ``ref_length`` = REFC / 2.

    Examples
    --------
    >>> model = dlm_model("tests/data/two_mode_plate/0012_flutter.bdf")  # doctest: +SKIP
    >>> model.mode_labels                                               # doctest: +SKIP
    ('plunge', 'pitch')
    """
    if units not in ("SI", "US"):
        raise NastranError(f"units = {units!r}: 'SI' (kg, m, s) or 'US' (slug, ft, s)")
    bulk = deck if isinstance(deck, BulkData) else read_bulk(deck)
    if notes is not None:
        notes.extend(deck_notes(bulk))
    shells = [n for n in ("CQUAD4", "CTRIA3") if bulk.named(n)]
    if not shells:
        built = deck_model(bulk, mach, k, units)
        if notes is not None:
            notes.extend(built.notes)
        return built.model
    try:
        sup = rigid_support(bulk)
    except NastranError as exc:
        first = bulk.named(shells[0])[0]
        raise NastranError(
            f"{first.where}: {len(bulk.named(shells[0]))} {shells[0]} card(s): shells are not read as an "
            f"elastic structure, only as a rigid surface on CELAS2 springs (docs/nastran.md), which this "
            f"deck is not ({exc})"
        ) from None
    ref = aero_reference(bulk)
    mach, kk = _mach_and_k(bulk, mach, k)
    grid = caero1_boxes(bulk, ref).grid
    b = ref.semichord
    pl, pj = ref.to_basic(grid.load_point), ref.to_basic(grid.downwash_point)
    tl, _ = sup.motions(pl)
    tj, rj = sup.motions(pj)
    gaf = half_model_gaf(
        grid, mach, kk, b, _to_aero(ref, tl), _to_aero(ref, tj), _to_aero(ref, rj), ref.symxz
    )
    n = len(sup.components)
    return ModalModel(
        mass=sup.mass,
        stiffness=sup.stiffness,
        k=kk,
        gaf=gaf,
        ref_length=b,
        mach=float(mach),
        damping=np.zeros((n, n)),
        mode_labels=sup.labels,
        units=units,
        source=f"{bulk.path} (doublet lattice, Mach {mach:g})",
    )
