"""Batch campaigns on Dask (``dask.distributed``), generic over a case-runner function.

:func:`run_batch` sends named cases to a Dask cluster: by default a local one started
here (one worker process per core, one thread each: JSBSim and the silenced-output file
descriptors are per process, so cases never share a process at the same time), or an
existing cluster given by its scheduler address. Each case runs ``runner(case)`` on a
worker; the runner writes the case's CSV itself.

Shared-filesystem assumption: the workers write the CSVs straight into the output folder,
given to them as an absolute path. On one machine this always holds; on a cluster the
folder must be on a filesystem every worker mounts at the same path (NFS, a cluster
scratch). Only the small per-case summaries travel back to the client.

The client keeps a progress bar on stderr, isolates failures (a case's exception becomes
its summary row, with the case named; the others go on), writes ``summary.csv`` and
``summary.json`` (case, status, trim, peak of each output, wall time, warnings), and on
Ctrl-C (SIGINT) cancels the pending cases, keeps the finished ones and raises
:class:`BatchInterrupted` (the command line exits 130). ``resume=True`` skips the cases
whose CSV is complete (a CSV only gets its final name once complete:
:mod:`aeroelastic_jsbsim.outputs`).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.outputs import check_output_path, partial_path, write_text

SUMMARY_CSV = "summary.csv"
WORKER_WAIT_S = 30.0  # how long a --scheduler batch waits for its first worker, s
SUMMARY_JSON = "summary.json"


class BatchSetupError(InputError):
    """The cluster cannot be reached or has no workers (names the scheduler address)."""


class BatchInterrupted(KeyboardInterrupt):
    """Ctrl-C during a batch: pending cases cancelled, finished ones kept (``report``)."""

    def __init__(self, report: BatchReport):
        super().__init__("batch interrupted")
        self.report = report


@dataclass
class CaseResult:
    """One case's summary row.

    Attributes
    ----------
    case : str
        The case's name.
    status : str
        'ok', 'failed' (``error`` says why), 'skipped' (complete CSV kept by ``resume``),
        'cancelled' (never started: Ctrl-C), 'interrupted' (stopped by Ctrl-C while running;
        its ``.partial`` file stays).
    csv : str or None
        The case's CSV path.
    wall_s : float or None
        The case's wall time on its worker (s).
    trim : dict of str to float
        The runner's trim values (names carry units).
    peaks : dict of str to float
        max |value| of each output column (the column's unit).
    warnings : list of str
        Saturation, out-of-table and similar.
    error : str or None
        One line naming the exception of a failed case.
    """

    case: str
    status: str
    csv: str | None = None
    wall_s: float | None = None
    trim: dict[str, float] = field(default_factory=dict)
    peaks: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None


@dataclass
class BatchReport:
    """All rows of a batch in case order, and where the summaries were written.

    Attributes
    ----------
    results : list of CaseResult
        The rows, in case order.
    output_dir : Path
        The folder of the CSVs and summaries.
    wall_s : float
        The batch's wall time (s).
    n_workers : int
        Number of Dask workers used.
    """

    results: list[CaseResult]
    output_dir: Path
    wall_s: float
    n_workers: int

    @property
    def failed(self) -> list[CaseResult]:
        """The rows of status 'failed'."""
        return [r for r in self.results if r.status == "failed"]

    def count(self, status: str) -> int:
        """Count the rows of one status.

        Parameters
        ----------
        status : str
            'ok', 'failed', 'skipped', 'cancelled' or 'interrupted'.

        Returns
        -------
        int
            The number of rows of that status.
        """
        return sum(r.status == status for r in self.results)

    def to_json(self) -> dict:
        """The report as JSON-ready data (what ``summary.json`` holds).

        Returns
        -------
        dict
            ``output_dir``, ``wall_s``, ``n_workers`` and ``cases`` (one dict per row).
        """
        return {
            "output_dir": str(self.output_dir),
            "wall_s": self.wall_s,
            "n_workers": self.n_workers,
            "cases": [asdict(r) for r in self.results],
        }


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text.splitlines()[0]}" if text else type(exc).__name__


def execute_case(runner: Callable[[Any], dict], name: str, case: Any, csv_path: str | None) -> CaseResult:
    """Run one case on a worker: time it and turn its exception into a 'failed' row.

    Parameters
    ----------
    runner : callable
        ``runner(case)`` returns a dict with optional 'trim', 'peaks', 'warnings'.
    name : str
        The case's name.
    case : object
        What the runner takes.
    csv_path : str or None
        The case's CSV, for the row.

    Returns
    -------
    CaseResult
        Status 'ok' with the runner's values, or 'failed' naming the exception.

    Examples
    --------
    >>> def runner(case):
    ...     return {"peaks": {"nz_pilot_g": 1.2 * case}}
    >>> row = execute_case(runner, "a", 1.0, None)
    >>> row.status, row.peaks
    ('ok', {'nz_pilot_g': 1.2})
    >>> execute_case(runner, "b", None, None).error
    "TypeError: unsupported operand type(s) for *: 'float' and 'NoneType'"
    """
    t0 = time.perf_counter()
    try:
        out = runner(case) or {}
    except Exception as exc:  # isolated: the row names the case and the reason
        return CaseResult(name, "failed", csv_path, time.perf_counter() - t0, error=_one_line(exc))
    return CaseResult(
        name,
        "ok",
        csv_path,
        time.perf_counter() - t0,
        trim={k: _num(v) for k, v in dict(out.get("trim", {})).items()},
        peaks={k: _num(v) for k, v in dict(out.get("peaks", {})).items()},
        warnings=[str(w) for w in out.get("warnings", [])],
    )


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return v
    return f if math.isfinite(f) else None


def csv_is_complete(path: str | os.PathLike) -> bool:
    """Whether a case CSV is complete.

    Complete: it has its final name (given only by the rename after the last row), is a
    regular file, has a header and ends with a newline, and no line is a ``# FAILED``
    marker.

    Parameters
    ----------
    path : str or path-like
        The case's CSV (its final name).

    Returns
    -------
    bool
        True when complete.
    """
    p = Path(path)
    if p.is_symlink() or not p.is_file():
        return False
    data = p.read_bytes()
    return bool(data) and data.endswith(b"\n") and b"# FAILED" not in data


def _peaks_from_csv(path: Path) -> dict[str, float]:
    import numpy as np

    with open(path) as fh:
        cols = fh.readline().strip().split(",")
    h = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {c: float(np.max(np.abs(h[:, j]))) for j, c in enumerate(cols) if c != "time_s"}


class _Progress:
    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.stream, self.width, self.done = total, stream or sys.stderr, width, 0
        self.failed = 0

    def update(self, ok: bool = True) -> None:
        self.done += 1
        self.failed += not ok
        n = self.width * self.done // max(self.total, 1)
        tail = f" ({self.failed} failed)" if self.failed else ""
        self.stream.write(f"\r[{'#' * n}{'.' * (self.width - n)}] {self.done}/{self.total}{tail}")
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


@contextlib.contextmanager
def _sigint_ignored():
    """Make worker processes started inside ignore SIGINT.

    A terminal's Ctrl-C goes to the whole process group: the client alone handles it,
    cancelling cases in order.
    """
    try:
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, n_workers: int | None = None):
    """A ``distributed.Client`` to a scheduler or to a local cluster (a context manager).

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler, such as ``tcp://10.0.0.5:8786``.
    n_workers : int, optional
        Without ``scheduler``: processes of the local cluster (default all cores), one
        thread each, no dashboard.

    Yields
    ------
    distributed.Client
        The connected client (closed, with the local cluster, on exit).

    Raises
    ------
    BatchSetupError
        Naming the address, when the scheduler cannot be reached or no worker joins within
        ``WORKER_WAIT_S``.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, ValueError, TypeError) as exc:
            raise BatchSetupError(f"--scheduler {scheduler}: cannot connect: {exc}") from None
        try:
            try:
                client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            except TimeoutError:
                msg = (
                    f"--scheduler {scheduler}: no worker joined within {WORKER_WAIT_S:g} s "
                    f"(start one with: dask worker {scheduler})"
                )
                raise BatchSetupError(msg) from None
            yield client
        finally:
            client.close()
        return
    n = int(n_workers or os.cpu_count() or 1)
    with _sigint_ignored():
        cluster = LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
        )
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close(timeout=5)


