"""Campaigns of many cases on Dask with the set-up done once and every file written by the client.

``docs/campaigns.md``. The engine of ``gust-loads`` and ``maneuver --batch``. The cases of one
flight condition (equal :func:`~.maneuvers.simulation_key`: aircraft, altitude, speed, mass
case, options) run as one task (:func:`chunks`) on one trimmed
:class:`~aeroelastic_jsbsim.coupling.simulation.FlexibleSimulation`: JSBSim loaded and
trimmed once, the ROM built once, the gust-force transfer functions computed once, and every
case started from the trimmed state by
:meth:`~aeroelastic_jsbsim.coupling.simulation.FlexibleSimulation.reset_to_trim`. A task
starts on a simulation of its own, so its results depend on the task alone, not on which
worker ran it or after what. The workers keep their imports between tasks: a worker pays
them once.

No shared folder: each aircraft folder's files travel to the workers once, as the result of a
task holding them (:func:`pack_aircraft`; the scheduler keeps the task, so a worker that joins
late or replaces a dead one gets them too) and are unpacked into the worker's temporary folder
under their digest (:func:`unpack_aircraft`). A task returns its cases' histories (and their
CSV text, formatted on the worker); the client writes every file (case CSVs and their
records, the Parquet store, the summaries) under its own output folder as the results
arrive, so relative paths are the client's. A worker that dies has its tasks rerun on
another by Dask; each case's result is written once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import math
import os
import signal
import sys
import tempfile
import time
import uuid
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.campaigns import batch
from aeroelastic_jsbsim.campaigns.batch import (
    LOCK_NAME,
    SUMMARY_CSV,
    SUMMARY_JSON,
    BatchInterrupted,
    BatchLost,
    BatchReport,
    BatchSetupError,
    CaseResult,
    _cluster_state,
    _kill,
    _num,
    _one_line,
    _Progress,
    _stop_signals,
    _Terminated,
    check_scheduler_address,
    dask_client,
    verify_case_csv,
    write_done_record,
    write_summaries,
)
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.outputs import OutputLock, check_output_path, partials_of, write_text

AIRCRAFT_CACHE_PREFIX = "aeroelastic-jsbsim-aircraft-"
"""Folder name prefix, in the worker's temporary folder, of an unpacked aircraft folder."""


@dataclass(frozen=True)
class AircraftPayload:
    """An aircraft folder's files as bytes: its name, their SHA-256 digest and the files."""

    name: str
    digest: str
    files: tuple[tuple[str, bytes], ...]


def pack_aircraft(folder: str | os.PathLike) -> AircraftPayload:
    """The files of an aircraft folder (its top level: TOML, model files, spec), to send.

    Parameters
    ----------
    folder : path
        The aircraft folder (relative to the current folder, or absolute).

    Returns
    -------
    AircraftPayload
        Name, digest (of names and contents) and files, sorted by name.
    """
    d = Path(folder).resolve()
    files = tuple((p.name, p.read_bytes()) for p in sorted(d.iterdir()) if p.is_file() and not p.is_symlink())
    h = hashlib.sha256()
    for name, data in files:
        h.update(name.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
    return AircraftPayload(d.name, h.hexdigest()[:16], files)


def unpack_aircraft(payload: AircraftPayload, root: str | os.PathLike | None = None) -> Path:
    """The payload as a folder on this machine (written once per digest, then reused).

    ``root/aeroelastic-jsbsim-aircraft-<digest>/<name>`` (default root: the temporary
    folder); written to a scratch folder and renamed, so a half-written folder is never used.

    Parameters
    ----------
    payload : AircraftPayload
        :func:`pack_aircraft`.
    root : path, optional
        Where the folders go (default the temporary folder).

    Returns
    -------
    Path
        The aircraft folder.
    """
    base = Path(root or tempfile.gettempdir()) / f"{AIRCRAFT_CACHE_PREFIX}{payload.digest}"
    target = base / payload.name
    if target.is_dir():
        return target
    base.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=".unpack-", dir=base))
    for name, data in payload.files:
        (scratch / name).write_bytes(data)
    try:
        os.rename(scratch, target)
    except OSError:  # another process of this machine unpacked it first
        import shutil

        shutil.rmtree(scratch, ignore_errors=True)
    return target


def _identity(x):
    return x


