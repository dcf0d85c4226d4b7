"""What every campaign on Dask shares: the cluster, its security, the summaries, the case records.

The engine itself is :func:`~.envelope.run_campaign` (``maneuver --batch`` and
``gust-loads`` both run on it): the workers get the aircraft files with the tasks and send
the histories back; the client writes every file. This module gives it:

- the cluster (:func:`dask_client`): by default a local one started here (one worker
  process per core, one thread each: JSBSim and the silenced-output file descriptors are
  per process, so cases never share a process at the same time), on 127.0.0.1 only with no
  dashboard, or an existing cluster given by its scheduler address, checked before any
  connection (:func:`check_scheduler_address`; docs/security.md: a scheduler runs whatever
  its clients send, so a plain ``tcp://`` address that is not this machine is refused unless
  ``insecure``; ``tls://`` addresses take the certificates of
  :func:`~.cluster_certs.make_certificates`) and probed within ``CONNECT_TIMEOUT_S``;
- the rows (:class:`CaseResult`, :class:`BatchReport`) and ``summary.csv``/``summary.json``
  (:func:`write_summaries`), the progress bar;
- the ways a campaign stops: Ctrl-C (SIGINT) or SIGTERM raise :class:`BatchInterrupted`
  (the command line exits 130 or 143), a cluster that loses its scheduler or its last
  worker for ``WORKER_WAIT_S`` :class:`BatchLost`; the summaries are written first;
- the records that ``resume`` trusts: each finished case leaves ``NAME.csv.done.json``
  beside its CSV (the case's digest, the CSV's SHA-256, row count and end time, and the
  summary row), written after the CSV got its final name; a CSV that is cut, edited, or
  from another case is run again (:func:`verify_case_csv`).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import ipaddress
import json
import math
import os
import signal
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.outputs import write_text

SUMMARY_CSV = "summary.csv"
WORKER_WAIT_S = 30.0  # how long a --scheduler batch waits for a worker (first, or after losing all), s
CONNECT_TIMEOUT_S = 10.0  # how long a --scheduler address has to answer as a Dask scheduler, s
POLL_S = 1.0  # how often the client checks the cluster while no case finishes, s
STOP_WAIT_S = 10.0  # after Ctrl-C/SIGTERM, how long to wait for cases running on a --scheduler cluster, s
SUMMARY_JSON = "summary.json"
DONE_SUFFIX = ".done.json"
LOCK_NAME = "batch"  # the folder's lock: batch.lock


class BatchSetupError(InputError):
    """The cluster cannot be reached or has no workers (names the scheduler address)."""


class BatchInterrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM during a batch: pending cases cancelled, finished ones kept.

    ``report`` holds the rows; ``signal_number`` is SIGINT or SIGTERM (exit 128 + it).
    """

    def __init__(self, report: BatchReport, signal_number: int = signal.SIGINT):
        super().__init__("batch interrupted")
        self.report = report
        self.signal_number = int(signal_number)


class BatchLost(RuntimeError):
    """The cluster went away mid-batch (no scheduler, or no worker for ``WORKER_WAIT_S``).

    The summaries are written (unfinished cases 'failed' naming the reason); ``report``.
    """

    def __init__(self, message: str, report: BatchReport):
        super().__init__(message)
        self.report = report


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C."""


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
    csv_sha256 : str or None
        SHA-256 of the finished CSV (what ``resume`` checks it against).
    """

    case: str
    status: str
    csv: str | None = None
    wall_s: float | None = None
    trim: dict[str, float] = field(default_factory=dict)
    peaks: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None
    csv_sha256: str | None = None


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


def case_digest(case: Any) -> str:
    """SHA-256 of a case's settings (its ``repr``: a dataclass lists every field).

    Parameters
    ----------
    case : object
        What the runner takes.

    Returns
    -------
    str
        Hex digest; a case changed in any setting has another.

    Examples
    --------
    >>> case_digest((1, "a")) == case_digest((1, "a")) != case_digest((2, "a"))
    True
    """
    return hashlib.sha256(repr(case).encode()).hexdigest()


