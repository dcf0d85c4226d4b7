"""Nastran coordinate systems, grids and card-field helpers (docs/nastran.md).

CORD2R/CORD2C/CORD2S and CORD1R/CORD1C/CORD1S (chained to any depth, in any order), GRID with
CP, CD and PS and the GRDSET defaults, resolved into the basic system with each grid's
displacement frame; component lists, id lists with THRU/BY, and case control set requests.
Used by :mod:`~aeroelastic_jsbsim.sources.nastran_fe`, :mod:`~aeroelastic_jsbsim.sources.nastran_spline`
and :mod:`~aeroelastic_jsbsim.sources.nastran_dlm`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.sources.nastran import BulkCard, BulkData, NastranError

__all__ = [
    "CoordSystem",
    "coordinate_systems",
    "Grids",
    "read_grids",
    "int_list",
    "components",
    "case_set",
]


# =============================================================================== helpers
def components(card: BulkCard, i: int, default: str | None = None) -> tuple[int, ...]:
    """Field ``i`` as Nastran components (digits 1-6, e.g. ``"1246"``), sorted.

    Parameters
    ----------
    card : BulkCard
        The card.
    i : int
        Field number.
    default : str, optional
        The components of a blank field; without it a blank field is an error.

    Returns
    -------
    tuple of int
        The components, each 1-6.

    Raises
    ------
    NastranError
        Naming the file, line, card and field, when not a component list.
    """
    s = card.field(i) or (default or "")
    if s in ("0",) and default is not None:
        return ()
    if not s or not s.isdigit() or any(ch not in "123456" for ch in s):
        raise NastranError(f"{card.where}: field {i} = {card.field(i)!r} is not a list of components 1-6")
    return tuple(sorted({int(ch) for ch in s}))


def int_list(card: BulkCard, start: int, stop: int | None = None) -> list[int]:
    """Integers from field ``start`` on (up to ``stop``, exclusive), with ``THRU`` (and ``BY``) ranges.

    Parameters
    ----------
    card : BulkCard
        The card.
    start : int
        First field.
    stop : int, optional
        One past the last field (default: to the end of the card).

    Returns
    -------
    list of int
        The ids.

    Raises
    ------
    NastranError
        Naming the card and field, for a field that is not an integer.
    """
    end = 2 + len(card.fields) if stop is None else stop
    vals = [card.field(i) for i in range(start, end)]
    out: list[int] = []
    j = 0

    def num(k: int) -> int:
        try:
            return int(vals[k])
        except (ValueError, IndexError):
            raise NastranError(
                f"{card.where}: field {start + k} = {vals[k] if k < len(vals) else ''!r} is not an integer"
            ) from None

    while j < len(vals):
        v = vals[j]
        if v == "THRU":
            hi = num(j + 1)
            step = 1
            if j + 3 < len(vals) + 1 and j + 2 < len(vals) and vals[j + 2] == "BY":
                step = num(j + 3)
                j += 2
            out.extend(range(out[-1] + step, hi + 1, step))
            j += 2
            continue
        if v:
            out.append(num(j))
        j += 1
    return out


def case_set(bulk: BulkData, name: str) -> int | None:
    """The set id a case control request selects (``SPC = 101``), the last one given, or None.

    Parameters
    ----------
    bulk : BulkData
        The deck.
    name : str
        The request (``"SPC"``, ``"METHOD"``, ``"SDAMP"``, ``"FMETHOD"``, ``"SUPORT1"``).

    Returns
    -------
    int or None
        The set id.
    """
    found = None
    for t in bulk.case_control:
        m = re.match(rf"{name}\s*(\([^)]*\))?\s*=\s*(\d+)", t)
        if m:
            found = int(m.group(2))
    return found


# =============================================================================== coordinates
@dataclass(frozen=True)
class CoordSystem:
    """A Nastran coordinate system resolved into the basic system.

    Attributes
    ----------
    cid : int
        Its id (0 is the basic system).
    kind : str
        ``"R"`` rectangular, ``"C"`` cylindrical (r, theta deg, z), ``"S"`` spherical
        (r, theta deg, phi deg).
    origin : numpy.ndarray, shape (3,)
        Origin in basic coordinates.
    axes : numpy.ndarray, shape (3, 3)
        Columns: its x, y, z unit vectors in the basic system.
    """

    cid: int
    kind: str
    origin: np.ndarray
    axes: np.ndarray

    def to_basic(self, x) -> np.ndarray:
        """Basic coordinates of a point given in this system.

        Parameters
        ----------
        x : array_like, shape (3,)
            The point's coordinates in this system (angles in degrees).

        Returns
        -------
        numpy.ndarray, shape (3,)
            Basic coordinates.

        Examples
        --------
        >>> c = CoordSystem(1, "C", np.zeros(3), np.eye(3))
        >>> np.round(c.to_basic([2.0, 90.0, 1.0]), 12).tolist()
        [0.0, 2.0, 1.0]
        """
        x = np.asarray(x, float)
        if self.kind == "C":
            t = math.radians(x[1])
            x = np.array([x[0] * math.cos(t), x[0] * math.sin(t), x[2]])
        elif self.kind == "S":
            t, p = math.radians(x[1]), math.radians(x[2])
            x = x[0] * np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])
        return self.origin + self.axes @ x

    def frame_at(self, point) -> np.ndarray:
        """The system's local unit vectors (columns, basic components) at a basic point.

        Rectangular: its axes; cylindrical: (e_r, e_theta, e_z); spherical (e_r, e_theta,
        e_phi) at the point (at r = 0 the angles are taken as 0).

        Parameters
        ----------
        point : array_like, shape (3,)
            Basic coordinates.

        Returns
        -------
        numpy.ndarray, shape (3, 3)
            Columns: the displacement directions 1, 2, 3 in basic components.
        """
        if self.kind == "R":
            return self.axes
        p = self.axes.T @ (np.asarray(point, float) - self.origin)
        th = math.atan2(p[1], p[0]) if math.hypot(p[0], p[1]) > 0 else 0.0
        c, s = math.cos(th), math.sin(th)
        if self.kind == "C":
            local = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        else:
            r = float(np.linalg.norm(p))
            t = math.acos(p[2] / r) if r > 0 else 0.0
            ct, st = math.cos(t), math.sin(t)
            local = np.array([[st * c, ct * c, -s], [st * s, ct * s, c], [ct, -st, 0.0]])
        return self.axes @ local


_BASIC = CoordSystem(0, "R", np.zeros(3), np.eye(3))


def _frame(a: np.ndarray, b: np.ndarray, c: np.ndarray, where: str) -> np.ndarray:
    """Axes (columns) from origin a, a point b on z, a point c in the x-z plane."""
    z = b - a
    nz = np.linalg.norm(z)
    xz = c - a
    if nz == 0:
        raise NastranError(f"{where}: points A and B coincide (no z axis)")
    z = z / nz
    x = xz - (xz @ z) * z
    if np.linalg.norm(x) < 1e-12 * max(np.linalg.norm(xz), 1.0):
        raise NastranError(f"{where}: point C lies on the z axis (no x-z plane)")
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def coordinate_systems(bulk: BulkData) -> dict[int, CoordSystem]:
    """Every coordinate system of the deck, resolved into the basic system.

    CORD2x refer to another system (RID); CORD1x to three grids, which may be given in other
    systems: both are resolved in any order, and a cycle is an error.

    Parameters
    ----------
    bulk : BulkData
        The deck.

    Returns
    -------
    dict of int to CoordSystem
        ``{cid: system}``, the basic system 0 included.

    Raises
    ------
    NastranError
        Naming the card: a system defined twice, a reference to a missing system or grid, a
        cycle, degenerate points.
    """
    pending: dict[int, tuple[str, BulkCard, tuple]] = {}
    for name in ("CORD2R", "CORD2C", "CORD2S"):
        for c in bulk.named(name):
            cid = c.integer(2)
            a = [c.real(i, 0.0) for i in range(4, 7)]
            b = [c.real(i, 0.0) for i in range(7, 10)]
            cc = [c.real(i, 0.0) for i in range(10, 13)]
            pending[cid] = (name[-1], c, ("2", c.integer(3, 0), a, b, cc))
    for name in ("CORD1R", "CORD1C", "CORD1S"):
        for c in bulk.named(name):
            for off in (0, 4):
                if c.field(2 + off):
                    cid = c.integer(2 + off)
                    pending[cid] = (name[-1], c, ("1", *[c.integer(3 + off + j) for j in range(3)]))
    systems = {0: _BASIC}
    raw_grids = {g.integer(2): g for g in bulk.named("GRID")}
    grid_xyz: dict[int, np.ndarray] = {}
    cp_default = _grdset(bulk)[0]

    def grid_point(gid: int, card: BulkCard) -> np.ndarray | None:
        if gid in grid_xyz:
            return grid_xyz[gid]
        g = raw_grids.get(gid)
        if g is None:
            raise NastranError(f"{card.where}: GRID {gid} is not in the deck")
        cp = g.integer(3, cp_default)
        if cp not in systems:
            return None
        grid_xyz[gid] = systems[cp].to_basic([g.real(i, 0.0) for i in range(4, 7)])
        return grid_xyz[gid]

    while pending:
        done = []
        for cid, (kind, card, spec) in pending.items():
            if spec[0] == "2":
                rid = spec[1]
                if rid not in systems:
                    if rid not in pending:
                        raise NastranError(f"{card.where}: RID (field 3) = {rid}: no such coordinate system")
                    continue
                ref = systems[rid]
                pts = [ref.to_basic(p) for p in spec[2:]]
            else:
                pts = [grid_point(g, card) for g in spec[1:]]
                if any(p is None for p in pts):
                    continue
            systems[cid] = CoordSystem(cid, kind, pts[0], _frame(*pts, f"{card.where} (CID {cid})"))
            done.append(cid)
        if not done:
            cid, (_, card, _) = next(iter(pending.items()))
            raise NastranError(f"{card.where}: coordinate system {cid} cannot be resolved (a cycle?)")
        for cid in done:
            del pending[cid]
    return systems


def _grdset(bulk: BulkData) -> tuple[int, int, str]:
    g = bulk.named("GRDSET")
    if not g:
        return 0, 0, ""
    return g[-1].integer(3, 0), g[-1].integer(7, 0), g[-1].field(8)


@dataclass(frozen=True)
class Grids:
    """The deck's grids in basic coordinates, with their displacement frames.

    Attributes
    ----------
    ids : numpy.ndarray, shape (ng,)
        Grid ids, in increasing order (the DOF order: grid i owns DOFs 6 i .. 6 i + 5).
    xyz : numpy.ndarray, shape (ng, 3)
        Basic coordinates.
    frames : numpy.ndarray, shape (ng, 3, 3)
        Columns: the grid's displacement directions 1, 2, 3 (its CD system at the grid) in
        basic components; rotations 4, 5, 6 are about the same axes.
    ps : tuple of str
        Permanent single-point constraints (GRID field 8, or GRDSET), ``""`` for none.
    """

    ids: np.ndarray
    xyz: np.ndarray
    frames: np.ndarray
    ps: tuple[str, ...]

    def index(self, gid: int, card: BulkCard) -> int:
        """Row of grid ``gid``.

        Parameters
        ----------
        gid : int
            Grid id.
        card : BulkCard
            The card that refers to it (named in the error).

        Returns
        -------
        int
            Its row (grid order).

        Raises
        ------
        NastranError
            When the grid is not in the deck.
        """
        i = int(np.searchsorted(self.ids, gid))
        if i >= self.ids.size or self.ids[i] != gid:
            raise NastranError(f"{card.where}: GRID {gid} is not in the deck")
        return i

    def dof(self, gid: int, comp: int, card: BulkCard) -> int:
        """Global DOF number of a grid's component.

        Parameters
        ----------
        gid : int
            Grid id.
        comp : int
            Component 1-6 (in the grid's CD frame).
        card : BulkCard
            The card that refers to it (named in the error).

        Returns
        -------
        int
            6 row + comp - 1.
        """
        return 6 * self.index(gid, card) + comp - 1


def read_grids(bulk: BulkData, systems: dict[int, CoordSystem] | None = None) -> Grids:
    """Grids of the deck in basic coordinates (CP), with their displacement frames (CD).

    Parameters
    ----------
    bulk : BulkData
        The deck.
    systems : dict, optional
        :func:`coordinate_systems` (computed when not given).

    Returns
    -------
    Grids
        Sorted by id.

    Raises
    ------
    NastranError
        Naming the card: a grid defined twice, a CP or CD that is not in the deck.
    """
    systems = coordinate_systems(bulk) if systems is None else systems
    cp0, cd0, ps0 = _grdset(bulk)
    rows = {}
    for g in bulk.named("GRID"):
        gid = g.integer(2)
        if gid in rows:
            raise NastranError(f"{g.where}: GRID {gid} is defined twice")
        cp, cd = g.integer(3, cp0), g.integer(7, cd0)
        for what, cid in (("CP (field 3)", cp), ("CD (field 7)", cd)):
            if cid not in systems:
                raise NastranError(f"{g.where}: {what} = {cid}: no such coordinate system")
        x = systems[cp].to_basic([g.real(i, 0.0) for i in range(4, 7)])
        rows[gid] = (x, systems[cd].frame_at(x), g.field(8) or ps0)
    ids = np.array(sorted(rows), int)
    if not ids.size:
        return Grids(np.zeros(0, int), np.zeros((0, 3)), np.zeros((0, 3, 3)), ())
    return Grids(
        ids,
        np.array([rows[i][0] for i in ids]),
        np.array([rows[i][1] for i in ids]),
        tuple(rows[i][2] for i in ids),
    )