def _kill(pids: Sequence[int]) -> None:
    """SIGKILL the local cluster's worker processes (children of this one).

    A case inside JSBSim cannot be interrupted otherwise, and a graceful close waits for it
    to finish.
    """
    for pid in pids:
        if pid != os.getpid():
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


def write_summaries(report: BatchReport) -> tuple[Path, Path]:
    """Write ``summary.json`` and ``summary.csv`` into the report's output folder.

    ``summary.json`` holds all rows; ``summary.csv`` one row per case: case, status,
    wall_s, error, warnings joined by ' | ', then ``trim_*`` and ``peak_*`` columns.

    Parameters
    ----------
    report : BatchReport
        The batch's rows.

    Returns
    -------
    csv_path, json_path : Path
        The two files written.
    """
    out = report.output_dir
    jpath = out / SUMMARY_JSON
    write_text(jpath, json.dumps(report.to_json(), indent=1) + "\n", option="summary.json")
    trim_keys = sorted({k for r in report.results for k in r.trim})
    peak_keys = list(dict.fromkeys(k for r in report.results for k in r.peaks))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(
        ["case", "status", "wall_s", "error", "warnings"]
        + [f"trim_{k}" for k in trim_keys]
        + [f"peak_{k}" for k in peak_keys]
    )
    for r in report.results:
        w.writerow(
            [
                r.case,
                r.status,
                "" if r.wall_s is None else f"{r.wall_s:.3f}",
                r.error or "",
                " | ".join(r.warnings),
            ]
            + [_fmt(r.trim.get(k)) for k in trim_keys]
            + [_fmt(r.peaks.get(k)) for k in peak_keys]
        )
    cpath = out / SUMMARY_CSV
    write_text(cpath, buf.getvalue(), option="summary.csv")
    return cpath, jpath