def _csv_facts(path: Path) -> dict:
    """SHA-256, size, data rows and the last row's first value (the end time) of a CSV."""
    return _text_facts(path.read_bytes())


def _text_facts(data: bytes) -> dict:
    """:func:`_csv_facts` of a CSV's bytes."""
    rows = data.count(b"\n") + (not data.endswith(b"\n") and bool(data))
    last = data.rstrip(b"\n").rsplit(b"\n", 1)[-1]
    end = last.split(b",", 1)[0].strip()
    try:
        end_time = float(end)
    except ValueError:
        end_time = None
    return {
        "sha256": hashlib.sha256(data).hexdigest(),
        "bytes": len(data),
        "rows": rows - 1,
        "end_time_s": end_time,
    }


def done_path(csv_path: str | os.PathLike) -> Path:
    """The record of a finished case beside its CSV: ``NAME.csv.done.json``.

    Parameters
    ----------
    csv_path : str or path-like
        The case's CSV.

    Returns
    -------
    Path
        The record's path.
    """
    p = Path(csv_path)
    return p.with_name(p.name + DONE_SUFFIX)


def write_done_record(
    csv_path: str | os.PathLike, case: Any, row: CaseResult, data: bytes | None = None
) -> str:
    """Record a finished case beside its CSV (by the client, after the CSV's rename).

    Parameters
    ----------
    csv_path : str or path-like
        The finished CSV.
    case : object
        The case (its :func:`case_digest` is stored).
    row : CaseResult
        The summary row (stored, so that ``resume`` keeps it whole).
    data : bytes, optional
        The CSV's bytes as written (default: read back).

    Returns
    -------
    str
        The CSV's SHA-256.
    """
    facts = _csv_facts(Path(csv_path)) if data is None else _text_facts(data)
    rec = {
        "case_digest": case_digest(case),
        "csv": facts,
        "row": {**asdict(row), "csv_sha256": facts["sha256"]},
    }
    write_text(done_path(csv_path), json.dumps(rec, indent=1) + "\n", option="case record")
    return facts["sha256"]


def verify_case_csv(csv_path: str | os.PathLike, case: Any) -> tuple[CaseResult | None, str]:
    """Whether ``csv_path`` is the CSV a finished run of ``case`` wrote (for ``resume``).

    It must be a regular file with its final name, its record (:func:`done_path`) must be
    for this case (:func:`case_digest`), and the file's size, SHA-256, row count and end
    time must be the recorded ones.

    Parameters
    ----------
    csv_path : str or path-like
        The case's CSV.
    case : object
        The case.

    Returns
    -------
    row : CaseResult or None
        The recorded summary row when the CSV is the finished one, else None.
    reason : str
        Why not ('' when it is).
    """
    p = Path(csv_path)
    if p.is_symlink() or not p.is_file():
        return None, "no CSV"
    try:
        rec = json.loads(done_path(p).read_text())
        want = rec["csv"]
        row = CaseResult(**rec["row"])
    except FileNotFoundError:
        return None, f"no record {done_path(p).name} (the run did not finish)"
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return None, f"its record {done_path(p).name} is unreadable ({_one_line(exc)})"
    if rec.get("case_digest") != case_digest(case):
        return None, "it was written for other case settings"
    try:
        have = _csv_facts(p)
    except OSError as exc:
        return None, f"unreadable ({exc.strerror})"
    for key, what in (
        ("bytes", "size"),
        ("rows", "row count"),
        ("end_time_s", "end time"),
        ("sha256", "digest"),
    ):
        if have[key] != want.get(key):
            return None, f"its {what} {have[key]} is not the recorded {want.get(key)}"
    return row, ""


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return v
    return f if math.isfinite(f) else None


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
def _signal_handler(signum: int, handler):
    """Install ``handler`` for ``signum`` meanwhile (nothing outside the main thread)."""
    try:
        old = signal.signal(signum, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signum, old)