def warm_worker() -> float:
    """Import what a case needs on this worker; the time it took (s), 0 when already imported.

    JSBSim, SciPy's interpolation, the coupling. The client runs it on every
    worker when a campaign starts, so that the imports are paid once per worker, in parallel.

    Returns
    -------
    float
        Seconds spent importing now.
    """
    if "imports_s" in _IMPORTED:
        return 0.0
    t0 = time.perf_counter()
    import aeroelastic_jsbsim.campaigns.maneuvers  # noqa: F401
    import aeroelastic_jsbsim.coupling.loop_loads  # noqa: F401
    import aeroelastic_jsbsim.gusts.response  # noqa: F401
    import aeroelastic_jsbsim.method.ptransform  # noqa: F401

    _IMPORTED["imports_s"] = time.perf_counter() - t0
    return _IMPORTED["imports_s"]


# ---------------------------------------------------------------------------------------
# The worker side
# ---------------------------------------------------------------------------------------

_SIMS: OrderedDict = OrderedDict()
_IMPORTED: dict[str, float] = {}


@dataclass
class CaseOutput:
    """What a worker returns for one case: its history (or why it failed) and its timings.

    ``timings`` (s): ``reset_s``, ``gust_forces_s``, ``frames_s``, ``format_s``, ``case_s``,
    ``cpu_s`` (the worker process's CPU time for the case), and on the first
    case of a chunk that had to build its simulation ``imports_s`` (first task of the worker),
    ``unpack_s``, ``jsbsim_load_s``, ``trim_s``, ``rom_s`` and ``attach_s`` (ROM included).
    """

    name: str
    status: str
    columns: list[str] = field(default_factory=list)
    history: np.ndarray | None = None
    trim: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None
    timings: dict = field(default_factory=dict)
    worker_pid: int = 0
    csv_text: str | None = None  # the case CSV's text (formatted on the worker), when asked


def _simulation(payload: AircraftPayload, case, timings: dict):
    """The worker's trimmed simulation for the case's condition (built on a miss)."""
    from aeroelastic_jsbsim.campaigns.maneuvers import simulation_key, trimmed_simulation

    key = (payload.digest, simulation_key(case)[1:])
    sim = _SIMS.get(key)
    if sim is not None:
        _SIMS.move_to_end(key)
        return sim
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir

    t0 = time.perf_counter()
    folder = unpack_aircraft(payload)
    t1 = time.perf_counter()
    local = dataclasses.replace(case, aircraft_dir=str(folder), csv=None)
    sim, _ = trimmed_simulation(local, load_aircraft_dir(folder))
    timings.update(unpack_s=t1 - t0, **sim.setup_timings)
    _SIMS[key] = sim
    return sim


def run_chunk(
    payload: AircraftPayload, chunk: Sequence[tuple[str, object]], csv: bool = False
) -> list[CaseOutput]:
    """Run named cases of one condition on this worker (a Dask task); never raises.

    Each case starts from the trimmed state (:meth:`~.FlexibleSimulation.reset_to_trim`); a
    case whose ROM follows Mach and qbar (a ROM schedule: the default of ``maneuver``, not
    ``frozen_rom``) changes its simulation's ROM as it flies, so it runs on a simulation
    trimmed for it alone, as :func:`~.maneuvers.run_maneuver` does. A case writes nothing: its
    history comes back in a :class:`CaseOutput`; a failing case becomes a 'failed' output
    naming the exception, and the simulation is rebuilt for the next one.

    Parameters
    ----------
    payload : AircraftPayload
        The aircraft folder's files (:func:`pack_aircraft`).
    chunk : sequence of (name, ManeuverCase)
        Cases of one condition (equal :func:`~.maneuvers.simulation_key` but the folder).
    csv : bool
        Also format each case's CSV here (:func:`~.logs.history_csv_text`, the bytes
        :class:`~aeroelastic_jsbsim.coupling.logs.CsvLog` writes), in parallel with the other
        workers, so that the client only writes them.

    Returns
    -------
    list of CaseOutput
        One per case, in order.
    """
    imports_s = warm_worker()  # 0 after this worker's first task
    # a task starts on a simulation of its own: its cases' bits then depend on the task alone,
    # not on what the worker ran before (a case run after others on one simulation can differ
    # from the same case after a fresh trim in the 15th digit), so a task rerun elsewhere, or
    # a campaign on another number of workers, writes the same bytes
    while _SIMS:
        with contextlib.suppress(Exception):
            _SIMS.popitem()[1].close()
    from aeroelastic_jsbsim.campaigns.maneuvers import run_on
    from aeroelastic_jsbsim.coupling.logs import history_csv_text

    out = []
    for name, case in chunk:
        timings: dict = {"imports_s": imports_s} if imports_s else {}
        imports_s = 0.0
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            sim = _simulation(payload, case, timings)
            t1 = time.perf_counter()
            scheduled = sim.schedule is not None
            if not scheduled:
                sim.reset_to_trim()
            t2 = time.perf_counter()
            try:
                res = run_on(sim, dataclasses.replace(case, csv=None), timings)
            finally:
                if scheduled:  # the ROM followed the flight: this simulation serves one case
                    for key in [k for k, s in _SIMS.items() if s is sim]:
                        _SIMS.pop(key).close()
        except Exception as exc:  # isolated: the row names the case and the reason
            for key in [k for k, s in _SIMS.items() if k[0] == payload.digest]:
                with contextlib.suppress(Exception):
                    _SIMS.pop(key).close()
            out.append(CaseOutput(name, "failed", error=_one_line(exc), worker_pid=os.getpid()))
            continue
        t3 = time.perf_counter()
        text = history_csv_text(res.columns, res.history) if csv else None
        timings.update(
            reset_s=t2 - t1,
            format_s=time.perf_counter() - t3,
            case_s=time.perf_counter() - t0,
            cpu_s=time.process_time() - c0 + timings.get("imports_s", 0.0),
        )
        out.append(
            CaseOutput(
                name,
                "ok",
                list(res.columns),
                res.history,
                trim_values(res.trim),
                list(res.warnings),
                timings=timings,
                worker_pid=os.getpid(),
                csv_text=text,
            )
        )
    return out


