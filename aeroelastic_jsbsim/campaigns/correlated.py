"""Correlated loads of a campaign: critical cases, and envelopes of time-correlated pairs.

The critical cases per monitor station and component, and the envelopes ("potatoes") of
time-correlated pairs with their convex hull.

``docs/campaigns.md``. A case's section loads are the history columns
``<monitor>_shear_lbf``, ``<monitor>_bending_lbft`` and ``<monitor>_torque_lbft`` (monitor
axes, 1 g trim loads plus increments, :mod:`~.coupling.loop_loads`). For each monitor and
component, the maximum and the minimum over every frame of every case, with the case, the
time and the other components at that instant (the correlated loads a stress engineer
sizes from, as Loads Kernel's ``gather_dyn2stat`` keeps them); for a pair of components,
every frame's point of every case and the convex hull of them all (``scipy.spatial``), whose
vertices are the critical combinations.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

COMPONENTS = ("shear_lbf", "bending_lbft", "torque_lbft")
"""The load components of a monitor station, as column suffixes."""

POTATO_PAIRS = (("bending_lbft", "torque_lbft"), ("shear_lbf", "bending_lbft"))
"""The (x, y) pairs plotted per monitor: (bending, torque) and (shear, bending)."""


@dataclass(frozen=True)
class CaseHistory:
    """A case's name, keys (str -> number or text) and history (columns, frames x columns)."""

    name: str
    keys: Mapping
    columns: Sequence[str]
    history: np.ndarray


@dataclass(frozen=True)
class CriticalLoad:
    """One row of ``critical.csv``: the extreme of ``component`` at ``monitor``.

    ``loads`` holds all three components at that instant (``COMPONENTS`` order), ``keys``
    the case's keys.
    """

    monitor: str
    component: str
    extreme: str  # 'max' or 'min'
    case: str
    time_s: float
    loads: tuple[float, float, float]
    keys: Mapping

    @property
    def value(self) -> float:
        """The extreme value (the component's unit)."""
        return self.load(self.component)

    def load(self, component: str) -> float:
        """One component at the instant of the extreme.

        Parameters
        ----------
        component : str
            One of :data:`COMPONENTS`.

        Returns
        -------
        float
            Its value (lbf or lbf ft).
        """
        return self.loads[COMPONENTS.index(component)]


def monitors(columns: Sequence[str]) -> list[str]:
    """The monitor stations with all three load columns, in column order.

    Parameters
    ----------
    columns : sequence of str
        History columns.

    Returns
    -------
    list of str
        Monitor names (``<monitor>_shear_lbf`` and the two others present).

    Examples
    --------
    >>> monitors(["time_s", "root_shear_lbf", "root_bending_lbft", "root_torque_lbft", "x_shear_lbf"])
    ['root']
    """
    cols = set(columns)
    out = []
    for c in columns:
        if c.endswith("_" + COMPONENTS[0]):
            m = c[: -len(COMPONENTS[0]) - 1]
            if all(f"{m}_{k}" in cols for k in COMPONENTS):
                out.append(m)
    return out


def critical_loads(cases: Sequence[CaseHistory]) -> list[CriticalLoad]:
    """The maximum and minimum of every component at every monitor over all cases and frames.

    Parameters
    ----------
    cases : sequence of CaseHistory
        The campaign's cases (same columns).

    Returns
    -------
    list of CriticalLoad
        Per monitor (column order), per component (:data:`COMPONENTS`), 'max' then 'min'; a
        tie keeps the first case and frame.
    """
    if not cases:
        return []
    mons = monitors(cases[0].columns)
    out = []
    for m in mons:
        for comp in COMPONENTS:
            for ext in ("max", "min"):
                best = None
                for c in cases:
                    cols = list(c.columns)
                    v = c.history[:, cols.index(f"{m}_{comp}")]
                    i = int(np.argmax(v) if ext == "max" else np.argmin(v))
                    if best is None or (v[i] > best[0] if ext == "max" else v[i] < best[0]):
                        best = (float(v[i]), c, i)
                _, c, i = best
                cols = list(c.columns)
                loads = tuple(float(c.history[i, cols.index(f"{m}_{k}")]) for k in COMPONENTS)
                t = float(c.history[i, cols.index("time_s")])
                out.append(CriticalLoad(m, comp, ext, c.name, t, loads, dict(c.keys)))
    return out


