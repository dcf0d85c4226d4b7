"""Campaigns of many cases on Dask with the set-up done once and every file written by the client.

``docs/campaigns.md``. The cases of one flight condition (equal
:func:`maneuvers.simulation_key`: aircraft, altitude, speed, mass case, options) share one
trimmed :class:`~aeroelastic_jsbsim.coupling.simulation.FlexibleSimulation`: JSBSim loaded
and trimmed once, the ROM built once, the gust-force transfer functions computed once, and
every case started from the trimmed state by
:meth:`~aeroelastic_jsbsim.coupling.simulation.FlexibleSimulation.reset_to_trim` (the same
state whatever ran before, so a case's history does not depend on which worker ran it or
after what). The workers keep these simulations (:data:`SIMULATIONS_PER_WORKER`, least
recently used dropped) and their imports between tasks: a worker pays the imports once.

No shared folder: the aircraft folder's files travel to the workers once, as the result of a
task holding them (:func:`pack_aircraft`; the scheduler keeps the task, so a worker that joins
late or replaces a dead one gets them too) and are unpacked into the worker's temporary folder
under their digest (:func:`unpack_aircraft`). A task runs a chunk of one condition's cases and
returns their histories; the client writes every file (case CSVs, the summaries, the Parquet
store) under its own output folder, so relative paths are the client's. A worker that dies
has its tasks rerun on another by Dask; each task's result arrives once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import math
import os
import sys
import tempfile
import time
import uuid
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.campaigns.batch import (
    BatchInterrupted,
    BatchReport,
    CaseResult,
    _kill,
    _one_line,
    _Progress,
    dask_client,
    write_summaries,
)
from aeroelastic_jsbsim.outputs import check_output_path, write_text

SIMULATIONS_PER_WORKER = 2
"""Trimmed simulations a worker keeps (one per flight condition, least recently used dropped)."""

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

    ``timings`` (s): ``reset_s``, ``gust_forces_s``, ``frames_s``, ``case_s``, and on the first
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
    while len(_SIMS) > SIMULATIONS_PER_WORKER:
        _, old = _SIMS.popitem(last=False)
        old.close()
    return sim


def run_chunk(payload: AircraftPayload, chunk: Sequence[tuple[str, object]]) -> list[CaseOutput]:
    """Run named cases of one condition on this worker (a Dask task); never raises.

    Each case starts from the trimmed state (:meth:`FlexibleSimulation.reset_to_trim`) and
    writes nothing: its history comes back in a :class:`CaseOutput`; a failing case becomes
    a 'failed' output naming the exception, and the simulation is rebuilt for the next one.

    Parameters
    ----------
    payload : AircraftPayload
        The aircraft folder's files (:func:`pack_aircraft`).
    chunk : sequence of (name, ManeuverCase)
        Cases of one condition (equal :func:`maneuvers.simulation_key` but the folder).

    Returns
    -------
    list of CaseOutput
        One per case, in order.
    """
    imports_s = warm_worker()  # 0 when the client warmed this worker already
    from aeroelastic_jsbsim.campaigns.maneuvers import run_on

    out = []
    for name, case in chunk:
        timings: dict = {"imports_s": imports_s} if imports_s else {}
        imports_s = 0.0
        t0 = time.perf_counter()
        try:
            sim = _simulation(payload, case, timings)
            t1 = time.perf_counter()
            sim.reset_to_trim()
            t2 = time.perf_counter()
            res = run_on(sim, dataclasses.replace(case, csv=None), timings)
        except Exception as exc:  # isolated: the row names the case and the reason
            for key in [k for k, s in _SIMS.items() if k[0] == payload.digest]:
                with contextlib.suppress(Exception):
                    _SIMS.pop(key).close()
            out.append(CaseOutput(name, "failed", error=_one_line(exc), worker_pid=os.getpid()))
            continue
        timings.update(reset_s=t2 - t1, case_s=time.perf_counter() - t0)
        tr = res.trim
        trim = {"alpha_deg": math.degrees(tr.alpha_rad), "mach": tr.mach, "kcas": tr.kcas}
        out.append(
            CaseOutput(
                name,
                "ok",
                list(res.columns),
                res.history,
                trim,
                list(res.warnings),
                timings=timings,
                worker_pid=os.getpid(),
            )
        )
    return out


# ---------------------------------------------------------------------------------------
# The client side
# ---------------------------------------------------------------------------------------


def chunks(cases: Sequence[tuple[str, object]], n_workers: int, per_worker: int = 1) -> list[list]:
    """The cases in tasks, in case order.

    One condition per task; with fewer conditions than ``per_worker`` x workers, each
    condition is split so that every worker gets a task (each such worker then sets the
    condition up once).

    Parameters
    ----------
    cases : sequence of (name, ManeuverCase)
        The campaign.
    n_workers : int
        Workers of the cluster.
    per_worker : int
        Tasks per worker at least.

    Returns
    -------
    list of list of (name, ManeuverCase)
        The tasks.
    """
    from aeroelastic_jsbsim.campaigns.maneuvers import simulation_key

    groups: dict[tuple, list] = {}
    for name, case in cases:
        groups.setdefault(simulation_key(case)[1:], []).append((name, case))
    split = max(1, math.ceil(per_worker * max(1, n_workers) / len(groups)))
    out = []
    for g in groups.values():
        size = math.ceil(len(g) / min(split, len(g)))
        out += [g[i : i + size] for i in range(0, len(g), size)]
    return out


@dataclass
class CampaignRun:
    """A finished campaign on the client: the summary rows, every case's output, the timings.

    ``outputs`` maps a case name to its :class:`CaseOutput` (histories included);
    ``write_s`` the client's time writing the case CSVs; ``wall_s`` the whole run;
    ``import_s`` the workers' imports, summed.
    """

    report: BatchReport
    outputs: dict[str, CaseOutput]
    wall_s: float
    write_s: float
    n_tasks: int
    import_s: float = 0.0  # the workers' imports when the campaign started, summed (s)


def run_campaign(
    cases: Sequence[tuple[str, object]],
    output_dir: str | os.PathLike,
    peaks: Callable[[list[str], np.ndarray], dict] | None = None,
    scheduler: str | None = None,
    n_workers: int | None = None,
    write_csv: bool = True,
    progress: bool = True,
    on_failure: Callable[[CaseResult], None] | None = None,
) -> CampaignRun:
    """Run named manoeuvre cases of one aircraft folder on Dask; the client writes the files.

    The cases are :class:`~aeroelastic_jsbsim.campaigns.maneuvers.ManeuverCase` s; the client
    writes ``NAME.csv`` per case and the summaries.

    Parameters
    ----------
    cases : sequence of (name, ManeuverCase)
        Unique names; every case's ``aircraft_dir`` the same folder (relative to the
        current folder or absolute). Their ``csv`` is ignored: ``output_dir/NAME.csv``.
    output_dir : path
        Where the client writes (created).
    peaks : callable, optional
        ``peaks(columns, history) -> dict`` for each case's summary row (default the
        largest |value| of each column).
    scheduler : str, optional
        Address of a running Dask scheduler (its workers need no access to the files);
        default a local cluster of ``n_workers`` processes.
    n_workers : int, optional
        Local cluster size (default all cores).
    write_csv : bool
        Write the case CSVs (the histories are in the returned outputs either way).
    progress : bool
        Progress bar on stderr.
    on_failure : callable, optional
        Called with each failed row as it arrives.

    Returns
    -------
    CampaignRun

    Raises
    ------
    BatchInterrupted
        On Ctrl-C, after cancelling the pending tasks and writing the summaries.
    """
    from aeroelastic_jsbsim.coupling.logs import history_csv_text

    names = [n for n, _ in cases]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"duplicate case names {dup}: each case writes its own CSV")
    if not cases:
        raise ValueError("no cases to run")
    if scheduler and n_workers is not None:
        raise ValueError("--jobs sets the local cluster's size; a --scheduler cluster has its own workers")
    if n_workers is not None and n_workers < 1:
        raise ValueError(f"--jobs {n_workers}: must be at least 1")
    folders = {str(Path(c.aircraft_dir).resolve()) for _, c in cases}
    if len(folders) != 1:
        raise ValueError(f"a campaign runs one aircraft folder, got {sorted(folders)}")
    out = check_output_path(Path(output_dir) / "summary.json", "output folder", make_parents=True).parent
    t0 = time.perf_counter()
    payload = pack_aircraft(folders.pop())
    results: dict[str, CaseResult] = {}
    outputs: dict[str, CaseOutput] = {}
    write_s = 0.0
    bar = _Progress(len(cases)) if progress else None
    with dask_client(scheduler, n_workers) as client:
        n_used = len(client.scheduler_info().get("workers", {}))
        local_pids = [] if scheduler else list(client.run(os.getpid).values())
        import_s = sum(client.run(warm_worker).values())
        tasks = chunks(cases, n_used)
        from distributed import as_completed

        ac = client.submit(_identity, payload, key=f"aircraft-{payload.digest}", pure=False)
        token = uuid.uuid4().hex[:12]  # two campaigns on one scheduler never share a task key
        futures = {
            client.submit(run_chunk, ac, chunk, key=f"cases-{token}-{i}-{chunk[0][0]}", retries=0): chunk
            for i, chunk in enumerate(tasks)
        }
        try:
            for fut in as_completed(list(futures)):
                try:
                    outs = fut.result()
                except Exception as exc:  # the task itself failed (not a case: run_chunk never raises)
                    outs = [CaseOutput(n, "failed", error=_one_line(exc)) for n, _ in futures[fut]]
                for o in outs:
                    t_w = time.perf_counter()
                    row = CaseResult(o.name, o.status, error=o.error)
                    if o.status == "ok":
                        path = out / f"{o.name}.csv"
                        if write_csv:
                            write_text(path, history_csv_text(o.columns, o.history), option="case CSV")
                        row = CaseResult(
                            o.name,
                            "ok",
                            str(path) if write_csv else None,
                            o.timings.get("case_s"),
                            trim=o.trim,
                            peaks=(peaks or _abs_peaks)(o.columns, o.history),
                            warnings=o.warnings,
                        )
                    write_s += time.perf_counter() - t_w
                    results[o.name] = row
                    outputs[o.name] = o
                    if row.status == "failed" and on_failure:
                        on_failure(row)
                    if bar:
                        bar.update(row.status != "failed")
        except KeyboardInterrupt:
            client.cancel(list(futures))
            _kill(local_pids)
            for n in names:
                results.setdefault(n, CaseResult(n, "cancelled"))
            if bar:
                sys.stderr.write("\n")
            report = BatchReport([results[n] for n in names], out.resolve(), time.perf_counter() - t0, n_used)
            write_summaries(report)
            raise BatchInterrupted(report) from None
    report = BatchReport([results[n] for n in names], out.resolve(), time.perf_counter() - t0, n_used)
    write_summaries(report)
    return CampaignRun(report, outputs, time.perf_counter() - t0, write_s, len(tasks), import_s)


def _abs_peaks(columns, history) -> dict[str, float]:
    return {c: float(np.max(np.abs(history[:, j]))) for j, c in enumerate(columns) if c != "time_s"}


def cost_breakdown(run: CampaignRun) -> dict[str, float]:
    """Per-case cost (s) of a campaign by stage, from the workers' timings.

    The set-up stages
    (imports, JSBSim load, trim, ROM build, the rest of the attach) summed over the campaign
    and divided by the number of cases, the per-case stages (reset, gust forces, frames)
    averaged, and the client's writing per case.

    Parameters
    ----------
    run : CampaignRun
        A finished campaign.

    Returns
    -------
    dict of str to float
        imports, jsbsim_load, trim, rom_build, attach_other, reset, gust_force_precompute,
        frames, writing: s per case.
    """
    outs = [o for o in run.outputs.values() if o.status == "ok"]
    n = max(1, len(outs))
    tot: dict[str, float] = {}
    for o in outs:
        for k, v in o.timings.items():
            tot[k] = tot.get(k, 0.0) + float(v)
    b = {
        "imports": tot.get("imports_s", 0.0) + run.import_s,
        "jsbsim_load": tot.get("jsbsim_load_s", 0.0) + tot.get("unpack_s", 0.0),
        "trim": tot.get("trim_s", 0.0),
        "rom_build": tot.get("rom_s", 0.0),
        "attach_other": tot.get("attach_s", 0.0) - tot.get("rom_s", 0.0),
        "reset": tot.get("reset_s", 0.0),
        "gust_force_precompute": tot.get("gust_forces_s", 0.0),
        "frames": tot.get("frames_s", 0.0),
    }
    b = {k: v / n for k, v in b.items()}
    b["writing"] = run.write_s / n
    return b