def trim_values(tr) -> dict:
    """A trim's values for the summary row (names carry units).

    Parameters
    ----------
    tr : coupling.simulation.TrimResult
        The trim.

    Returns
    -------
    dict
        mode, altitude_ft, mach, kcas, alpha_deg, theta_deg, phi_deg, elevator_deg, throttle_norm.
    """
    return {
        "mode": tr.mode,
        "altitude_ft": tr.altitude_ft,
        "mach": tr.mach,
        "kcas": tr.kcas,
        "alpha_deg": math.degrees(tr.alpha_rad),
        "theta_deg": math.degrees(tr.theta_rad),
        "phi_deg": math.degrees(tr.phi_rad),
        "elevator_deg": math.degrees(tr.elevator_rad),
        "throttle_norm": tr.throttle_norm[0],
    }


# ---------------------------------------------------------------------------------------
# The client side
# ---------------------------------------------------------------------------------------


TAIL_SPLIT = 2
"""The last conditions of a campaign, in case order, run as two tasks each (halves)."""


def chunks(cases: Sequence[tuple[str, object]]) -> list[list]:
    """The cases in tasks, in case order: one condition per task, the last ones halved.

    One condition (equal :func:`~.maneuvers.simulation_key`) per task, so that a task sets it
    up once. The last :data:`TAIL_SPLIT` conditions are cut in two (at an even case, keeping
    an up/down gust pair together): the last tasks to start are short, so the workers finish
    together, and a campaign of one condition keeps two workers busy. The tasks depend on
    the cases only, not on the cluster: a campaign writes the same bytes on any number of
    workers.

    Parameters
    ----------
    cases : sequence of (name, ManeuverCase)
        The campaign.

    Returns
    -------
    list of list of (name, ManeuverCase)
        The tasks, in the order they are to start.

    Examples
    --------
    >>> from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase
    >>> cases = [(f"c{i}", ManeuverCase("ac", altitude_ft=1000.0 * (i // 4))) for i in range(12)]
    >>> [len(t) for t in chunks(cases)]
    [4, 2, 2, 2, 2]
    """
    from aeroelastic_jsbsim.campaigns.maneuvers import simulation_key

    groups: dict[tuple, list] = {}
    for name, case in cases:
        groups.setdefault(simulation_key(case), []).append((name, case))
    out = []
    for k, g in enumerate(groups.values()):
        size = 2 * math.ceil(len(g) / 4) if k >= len(groups) - TAIL_SPLIT and len(g) >= 4 else len(g)
        out += [g[i : i + size] for i in range(0, len(g), size)]
    return out


