"""The structure of a Nastran deck: coordinate systems, grids, a stick/beam FE model and its modes.

Reads the bulk data of :func:`~aeroelastic_jsbsim.sources.nastran.read_bulk` into a finite
element model and solves its normal modes as Nastran's SOL 103 part of a SOL 145 run does
(docs/nastran.md). This is the package's own FE for decks: the element matrices are those of
:mod:`aeroelastic_jsbsim.sources.beam` (Euler-Bernoulli 12 x 12 beam, rigid lumped masses); what
is new here is the deck's bookkeeping (coordinate systems, displacement frames, offsets,
multipoint constraints, sets).

What is read
------------
* the grids and coordinate systems of :mod:`~aeroelastic_jsbsim.sources.nastran_grids`
  (CORD1x/CORD2x, GRID with CP, CD and PS).
* MAT1 (E, G, NU, RHO; the third from the other two); PBAR (A, I1, I2, J, NSM; K1/K2 shear
  factors are ignored: Euler-Bernoulli bars, Nastran's default of blank K1/K2), PBARL (ROD,
  TUBE, BAR, BOX), PBEAM (end A properties), PROD, CONROD.
* CBAR/CBEAM (orientation vector or G0, OFFT G/B, offsets W), CROD; BAROR/BEAMOR defaults.
* CONM2 (CID = -1 or a system, inertia with Nastran's signs of the products), CMASS1/CMASS2
  with PMASS, CELAS1/CELAS2 with PELAS; the lumped bar/rod mass (rho A + NSM, half at each
  end, translations only: Nastran's default COUPMASS = -1); PARAM WTMASS.
* RBE2, RBAR (one end independent in all six components), RBE3 (the reference grid as the
  weighted least-squares rigid fit of the independent grids: an interpolation element).
* SPC/SPC1/SPCADD (the case control's SPC set; zero enforced values), GRID PS, SUPORT;
  degrees of freedom with neither stiffness nor mass are removed (Nastran's AUTOSPC).

Solution: dependent DOFs of the rigid elements are eliminated (chains of rigid elements
resolved), the constrained ones removed, the massless ones condensed statically (exact for
modes: they carry no inertia), and K phi = omega^2 M phi is solved densely. Modes are
normalised as the EIGR/EIGRL card says (MASS or MAX) with a sign that cannot tie (the
component of largest magnitude positive, ties to the first in DOF order after rounding to 1e-9
of the largest). With SUPORT, the zero-frequency modes are replaced by the exact rigid
motions of the supported DOFs, mass-orthonormalised.

Shells and solids (CQUAD4, CTRIA3, CHEXA, ...) are not read: :func:`read_structure` names
the first such card and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from aeroelastic_jsbsim.model.rigid import skew
from aeroelastic_jsbsim.sources.beam import element_stiffness_local, lumped_mass_matrix
from aeroelastic_jsbsim.sources.nastran import BulkCard, BulkData, NastranError
from aeroelastic_jsbsim.sources.nastran_grids import (
    Grids,
    case_set,
    components,
    coordinate_systems,
    int_list,
    read_grids,
)

__all__ = [
    "Structure",
    "read_structure",
    "StructureModes",
    "structure_modes",
]

UNREAD_STRUCTURE = (
    "CQUAD4", "CQUAD8", "CQUADR", "CTRIA3", "CTRIA6", "CTRIAR", "CSHEAR", "CHEXA", "CPENTA",
    "CTETRA", "CONM1", "CBUSH", "CBUSH1D", "CGAP", "CTUBE", "CVISC", "CDAMP1", "CDAMP2",
    "CMASS3", "CMASS4", "CELAS3", "CELAS4", "MPC", "RBE1", "RSPLINE", "GENEL", "DMIG", "SPOINT",
)  # fmt: skip
"""Structural cards that :func:`read_structure` does not read (it names the first found)."""


# =============================================================================== properties
@dataclass(frozen=True)
class _Section:
    mid: int
    A: float
    I1: float
    I2: float
    J: float
    nsm: float
    card: BulkCard


def _materials(bulk: BulkData) -> dict[int, tuple[float, float, float]]:
    """MAT1 ``{mid: (E, G, rho)}``."""
    out = {}
    for m in bulk.named("MAT1"):
        E, G, nu = m.real(3, 0.0), m.real(4, 0.0), m.field(5)
        if not E and not G:
            raise NastranError(f"{m.where}: E (field 3) and G (field 4) are both blank")
        if not G:
            G = E / (2.0 * (1.0 + (m.real(5) if nu else 0.0)))
        elif not E:
            E = 2.0 * (1.0 + (m.real(5) if nu else 0.0)) * G
        out[m.integer(2)] = (E, G, m.real(6, 0.0))
    return out


def _pbarl(p: BulkCard) -> tuple[float, float, float, float, float]:
    """A, I1, I2, J, NSM of a PBARL cross-section (ROD, TUBE, BAR, BOX)."""
    kind = p.field(5)
    need = {"ROD": 1, "TUBE": 2, "BAR": 2, "BOX": 4}
    if kind not in need:
        raise NastranError(
            f"{p.where}: TYPE (field 5) = {kind!r}: only ROD, TUBE, BAR and BOX cross-sections are read"
        )
    n = need[kind]
    d = [p.real(10 + i) for i in range(n)]  # end A (PBEAML) or the only section (PBARL)
    nsm = p.real(10 + n, 0.0)
    if kind == "ROD":
        r = d[0]
        A, I1 = math.pi * r**2, math.pi * r**4 / 4
        return A, I1, I1, 2 * I1, nsm
    if kind == "TUBE":
        ro, ri = d
        A, I1 = math.pi * (ro**2 - ri**2), math.pi * (ro**4 - ri**4) / 4
        return A, I1, I1, 2 * I1, nsm
    if kind == "BAR":
        w, h = d  # DIM1 along the element y axis, DIM2 along z
        a, b = max(w, h), min(w, h)
        J = a * b**3 * (1 / 3 - 0.21 * (b / a) * (1 - b**4 / (12 * a**4)))
        return w * h, h * w**3 / 12, w * h**3 / 12, J, nsm
    w, h, t1, t2 = d  # BOX: width (y), height (z), wall thickness of the sides, of top/bottom
    A = w * h - (w - 2 * t1) * (h - 2 * t2)
    I1 = (h * w**3 - (h - 2 * t2) * (w - 2 * t1) ** 3) / 12
    I2 = (w * h**3 - (w - 2 * t1) * (h - 2 * t2) ** 3) / 12
    J = 2 * t1 * t2 * (w - t1) ** 2 * (h - t2) ** 2 / (w * t1 + h * t2 - t1**2 - t2**2)
    return A, I1, I2, J, nsm


def _sections(bulk: BulkData, notes: list[str]) -> dict[int, _Section]:
    out: dict[int, _Section] = {}
    for p in bulk.named("PBAR"):
        if p.real(18, 0.0) or p.real(19, 0.0):
            notes.append(f"{p.where}: shear factors K1, K2 ignored (Euler-Bernoulli bar)")
        if p.real(20, 0.0):
            raise NastranError(
                f"{p.where}: I12 (field 20) = {p.real(20):g}: unsymmetric sections are not read"
            )
        out[p.integer(2)] = _Section(
            p.integer(3), p.real(4, 0.0), p.real(5, 0.0), p.real(6, 0.0), p.real(7, 0.0), p.real(8, 0.0), p
        )
    for p in bulk.named("PBARL") + bulk.named("PBEAML"):
        if p.name == "PBEAML" and len(p.fields) > 9 + {"ROD": 1, "TUBE": 2, "BAR": 2, "BOX": 4}.get(
            p.field(5), 0
        ):
            notes.append(f"{p.where}: PBEAML read with its end A dimensions (taper ignored)")
        A, I1, I2, J, nsm = _pbarl(p)
        out[p.integer(2)] = _Section(p.integer(3), A, I1, I2, J, nsm, p)
    for p in bulk.named("PBEAM"):
        if p.real(7, 0.0):
            raise NastranError(
                f"{p.where}: I12(A) (field 7) = {p.real(7):g}: unsymmetric sections are not read"
            )
        if len(p.fields) > 16:
            notes.append(f"{p.where}: PBEAM read with its end A properties (taper and shear ignored)")
        out[p.integer(2)] = _Section(
            p.integer(3), p.real(4, 0.0), p.real(5, 0.0), p.real(6, 0.0), p.real(8, 0.0), p.real(9, 0.0), p
        )
    for p in bulk.named("PROD"):
        out[p.integer(2)] = _Section(
            p.integer(3), p.real(4, 0.0), 0.0, 0.0, p.real(5, 0.0), p.real(7, 0.0), p
        )
    return out


# =============================================================================== model
@dataclass(frozen=True)
class Structure:
    """The assembled finite element model of a deck, before constraints.

    Attributes
    ----------
    grids : Grids
        Grids (the DOF order).
    stiffness, mass : numpy.ndarray, shape (6 ng, 6 ng)
        K and M in the grids' displacement frames (the deck's units; WTMASS applied).
    dependent : dict of int to dict of int to float
        Rigid-element equations ``{dof: {dof: coefficient}}``: u_dof = sum c u_other.
    constrained : frozenset of int
        DOFs fixed by SPC/SPC1 (the case control set) and GRID PS.
    supported : tuple of int
        SUPORT DOFs.
    notes : tuple of str
        What was read approximately (one line each).
    """

    grids: Grids
    stiffness: np.ndarray
    mass: np.ndarray
    dependent: dict
    constrained: frozenset
    supported: tuple[int, ...]
    notes: tuple[str, ...] = ()


def _grid_to_basic(grids: Grids, gi: int) -> np.ndarray:
    """6 x 6: basic (translation, rotation) of grid row gi from its CD-frame DOFs."""
    T = grids.frames[gi]
    return scipy.linalg.block_diag(T, T)


def _offset_vector(card: BulkCard, grids: Grids, gi: int, first: int, basic: bool) -> np.ndarray:
    w = np.array([card.real(first + j, 0.0) for j in range(3)])
    return w if basic else grids.frames[gi] @ w


def _bar(card, sec, mats, grids, notes, defaults) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """12 x 12 K and M of a CBAR/CBEAM on its two grids' CD DOFs, and the 12 DOF numbers."""
    ga, gb = card.integer(4), card.integer(5)
    ia, ib = grids.index(ga, card), grids.index(gb, card)
    offt = (card.field(9) or defaults.get("offt") or "GGG").ljust(3, "G")
    if card.name == "CBEAM" and card.field(9) and card.field(9) not in ("GGG", "BGG", "GGO", "BGO", "GOG"):
        offt = "GGG"
    if card.field(10) or card.field(11):
        raise NastranError(f"{card.where}: pin flags PA/PB (fields 10, 11) are not read")
    if "E" in offt[1:]:
        raise NastranError(f"{card.where}: OFFT = {offt!r}: offsets in the element system are not read")
    wa = _offset_vector(card, grids, ia, 12, offt[1] == "B")
    wb = _offset_vector(card, grids, ib, 15, offt[2] == "B")
    pa, pb = grids.xyz[ia] + wa, grids.xyz[ib] + wb
    f6 = card.field(6) or defaults.get("x1", "")
    if f6 and "." not in f6 and not card.field(7) and not card.field(8) and f6 not in ("0",):
        v = grids.xyz[grids.index(int(f6), card)] - grids.xyz[ia]
    else:
        x = [
            card.real(6 + j, None) if card.field(6 + j) else defaults.get(f"x{j + 1}v", 0.0) for j in range(3)
        ]
        v = np.asarray(x, float)
        v = v if offt[0] == "B" else grids.frames[ia] @ v
    d = pb - pa
    L = float(np.linalg.norm(d))
    if L <= 0:
        raise NastranError(f"{card.where}: zero length")
    ex = d / L
    ey = v - (v @ ex) * ex
    if np.linalg.norm(ey) < 1e-8 * max(np.linalg.norm(v), 1e-300):
        raise NastranError(f"{card.where}: the orientation vector is parallel to the bar (or zero)")
    ey /= np.linalg.norm(ey)
    R = np.vstack([ex, ey, np.cross(ex, ey)])
    if sec.mid not in mats:
        raise NastranError(f"{sec.card.where}: MAT1 {sec.mid} is not in the deck (only MAT1 is read)")
    E, G, rho = mats[sec.mid]
    # I1 resists bending in plane 1 (local x-y, displacement along y): beam.py's EIz
    kl = element_stiffness_local(L, E * sec.A, E * sec.I2, E * sec.I1, G * sec.J)
    return _place(kl, R, grids, ia, ib, wa, wb, (rho * sec.A + sec.nsm) * L, defaults.get("coupled", False))