def _sigint_ignored():
    """Make worker processes started inside ignore SIGINT.

    A terminal's Ctrl-C goes to the whole process group: the client alone handles it,
    cancelling cases in order.
    """
    return _signal_handler(signal.SIGINT, signal.SIG_IGN)


def is_loopback_host(host: str) -> bool:
    """Whether a host names this machine's loopback interface, without any name lookup.

    Parameters
    ----------
    host : str
        A host name or IP address (IPv6 in brackets or not).

    Returns
    -------
    bool
        True for ``localhost`` and 127.0.0.0/8 or ::1; False for every other name (no DNS
        query is made, so no other name is trusted).

    Examples
    --------
    >>> [is_loopback_host(h) for h in ("127.0.0.1", "localhost", "[::1]", "10.0.0.5", "myhost")]
    [True, True, True, False, False]
    """
    h = host.strip().strip("[]").lower()
    if h in ("localhost", "localhost.localdomain"):
        return True
    try:
        return ipaddress.ip_address(h).is_loopback
    except ValueError:
        return False


def check_scheduler_address(scheduler: str, tls_dir: str | os.PathLike | None = None, insecure: bool = False):
    """Refuse, before any connection, a scheduler address that would expose the workers.

    A Dask scheduler runs whatever a client sends it (pickled code), so a plain ``tcp://``
    address that is not this machine's loopback is refused unless ``insecure`` (a network
    the user trusts); ``tls://`` needs ``tls_dir`` (certificates of ``cluster-certs``).

    Parameters
    ----------
    scheduler : str
        ``tls://HOST:PORT`` or ``tcp://HOST:PORT`` (no scheme: tcp).
    tls_dir : path, optional
        The folder of ``cluster-certs`` (``--tls``).
    insecure : bool
        Allow plain TCP to another machine (``--insecure``).

    Returns
    -------
    distributed.Security or None
        The client's TLS settings (None for plain TCP).

    Raises
    ------
    BatchSetupError
        One line naming the address, what is wrong and the option that would allow it.

    Examples
    --------
    >>> check_scheduler_address("tcp://127.0.0.1:8786") is None
    True
    >>> try:
    ...     check_scheduler_address("tcp://10.0.0.5:8786")
    ... except BatchSetupError as exc:
    ...     print(str(exc)[:70])
    --scheduler tcp://10.0.0.5:8786: plain TCP to another machine lets any
    """
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, loc = parse_address(scheduler)
        host, _ = parse_host_port(loc)
    except (ValueError, TypeError) as exc:
        raise BatchSetupError(f"--scheduler {scheduler}: not a scheduler address ({exc})") from None
    if scheme not in ("tcp", "tls"):
        raise BatchSetupError(f"--scheduler {scheduler}: give a tls:// (or tcp://) address, not {scheme}://")
    if scheme == "tls":
        if insecure:
            raise BatchSetupError("--insecure is for a plain tcp:// address; a tls:// one is encrypted")
        if tls_dir is None:
            raise BatchSetupError(
                f"--scheduler {scheduler}: a tls:// scheduler needs --tls DIR (the certificates of "
                "aeroelastic-jsbsim cluster-certs DIR)"
            )
        from aeroelastic_jsbsim.campaigns.cluster_certs import cluster_security

        return cluster_security(tls_dir, "client")
    if tls_dir is not None:
        raise BatchSetupError(f"--tls is for a tls:// scheduler address, not {scheduler}")
    if not insecure and not is_loopback_host(host):
        raise BatchSetupError(
            f"--scheduler {scheduler}: plain TCP to another machine lets anyone who can reach "
            "the port run code on every worker; use tls://HOST:PORT --tls DIR (aeroelastic-jsbsim "
            "cluster-certs DIR), or --insecure on a network you trust (docs/security.md)"
        )
    return None