@dataclass
class CampaignRun:
    """A finished campaign on the client: the summary rows, every case's output, the timings.

    ``outputs`` maps a case name to its :class:`CaseOutput` (histories included; the cases
    run, not those kept by ``resume``); ``stages`` the client's time per stage (s): ``start``
    (cluster and connection), ``csv_write`` (writing the case CSVs and their records),
    ``store_write`` (the Parquet store), ``wait`` (waiting for the workers), and its CPU time
    (``client_cpu``, of which ``client_cpu_while_running`` while the workers ran); ``wall_s``
    the whole run.
    """

    report: BatchReport
    outputs: dict[str, CaseOutput]
    wall_s: float
    n_tasks: int
    stages: dict[str, float] = field(default_factory=dict)

    @property
    def write_s(self) -> float:
        """The client's time writing the case CSVs and their records (s)."""
        return self.stages.get("csv_write", 0.0)


def run_campaign(
    cases: Sequence[tuple[str, object]],
    output_dir: str | os.PathLike,
    peaks: Callable[[list[str], np.ndarray], dict] | None = None,
    scheduler: str | None = None,
    n_workers: int | None = None,
    write_csv: bool = True,
    progress: bool = True,
    on_failure: Callable[[CaseResult], None] | None = None,
    resume: bool = False,
    tls_dir: str | os.PathLike | None = None,
    insecure: bool = False,
    store_keys: dict[str, dict] | None = None,
) -> CampaignRun:
    """Run named manoeuvre cases on Dask; the client writes every file as the results arrive.

    The cases are :class:`~aeroelastic_jsbsim.campaigns.maneuvers.ManeuverCase` s of one
    aircraft folder or several (each folder's files are sent to the workers,
    :func:`pack_aircraft`). As each task's results arrive the client writes each case's
    ``NAME.csv`` (formatted by the worker) and its record ``NAME.csv.done.json``
    (:func:`~.batch.write_done_record`: what ``resume`` checks), and appends the case to the
    Parquet store (in case order); at the end ``summary.csv`` and ``summary.json``. The
    folder is locked meanwhile (``batch.lock``).

    Parameters
    ----------
    cases : sequence of (name, ManeuverCase)
        Unique names. Their ``csv`` is ignored: ``output_dir/NAME.csv``; their
        ``aircraft_dir`` is read here, relative to the current folder or absolute.
    output_dir : path
        Where the client writes (created).
    peaks : callable, optional
        ``peaks(columns, history) -> dict`` for each case's summary row (default the
        largest |value| of each column).
    scheduler : str, optional
        Address of a running Dask scheduler (its workers need no access to the files;
        ``tls://`` with ``tls_dir``, plain ``tcp://`` only on loopback or with
        ``insecure``: :func:`~.batch.check_scheduler_address`); default a local cluster.
    n_workers : int, optional
        Local cluster size (default all cores).
    write_csv : bool
        Write the case CSVs (the histories are in the returned outputs either way).
    progress : bool
        Progress bar on stderr.
    on_failure : callable, optional
        Called with each failed row as it arrives.
    resume : bool
        Skip the cases whose CSV is the finished one of the same case
        (:func:`~.batch.verify_case_csv`); their rows are the recorded ones.
    tls_dir : path, optional
        Certificates of ``cluster-certs`` for a ``tls://`` scheduler.
    insecure : bool
        Allow a plain ``tcp://`` scheduler on another machine.
    store_keys : dict of str to dict, optional
        Case name -> its keys: write ``histories.parquet`` (:class:`~.store.HistoryWriter`)
        with these key columns. Needs pyarrow.

    Returns
    -------
    CampaignRun

    Raises
    ------
    BatchInterrupted
        On Ctrl-C or SIGTERM, after cancelling the pending tasks and writing the summaries.
    BatchLost
        When the scheduler, or every worker, is gone for ``batch.WORKER_WAIT_S``.
    BatchSetupError
        The scheduler address is refused or does not answer (nothing written).
    outputs.OutputBusyError
        Another campaign is writing ``output_dir``.
    """
    names = [n for n, _ in cases]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"duplicate case names {dup}: each case writes its own CSV")
    if not cases:
        raise InputError("no cases to run")
    if scheduler and n_workers is not None:
        raise InputError("--jobs sets the local cluster's size; a --scheduler cluster has its own workers")
    if n_workers is not None and n_workers < 1:
        raise InputError(f"--jobs {n_workers}: must be at least 1")
    if not scheduler and (tls_dir is not None or insecure):
        raise InputError("--tls and --insecure are for --scheduler; the local cluster is on loopback")
    if resume and store_keys is not None:
        raise InputError("resume keeps finished CSVs; the store needs every case's history (run it whole)")
    security = check_scheduler_address(scheduler, tls_dir, insecure) if scheduler else None
    folder = Path(output_dir)
    created = [q for q in [folder, *folder.parents] if not q.exists()]
    out = check_output_path(folder / SUMMARY_JSON, "output folder", make_parents=True).parent
    check_output_path(out / SUMMARY_CSV, "output folder")  # a link or a folder there: refused now
    try:
        lock = OutputLock(out / LOCK_NAME, "-o/--output", what="batch")
    except Exception:
        _remove_empty(created)
        raise
    try:
        return _Campaign(cases, out, peaks, write_csv, progress, on_failure, store_keys).run(
            scheduler, n_workers, security, resume
        )
    except BatchSetupError:
        lock.release()
        _remove_empty(created)  # a failed connect leaves no empty folder behind
        raise
    finally:
        lock.release()