def consistent_mass_local(L: float, mass: float, bending: bool = True) -> np.ndarray:
    """12 x 12 coupled (consistent) mass of a bar in local axes.

    Axial and, for bars and beams, transverse Hermite terms; no rotary or torsional inertia
    (Nastran's COUPMASS = 1 for CBAR without NSI).

    Parameters
    ----------
    L : float
        Length.
    mass : float
        Total mass (rho A + NSM) L.
    bending : bool
        False for rods (axial terms only).

    Returns
    -------
    numpy.ndarray, shape (12, 12)
        Local DOF order (u1, v1, w1, rx1, ry1, rz1, u2, ...).
    """
    m = np.zeros((12, 12))
    m[np.ix_([0, 6], [0, 6])] = mass / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
    if not bending:
        m[np.ix_([1, 7], [1, 7])] = m[np.ix_([2, 8], [2, 8])] = mass / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
        return m
    h = (
        mass
        / 420
        * np.array(
            [
                [156, 22 * L, 54, -13 * L],
                [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                [54, 13 * L, 156, -22 * L],
                [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
            ]
        )
    )
    m[np.ix_([1, 5, 7, 11], [1, 5, 7, 11])] = h
    flip = np.diag([1.0, -1.0, 1.0, -1.0])  # x-z plane: the rotation about y is -dw/dx
    m[np.ix_([2, 4, 8, 10], [2, 4, 8, 10])] = flip @ h @ flip
    return m


def _place(kl, R, grids, ia, ib, wa, wb, mass, coupled=False, bending=True):
    """Local 12 x 12 stiffness -> grids' CD DOFs (offset arms), and the mass.

    Lumped: half at each end, translations only; ``coupled``: :func:`consistent_mass_local`.
    """
    Tl = scipy.linalg.block_diag(R, R, R, R)
    arm = np.eye(12)
    for j, w in ((0, wa), (6, wb)):
        arm[j : j + 3, j + 3 : j + 6] = -skew(w)
    cd = scipy.linalg.block_diag(_grid_to_basic(grids, ia), _grid_to_basic(grids, ib))
    T = Tl @ arm @ cd
    K = T.T @ kl @ T
    if coupled:
        L = float(np.linalg.norm(grids.xyz[ib] + wb - grids.xyz[ia] - wa))
        M = T.T @ consistent_mass_local(L, mass, bending) @ T
    else:
        M = np.zeros((12, 12))
        for j, gi, w in ((0, ia, wa), (6, ib, wb)):
            mb = lumped_mass_matrix(w, 0.5 * mass, np.zeros((3, 3)))
            C = _grid_to_basic(grids, gi)
            M[j : j + 6, j : j + 6] = C.T @ mb @ C
    dofs = np.r_[6 * ia : 6 * ia + 6, 6 * ib : 6 * ib + 6]
    return K, M, dofs


def _rigid_rows(grids: Grids, gi_dep: int, gi_ind: int) -> np.ndarray:
    """6 x 6: dependent grid's CD DOFs from the independent grid's, moving rigidly."""
    r = grids.xyz[gi_dep] - grids.xyz[gi_ind]
    S = np.eye(6)
    S[:3, 3:] = -skew(r)
    return _grid_to_basic(grids, gi_dep).T @ S @ _grid_to_basic(grids, gi_ind)


def _add_equation(dep: dict, dof: int, row: dict, card: BulkCard) -> None:
    if dof in dep:
        raise NastranError(
            f"{card.where}: DOF {dof % 6 + 1} of a grid is already dependent on another rigid element"
        )
    dep[dof] = row


def _rigid_elements(bulk: BulkData, grids: Grids, dep: dict) -> None:
    for r in bulk.named("RBE2"):
        gn = r.integer(3)
        cm = components(r, 4)
        fields = [r.field(i) for i in range(5, 2 + len(r.fields))]
        last = 5 + len(fields)
        if fields and "." in fields[-1]:
            last -= 1  # ALPHA (thermal expansion)
        ind = grids.index(gn, r)
        for gm in int_list(r, 5, last):
            S = _rigid_rows(grids, grids.index(gm, r), ind)
            for c in cm:
                row = {6 * ind + j: S[c - 1, j] for j in range(6) if S[c - 1, j] != 0.0}
                _add_equation(dep, grids.dof(gm, c, r), row, r)
    for r in bulk.named("RBAR"):
        ga, gb = r.integer(3), r.integer(4)
        cna, cnb = r.field(5), r.field(6)
        cma, cmb = r.field(7), r.field(8)
        if cna in ("", "123456") and not cnb and (cna == "123456" or not cma):
            ind, depg, cm = ga, gb, components(r, 8, "123456") if cmb else (1, 2, 3, 4, 5, 6)
        elif cnb == "123456" and not cna:
            ind, depg, cm = gb, ga, components(r, 7, "123456") if cma else (1, 2, 3, 4, 5, 6)
        else:
            raise NastranError(
                f"{r.where}: CNA = {cna!r}, CNB = {cnb!r}: only an RBAR with one end independent in all six "
                "components (123456) is read"
            )
        S = _rigid_rows(grids, grids.index(depg, r), grids.index(ind, r))
        i0 = 6 * grids.index(ind, r)
        for c in cm:
            row = {i0 + j: S[c - 1, j] for j in range(6) if S[c - 1, j] != 0.0}
            _add_equation(dep, grids.dof(depg, c, r), row, r)
    for r in bulk.named("RBE3"):
        _rbe3(r, grids, dep)


def _rbe3(r: BulkCard, grids: Grids, dep: dict) -> None:
    """RBE3: the reference grid's REFC components as the weighted least-squares rigid fit."""
    ref = r.integer(4)
    refc = components(r, 5)
    vals = [r.field(i) for i in range(6, 2 + len(r.fields))]
    if any(v in ("UM", "ALPHA") for v in vals):
        raise NastranError(f"{r.where}: UM/ALPHA fields of RBE3 are not read")
    groups: list[tuple[float, tuple[int, ...], list[int]]] = []
    j = 0
    while j < len(vals):
        if not vals[j]:
            j += 1
            continue
        try:
            wt = float(vals[j].replace("D", "E"))
        except ValueError:
            raise NastranError(
                f"{r.where}: field {6 + j} = {vals[j]!r}: a weight (real) was expected"
            ) from None
        comp = components(r, 7 + j)
        j += 2
        gl: list[int] = []
        while j < len(vals) and (not vals[j] or "." not in vals[j]):
            if vals[j] == "THRU":
                gl.extend(range(gl[-1] + 1, int(vals[j + 1]) + 1))
                j += 2
                continue
            if vals[j]:
                gl.append(int(vals[j]))
            j += 1
        groups.append((wt, comp, gl))
    ir = grids.index(ref, r)
    pts = [grids.xyz[grids.index(g, r)] for _, _, gl in groups for g in gl]
    lc = float(np.mean([np.linalg.norm(p - grids.xyz[ir]) for p in pts])) if pts else 1.0
    lc = lc if lc > 0 else 1.0
    A = np.zeros((6, 6))
    B: dict[int, np.ndarray] = {}
    for wt, comp, gl in groups:
        for g in gl:
            gi = grids.index(g, r)
            S = _rigid_rows(grids, gi, ir)  # independent grid's CD DOFs from the reference's
            for c in comp:
                w = wt * (lc**2 if c > 3 else 1.0)
                A += w * np.outer(S[c - 1], S[c - 1])
                B.setdefault(6 * gi + c - 1, np.zeros(6))
                B[6 * gi + c - 1] += w * S[c - 1]
    # A may be singular (collinear grids leave the rotation about their line free): the REFC
    # components must not lie in its null space; the others are not used
    lam, vec = np.linalg.eigh(A)
    null = vec[:, lam <= 1e-12 * max(float(lam.max()), 1e-300)]
    if any(np.max(np.abs(null[c - 1]), initial=0.0) > 1e-9 for c in refc):
        raise NastranError(
            f"{r.where}: the independent grids do not fix components {''.join(map(str, refc))} "
            "of the reference grid"
        )
    Ainv = np.linalg.pinv(A, rcond=1e-12, hermitian=True)
    for c in refc:
        coef = {d: float((Ainv @ b)[c - 1]) for d, b in B.items()}
        big = max((abs(v) for v in coef.values()), default=0.0)
        row = {d: v for d, v in coef.items() if abs(v) > 1e-13 * big}
        _add_equation(dep, 6 * ir + c - 1, row, r)


def _spc(bulk: BulkData, grids: Grids) -> set[int]:
    sid = case_set(bulk, "SPC")
    sids = {sid} if sid is not None else set()
    for a in bulk.named("SPCADD"):
        if a.integer(2) == sid:
            sids |= set(int_list(a, 3))
    fixed: set[int] = set()
    for i, ps in enumerate(grids.ps):
        if ps:
            fixed |= {6 * i + int(c) - 1 for c in ps if c in "123456"}
    for s in bulk.named("SPC1"):
        if s.integer(2) in sids:
            comp = components(s, 3)
            for g in int_list(s, 4):
                fixed |= {grids.dof(g, c, s) for c in comp}
    for s in bulk.named("SPC"):
        if s.integer(2) in sids:
            for off in (3, 6):
                if s.field(off):
                    if s.real(off + 2, 0.0) != 0.0:
                        raise NastranError(
                            f"{s.where}: enforced displacement D (field {off + 2}) is not read"
                        )
                    fixed |= {grids.dof(s.integer(off), c, s) for c in components(s, off + 1)}
    return fixed


def _scalar_pairs(card: BulkCard, grids: Grids, first: int) -> list[int | None]:
    """The two DOFs (G1, C1), (G2, C2) of a scalar element from field ``first``; None: grounded."""
    out: list[int | None] = []
    for off in (0, 2):
        g = card.integer(first + off, 0)
        if g:
            c = card.integer(first + off + 1, 0)
            if not 1 <= c <= 6:
                raise NastranError(f"{card.where}: field {first + off + 1} = {c}: a component 1-6 is needed")
            out.append(grids.dof(g, c, card))
        else:
            out.append(None)
    return out


def _scalar(Mat: np.ndarray, value: float, dofs: list[int | None]) -> None:
    d1, d2 = dofs
    for d in (d1, d2):
        if d is not None:
            Mat[d, d] += value
    if d1 is not None and d2 is not None:
        Mat[d1, d2] -= value
        Mat[d2, d1] -= value


def read_structure(bulk: BulkData) -> Structure:
    """Assemble the deck's structure (module docstring): K, M, rigid elements, constraints.

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`~aeroelastic_jsbsim.sources.nastran.read_bulk`).

    Returns
    -------
    Structure
        Matrices in the grids' CD frames, rigid-element equations, SPC and SUPORT DOFs.

    Raises
    ------
    NastranError
        Naming the file, line and card: an element or property that is not read (shells,
        solids, pin flags, element-system offsets), a missing grid, property or material.
    """
    for name in UNREAD_STRUCTURE:
        if bulk.named(name):
            c = bulk.named(name)[0]
            raise NastranError(
                f"{c.where}: {len(bulk.named(name))} {name} card(s): not read (the structure reader takes "
                "bars, beams, rods, springs, masses and rigid elements: docs/nastran.md)"
            )
    notes: list[str] = []
    systems = coordinate_systems(bulk)
    grids = read_grids(bulk, systems)
    if not grids.ids.size:
        raise NastranError(f"{bulk.path}: no GRID card")
    n = 6 * grids.ids.size
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    mats = _materials(bulk)
    secs = _sections(bulk, notes)
    wt = bulk.param("WTMASS")
    wtmass = wt.real(3) if wt is not None else 1.0
    cm = bulk.param("COUPMASS")
    coupled = cm is not None and cm.integer(3, -1) > 0
    for name, orname in (("CBAR", "BAROR"), ("CBEAM", "BEAMOR")):
        od = bulk.named(orname)
        defaults: dict = {"coupled": coupled}
        if od:
            o = od[-1]
            defaults.update(pid=o.integer(3, 0), x1=o.field(6), offt=o.field(9))
            for j in range(3):
                defaults[f"x{j + 1}v"] = (
                    o.real(6 + j, 0.0) if o.field(6 + j) and "." in o.field(6 + j) else 0.0
                )
        for e in bulk.named(name):
            pid = e.integer(3, defaults.get("pid") or e.integer(2))
            if pid not in secs:
                raise NastranError(f"{e.where}: property {pid} (field 3) is not in the deck")
            ke, me, dofs = _bar(e, secs[pid], mats, grids, notes, defaults)
            K[np.ix_(dofs, dofs)] += ke
            M[np.ix_(dofs, dofs)] += me
    rods = [(e, secs.get(e.integer(3))) for e in bulk.named("CROD")]
    for e in bulk.named("CONROD"):
        rods.append((e, _Section(e.integer(5), e.real(6, 0.0), 0.0, 0.0, e.real(7, 0.0), e.real(9, 0.0), e)))
    for e, sec in rods:
        if sec is None:
            raise NastranError(f"{e.where}: PROD {e.integer(3)} (field 3) is not in the deck")
        g1, g2 = (e.integer(4), e.integer(5)) if e.name == "CROD" else (e.integer(3), e.integer(4))
        ia, ib = grids.index(g1, e), grids.index(g2, e)
        d = grids.xyz[ib] - grids.xyz[ia]
        L = float(np.linalg.norm(d))
        if L <= 0:
            raise NastranError(f"{e.where}: zero length")
        ex = d / L
        helper = np.eye(3)[int(np.argmin(np.abs(ex)))]
        ey = helper - (helper @ ex) * ex
        ey /= np.linalg.norm(ey)
        R = np.vstack([ex, ey, np.cross(ex, ey)])
        if sec.mid not in mats:
            raise NastranError(f"{sec.card.where}: MAT1 {sec.mid} is not in the deck (only MAT1 is read)")
        E, G, rho = mats[sec.mid]
        kl = element_stiffness_local(L, E * sec.A, 0.0, 0.0, G * sec.J)
        ke, me, dofs = _place(
            kl,
            R,
            grids,
            ia,
            ib,
            np.zeros(3),
            np.zeros(3),
            (rho * sec.A + sec.nsm) * L,
            coupled,
            bending=False,
        )
        K[np.ix_(dofs, dofs)] += ke
        M[np.ix_(dofs, dofs)] += me
    M *= wtmass
    for c in bulk.named("CONM2"):
        gi = grids.index(c.integer(3), c)
        cid = c.integer(4, 0)
        x = np.array([c.real(i, 0.0) for i in (6, 7, 8)])
        inertia = [c.real(i, 0.0) for i in range(10, 16)]
        i11, i21, i22, i31, i32, i33 = inertia
        J = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
        if cid == -1:
            off, Tc = x - grids.xyz[gi], np.eye(3)
        else:
            if cid not in systems:
                raise NastranError(f"{c.where}: CID (field 4) = {cid}: no such coordinate system")
            Tc = systems[cid].frame_at(grids.xyz[gi])
            off = Tc @ x
        mb = lumped_mass_matrix(off, c.real(5, 0.0) * wtmass, Tc @ J @ Tc.T * wtmass)
        C = _grid_to_basic(grids, gi)
        d = slice(6 * gi, 6 * gi + 6)
        M[d, d] += C.T @ mb @ C
    pmass = {}
    for p in bulk.named("PMASS"):
        for off in range(2, 2 + len(p.fields), 2):
            if p.field(off):
                pmass[p.integer(off)] = p.real(off + 1)
    for c in bulk.named("CMASS1"):
        if c.integer(3) not in pmass:
            raise NastranError(f"{c.where}: PMASS {c.integer(3)} is not in the deck")
        _scalar(M, pmass[c.integer(3)] * wtmass, _scalar_pairs(c, grids, 4))
    for c in bulk.named("CMASS2"):
        _scalar(M, c.real(3) * wtmass, _scalar_pairs(c, grids, 4))
    pelas = {}
    for p in bulk.named("PELAS"):
        for off in (2, 6):
            if p.field(off):
                pelas[p.integer(off)] = p.real(off + 1)
                if p.real(off + 2, 0.0):
                    notes.append(f"{p.where}: element damping GE ignored (use TABDMP1/SDAMP)")
    for c in bulk.named("CELAS1"):
        if c.integer(3) not in pelas:
            raise NastranError(f"{c.where}: PELAS {c.integer(3)} is not in the deck")
        _scalar(K, pelas[c.integer(3)], _scalar_pairs(c, grids, 4))
    for c in bulk.named("CELAS2"):
        if c.real(8, 0.0):
            notes.append(f"{c.where}: element damping GE ignored (use TABDMP1/SDAMP)")
        _scalar(K, c.real(3), _scalar_pairs(c, grids, 4))
    dep: dict = {}
    _rigid_elements(bulk, grids, dep)
    fixed = _spc(bulk, grids)
    sup: list[int] = []
    sup_sid = case_set(bulk, "SUPORT1?")
    for s in bulk.named("SUPORT"):
        for off in range(2, 2 + len(s.fields), 2):
            if s.field(off):
                sup.extend(grids.dof(s.integer(off), c, s) for c in components(s, off + 1))
    for s in bulk.named("SUPORT1"):
        if s.integer(2) == sup_sid:
            for off in range(3, 2 + len(s.fields), 2):
                if s.field(off):
                    sup.extend(grids.dof(s.integer(off), c, s) for c in components(s, off + 1))
    return Structure(grids, 0.5 * (K + K.T), 0.5 * (M + M.T), dep, frozenset(fixed), tuple(sup), tuple(notes))


# =============================================================================== modes
@dataclass(frozen=True)
class StructureModes:
    """Normal modes of a deck's structure.

    Attributes
    ----------
    grids : Grids
        The grids.
    frequency_hz : numpy.ndarray, shape (N,)
        Natural frequencies (Hz); 0 for rigid-body modes.
    generalized_mass, generalized_stiffness : numpy.ndarray, shape (N,)
        phi^T M phi and phi^T K phi.
    shapes : numpy.ndarray, shape (ng, 6, N)
        Translation (1-3) and rotation (4-6) of every grid per mode, in **basic** axes.
    notes : tuple of str
        What was read approximately or skipped.
    """

    grids: Grids
    frequency_hz: np.ndarray
    generalized_mass: np.ndarray
    generalized_stiffness: np.ndarray
    shapes: np.ndarray
    notes: tuple[str, ...] = ()


def _transformation(st: Structure) -> tuple[np.ndarray, np.ndarray]:
    """u_g = T u_n: the independent DOFs (n) of the rigid elements, chains resolved."""
    n = st.stiffness.shape[0]
    dep = sorted(st.dependent)
    ind = np.array([i for i in range(n) if i not in st.dependent], int)
    if not dep:
        return np.eye(n), ind
    pos = {d: i for i, d in enumerate(dep)}
    A = np.zeros((len(dep), n))
    for d, row in st.dependent.items():
        for j, c in row.items():
            A[pos[d], j] += c
    Ad = A[:, dep]
    An = A[:, ind]
    Td = np.linalg.solve(np.eye(len(dep)) - Ad, An)
    T = np.zeros((n, ind.size))
    T[ind, np.arange(ind.size)] = 1.0
    T[dep] = Td
    return T, ind


def _eig_method(bulk: BulkData) -> tuple[float, float, int | None, str, BulkCard | None]:
    """(f_low, f_high, number, normalisation) of the METHOD's EIGRL/EIGR card."""
    sid = case_set(bulk, "METHOD")
    for c in bulk.named("EIGRL"):
        if sid is None or c.integer(2) == sid:
            lo, hi = c.real(3, -math.inf), c.real(4, math.inf)
            return lo, hi, (c.integer(5) if c.field(5) else None), c.field(9) or "MASS", c
    for c in bulk.named("EIGR"):
        if sid is None or c.integer(2) == sid:
            lo, hi = c.real(4, -math.inf), c.real(5, math.inf)
            nd = c.integer(7) if c.field(7) else (c.integer(6) if c.field(6) else None)
            if nd is not None and c.field(3) in ("GIV", "MGIV", "HOU", "MHOU", "AGIV", "AHOU"):
                lo, hi = -math.inf, math.inf  # tridiagonal methods: the ND lowest roots
            return lo, hi, nd, c.field(10) or "MASS", c
    return -math.inf, math.inf, None, "MASS", None


def _sign(phi: np.ndarray) -> np.ndarray:
    """Each column's sign made so its largest |component| is positive (ties: first, at 1e-9)."""
    out = phi.copy()
    for j in range(phi.shape[1]):
        a = np.abs(phi[:, j])
        i = int(np.flatnonzero(a >= a.max() * (1 - 1e-9))[0])
        if phi[i, j] < 0:
            out[:, j] = -out[:, j]
    return out


def structure_modes(bulk: BulkData, n_modes: int | None = None) -> StructureModes:
    """Normal modes of the deck's structure, as its EIGR/EIGRL and PARAM LMODES ask.

    The modes in the EIGRL/EIGR frequency range (V1..V2, F1..F2, Hz), at most ND of them;
    then PARAM LMODES, when given, is the number used in the dynamic analysis (Nastran adds
    residual vectors to reach it; true eigenvectors are taken here instead). ``n_modes``
    overrides both.

    Parameters
    ----------
    bulk : BulkData
        The deck.
    n_modes : int, optional
        The number of lowest modes to return.

    Returns
    -------
    StructureModes
        Frequencies, generalized mass and stiffness (MASS: 1; MAX: unit largest component),
        shapes (ng, 6, N) in basic axes.

    Raises
    ------
    NastranError
        A mechanism that carries no mass (a singular massless block), no mass at all, fewer
        modes than asked.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.nastran import read_bulk
    >>> modes = structure_modes(read_bulk("tests/data/bah_plane/bah_plane_qhh.bdf"))  # doctest: +SKIP
    >>> modes.frequency_hz[2:4].round(3).tolist()                                     # doctest: +SKIP
    [2.454, 3.754]
    """
    st = read_structure(bulk)
    T, ind = _transformation(st)
    Kn, Mn = T.T @ st.stiffness @ T, T.T @ st.mass @ T
    nind = T.shape[1]
    fixed_cols = {j for j in range(nind) if int(ind[j]) in st.constrained}
    dep_fixed = [d for d in st.constrained if d in st.dependent]
    if dep_fixed:
        raise NastranError(f"{bulk.path}: an SPC constrains a DOF that a rigid element makes dependent")
    scale_k = max(float(np.max(np.abs(np.diag(Kn)))), 1e-300)
    scale_m = max(float(np.max(np.abs(np.diag(Mn)))), 1e-300)
    if scale_m <= 1e-299:
        raise NastranError(f"{bulk.path}: the structure has no mass")
    free = [
        j
        for j in range(nind)
        if j not in fixed_cols
        and (np.max(np.abs(Kn[j])) > 1e-13 * scale_k or np.max(np.abs(Mn[j])) > 1e-13 * scale_m)
    ]
    cols = np.array(free, int)
    Kf, Mf = Kn[np.ix_(cols, cols)], Mn[np.ix_(cols, cols)]
    massless = np.max(np.abs(Mf), axis=1) <= 1e-13 * scale_m
    a, o = np.flatnonzero(~massless), np.flatnonzero(massless)
    if o.size:
        Koo = Kf[np.ix_(o, o)]
        try:
            c, low = scipy.linalg.cho_factor(Koo)
            Xo = -scipy.linalg.cho_solve((c, low), Kf[np.ix_(o, a)])
        except np.linalg.LinAlgError:
            raise NastranError(
                f"{bulk.path}: a mechanism without mass (degrees of freedom with no mass whose stiffness is "
                "singular): constrain it (SPC) or connect it"
            ) from None
    else:
        Xo = np.zeros((0, a.size))
    Ka = Kf[np.ix_(a, a)] + Kf[np.ix_(a, o)] @ Xo
    Ka = 0.5 * (Ka + Ka.T)
    Ma = Mf[np.ix_(a, a)]
    w2, vec = scipy.linalg.eigh(Ka, Ma)
    lo, hi, nd, norm, card = _eig_method(bulk)
    f = np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)
    # zero-frequency (rigid-body or mechanism) modes: |omega| below 1e-6 of the highest
    # frequency of the model, the round-off level of its eigenvalues
    rigid = np.abs(w2) <= 1e-12 * max(float(np.max(np.abs(w2))), 1e-300)
    f = np.where(rigid, 0.0, f)
    if n_modes is None:
        keep = np.flatnonzero((f >= (lo if lo > -math.inf else -1.0)) & (f <= hi))
        if nd is not None:
            keep = keep[:nd]
        lm = bulk.param("LMODES")
        if lm is not None and lm.integer(3, 0) > 0:
            if lm.integer(3) > keep.size:
                st = _with_note(
                    st,
                    f"{lm.where}: LMODES = {lm.integer(3)} but the eigenvalue card asks for {keep.size} "
                    "modes: "
                    f"Nastran fills the rest with residual vectors, which are not computed here ({keep.size} "
                    "modes used)",
                )
            keep = keep[: lm.integer(3)]
    else:
        keep = np.arange(n_modes)
    if keep.size == 0 or keep[-1] >= f.size:
        raise NastranError(
            f"{bulk.path}: {keep.size} modes asked, the structure has {f.size} free DOFs with mass"
        )
    full = np.zeros((cols.size, vec.shape[1]))
    full[a] = vec
    full[o] = Xo @ vec
    phi_n = np.zeros((nind, vec.shape[1]))
    phi_n[cols] = full
    if st.supported:
        phi_n = _suported(st, ind, Kn, Mn, cols, phi_n, rigid)
    phi_n = phi_n[:, keep]
    phi_g = T @ phi_n
    phi_g = _sign(phi_g)
    if norm == "MAX":
        phi_g = phi_g / np.max(np.abs(phi_g), axis=0)
    elif norm != "MASS":
        raise NastranError(f"{card.where}: NORM = {norm!r}: only MASS and MAX are read")
    gm = np.einsum("ij,ik,kj->j", phi_g, st.mass, phi_g)
    if norm == "MASS":
        phi_g = phi_g / np.sqrt(gm)
        gm = np.ones_like(gm)
    fr = f[keep]
    gk = np.where(fr == 0.0, 0.0, w2[keep] * gm)  # the eigenvalue itself: omega^2 m
    ng = st.grids.ids.size
    basic = np.einsum("gab,gbn->gan", _block_frames(st.grids), phi_g.reshape(ng, 6, -1))
    return StructureModes(st.grids, fr, gm, gk, basic, st.notes)


def _with_note(st: Structure, note: str) -> Structure:
    return Structure(
        st.grids, st.stiffness, st.mass, st.dependent, st.constrained, st.supported, st.notes + (note,)
    )


def _block_frames(grids: Grids) -> np.ndarray:
    out = np.zeros((grids.ids.size, 6, 6))
    out[:, :3, :3] = grids.frames
    out[:, 3:, 3:] = grids.frames
    return out


def _suported(st, ind, Kn, Mn, cols, phi_n, rigid):
    """Replace the zero-frequency modes by the SUPORT DOFs' rigid motions (M-orthonormal)."""
    ncol = {int(g): j for j, g in enumerate(ind)}
    r = [ncol[d] for d in st.supported if d in ncol]
    fr = list(cols)
    rr = [fr.index(j) for j in r if j in fr]
    ll = [i for i in range(len(fr)) if i not in rr]
    K = Kn[np.ix_(cols, cols)]
    D = np.zeros((len(fr), len(rr)))
    D[rr, np.arange(len(rr))] = 1.0
    D[ll] = -np.linalg.lstsq(K[np.ix_(ll, ll)], K[np.ix_(ll, rr)], rcond=None)[0]
    Mf = Mn[np.ix_(cols, cols)]
    L = np.linalg.cholesky(D.T @ Mf @ D)
    D = D @ np.linalg.inv(L).T
    nr = int(np.count_nonzero(rigid))
    out = phi_n.copy()
    if nr != len(rr):
        return out
    el = out[cols][:, nr:]
    el = el - D @ (D.T @ Mf @ el)
    out[cols] = np.hstack([D, el])
    return out