def _fmt(v) -> str:
    return "" if v is None else (f"{v:.9g}" if isinstance(v, float) else str(v))


def _previous_rows(out: Path) -> dict[str, dict]:
    try:
        data = json.loads((out / SUMMARY_JSON).read_text())
        return {row["case"]: row for row in data.get("cases", []) if row.get("status") == "ok"}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return {}


def run_batch(
    cases: Sequence[tuple[str, Any]],
    runner: Callable[[Any], dict],
    output_dir: str | os.PathLike,
    scheduler: str | None = None,
    n_workers: int | None = None,
    resume: bool = False,
    progress: bool = True,
    on_failure: Callable[[CaseResult], None] | None = None,
) -> BatchReport:
    """Run named cases on Dask and write ``summary.csv``/``summary.json`` in ``output_dir``.

    Parameters
    ----------
    cases : sequence of (name, case)
        Unique names (the CSV is ``output_dir/<name>.csv``); ``case`` is what the
        runner takes, picklable, with its CSV path already set to that file.
    runner : callable
        ``runner(case) -> dict`` (keys 'trim', 'peaks', 'warnings'), importable by the
        workers (a module-level function).
    output_dir : path
        Folder for the CSVs and the summaries (created; on a cluster, shared by all
        workers at the same path).
    scheduler : str, optional
        Address of a running Dask scheduler; default a local cluster.
    n_workers : int, optional
        Local cluster size (default all cores); with ``scheduler`` it must be None.
    resume : bool
        Skip cases whose CSV is complete (:func:`csv_is_complete`).
    progress : bool
        Progress bar on stderr.
    on_failure : callable, optional
        Called with each failed row as it arrives (e.g. to print it).

    Returns
    -------
    BatchReport
        Rows in case order.

    Raises
    ------
    BatchInterrupted
        On Ctrl-C, after cancelling pending cases and writing the summaries.

    Examples
    --------
    Not run as a doctest (it starts a Dask cluster); :func:`execute_case` is what each
    worker does.

    >>> report = run_batch([("a", case_a), ("b", case_b)], run_one, "out")  # doctest: +SKIP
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
    out = check_output_path(Path(output_dir) / SUMMARY_JSON, "output folder", make_parents=True).parent
    out = out.resolve()
    t0 = time.perf_counter()
    results: dict[str, CaseResult] = {}
    previous = _previous_rows(out) if resume else {}
    todo = []
    for name, case in cases:
        path = out / f"{name}.csv"
        if resume and csv_is_complete(path):
            row = previous.get(name)
            if row is not None:
                results[name] = CaseResult(**{**row, "status": "skipped"})
            else:
                results[name] = CaseResult(name, "skipped", str(path), peaks=_peaks_from_csv(path))
        else:
            todo.append((name, case, str(path)))
    bar = _Progress(len(cases)) if progress else None
    if bar:
        for _ in range(len(cases) - len(todo)):
            bar.update()
    n_used = 0
    interrupted = False
    if todo:
        from distributed import as_completed

        with dask_client(scheduler, n_workers) as client:
            n_used = len(client.scheduler_info().get("workers", {}))
            local_pids = [] if scheduler else list(client.run(os.getpid).values())
            futures = {
                client.submit(execute_case, runner, name, case, path, key=f"case-{i}-{name}"): name
                for i, (name, case, path) in enumerate(todo)
            }
            try:
                for fut in as_completed(list(futures)):
                    try:
                        res = fut.result()
                    except Exception as exc:  # the worker itself died
                        res = CaseResult(futures[fut], "failed", error=_one_line(exc))
                    results[res.case] = res
                    if res.status == "failed" and on_failure:
                        on_failure(res)
                    if bar:
                        bar.update(res.status != "failed")
            except KeyboardInterrupt:
                interrupted = True
                client.cancel([f for f in futures if f.status == "pending"])
                for f in futures:
                    if futures[f] not in results and f.status == "finished":
                        results[futures[f]] = f.result()
                _kill(local_pids)  # our own local workers: stop their running cases now
        # the local cluster is closed here; a --scheduler cluster's workers finish their
        # running case (its CSV is then complete) and drop the cancelled ones
    if interrupted:
        for name, _, path in todo:
            if name in results:
                continue
            if csv_is_complete(path):  # finished while the batch was being cancelled
                results[name] = CaseResult(
                    name,
                    "ok",
                    path,
                    peaks=_peaks_from_csv(Path(path)),
                    warnings=["finished after Ctrl-C: trim values not recorded"],
                )
            elif partial_path(path).exists():  # stopped while running: its .partial stays
                results[name] = CaseResult(name, "interrupted", path)
            else:
                results[name] = CaseResult(name, "cancelled", path)
        if bar:
            sys.stderr.write("\n")
        report = BatchReport([results[n] for n in names], out, time.perf_counter() - t0, n_used)
        write_summaries(report)
        raise BatchInterrupted(report)
    report = BatchReport([results[n] for n in names], out, time.perf_counter() - t0, n_used)
    write_summaries(report)
    # a leftover .partial of a case that is now complete is stale: remove it
    for name in names:
        part = partial_path(out / f"{name}.csv")
        if results[name].status in ("ok", "skipped") and part.is_file() and not part.is_symlink():
            part.unlink()
    return report