def _remove_empty(folders: list[Path]) -> None:
    """Remove the folders this campaign created, if still empty (a failed connect leaves none)."""
    for q in folders:
        with contextlib.suppress(OSError):
            q.rmdir()


class _Campaign:
    """The client's side of one campaign: results in, files out, as they arrive."""

    def __init__(self, cases, out, peaks, write_csv, progress, on_failure, store_keys):
        self.cases, self.out, self.peaks = list(cases), out, peaks or _abs_peaks
        self.case_of = dict(self.cases)
        self.names = [n for n, _ in self.cases]
        self.write_csv, self.on_failure, self.store_keys = write_csv, on_failure, store_keys
        self.bar = _Progress(len(self.cases)) if progress else None
        self.results: dict[str, CaseResult] = {}
        self.outputs: dict[str, CaseOutput] = {}
        self.stages = {"start": 0.0, "csv_write": 0.0, "store_write": 0.0, "wait": 0.0}
        self.store = None
        self._unfinished: dict[str, str] = {}  # a stopped campaign's cases whose task was running
        self._next = 0  # the store takes the cases in case order: the first not yet stored

    def run(self, scheduler, n_workers, security, resume) -> CampaignRun:
        t0, c0 = time.perf_counter(), time.process_time()
        todo = []
        for name, case in self.cases:
            row, _ = verify_case_csv(self.out / f"{name}.csv", case) if resume else (None, "")
            if row is not None:
                self._finish(CaseResult(**{**dataclasses.asdict(row), "status": "skipped"}), None)
            else:
                todo.append((name, case))
        if self.store_keys is not None:
            from aeroelastic_jsbsim.campaigns.store import HISTORIES, HistoryWriter

            self.store = HistoryWriter(self.out / HISTORIES)
        n_used, n_tasks = 0, 0
        stopped = lost = None
        try:
            if todo:
                n_used, n_tasks, stopped, lost = self._on_cluster(todo, scheduler, n_workers, security)
        except BaseException:
            if self.store is not None:
                self.store.abort()
            raise
        if stopped is not None or lost is not None:
            if self.store is not None:
                self.store.abort()
            for name in self.names:
                if name not in self.results:
                    why = self._unfinished.get(name, "cancelled")
                    row = CaseResult(
                        name, "failed" if lost else why, error=f"BatchLost: {lost}" if lost else None
                    )
                    if why == "interrupted":
                        row.warnings.append("its task was running when the campaign stopped: nothing written")
                    self.results[name] = row
            if self.bar:
                sys.stderr.write("\n")
        elif self.store is not None:
            t = time.perf_counter()
            self.store.close() if any(r.status == "ok" for r in self.results.values()) else self.store.abort()
            self.stages["store_write"] += time.perf_counter() - t
        report = BatchReport([self.results[n] for n in self.names], self.out.resolve(), 0.0, n_used)
        report.wall_s = time.perf_counter() - t0
        self.stages["client_cpu"] = time.process_time() - c0  # this process's CPU, all threads
        write_summaries(report)
        if lost is not None:
            raise BatchLost(lost, report)
        if stopped is not None:
            raise BatchInterrupted(report, stopped)
        for name in self.names:  # stale .partial files of a case now complete
            if self.results[name].status in ("ok", "skipped"):
                for part in partials_of(self.out / f"{name}.csv"):
                    part.unlink()
        return CampaignRun(report, self.outputs, report.wall_s, n_tasks, self.stages)

    def _on_cluster(self, todo, scheduler, n_workers, security):
        import dask
        from distributed import wait

        t = time.perf_counter()
        client_cm = dask_client(scheduler, n_workers, security)
        client = client_cm.__enter__()
        stopped = lost = None
        try:
            with _stop_signals():
                try:
                    n_used = len(client.scheduler_info().get("workers", {}))
                    local_pids = [] if scheduler else list(client.run(os.getpid).values())
                    tasks = chunks(todo)
                    token = uuid.uuid4().hex[:12]  # two campaigns on one scheduler never share a task key
                    shipped = {}
                    for _, case in todo:
                        d = str(Path(case.aircraft_dir).resolve())
                        if d not in shipped:
                            pay = pack_aircraft(d)
                            # the folder's files, sent once on purpose (an aircraft with mass
                            # cases is over Dask's 10 MiB warning of a large graph)
                            with dask.config.set({"distributed.admin.large-graph-warning-threshold": "1GiB"}):
                                shipped[d] = client.submit(
                                    _identity, pay, key=f"aircraft-{token}-{pay.digest}"
                                )
                    futures = {}
                    for i, chunk in enumerate(tasks):
                        ac = shipped[str(Path(chunk[0][1].aircraft_dir).resolve())]
                        key = f"cases-{token}-{i}-{chunk[0][0]}"
                        # priority: the tasks start in this order (the halved ones last)
                        fut = client.submit(run_chunk, ac, chunk, self.write_csv, key=key, priority=-i)
                        futures[fut] = chunk
                    self.stages["start"] = time.perf_counter() - t
                    c_run = time.process_time()
                    pending = set(futures)
                    lost_since = None
                    while pending:
                        tw = time.perf_counter()
                        try:
                            done, pending = wait(
                                list(pending), timeout=batch.POLL_S, return_when="FIRST_COMPLETED"
                            )
                        except TimeoutError:
                            done = set()
                        self.stages["wait"] += time.perf_counter() - tw
                        for fut in done:
                            self._arrived(fut, futures[fut])
                        if done:
                            lost_since = None
                            continue
                        up, n_now = _cluster_state(client)
                        if up and n_now:
                            lost_since = None
                            continue
                        lost_since = lost_since or time.monotonic()
                        if time.monotonic() - lost_since >= batch.WORKER_WAIT_S:
                            where = scheduler or "the local cluster"
                            n_left = len(self.names) - len(self.results)
                            lost = (
                                f"{where}: {'no worker left' if up else 'the scheduler is gone'} for "
                                f"{batch.WORKER_WAIT_S:g} s with {n_left} case(s) unfinished"
                            )
                            break
                    self.stages["client_cpu_while_running"] = time.process_time() - c_run
                except KeyboardInterrupt as exc:
                    stopped = signal.SIGTERM if isinstance(exc, _Terminated) else signal.SIGINT
                    self._stop(client, futures, scheduler, local_pids)
        finally:
            with contextlib.suppress(Exception):
                client_cm.__exit__(None, None, None)
        return n_used, len(tasks), stopped, lost

    def _stop(self, client, futures, scheduler, local_pids) -> None:
        """Ctrl-C/SIGTERM: keep what arrived, cancel what did not start, wait a little for the rest."""
        try:
            running = {k for ks in client.processing().values() for k in ks}
        except Exception:
            running = set()
        for f, chunk in futures.items():
            if f.key in running:
                for n, _ in chunk:
                    self._unfinished[n] = "interrupted"
        with contextlib.suppress(Exception):
            client.cancel([f for f in futures if f.key not in running and f.status == "pending"])
        for f in [f for f in futures if f.status == "finished"]:
            with contextlib.suppress(Exception):
                self._arrived(f, futures[f])
        if not scheduler:
            _kill(local_pids)  # our own local workers: stop their running cases now
            return
        # a --scheduler cluster's workers finish the task they run; its results are written
        left = [f for f in futures if f.key in running and f.status == "pending"]
        if not left:
            return
        if self.bar:
            sys.stderr.write(
                f"\nwaiting up to {batch.STOP_WAIT_S:g} s for {len(left)} task(s) running on the cluster "
                "(Ctrl-C again: stop waiting)\n"
            )
        from distributed import wait

        try:
            done, _ = wait(left, timeout=batch.STOP_WAIT_S)
        except TimeoutError:
            done = [f for f in left if f.status == "finished"]
        except KeyboardInterrupt:
            done = [f for f in left if f.status == "finished"]
        for f in done:
            with contextlib.suppress(Exception):
                self._arrived(f, futures[f])
        with contextlib.suppress(Exception):
            client.cancel(left)

    def _arrived(self, fut, chunk) -> None:
        """A task's results: each case's CSV, record, row and store row group, written now."""
        from aeroelastic_jsbsim.coupling.logs import history_csv_text

        try:
            outs = fut.result()
        except Exception as exc:  # the task itself failed (a worker died too often, lost): not a case
            outs = [CaseOutput(n, "failed", error=_one_line(exc)) for n, _ in chunk]
        for o in outs:
            if o.name in self.results:  # never twice (a task is not rerun once its result is in)
                continue
            row = CaseResult(o.name, o.status, error=o.error)
            if o.status == "ok":
                path = self.out / f"{o.name}.csv"
                row = CaseResult(
                    o.name,
                    "ok",
                    str(path) if self.write_csv else None,
                    o.timings.get("case_s"),
                    trim={k: _num(v) for k, v in o.trim.items()},
                    peaks={k: _num(v) for k, v in self.peaks(o.columns, o.history).items()},
                    warnings=list(o.warnings),
                )
                if self.write_csv:
                    t = time.perf_counter()
                    text = o.csv_text if o.csv_text is not None else history_csv_text(o.columns, o.history)
                    write_text(path, text, option="case CSV")
                    row.csv_sha256 = write_done_record(path, self.case_of[o.name], row, text.encode())
                    o.csv_text = None  # written: the history stays, the bytes go
                    self.stages["csv_write"] += time.perf_counter() - t
            self.outputs[o.name] = o
            self._finish(row, o)

    def _finish(self, row: CaseResult, o: CaseOutput | None) -> None:
        self.results[row.case] = row
        if row.status == "failed" and self.on_failure:
            self.on_failure(row)
        if self.bar:
            self.bar.update(row.status != "failed")
        if self.store is None:
            return
        t = time.perf_counter()
        while self._next < len(self.names) and self.names[self._next] in self.results:
            name = self.names[self._next]
            done = self.outputs.get(name)
            if done is not None and done.status == "ok":
                self.store.add(name, self.store_keys[name], done.columns, done.history)
            self._next += 1
        self.stages["store_write"] += time.perf_counter() - t