def _probe_scheduler(address: str, security=None, timeout_s: float | None = None) -> None:
    """Ask ``address`` who it is, within ``timeout_s`` whatever the other end does.

    A port that accepts and never answers, a port that is not Dask's (an HTTP server), a
    refused TLS handshake or certificate: each is one :class:`BatchSetupError` line.
    """
    import asyncio

    from distributed.comm import connect

    kw = security.get_connection_args("client") if security is not None else {}
    timeout_s = CONNECT_TIMEOUT_S if timeout_s is None else timeout_s

    async def ask():
        comm = await connect(address, timeout=timeout_s, **kw)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    from concurrent.futures import ThreadPoolExecutor
    from urllib.parse import urlsplit

    parts = urlsplit(address)
    if parts.hostname and parts.port:  # a refused port is said at once (Dask's connect retries it)
        import socket

        try:
            socket.create_connection((parts.hostname, parts.port), timeout=timeout_s).close()
        except ConnectionRefusedError:
            raise BatchSetupError(f"--scheduler {address}: cannot connect: connection refused") from None
        except OSError:
            pass  # Dask's connect below says what it is
    try:  # in a thread of its own: works whether or not the caller runs an event loop (Jupyter)
        with ThreadPoolExecutor(1) as pool:
            info = pool.submit(asyncio.run, asyncio.wait_for(ask(), timeout_s)).result()
    except TimeoutError:
        raise BatchSetupError(
            f"--scheduler {address}: no answer from a Dask scheduler within {timeout_s:g} s"
        ) from None
    except MemoryError:  # another protocol's bytes read as Dask's frame lengths
        raise BatchSetupError(
            f"--scheduler {address}: not a Dask scheduler (it speaks another protocol)"
        ) from None
    except Exception as exc:
        raise BatchSetupError(f"--scheduler {address}: cannot connect: {_one_line(exc)}") from None
    if not isinstance(info, dict) or info.get("type") != "Scheduler":
        raise BatchSetupError(f"--scheduler {address}: not a Dask scheduler")


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, n_workers: int | None = None, security=None):
    """A ``distributed.Client`` to a scheduler or to a local cluster (a context manager).

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler, such as ``tls://10.0.0.5:8786`` (checked first by
        :func:`check_scheduler_address`).
    n_workers : int, optional
        Without ``scheduler``: processes of the local cluster (default all cores), one
        thread each, listening on 127.0.0.1 only, no dashboard.
    security : distributed.Security, optional
        The client's TLS settings (:func:`check_scheduler_address` returns them).

    Yields
    ------
    distributed.Client
        The connected client (closed, with the local cluster, on exit).

    Raises
    ------
    BatchSetupError
        Naming the address, when the scheduler does not answer as one within
        ``CONNECT_TIMEOUT_S`` or no worker joins within ``WORKER_WAIT_S``.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        _probe_scheduler(scheduler, security)
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S:g}s", security=security)
        except Exception as exc:
            raise BatchSetupError(f"--scheduler {scheduler}: cannot connect: {_one_line(exc)}") from None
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
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",  # scheduler, nannies and workers on loopback only
            dashboard_address="127.0.0.1:0",  # its HTTP routes on loopback, any free port
            scheduler_kwargs={"dashboard": False},
            silence_logs=40,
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


def _raise_terminated(signum, frame):
    raise _Terminated()


def _stop_signals():
    """SIGTERM raises :class:`_Terminated` in the main thread meanwhile (like Ctrl-C)."""
    return _signal_handler(signal.SIGTERM, _raise_terminated)


def _cluster_state(client) -> tuple[bool, int]:
    """(scheduler connected, number of workers) as the client last heard."""
    if client.status != "running":
        return False, 0
    try:
        return True, len(client.scheduler_info().get("workers", {}))
    except Exception:
        return False, 0
