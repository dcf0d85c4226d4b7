"""Manoeuvres and JSBSim scripts with the flexible aircraft.

ManeuverCase, run_maneuver, run_script, and the case format shared by the command line and
batch files (CASE_KEYS, case_from_values, load_batch).

Results are dataclasses (:class:`ManeuverResult`, :class:`ScriptResult`) with ``to_json()``.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import os
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import jsbsim
import numpy as np

from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, load_aircraft_dir, with_mass_case
from aeroelastic_jsbsim.coupling.disturbances import InputSignal, parse_input
from aeroelastic_jsbsim.coupling.logs import CsvLog, elastic_columns, history_columns, history_parts
from aeroelastic_jsbsim.coupling.realtime import LiveOptions, LiveSession, PacingReport
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation, SimulationDiverged
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.gusts.fields import GustSpec
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import script_aircraft_name
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimInputError, TrimResult
from aeroelastic_jsbsim.method.methods import AERO_METHODS

FIG3_INPUT = InputSignal("elevator", "doublet", amplitude_deg=2.0, start_s=2.5, period_s=5.0, ramp_s=0.1)
"""The paper's Fig. 3 input: horizontal-tail doublet +-2 deg, 5 s period, from 2.5 s, 0.1 s C2
ramps (the report's linear and exact references take the same input)."""


@dataclass
class ManeuverCase:
    """One manoeuvre run. Speeds: ``mach`` or ``kcas`` (kt); angles deg; gust ft/s, ft.

    ``gust``: the run's gusts (:class:`~aeroelastic_jsbsim.gusts.fields.GustSpec`: a 1-cosine
    gust, von Karman turbulence of an RMS or of a MIL-F-8785C severity at ``altitude_ft``),
    every one a field fed from Python (:mod:`~aeroelastic_jsbsim.gusts.feed`, the gust zones'
    force path with exact delays; JSBSim's rigid aircraft meets the same field at its
    aerodynamic reference point), turbulence band-limited by default at
    :func:`turbulence_band_limit_hz`. docs/method.md §11, docs/gusts.md.
    """

    aircraft_dir: str
    altitude_ft: float = 20000.0
    mach: float | None = 0.65
    kcas: float | None = None
    bank_deg: float = 0.0
    load_factor: float | None = None
    inputs: list[InputSignal] = field(default_factory=lambda: [FIG3_INPUT])
    duration_s: float = 15.0
    rigid: bool = False
    gust: GustSpec = field(default_factory=GustSpec)  # the run's gusts (none by default)
    csv: str | None = None
    output_dir: str | None = None
    divergence_bound: float = 50.0  # largest |elastic displacement| (model units, ft) before stopping
    all_elastic: bool = False  # log every elastic coordinate (default: the first 4)
    allow_mass_mismatch: bool = False  # run a model whose mass/CG/inertia differ from JSBSim's (warned)
    loads: bool = False  # section loads at the monitor stations in the CSV (loop_loads.py)
    aero: str = "ptransform"  # aerodynamic model: 'ptransform', 'roger', 'minimum-state' (aircraft.rom_at)
    lags: int | None = None  # lag roots of an RFA model (None: its default)
    mach_policy: str = "interpolate"  # the p-transform's Mach table: 'interpolate' or 'nearest'
    static_correction: bool = True  # the p-transform's 0 Hz correction (False: the paper's pure form)
    loops: tuple[str, ...] = ()  # FCS loops with a system file to engage (docs/ase.md)
    loop_gains: dict[str, float] = field(default_factory=dict)  # loop -> factor on its nominal gain
    frozen_rom: bool = False  # keep the ROM of the trim point (default: it follows Mach and qbar)
    mass_case: str = "default"  # the aircraft folder's mass case (its models and JSBSim loading)


ALPHA_RANGE_DEG = 10.0
"""|alpha - alpha_trim| (deg) beyond which a run warns that the linear ROM is used outside
the small-perturbation range it was built for."""


@dataclass
class ManeuverResult:
    """One manoeuvre's time history.

    ``columns`` (units in the names, see :func:`~.logs.history_columns`); ``csv`` the written
    file (or None); ``notes`` what the ROM build said; ``elastic_columns``,
    ``load_factor_columns``, ``acceleration_columns``: the columns of the elastic coordinates
    and of the aircraft folder's ``[outputs]`` stations (n_z, vertical acceleration);
    ``warnings`` the limits reached (surface saturation, Mach outside the model table, alpha
    beyond :data:`ALPHA_RANGE_DEG` of trim); ``minimum``/``maximum`` each column's extremes
    and ``frames`` the row count, kept as the run goes.

    The history is streamed to the CSV, not kept in memory, so a run's memory does not grow
    with its duration: ``history`` reads it back from the CSV when asked (or is the
    in-memory array of a run without a CSV file).
    """

    trim: TrimResult
    columns: list[str]
    csv: Path | None
    notes: list[str]
    elastic_columns: list[str]
    load_factor_columns: list[str]
    acceleration_columns: list[str]
    minimum: np.ndarray
    maximum: np.ndarray
    frames: int
    warnings: list[str] = field(default_factory=list)
    pacing: PacingReport | None = None  # a real-time run's pacing (coupling/realtime.py)
    pilot_commands: list = field(default_factory=list)  # pilot_input.AppliedCommand, in order
    kept: np.ndarray | None = field(default=None, repr=False)

    @property
    def history(self) -> np.ndarray:
        """The time history (frames, columns): the CSV read back, or the kept array."""
        if self.kept is None:
            if self.csv is None:
                raise ValueError("no history: the run wrote it to standard output")
            self.kept = np.loadtxt(self.csv, delimiter=",", skiprows=1, ndmin=2)
        return self.kept

    def column(self, name: str) -> np.ndarray:
        """One column of the history.

        Parameters
        ----------
        name : str
            The column (``nz_pilot_g``, ``q_deg_s``, ...; ``columns``).

        Returns
        -------
        numpy.ndarray, shape (frames,)
            Its values, in the unit its name carries.
        """
        return self.history[:, self.columns.index(name)]

    def peaks(self) -> dict[str, float]:
        """Max |value| of each column but time (from the extremes kept as the run went).

        Returns
        -------
        dict of str to float
            Column -> max(|minimum|, |maximum|), in the column's units.
        """
        big = np.maximum(np.abs(self.minimum), np.abs(self.maximum))
        return {c: float(v) for c, v in zip(self.columns, big, strict=True) if c != "time_s"}

    def summary(self) -> dict[str, tuple[float, float]]:
        """(min, max) of the load factors of the ``[outputs]`` stations and of the pitch rate.

        Returns
        -------
        dict of str to (float, float)
            Column -> (min, max).
        """
        cols = [c for c in [*self.load_factor_columns, "q_deg_s"] if c in self.columns]
        idx = [self.columns.index(c) for c in cols]
        return {c: (float(self.minimum[j]), float(self.maximum[j])) for c, j in zip(cols, idx, strict=True)}

    def to_json(self) -> dict:
        """Trim, file, notes, warnings, columns, frame count and :meth:`summary` (not the history).

        Returns
        -------
        dict
            JSON-ready.
        """
        trim = dataclasses.asdict(self.trim)
        trim["throttle_norm"] = list(trim["throttle_norm"])
        return {
            "trim": trim,
            "csv": None if self.csv is None else str(self.csv),
            "notes": list(self.notes),
            "warnings": list(self.warnings),
            "columns": list(self.columns),
            "frames": int(self.frames),
            "summary": {c: {"min": lo, "max": hi} for c, (lo, hi) in self.summary().items()},
        }


class _Extremes:
    """Running min and max of each column, and the frame of the largest |alpha - trim|."""

    def __init__(self, n: int, alpha_col: int, alpha_trim_deg: float):
        self.lo = np.full(n, np.inf)
        self.hi = np.full(n, -np.inf)
        self.n = 0
        self.a, self.a0 = alpha_col, alpha_trim_deg
        self.worst = (0.0, 0.0, 0.0)  # (|d alpha|, alpha, t)

    def add(self, rows) -> None:
        """Take rows (n, columns), or one row."""
        r = np.atleast_2d(np.asarray(rows, float))
        if not r.shape[0]:
            return
        np.minimum(self.lo, r.min(axis=0), out=self.lo)
        np.maximum(self.hi, r.max(axis=0), out=self.hi)
        self.n += r.shape[0]
        da = np.abs(r[:, self.a] - self.a0)
        k = int(np.argmax(da))  # the first of the largest
        if da[k] > self.worst[0]:
            self.worst = (float(da[k]), float(r[k, self.a]), float(r[k, 0]))


def late_starts(case: ManeuverCase) -> list[str]:
    """Warnings for inputs (and a gust) that start at or after the run's end: they never act.

    Parameters
    ----------
    case : ManeuverCase
        The case (its inputs, gust and ``duration_s``).

    Returns
    -------
    list of str
        One warning per input (or gust) that never acts; empty when all do.

    Examples
    --------
    >>> late_starts(ManeuverCase("ac", duration_s=2.0))
    ['input elevator-doublet starts at 2.5 s, at or after the end of the run (duration_s 2 s): it never acts']
    """
    out = [
        f"input {s.channel}-{s.kind} starts at {s.start_s:g} s, at or after the end of the run "
        f"(duration_s {case.duration_s:g} s): it never acts"
        for s in case.inputs
        if s.start_s >= case.duration_s
    ]
    if case.gust.amplitude_fps != 0.0 and case.gust.start_s >= case.duration_s:
        out.append(
            f"the gust starts at {case.gust.start_s:g} s, at or after the end of the run "
            f"(duration_s {case.duration_s:g} s): it never acts"
        )
    return out


def run_maneuver(
    case: ManeuverCase, live: LiveOptions | None = None, announce: Callable[[str], None] | None = None
) -> ManeuverResult:
    """Trim, run ``duration_s`` with the inputs and disturbances, log every frame.

    Parameters
    ----------
    case : ManeuverCase
        ``case.csv`` is written to ``.partial`` as it goes and renamed at the end; a failing
        run leaves the partial file ending in ``# FAILED: ...`` and raises.
    live : LiveOptions, optional
        Real time, FlightGear output, pilot input (:mod:`~.coupling.realtime`); with
        ``realtime`` the CSV gains ``wall_s`` (the frame's start on the wall clock, s).
    announce : callable, optional
        Called with a line when the pilot input listens (before the run) and for warnings.

    Returns
    -------
    ManeuverResult

    Examples
    --------
    >>> res = run_maneuver(ManeuverCase("aircraft/flex737", duration_s=5.0))  # doctest: +SKIP
    >>> res.summary()["nz_cg_g"]  # doctest: +SKIP
    """
    sim, session = trimmed_simulation(case, live=live, announce=announce)
    try:
        return run_on(sim, case, session=session)
    except BaseException:
        if session is not None:
            session.close()
        raise
    finally:
        sim.close()


SIMULATION_FIELDS = (
    "aircraft_dir",
    "altitude_ft",
    "mach",
    "kcas",
    "bank_deg",
    "load_factor",
    "rigid",
    "output_dir",
    "divergence_bound",
    "allow_mass_mismatch",
    "loads",
    "aero",
    "lags",
    "mach_policy",
    "static_correction",
    "frozen_rom",
    "loops",
    "mass_case",
)
"""The :class:`ManeuverCase` fields that make its trimmed :class:`~.FlexibleSimulation` (with
its loop gains, :func:`simulation_key`); the others (inputs, gusts, duration, log) are run on
it by :func:`run_on`."""


def simulation_key(case: ManeuverCase) -> tuple:
    """The flight condition and set-up of a case: cases with equal keys share one simulation.

    Cases with equal keys can share one trimmed simulation
    (:meth:`~.FlexibleSimulation.reset_to_trim` between them): the fields of
    :data:`SIMULATION_FIELDS` and the loop gains.

    Parameters
    ----------
    case : ManeuverCase
        The case.

    Returns
    -------
    tuple
        Hashable; equal for cases that differ only in what :func:`run_on` runs (inputs,
        gusts, duration, log).

    Examples
    --------
    >>> simulation_key(ManeuverCase("ac", duration_s=2.0)) == simulation_key(ManeuverCase("ac"))
    True
    >>> simulation_key(ManeuverCase("ac", mach=0.7)) == simulation_key(ManeuverCase("ac", mach=0.6))
    False
    """
    return (*(getattr(case, f) for f in SIMULATION_FIELDS), tuple(sorted(case.loop_gains.items())))


def trimmed_simulation(
    case: ManeuverCase,
    config=None,
    live: LiveOptions | None = None,
    announce: Callable[[str], None] | None = None,
) -> tuple[FlexibleSimulation, LiveSession | None]:
    """The case's :class:`~.FlexibleSimulation`, trimmed and attached, and its live session.

    Parameters
    ----------
    case : ManeuverCase
        The case (its :data:`SIMULATION_FIELDS`).
    config : AircraftConfig, optional
        The case's aircraft folder already read (default: read ``aircraft_dir``).
    live : LiveOptions, optional
        Real time, FlightGear, pilot input (:func:`run_maneuver`).
    announce : callable, optional
        As :func:`run_maneuver`'s.

    Returns
    -------
    tuple
        The simulation and the :class:`~aeroelastic_jsbsim.coupling.realtime.LiveSession`
        (None without ``live``); the caller closes both.
    """
    cfg = with_mass_case(config or load_aircraft_dir(case.aircraft_dir), case.mass_case)
    unknown = sorted({s.channel for s in case.inputs} - {k for k, c in cfg.controls.items() if c.command})
    if unknown:
        raise AircraftConfigError(
            f"input channel(s) {unknown} are not controls with a command_property in {cfg.folder.name}'s TOML"
        )
    sim = FlexibleSimulation(
        cfg,
        rigid=case.rigid,
        output_dir=case.output_dir,
        publish_every=0,
        divergence_bound=case.divergence_bound,
        allow_mass_mismatch=case.allow_mass_mismatch,
        aero=case.aero,
        n_lags=case.lags,
        mach_policy=case.mach_policy,
        loads=case.loads,
        static_correction=case.static_correction,
        loops=tuple(case.loops) + tuple(k for k in case.loop_gains if k not in case.loops),
        loop_gains=case.loop_gains,
        rom_schedule=not case.frozen_rom,
        keep_network_outputs=bool(live and live.keep_aircraft_outputs),
    )
    session = None
    try:
        if live is not None:
            session = LiveSession(sim, live, sim.aircraft.aircraft_path, announce)
        sim.trim(
            case.altitude_ft,
            mach=case.mach if case.kcas is None else None,
            kcas=case.kcas,
            bank_deg=case.bank_deg,
            load_factor=case.load_factor,
        )
    except Exception:
        if session is not None:
            session.close()
        sim.close()
        raise
    return sim, session


def run_on(
    sim: FlexibleSimulation,
    case: ManeuverCase,
    timings: dict | None = None,
    session: LiveSession | None = None,
) -> ManeuverResult:
    """Run a case on a trimmed simulation of its condition: inputs, disturbances, frames, the log.

    The simulation is :func:`trimmed_simulation`'s (of an equal :func:`simulation_key`); the
    run is ``duration_s`` of frames. The simulation is left at the end of the run (reset it
    with :meth:`~.FlexibleSimulation.reset_to_trim` for the next case).

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed and attached for the case's condition (:func:`trimmed_simulation`).
    case : ManeuverCase
        The case; ``case.csv`` is written to ``.partial`` as it goes and renamed at the end
        (as :func:`run_maneuver`).
    timings : dict, optional
        Receives ``gust_forces_s`` (the fed gust's precomputation) and ``frames_s`` (the
        frame loop with the rows), in s.
    session : LiveSession, optional
        The live session of :func:`trimmed_simulation`, started here and closed at the end of
        the run.

    Returns
    -------
    ManeuverResult
        The log's extremes, warnings and the CSV written.

    Examples
    --------
    >>> case = ManeuverCase("aircraft/flex737", duration_s=5.0)  # doctest: +SKIP
    >>> sim, session = trimmed_simulation(case)  # doctest: +SKIP
    >>> res = run_on(sim, case, session=session)  # doctest: +SKIP
    """
    t0 = time.perf_counter()
    cfg = sim.config
    res = sim.trim_result
    log = None
    try:
        sim.set_inputs(case.inputs)
        warnings = list(sim.warnings) + sim.input_saturation(case.duration_s) + late_starts(case)
        fields, notes = case_gust_fields(case, sim)
        sim.notes.extend(notes)
        sim.set_gust_field(fields)
        t1 = time.perf_counter()
        parts = history_parts(sim, None if case.all_elastic else 4)
        cols, read = parts.columns, parts.read
        paced = session is not None and session.pacer is not None
        if paced:
            cols = [*cols, "wall_s"]
        log = CsvLog(case.csv, cols) if case.csv else None
        keep = [] if log is None or log.path is None else None  # no file to read it back from
        ext = _Extremes(len(cols), cols.index("alpha_deg"), float(np.degrees(res.alpha_rad)))
        reads, walls = [read()], [session.wall_s] if paced else []

        def emit(published, times_s) -> None:
            """The rows of the frames read so far: logged up to the first diverged one."""
            rows = parts.rows(reads, published)
            if paced:
                rows = np.hstack([rows, np.array(walls)[:, None]])
            reads.clear()
            walls.clear()
            bad = sim.divergence(published, times_s)
            if bad is not None:
                rows = rows[: bad[0]]
            ext.add(rows)
            if log:
                log.rows(rows)
            if keep is not None:
                keep.append(rows)
            if bad is not None:
                raise SimulationDiverged(bad[1])

        # the row before the first frame: the published vector of the attach (or reset);
        # then the published vector of every frame, recorded by the frame and evaluated a
        # chunk at a time (FlexibleSimulation.record_frames), the divergence checked per chunk
        emit(sim.published[None, :], np.array([sim.time_s]))
        chunk = max(1, sim.evaluate_every)
        sim.record_frames(chunk)
        if session is not None:
            session.start()
        n = 0
        while sim.time_s < case.duration_s - 1e-9:
            if session is not None:
                session.before_frame()
            try:
                sim.step()
            except Exception:
                pub, t = sim.take_recorded()  # the frames before it (an earlier divergence first)
                emit(pub[: len(reads)], t[: len(reads)])
                raise
            reads.append(read())
            if paced:
                walls.append(session.wall_s)
            n += 1
            if n == chunk:
                emit(*sim.take_recorded())
                n = 0
        emit(*sim.take_recorded())
        sim.record_frames(0)
        pacing = session.close() if session is not None else None
        commands = list(session.pilot.applied) if session is not None and session.pilot else []
        session = None
        path = log.finish() if log else None
        warnings += [w for w in sim.warnings if w not in warnings]  # found during the run (schedule)
        if sim.schedule is not None:
            sim.notes.append(sim.schedule.summary())
        if timings is not None:
            timings.update(gust_forces_s=t1 - t0, frames_s=time.perf_counter() - t1)
        da, alpha, t_a = ext.worst
        if da > ALPHA_RANGE_DEG:
            warnings.append(
                f"alpha reaches {alpha:.1f} deg at t = {t_a:.2f} s, "
                f"{alpha - np.degrees(res.alpha_rad):+.1f} deg from trim: the linear ROM is outside its "
                "small-perturbation range"
            )
        return ManeuverResult(
            trim=res,
            columns=cols,
            csv=path,
            notes=list(sim.notes),
            elastic_columns=[c for c in elastic_columns(sim.elastic_labels) if c in cols],
            load_factor_columns=[f"nz_{s}_g" for s in cfg.load_factor_stations],
            acceleration_columns=[f"az_{s}_ft_s2" for s in cfg.acceleration_stations],
            minimum=ext.lo,
            maximum=ext.hi,
            frames=ext.n,
            warnings=warnings,
            pacing=pacing,
            pilot_commands=commands,
            kept=None if keep is None else np.vstack(keep),
        )
    except Exception as exc:
        if log:
            log.fail(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        raise


def turbulence_band_limit_hz(sim: FlexibleSimulation) -> float:
    """Default band limit of fed turbulence (Hz).

    The lower of the frame's Nyquist frequency and the top of the model's GAF table,
    f = k_max U / (2 pi b). Above k_max the ROM's gust forces are extrapolated, and its lag-free
    gust columns pass the gust-rate spectrum (rising as f^(1/3) for von Karman) straight to the
    station accelerations; the turbulence above it carries under 1 % of the gust variance
    (flex737).

    Parameters
    ----------
    sim : FlexibleSimulation
        Attached (its ROM, frame interval and true airspeed).

    Returns
    -------
    float
        The band limit (Hz).
    """
    lv = 1.0 if sim.config.units == "US" else 0.3048
    u_model = sim.trim_point.vtrue_fps * lv
    f_table = float(np.max(sim.model.k)) * u_model / (2.0 * np.pi * float(sim.model.ref_length))
    return min(0.5 / sim.link.dt_s, f_table)


def case_gust_fields(case: ManeuverCase, sim: FlexibleSimulation) -> tuple[dict, list[str]]:
    """The gust fields of a case, and notes saying what was synthesised.

    The fields are :meth:`~aeroelastic_jsbsim.gusts.fields.GustSpec.fields`, field x = 0 at
    the gust reference point now; the turbulence record is sampled at a quarter of a frame's
    flight, band-limited by default at :func:`turbulence_band_limit_hz`, with the severity's
    intensity at the case altitude. ``docs/method.md §11``.

    Parameters
    ----------
    case : ManeuverCase
        The case (its ``gust``, ``duration_s`` and ``altitude_ft``).
    sim : FlexibleSimulation
        The trimmed simulation (its true airspeed, time and frame time step).

    Returns
    -------
    fields : dict
        Axis ('w', 'v') -> :class:`~aeroelastic_jsbsim.gusts.fields.GustField` (ft, ft/s).
    notes : list of str
        What was synthesised.
    """
    u = sim.trim_point.vtrue_fps
    return case.gust.fields(
        u,
        sim.time_s,
        case.duration_s,
        u * sim.link.dt_s / 4.0,
        case.altitude_ft,
        turbulence_band_limit_hz(sim),
    )


COUPLING_MIN_KCAS = 100.0
"""Calibrated airspeed (kt) below which :func:`run_script` keeps the aircraft rigid: the
ROMs are built for flight (the lowest Mach of flex737's table is 0.3); on the ground or at
taxi speeds the p-transform at V ~ 0 is meaningless (docs/howto/jsbsim-script.md)."""


@dataclass(frozen=True)
class ScriptResult:
    """A JSBSim script run.

    When the coupling attached (s, or None), start and end times (s), the final state (ft, deg,
    ft/s), the CSV written (or None), the airspeed above which the coupling may attach (kt) and the
    warnings.
    """

    script: str
    rigid: bool
    attached_at_s: float | None
    end_time_s: float
    start_time_s: float
    altitude_ft: float
    theta_deg: float
    phi_deg: float
    psi_deg: float
    vtrue_fps: float
    latitude_deg: float
    longitude_deg: float
    csv: str | None
    notes: tuple[str, ...]
    couple_above_kcas: float = 100.0
    warnings: tuple[str, ...] = ()
    pacing: dict | None = None  # a real-time run's PacingReport.to_json()
    schedule: dict | None = None  # the ROM schedule: switches, Mach and altitude ranges once coupled

    def to_json(self) -> dict:
        """Every field, JSON-ready (``run --json``).

        Returns
        -------
        dict
            The fields by name.
        """
        out = dataclasses.asdict(self)
        out["notes"] = list(self.notes)
        out["warnings"] = list(self.warnings)
        return out


MAX_DURATION_S = 36000.0
"""Longest simulated time of a run (s): ``duration_s``'s upper limit and a script's end time."""

MAX_FRAMES = 36000 * 120
"""Most frames of a run (10 h at JSBSim's default 120 Hz): a script's ``(end - start) / dt``."""


def check_script_limits(script: str | os.PathLike) -> None:
    """Refuse, before running, a script whose end time or frame count is beyond the limits.

    Parameters
    ----------
    script : path
        The JSBSim script.

    Raises
    ------
    ValueError
        Naming the script, the value and the limit (:data:`MAX_DURATION_S`, :data:`MAX_FRAMES`).
    """
    from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import script_run

    r = script_run(script)
    if r.end_s > MAX_DURATION_S:
        raise InputError(
            f"script {Path(script).name}: <run end={r.end_s:g}> is beyond the limit of {MAX_DURATION_S:g} s "
            "of simulated time"
        )
    if r.frames > MAX_FRAMES:
        raise InputError(
            f"script {Path(script).name}: <run> asks for {r.frames:.3g} frames (dt {r.dt_s:g} s), beyond the "
            f"limit of {MAX_FRAMES:,} frames"
        )


def run_script(
    script: str | os.PathLike,
    aircraft_dir: str | os.PathLike,
    rigid: bool = False,
    csv: str | os.PathLike | None = None,
    output_dir: str | os.PathLike | None = None,
    progress: Callable[[float], None] | None = None,
    couple_above_kcas: float = COUPLING_MIN_KCAS,
    all_elastic: bool = False,
    allow_mass_mismatch: bool = False,
    static_correction: bool = True,
    live: LiveOptions | None = None,
    announce: Callable[[str], None] | None = None,
    frozen_rom: bool = False,
) -> ScriptResult:
    """Run a JSBSim script with the flexible model attached to its aircraft.

    Events, ``<output>`` directives and conditions run as in JSBSim (the ``aeroelastic/``
    properties are declared in the augmented aircraft, so outputs can log them). The coupling is
    attached at the first frame where (1) the script's trim has completed
    (``simulation/trim-completed``; scripts trim in an event; a script without
    ``do_simple_trim`` needs no trim), (2) no gear carries weight (``gear/wow`` 0) and
    (3) the calibrated airspeed is at least ``couple_above_kcas`` (kt, default
    :data:`COUPLING_MIN_KCAS`). Before that the aircraft is rigid (ground phases, take-off
    roll); once attached the coupling stays on. A gust the script commands (JSBSim's
    cosine gust, turbulence, ``atmosphere/gust-*-fps``) acts on JSBSim's rigid aircraft at
    once and reaches the gust zones at their delays
    (:meth:`~.FlexibleSimulation.take_jsbsim_gusts`). The CSV's ``coupled`` column and the
    returned ``attached_at_s`` (None: never) say when it started. ``progress(t_s)`` is called
    every 1200 frames. At the attach the model's rigid-body properties are checked against
    JSBSim's (:func:`~.mass_check.check_mass`; ``allow_mass_mismatch`` makes a mismatch a warning).
    ``static_correction`` False: the p-transform's pure form (docs/method.md §10).
    Once attached the ROM follows Mach and qbar (:mod:`~.coupling.schedule`; ``frozen_rom``: the
    ROM of the attach point). ``live``: real time, FlightGear, pilot input as in
    :func:`run_maneuver` (``wall_s`` in the CSV when paced).

    Parameters
    ----------
    script : str or path-like
        The JSBSim script (.xml).
    aircraft_dir : str or path-like
        The aircraft folder, or a built-in aircraft's name; its JSBSim aircraft must be the
        script's.
    rigid : bool
        Never attach the coupling.
    csv : str or path-like, optional
        The CSV time history to write (``-``: stdout).
    output_dir : str or path-like, optional
        Folder for JSBSim's own ``<output>`` files.
    progress : callable, optional
        ``progress(t_s)`` is called every 1200 frames.
    couple_above_kcas : float
        Calibrated airspeed (kt) from which the coupling may attach (default
        :data:`COUPLING_MIN_KCAS`).
    all_elastic : bool
        Log every elastic coordinate (default the first 4).
    allow_mass_mismatch : bool
        Make a rigid-body mismatch with JSBSim a warning instead of an error.
    static_correction : bool
        The p-transform's static correction (False: its pure form, docs/method.md §10).
    live : LiveOptions, optional
        Real time, FlightGear output, pilot input, as in :func:`run_maneuver`.
    announce : callable, optional
        Called with a line when the pilot input listens, and for each warning of the live session.
    frozen_rom : bool
        Keep the ROM of the attach point (default: it follows Mach and qbar).

    Returns
    -------
    ScriptResult
        When the coupling attached (``attached_at_s``, None: never), the final state, the CSV.

    Examples
    --------
    >>> out = run_script("737_cruise.xml", "flex737")  # doctest: +SKIP
    >>> out.attached_at_s  # doctest: +SKIP
    """
    cfg = load_aircraft_dir(aircraft_dir)
    name = script_aircraft_name(script)
    if name != cfg.jsbsim_aircraft:
        raise AircraftConfigError(
            f"script {Path(script).name} uses aircraft {name!r}; "
            f"{cfg.folder.name} is built on {cfg.jsbsim_aircraft!r}"
        )
    check_script_limits(script)
    trims = "do_simple_trim" in Path(script).read_text()
    sim = FlexibleSimulation(
        cfg,
        rigid=rigid,
        script=script,
        output_dir=output_dir,
        publish_every=1,
        evaluate_every=1,
        allow_mass_mismatch=allow_mass_mismatch,
        static_correction=static_correction,
        rom_schedule=not frozen_rom,
        keep_network_outputs=bool(live and live.keep_aircraft_outputs),
    )
    f = sim.link.fdm
    session = None
    done = sim.link.node("simulation/trim-completed").get_double_value
    wow = sim.link.node("gear/wow").get_double_value
    vc = sim.link.node("velocities/vc-kts").get_double_value
    log = None
    attached_at = None
    pacing = None
    coupled_range = None  # (Mach min, max, altitude min, max) once coupled
    try:
        if live is not None:
            session = LiveSession(sim, live, sim.aircraft.aircraft_path, announce)
        cols, row = history_columns(sim, None if all_elastic else 4)
        if session is not None and session.pacer is not None:
            cols, frame_row = [*cols, "wall_s"], row

            def row():
                return [*frame_row(), session.wall_s]

        log = CsvLog(csv, cols) if csv else None
        end = f.get_property_value("simulation/sim-time-sec")
        mach, alt = sim.link.node("velocities/mach"), sim.link.node("position/h-sl-ft")
        if session is not None:
            session.start()
        while True:
            if session is not None:
                session.before_frame()
            try:
                going = sim.step()
            except jsbsim.BaseError as exc:  # JSBSim's own exceptions (e.g. LogExceptionError)
                msg = f"JSBSim stopped {Path(script).name} at t = {sim.time_s:.3f} s: {exc}"
                raise JSBSimInputError(msg) from None
            if not going:
                break
            if (
                not rigid
                and not sim.coupled
                and (done() > 0.5 or not trims)
                and wow() < 0.5
                and vc() >= couple_above_kcas
            ):
                sim.attach()
                sim.take_jsbsim_gusts()  # the script's own gusts reach the zones at their delays
                attached_at = sim.time_s
                sim.notes.append(f"coupling attached at t = {attached_at:.3f} s, {vc():.1f} KCAS")
            if sim.coupled:
                m, h = mach.get_double_value(), alt.get_double_value()
                c = coupled_range or (m, m, h, h)
                coupled_range = (min(c[0], m), max(c[1], m), min(c[2], h), max(c[3], h))
            if log:
                log.row(row())
            if progress and sim.frame_count % 1200 == 0:
                progress(sim.time_s)
        if session is not None:
            rep = session.close()
            session = None
            pacing = rep.to_json() if rep is not None else None
        path = log.finish() if log else None
    except Exception as exc:
        if session is not None:
            session.close()
        if log:
            log.fail(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        sim.close()
        raise
    schedule = None
    if sim.schedule is not None:
        sch = sim.schedule
        sim.notes.append(sch.summary())
        schedule = {
            "switches": len(sch.switches),
            "mach_range": list(coupled_range[:2]) if coupled_range else None,
            "altitude_ft_range": list(coupled_range[2:]) if coupled_range else None,
            "rom_mach_range": [min(s.new.mach for s in sch.switches), max(s.new.mach for s in sch.switches)]
            if sch.switches
            else None,
            "max_mach_distance": sch.max_mach_error,
            "max_qbar_distance": sch.max_qbar_error,
        }
    out = ScriptResult(
        script=str(script),
        rigid=rigid,
        attached_at_s=attached_at,
        end_time_s=sim.time_s,
        start_time_s=end,
        altitude_ft=f["position/h-sl-ft"],
        theta_deg=f["attitude/theta-deg"],
        phi_deg=f["attitude/phi-deg"],
        psi_deg=f["attitude/psi-deg"],
        vtrue_fps=f["velocities/vt-fps"],
        latitude_deg=f["position/lat-geod-deg"],
        longitude_deg=f["position/long-gc-deg"],
        csv=str(path) if path else None,
        notes=tuple(sim.notes),
        couple_above_kcas=couple_above_kcas,
        warnings=tuple(sim.warnings),
        pacing=pacing,
        schedule=schedule,
    )
    sim.close()
    return out


# ---------------------------------------------------------------------------------------
# The case format: one table of keys, limits and units for the command line and batches
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CaseKey:
    """One manoeuvre setting: its batch key, the case field it sets, type, limits, unit, default.

    The batch key is the command-line option without ``--``, with ``_``; the field is the
    :class:`ManeuverCase` field it sets (``gust.<name>``: a field of its
    :class:`~aeroelastic_jsbsim.gusts.fields.GustSpec`).
    """

    key: str
    field: str
    kind: type
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""
    help: str = ""

    def describe_range(self) -> str:
        """The accepted range in words (``"> 0 and <= 5"``, ``"true or false"``).

        Returns
        -------
        str
            The range.
        """
        if self.kind is bool:
            return "true or false"
        lo = "" if self.lo is None else f"{'>' if self.lo_open else '>='} {self.lo:g}"
        hi = "" if self.hi is None else f"{'<' if self.hi_open else '<='} {self.hi:g}"
        return " and ".join(x for x in (lo, hi) if x) or "finite"

    def check(self, value):
        """The value converted to ``kind``.

        Parameters
        ----------
        value : object
            The value from a batch file or the command line.

        Returns
        -------
        object
            The value, converted (an integer-valued float to int for an int key).

        Raises
        ------
        ValueError
            The type or the range is wrong (without the key: the caller names it).
        """
        if self.kind is bool:
            if not isinstance(value, bool):
                raise InputError(f"expected true or false, got {value!r}")
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"expected a number, got {value!r}")
        if self.kind is int and not float(value).is_integer():
            raise InputError(f"expected an integer, got {value!r}")
        v = self.kind(value) if math.isfinite(value) else float(value)
        bad = not math.isfinite(v)
        if self.lo is not None:
            bad |= v <= self.lo if self.lo_open else v < self.lo
        if self.hi is not None:
            bad |= v >= self.hi if self.hi_open else v > self.hi
        if bad:
            raise InputError(f"{value!r} is out of range: must be {self.describe_range()}")
        return v


_K = CaseKey
CASE_KEYS: dict[str, CaseKey] = {
    k.key: k
    for k in (
        _K(
            "altitude_ft",
            "altitude_ft",
            float,
            -1000.0,
            100000.0,
            unit="ft",
            help="trim altitude above sea level",
        ),
        _K("mach", "mach", float, 0.0, 5.0, lo_open=True, help="trim Mach number (or kcas)"),
        _K("kcas", "kcas", float, 0.0, 1000.0, lo_open=True, unit="kt", help="trim calibrated airspeed"),
        _K("bank_deg", "bank_deg", float, -80.0, 80.0, unit="deg", help="bank of a steady turn (0: level)"),
        _K(
            "load_factor",
            "load_factor",
            float,
            0.0,
            9.0,
            lo_open=True,
            unit="g",
            help="pull-up trim at this load factor (not with bank_deg)",
        ),
        _K(
            "duration_s",
            "duration_s",
            float,
            0.0,
            MAX_DURATION_S,
            lo_open=True,
            unit="s",
            help="simulated time",
        ),
        _K("rigid", "rigid", bool, help="JSBSim alone (no elastic increments)"),
        _K(
            "gust_fps",
            "gust.amplitude_fps",
            float,
            -300.0,
            300.0,
            unit="ft/s",
            help="1-cosine gust amplitude, upward (0: none)",
        ),
        _K(
            "gust_length_ft",
            "gust.gradient_ft",
            float,
            0.0,
            10000.0,
            lo_open=True,
            unit="ft",
            help="gust gradient length H",
        ),
        _K("gust_start_s", "gust.start_s", float, 0.0, unit="s", help="time the gust front reaches the nose"),
        _K(
            "gust_lateral",
            "gust.lateral",
            bool,
            help="the gust is lateral (else vertical; needs lateral gust zones, docs/gusts.md)",
        ),
        _K(
            "turbulence",
            "gust.turbulence_severity",
            int,
            0,
            7,
            help="von Karman turbulence of this MIL-F-8785C severity 1-7 at the trim altitude (0: off)",
        ),
        _K("seed", "gust.seed", int, 0, 2**31 - 1, help="turbulence random seed"),
        _K(
            "von_karman_sigma_fps",
            "gust.von_karman_sigma_fps",
            float,
            0.0,
            300.0,
            unit="ft/s",
            help="RMS of vertical von Karman turbulence (L = 2500 ft) fed from Python, from seed (0: none)",
        ),
        _K(
            "von_karman_max_hz",
            "gust.max_hz",
            float,
            0.0,
            lo_open=True,
            unit="Hz",
            help="band limit of the fed turbulence (default: the GAF table's k_max, at most the Nyquist)",
        ),
        _K(
            "divergence_bound",
            "divergence_bound",
            float,
            0.0,
            lo_open=True,
            unit="ft",
            help="stop when an elastic displacement exceeds this",
        ),
        _K("all_elastic", "all_elastic", bool, help="log every elastic coordinate (else the first 4)"),
        _K("loads", "loads", bool, help="log the section loads at the model's monitor stations"),
        _K(
            "frozen_rom",
            "frozen_rom",
            bool,
            help="keep the ROM of the trim point all run (default: the ROM follows Mach and qbar)",
        ),
        _K(
            "allow_mass_mismatch",
            "allow_mass_mismatch",
            bool,
            help="run although the model's mass, CG or inertia differ from JSBSim's by > 2 % (warned)",
        ),
        _K("lags", "lags", int, 1, 64, help="lag roots of an RFA aero model (default: the method's)"),
        _K(
            "static_correction",
            "static_correction",
            bool,
            help="the p-transform's 0 Hz correction (default true; false: the paper's pure form)",
        ),
    )
}
"""Batch keys (also the command-line options, ``--altitude-ft`` for ``altitude_ft``) and
their limits; ``name``, ``input`` (a list of input specs) and ``aero`` (one of
:data:`~.methods.AERO_METHODS`) are the other batch keys."""

BATCH_KEYS = ("name", "input", "aero", "loop", "loop_gain", *CASE_KEYS)


def option_type(key: str) -> Callable[[str], float]:
    """An argparse ``type`` that checks the option against :data:`CASE_KEYS`.

    Parameters
    ----------
    key : str
        The case key (``altitude_ft``).

    Returns
    -------
    callable
        str -> the checked value; raises ``argparse.ArgumentTypeError`` naming the range.
    """
    import argparse

    spec = CASE_KEYS[key]

    def parse(text: str):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        try:
            return spec.check(int(v) if spec.kind is int and v.is_integer() else v)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = spec.kind.__name__
    return parse


def _parse_inputs(value) -> list[InputSignal]:
    if isinstance(value, str):
        raise InputError(f"'input' must be a list of input specs, e.g. [{value!r}], not a string")
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(f"'input' must be a list of input spec strings, got {value!r}")
    return [parse_input(v) for v in value]


def parse_loop_gains(items) -> dict[str, float]:
    """``["NAME=FACTOR", ...]`` -> {NAME: FACTOR} (``maneuver --loop-gain``).

    Parameters
    ----------
    items : iterable of str
        ``NAME=FACTOR`` items: a loop of the aircraft TOML and its gain factor.

    Returns
    -------
    dict of str to float
        Loop name -> gain factor.

    Raises
    ------
    InputError
        Naming the bad item (no ``=``, no name, or a factor that is not a finite number).

    Examples
    --------
    >>> parse_loop_gains(["pitch_sas=1.1", "yaw_damper=0"])
    {'pitch_sas': 1.1, 'yaw_damper': 0.0}
    """
    out = {}
    for it in items:
        name, sep, val = str(it).partition("=")
        try:
            factor = float(val)
        except ValueError:
            factor = float("nan")
        if not sep or not name or not np.isfinite(factor):
            raise InputError(f"loop gain {it!r}: expected NAME=FACTOR (e.g. pitch_sas=1.1)")
        out[name] = factor
    return out


def case_from_values(
    values: dict, aircraft_dir: str, csv: str | None = None, output_dir: str | None = None
) -> ManeuverCase:
    """A validated :class:`ManeuverCase` from batch keys.

    Parameters
    ----------
    values : dict
        Batch keys -> values (``input`` a list of specs or of :class:`~.InputSignal`).
    aircraft_dir : str
        The aircraft folder or built-in name.
    csv : str, optional
        The case's CSV.
    output_dir : str, optional
        Folder for JSBSim's own output files.

    Returns
    -------
    ManeuverCase
        The case.

    Raises
    ------
    ValueError
        A key unknown, of the wrong type or out of range (the message names it).
    """
    kw: dict = {}
    for key, v in values.items():
        if key in ("name",):
            continue
        if key == "input":
            if v is None:
                continue
            kw["inputs"] = v if v and isinstance(v[0], InputSignal) else _parse_inputs(v)
            continue
        if key == "loop":
            kw["loops"] = tuple(str(x) for x in ([v] if isinstance(v, str) else v))
            continue
        if key == "loop_gain":
            kw["loop_gains"] = parse_loop_gains([v] if isinstance(v, str) else v)
            continue
        if key == "aero":
            if v not in AERO_METHODS:
                raise InputError(f"aero: must be one of {', '.join(AERO_METHODS)}, got {v!r}")
            kw["aero"] = v
            continue
        spec = CASE_KEYS.get(key)
        if spec is None:
            near = difflib.get_close_matches(key, BATCH_KEYS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise InputError(f"unknown key {key!r}{hint}; expected one of {', '.join(BATCH_KEYS)}")
        if v is None and key in ("mach", "kcas", "load_factor", "lags"):
            kw[spec.field] = None
            continue
        try:
            kw[spec.field] = spec.check(v)
        except ValueError as exc:
            raise InputError(f"{key}: {exc}") from None
    gust = {f[len("gust.") :]: kw.pop(f) for f in [k for k in kw if k.startswith("gust.")]}
    if gust:
        kw["gust"] = GustSpec(**gust)
    if kw.get("mach") is not None and kw.get("kcas") is not None:
        raise InputError("give mach or kcas, not both")
    if kw.get("kcas") is not None:
        kw["mach"] = None
    if kw.get("lags") is not None and kw.get("aero", "ptransform") == "ptransform":
        raise InputError("lags: apply to aero roger or minimum-state, not the p-transform")
    if kw.get("static_correction") is False and kw.get("aero", "ptransform") != "ptransform":
        raise InputError(
            "static_correction: false applies to aero ptransform (an RFA has no static correction)"
        )
    if kw.get("load_factor") is not None and kw.get("bank_deg", 0.0) != 0.0:
        raise InputError(
            "give load_factor (a pull-up) or bank_deg (a steady turn, load factor 1/cos(bank)), not both"
        )
    return ManeuverCase(aircraft_dir=str(aircraft_dir), csv=csv, output_dir=output_dir, **kw)


_NAME_OK = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*\Z")
MAX_NAME_LENGTH = 100
"""Longest case name: NAME.csv, its temporary and record names must fit a file name (255 bytes)."""


def load_batch(
    path: str | os.PathLike,
    aircraft_dir: str,
    out_dir: str | os.PathLike,
    defaults: dict | None = None,
    output_dir: str | None = None,
) -> list[tuple[str, ManeuverCase]]:
    """Read and validate a batch file before anything runs.

    Parameters
    ----------
    path : path
        JSON: a list of case objects, or ``{"defaults": {...}, "cases": [...]}``. Keys
        ``BATCH_KEYS`` (docs/reference/batch-cases.md); ``name`` defaults to ``case001``, ...
    aircraft_dir : str
        The aircraft folder (the same for every case).
    out_dir : path
        Output folder: case ``NAME`` writes ``out_dir/NAME.csv``.
    defaults : dict, optional
        Batch keys applied to every case under the file's own ``defaults`` and the case's
        keys (the command-line options).
    output_dir : str, optional
        JSBSim's output folder for every case.

    Returns
    -------
    list of (name, ManeuverCase)

    Raises
    ------
    ValueError
        Every problem found, in one line: the file, then each case by index (from 1) and
        name with what is wrong (unknown keys, types, ranges, input specs, duplicate names).
    """
    p = Path(path)
    spec = _read_json(p, "--batch")
    file_defaults: dict = {}
    if isinstance(spec, dict):
        if not spec:
            raise InputError(f'{p}: empty object; expected a list of cases or {{"cases": [...]}}')
        extra = sorted(set(spec) - {"cases", "defaults"})
        if extra or "cases" not in spec:
            raise InputError(
                f"{p}: an object needs a 'cases' list (and optional 'defaults'); unexpected keys {extra}"
                if extra
                else f"{p}: no 'cases' list"
            )
        file_defaults = spec.get("defaults", {})
        if not isinstance(file_defaults, dict):
            raise InputError(f"{p}: 'defaults' must be an object of case keys")
        spec = spec["cases"]
    if not isinstance(spec, list):
        raise InputError(f"{p}: expected a list of case objects, got {type(spec).__name__}")
    if not spec:
        raise InputError(f"{p}: the case list is empty")
    base = {**(defaults or {}), **file_defaults}
    if "name" in file_defaults:
        raise InputError(f"{p}: 'defaults' cannot set 'name'")
    errors: list[str] = []
    out: list[tuple[str, ManeuverCase]] = []
    seen: dict[str, int] = {}
    for i, c in enumerate(spec, 1):
        if not isinstance(c, dict):
            errors.append(f"case {i}: expected an object, got {json.dumps(c)[:40]}")
            continue
        name = c.get("name", f"case{i:03d}")
        label = f"case {i} ({name!r})"
        if name in ("summary",):
            errors.append(f"{label}: the name 'summary' is taken by the batch's summary.csv/summary.json")
            continue
        if not isinstance(name, str) or not _NAME_OK.match(name):
            errors.append(
                f"{label}: name must be letters, digits, '.', '_' or '-' (a file name), got {name!r}"
            )
            continue
        if len(name) > MAX_NAME_LENGTH:
            errors.append(f"case {i}: name is {len(name)} characters long; at most {MAX_NAME_LENGTH}")
            continue
        if name in seen:
            errors.append(f"cases {seen[name]} and {i} are both named {name!r} (each case writes NAME.csv)")
            continue
        seen[name] = i
        vals = dict(base)
        if any(k in c for k in ("mach", "kcas")):  # a case's speed replaces the default speed
            vals.pop("mach", None)
            vals.pop("kcas", None)
        vals.update(c)
        try:
            case = case_from_values(vals, aircraft_dir, str(Path(out_dir) / f"{name}.csv"), output_dir)
        except ValueError as exc:
            errors.append(f"{label}: {exc}")
            continue
        out.append((name, case))
    if errors:
        more = f" (and {len(errors) - 3} more)" if len(errors) > 3 else ""
        raise InputError(f"{p}: " + "; ".join(errors[:3]) + more)
    return out


def _no_duplicate_keys(pairs: list) -> dict:
    keys = [k for k, _ in pairs]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise InputError(f"key {twice[0]!r} is given twice in one object")
    return dict(pairs)


def _read_json(p: Path, option: str):
    """A JSON file as data, or an InputError of one line naming the file.

    For a missing file, a file that is not UTF-8, not JSON, nested too deeply, or an object
    with a key given twice.
    """
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"{option} {p}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{option} {p}: is a folder, not a JSON file") from None
    except OSError as exc:
        raise InputError(f"{option} {p}: cannot read: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        bom = data[:2] in (b"\xff\xfe", b"\xfe\xff")
        raise InputError(
            f"{option} {p}: not UTF-8 text{' (it is UTF-16: save it as UTF-8)' if bom else ''}"
        ) from None
    try:
        return json.loads(text, object_pairs_hook=_no_duplicate_keys)
    except json.JSONDecodeError as exc:
        raise InputError(f"{p}: not JSON: {exc}") from None
    except RecursionError:
        raise InputError(f"{p}: nested too deeply (a batch file is a list of flat case objects)") from None
    except ValueError as exc:
        raise InputError(f"{p}: {exc}") from None
