"""Time histories: the CSV log (never looks complete when a run fails) and the history columns."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.outputs import SafeOutput


class CsvLog:
    """CSV time history written as it goes to ``path + '.partial'``.

    Renamed to ``path`` by :meth:`finish` only (:class:`~.SafeOutput`): a failed run
    never leaves a file that looks complete (the partial file stays, flushed, ending with a
    ``# FAILED: ...`` line). Only a regular file is ever replaced at ``path``; ``-`` writes
    to stdout.

    Parameters
    ----------
    path : str or path-like
        The CSV file, or ``-`` for standard output.
    columns : sequence of str
        The header (names carry their units, e.g. ``altitude_ft``).
    flush_every : int
        Flush the partial file every this many rows.

    Raises
    ------
    outputs.OutputPathError
        When ``path`` cannot be written as a regular file.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     log = CsvLog(pathlib.Path(d) / "run.csv", ["time_s", "altitude_ft"])
    ...     log.row([0.0, 10000.0])
    ...     print(log.finish().read_text(), end="")
    time_s,altitude_ft
    0,10000
    """

    def __init__(self, path: str | os.PathLike, columns: Sequence[str], flush_every: int = 120):
        self._out = SafeOutput(path, allow_stdout=True)
        self.path = self._out.path
        self.partial = self._out.partial
        self._f = self._out
        self._f.write(",".join(columns) + "\n")
        self._n = 0
        self.flush_every = flush_every

    def row(self, values: Sequence[float]) -> None:
        """Append one row.

        Parameters
        ----------
        values : sequence of float
            One value per column, in the columns' units (written with 9 significant digits).
        """
        self.rows([values])

    def rows(self, values) -> None:
        """Append rows (the same text as one :meth:`row` each).

        Parameters
        ----------
        values : array-like, shape (n, columns)
            The rows, in the columns' units (9 significant digits).
        """
        values = np.asarray(values, float)
        if not values.size:
            return
        fmt = ",".join(["%.9g"] * values.shape[1]) + "\n"  # '%.9g' % v == f"{v:.9g}" for every float
        self._f.write("".join(map(fmt.__mod__, map(tuple, values.tolist()))))
        n0, self._n = self._n, self._n + values.shape[0]
        if self._n // self.flush_every > n0 // self.flush_every:
            self._f.flush()

    def fail(self, message: str) -> None:
        """End the partial file with ``# FAILED: message``; it keeps its partial name.

        Parameters
        ----------
        message : str
            Why the run failed (its first line is written).
        """
        self._out.fail(message)

    def finish(self) -> Path | None:
        """Rename the complete file into place.

        Returns
        -------
        Path or None
            The file's path (None for standard output).
        """
        return self._out.commit()


def history_csv_text(columns: Sequence[str], history) -> str:
    """The text :class:`CsvLog` writes for a whole history (the same bytes, 9 significant digits).

    Parameters
    ----------
    columns : sequence of str
        The header.
    history : numpy.ndarray, shape (frames, len(columns))
        The rows.

    Returns
    -------
    str
        Header and rows, each line ending in a newline.

    Examples
    --------
    >>> import numpy as np
    >>> print(history_csv_text(["time_s", "x_ft"], np.array([[0.0, 1.5], [0.1, -2e-10]])), end="")
    time_s,x_ft
    0,1.5
    0.1,-2e-10
    """
    fmt = ",".join(["%.9g"] * len(columns)) + "\n"  # '%.9g' % v == f"{v:.9g}" for every float
    return ",".join(columns) + "\n" + "".join(map(fmt.__mod__, map(tuple, history.tolist())))


def elastic_columns(elastic_labels: Sequence[str]) -> list[str]:
    """CSV column names of elastic coordinates: ``<label>_ft`` (model units, ft).

    Parameters
    ----------
    elastic_labels : sequence of str
        The elastic mode labels.

    Returns
    -------
    list of str
        One column name per label.

    Examples
    --------
    >>> elastic_columns(["e1", "e2"])
    ['e1_ft', 'e2_ft']
    """
    return [f"{lab}_ft" for lab in elastic_labels]


@dataclass(frozen=True)
class HistoryParts:
    """A history's columns and how a row is made, in two steps (:func:`history_parts`).

    ``read()`` takes one frame's readings (JSBSim's time and properties, the ROM's condition,
    whether coupled) as a list of floats; ``rows(reads, published)`` turns n frames' readings
    and published vectors (``FlexibleSimulation.published``, or
    :meth:`~aeroelastic_jsbsim.coupling.simulation.FlexibleSimulation.take_recorded`) into
    the rows, shape (n, len(columns)), in the columns' units. A row made one frame at a time
    (:func:`history_columns`) and a chunk of frames made at once are the same bits.
    """

    columns: list[str]
    read: Callable[[], list[float]]
    rows: Callable[..., np.ndarray]


def history_columns(
    sim: FlexibleSimulation, n_modes: int | None = 4
) -> tuple[list[str], Callable[[], list[float]]]:
    """CSV columns (units in the names) and a function returning one row (:func:`history_parts`).

    Parameters
    ----------
    sim : FlexibleSimulation
        The simulation (its JSBSim link, aircraft folder and ROM state).
    n_modes : int or None
        How many elastic coordinates to log (None: all).

    Returns
    -------
    columns : list of str
        The column names.
    row : callable
        ``row()`` -> list of float, the current values (``FlexibleSimulation.published``
        at the last evaluated frame) in the columns' order and units.
    """
    h = history_parts(sim, n_modes)

    def row() -> list[float]:
        return h.rows(h.read(), sim.published).reshape(-1).tolist()

    return h.columns, row


def history_parts(sim: FlexibleSimulation, n_modes: int | None = 4) -> HistoryParts:
    """CSV columns (units in the names) and how their rows are made (:class:`HistoryParts`).

    Columns: time, altitude, true airspeed, alpha, theta, phi, body rates q, p, r (deg/s),
    each control of the aircraft folder's ``[controls]`` (``<name>_deg``: its JSBSim position
    property, rad, in deg), ``nz_<station>_g`` and ``az_<station>_ft_s2`` for every station,
    the first ``n_modes`` elastic coordinates (None: all; :func:`elastic_columns`), the
    injected increments ``fz_increment_lbf``, ``my_increment_lbft`` and ``coupled``, then
    JSBSim's ``mach`` and ``qbar_psf`` and the condition the ROM in use was built for,
    ``rom_mach`` and ``rom_qbar_psf`` (NaN while rigid; :mod:`~.coupling.schedule`).

    Axes and signs (docs/reference/csv-columns.md): angles, rates, surface positions and ``az_*``
    (station specific force, ft/s^2) are JSBSim's (body x forward, y starboard, z down:
    ``az`` is about -32.2 in level flight); ``nz_*`` is the load factor, positive up (1 g
    level); the elastic coordinates are the modal amplitudes in the model's units and axes
    (paper axes, Z up); the increments are the ROM's force and pitching moment applied to
    JSBSim in body axes (Fz positive down, My positive nose up); ``coupled`` is 1 once the
    elastic increments act (0: rigid, e.g. a ground phase). With a gust field set
    (:meth:`~.FlexibleSimulation.set_gust_field`) two more columns: ``gust_up_fps`` and
    ``gust_east_fps``, the wind JSBSim applies (``atmosphere/total-wind-*``, ft/s; up and
    east in the local frame).
    With section loads (``sim.loads_on``) last ``<monitor>_shear_lbf``,
    ``<monitor>_bending_lbft``, ``<monitor>_torque_lbft`` per monitor (monitor axes, 1 g trim
    loads plus increments, :mod:`~.loop_loads`). docs/method.md §9.

    Parameters
    ----------
    sim : FlexibleSimulation
        The simulation (its JSBSim link, aircraft folder and ROM state).
    n_modes : int or None
        How many elastic coordinates to log (None: all).

    Returns
    -------
    HistoryParts
        The columns, ``read`` and ``rows``.
    """
    f = sim.link.fdm
    st = list(sim.config.stations_in)
    controls = sim.config.controls
    cols = [
        "time_s",
        "altitude_ft",
        "vtrue_fps",
        "alpha_deg",
        "theta_deg",
        "phi_deg",
        "q_deg_s",
        "p_deg_s",
        "r_deg_s",
    ]
    cols += [f"{name}_deg" for name in controls]
    cols += [f"nz_{s}_g" for s in st]
    cols += [f"az_{s}_ft_s2" for s in st]
    labels = sim.elastic_labels[:n_modes] if n_modes is not None else list(sim.elastic_labels)
    cols += elastic_columns(labels)
    cols += ["fz_increment_lbf", "my_increment_lbft", "coupled"]
    cols += ["mach", "qbar_psf", "rom_mach", "rom_qbar_psf"]
    feed = getattr(sim, "feed", None)
    fed = feed is not None and bool(feed.fields)
    if fed:
        cols += ["gust_up_fps", "gust_east_fps"]
    loads_on = bool(getattr(sim, "loads_on", False))
    if loads_on:
        from aeroelastic_jsbsim.gusts.loads import load_output_names

        load_cols = list(load_output_names(sim.model))
        cols += load_cols
    nodes = [
        sim.link.node(p).get_double_value
        for p in (
            "position/h-sl-ft",
            "velocities/vt-fps",
            "aero/alpha-deg",
            "attitude/theta-deg",
            "attitude/phi-deg",
            "velocities/q-rad_sec",
            "velocities/p-rad_sec",
            "velocities/r-rad_sec",
            "forces/fbz-external-lbs",
            "moments/m-external-lbsft",
            "velocities/mach",
            "aero/qbar-psf",
        )
    ]
    nodes += [sim.link.node(c.prop).get_double_value for c in controls.values()]
    if fed:
        nodes += [sim.link.node(f"atmosphere/total-wind-{a}-fps").get_double_value for a in ("down", "east")]
    get_time = f.get_sim_time
    n_sf, n_lab, nan = len(controls), len(labels), float("nan")

    def read() -> list[float]:
        """One frame's readings: time, the JSBSim properties, the ROM's condition, coupled."""
        c = getattr(sim, "rom_condition", None) if sim.coupled and not sim.rigid else None
        rom = (nan, nan) if c is None else (c.mach, c.qbar_psf)
        return [get_time(), *[g() for g in nodes], *rom, 1.0 if sim.coupled and not sim.rigid else 0.0]

    # where each column comes from: a reading (times a scale: 1, deg per rad, -1 for the gust
    # up) or an entry of the published vector [q | per station ax ay az nz | loads]
    d = units.DEG_PER_RAD
    n_st, n_q = len(st), len(sim.elastic_labels)
    i_sf = 13  # read(): time, 12 properties, the surfaces, the gust (fed), rom mach, rom qbar, coupled
    i_g = i_sf + n_sf
    n_read = i_g + (2 if fed else 0) + 3
    src = [("r", k, 1.0) for k in range(6)] + [("r", k, d) for k in (6, 7, 8)]
    src += [("r", i_sf + k, d) for k in range(n_sf)]
    src += [("p", n_q + 4 * k + 3, 1.0) for k in range(n_st)] + [
        ("p", n_q + 4 * k + 2, 1.0) for k in range(n_st)
    ]
    src += [("p", k, 1.0) for k in range(n_lab)]
    src += [("r", 9, 1.0), ("r", 10, 1.0), ("r", n_read - 1, 1.0), ("r", 11, 1.0), ("r", 12, 1.0)]
    src += [("r", n_read - 3, 1.0), ("r", n_read - 2, 1.0)]
    if fed:
        src += [("r", i_g, -1.0), ("r", i_g + 1, 1.0)]
    if loads_on:
        src += [("p", n_q + 4 * n_st + k, 1.0) for k in range(len(load_cols))]
    if len(src) != len(cols):
        raise AssertionError(f"{len(src)} column sources for {len(cols)} columns")
    dst_r = np.array([c for c, (kind, _, _) in enumerate(src) if kind == "r"], int)
    src_r = np.array([k for kind, k, _ in src if kind == "r"], int)
    scale_r = np.array([f for kind, _, f in src if kind == "r"])
    dst_p = np.array([c for c, (kind, _, _) in enumerate(src) if kind == "p"], int)
    src_p = np.array([k for kind, k, _ in src if kind == "p"], int)

    def rows(reads, published) -> np.ndarray:
        """The rows (n, columns) of n frames' ``read`` values and published vectors."""
        v = np.asarray(reads, float).reshape(-1, n_read)
        out = np.empty((v.shape[0], len(cols)))
        if v.shape[0]:
            out[:, dst_r] = v[:, src_r] * scale_r  # x 1 and x -1 are exact
            out[:, dst_p] = np.asarray(published, float).reshape(v.shape[0], -1)[:, src_p]
        return out

    return HistoryParts(cols, read, rows)