def _abs_peaks(columns, history) -> dict[str, float]:
    return {c: float(np.max(np.abs(history[:, j]))) for j, c in enumerate(columns) if c != "time_s"}


def cost_breakdown(run: CampaignRun) -> dict[str, float]:
    """Per-case cost (s) of a campaign by stage, from the workers' timings.

    The set-up stages
    (imports, JSBSim load, trim, ROM build, the rest of the attach) summed over the campaign
    and divided by the number of cases, the per-case stages (reset, gust forces, frames,
    the CSV's formatting on the worker) averaged, and the client's writing per case.

    Parameters
    ----------
    run : CampaignRun
        A finished campaign.

    Returns
    -------
    dict of str to float
        imports, jsbsim_load, trim, rom_build, attach_other, reset, gust_force_precompute,
        frames, csv_format, writing: s per case.
    """
    outs = [o for o in run.outputs.values() if o.status == "ok"]
    n = max(1, len(outs))
    tot: dict[str, float] = {}
    for o in outs:
        for k, v in o.timings.items():
            tot[k] = tot.get(k, 0.0) + float(v)
    b = {
        "imports": tot.get("imports_s", 0.0),
        "jsbsim_load": tot.get("jsbsim_load_s", 0.0) + tot.get("unpack_s", 0.0),
        "trim": tot.get("trim_s", 0.0),
        "rom_build": tot.get("rom_s", 0.0),
        "attach_other": tot.get("attach_s", 0.0) - tot.get("rom_s", 0.0),
        "reset": tot.get("reset_s", 0.0),
        "gust_force_precompute": tot.get("gust_forces_s", 0.0),
        "frames": tot.get("frames_s", 0.0),
        "csv_format": tot.get("format_s", 0.0),
    }
    b = {k: v / n for k, v in b.items()}
    b["writing"] = run.write_s / n
    return b