def critical_csv_text(rows: Sequence[CriticalLoad]) -> str:
    """The text of ``critical.csv``.

    Columns: monitor, component, extreme, value, case, the case's keys, time_s and the three
    components at that instant (9 significant digits).

    Parameters
    ----------
    rows : sequence of CriticalLoad
        :func:`critical_loads`.

    Returns
    -------
    str
        The CSV text, header first.
    """
    key_names = list(rows[0].keys) if rows else []
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["monitor", "component", "extreme", "value", "case", *key_names, "time_s", *COMPONENTS])
    for r in rows:
        keys = [r.keys[k] if isinstance(r.keys[k], str) else f"{r.keys[k]:g}" for k in key_names]
        w.writerow(
            [r.monitor, r.component, r.extreme, f"{r.value:.9g}", r.case, *keys, f"{r.time_s:.9g}"]
            + [f"{v:.9g}" for v in r.loads]
        )
    return buf.getvalue()


@dataclass(frozen=True)
class Potato:
    """The time-correlated pairs (x, y) of one monitor over a campaign and their convex hull.

    ``points`` (n, 2), ``case_index`` (n,) into ``cases``, ``hull`` the vertex indices into
    ``points`` (counter-clockwise, ``scipy.spatial.ConvexHull``), ``critical`` the rows of
    :func:`critical_loads` for x and y at this monitor (they lie on the hull).
    """

    monitor: str
    x: str
    y: str
    points: np.ndarray
    case_index: np.ndarray
    cases: tuple[str, ...]
    hull: np.ndarray
    critical: tuple[CriticalLoad, ...]


def potato(cases: Sequence[CaseHistory], monitor: str, x: str, y: str, critical=()) -> Potato:
    """Every frame's (x, y) of ``monitor`` in every case, and the convex hull of all of them.

    Parameters
    ----------
    cases : sequence of CaseHistory
        The campaign's cases.
    monitor : str
        The monitor station.
    x, y : str
        Components (:data:`COMPONENTS`).
    critical : sequence of CriticalLoad
        The campaign's critical loads (those of x and y at this monitor are kept).

    Returns
    -------
    Potato
    """
    from scipy.spatial import ConvexHull

    pts, idx = [], []
    for i, c in enumerate(cases):
        cols = list(c.columns)
        pts.append(c.history[:, [cols.index(f"{monitor}_{x}"), cols.index(f"{monitor}_{y}")]])
        idx.append(np.full(c.history.shape[0], i))
    p = np.vstack(pts)
    hull = ConvexHull(p).vertices
    crit = tuple(r for r in critical if r.monitor == monitor and r.component in (x, y))
    return Potato(monitor, x, y, p, np.concatenate(idx), tuple(c.name for c in cases), hull, crit)


def potato_jobs(cases: Sequence[CaseHistory], critical, folder: str | os.PathLike) -> list:
    """The envelope PNGs ``potato_<monitor>_<x>_<y>.png`` to draw, one job each.

    One per monitor and pair of :data:`POTATO_PAIRS` (:func:`~.plotting.plot_potato`), for
    :func:`~.plotting.draw_in_processes`.

    Parameters
    ----------
    cases : sequence of CaseHistory
        The campaign's cases.
    critical : sequence of CriticalLoad
        :func:`critical_loads` (labelled on the plots).
    folder : path
        Where the PNGs go.

    Returns
    -------
    list of callable
        Each draws one PNG and returns its path, in monitor and pair order.
    """
    import functools

    return [
        functools.partial(
            _draw_potato,
            cases,
            critical,
            m,
            x,
            y,
            Path(folder) / f"potato_{m}_{x.split('_')[0]}_{y.split('_')[0]}.png",
        )
        for m in (monitors(cases[0].columns) if cases else [])
        for x, y in POTATO_PAIRS
    ]


def _draw_potato(cases, critical, m: str, x: str, y: str, path: Path) -> Path:
    from aeroelastic_jsbsim.campaigns.plotting import plot_potato

    return plot_potato(potato(cases, m, x, y, critical), path)
