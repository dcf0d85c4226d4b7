"""The Dask batch engine (campaigns.batch) on a cheap runner: isolation, summaries, resume."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import cloudpickle
import pytest

from aeroelastic_jsbsim.campaigns import batch as batch_mod
from aeroelastic_jsbsim.campaigns.batch import (
    BatchInterrupted,
    BatchLost,
    BatchSetupError,
    check_scheduler_address,
    csv_is_complete,
    run_batch,
)
from aeroelastic_jsbsim.outputs import OutputBusyError, OutputLock, SafeOutput, partials_of

cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers need not import tests/


def ramp_runner(case):
    """Writes ``n`` rows of (i, -i); fails when asked; a float ``fail`` sleeps that long first."""
    path, n, fail = case
    if fail is True:
        raise RuntimeError(f"trim failed for {path}\nsecond line not shown")
    if fail:
        time.sleep(fail)
    with SafeOutput(path) as out:
        out.write("time_s,x\n")
        for i in range(n):
            out.write(f"{i},{-i}\n")
    return {"trim": {"alpha_deg": 1.5}, "peaks": {"x": float(n - 1)}, "warnings": [f"n={n}"]}


def _cases(out, spec):
    return [(name, (str(out / f"{name}.csv"), n, fail)) for name, n, fail in spec]


def test_failure_isolated_named_and_summaries_written(tmp_path):
    spec = [("a", 3, False), ("b", 4, True), ("c", 5, False)]
    seen = []
    rep = run_batch(
        _cases(tmp_path, spec), ramp_runner, tmp_path, n_workers=2, progress=False, on_failure=seen.append
    )
    assert [r.status for r in rep.results] == ["ok", "failed", "ok"]
    assert [r.case for r in seen] == ["b"] and seen[0].error.startswith("RuntimeError: trim failed for")
    assert "second line" not in seen[0].error
    assert (tmp_path / "c.csv").read_text() == "time_s,x\n0,0\n1,-1\n2,-2\n3,-3\n4,-4\n"
    assert not (tmp_path / "b.csv").exists()
    js = json.loads((tmp_path / "summary.json").read_text())
    assert [c["case"] for c in js["cases"]] == ["a", "b", "c"]
    assert js["cases"][2]["peaks"] == {"x": 4.0} and js["cases"][2]["warnings"] == ["n=5"]
    lines = (tmp_path / "summary.csv").read_text().splitlines()
    assert lines[0] == "case,status,wall_s,error,warnings,trim_alpha_deg,peak_x"
    assert lines[3].startswith("c,ok,") and lines[3].endswith(",n=5,1.5,4")


def test_duplicate_names_and_empty_refused(tmp_path):
    with pytest.raises(ValueError, match=r"duplicate case names \['same'\]"):
        run_batch(_cases(tmp_path, [("same", 2, False), ("same", 3, False)]), ramp_runner, tmp_path)
    with pytest.raises(ValueError, match="no cases"):
        run_batch([], ramp_runner, tmp_path)
    assert list(tmp_path.iterdir()) == []  # refused before anything ran


def test_resume_skips_complete_csvs_and_reruns_partial_ones(tmp_path):
    spec = [("a", 3, False), ("b", 4, False)]
    cases = _cases(tmp_path, spec)
    run_batch(cases, ramp_runner, tmp_path, n_workers=1, progress=False)
    a_stat = (tmp_path / "a.csv").stat()
    (tmp_path / "b.csv").unlink()
    (tmp_path / "b.csv.123-0badf00d.partial").write_text("time_s,x\n0,0\n1,")  # an interrupted case
    assert not csv_is_complete(tmp_path / "b.csv")
    rep = run_batch(cases, ramp_runner, tmp_path, n_workers=1, resume=True, progress=False)
    assert [r.status for r in rep.results] == ["skipped", "ok"]
    assert rep.results[0].peaks == {"x": 2.0}  # kept from the case's record
    assert (tmp_path / "a.csv").stat().st_mtime_ns == a_stat.st_mtime_ns
    assert (tmp_path / "b.csv").read_text() == "time_s,x\n0,0\n1,-1\n2,-2\n3,-3\n"
    assert not partials_of(tmp_path / "b.csv")


@pytest.mark.parametrize("damage", ["truncated", "garbage_line", "other_case", "no_record", "no_summary"])
def test_resume_reruns_a_csv_that_is_not_its_cases_finished_one(tmp_path, damage):
    cases = _cases(tmp_path, [("a", 241, False), ("b", 5, False)])
    run_batch(cases, ramp_runner, tmp_path, n_workers=1, progress=False)
    whole = (tmp_path / "a.csv").read_bytes()
    a = tmp_path / "a.csv"
    if damage == "truncated":  # cut to 49 of 241 rows, still ending in a newline
        a.write_bytes(b"".join(whole.splitlines(keepends=True)[:50]))
    elif damage == "garbage_line":
        lines = whole.splitlines(keepends=True)
        a.write_bytes(b"".join(lines[:100] + [b"\xff\xfe garbage,\n"] + lines[101:]))
    elif damage == "other_case":
        cases[0] = ("a", (cases[0][1][0], 240, False))  # the case changed since
    elif damage == "no_record":
        (tmp_path / "a.csv.done.json").unlink()
    else:  # header-only CSV, no summary.json: rerun, no traceback
        a.write_text("time_s,x\n")
        (tmp_path / "summary.json").unlink()
    rep = run_batch(cases, ramp_runner, tmp_path, n_workers=1, resume=True, progress=False)
    assert [r.status for r in rep.results] == ["ok", "skipped"]
    n = 240 if damage == "other_case" else 241
    assert a.read_bytes() == b"time_s,x\n" + b"".join(f"{i},{-i}\n".encode() for i in range(n))
    assert rep.results[0].peaks == {"x": float(n - 1)}  # the new run's, not the old summary's


def test_second_batch_into_one_folder_refused_and_first_untouched(tmp_path):
    cases = _cases(tmp_path, [("a", 3, False)])
    with OutputLock(tmp_path / "batch", what="batch"):  # as a running batch holds it
        with pytest.raises(OutputBusyError, match=rf"being written by another batch \(pid {os.getpid()}\)"):
            run_batch(cases, ramp_runner, tmp_path, n_workers=1, progress=False)
        assert sorted(q.name for q in tmp_path.iterdir()) == ["batch.lock"]  # nothing else written
    run_batch(cases, ramp_runner, tmp_path, n_workers=1, progress=False)
    assert "batch.lock" not in {q.name for q in tmp_path.iterdir()}


def test_sigterm_stops_the_batch_and_writes_the_summary(tmp_path):
    cases = _cases(tmp_path, [(f"c{i}", 3, 0.5 if i else False) for i in range(8)])

    def term_after_first_case():
        for _ in range(1200):
            if (tmp_path / "c0.csv.done.json").exists():
                break
            time.sleep(0.05)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=term_after_first_case, daemon=True).start()
    with pytest.raises(BatchInterrupted) as info:
        run_batch(cases, ramp_runner, tmp_path, n_workers=1, progress=False)
    assert info.value.signal_number == signal.SIGTERM
    rows = json.loads((tmp_path / "summary.json").read_text())["cases"]
    status = [r["status"] for r in rows]
    assert status[0] == "ok" and "cancelled" in status and len(rows) == 8


# a separate scheduler and worker import this module by name (Dask pickles the runner by reference)
ENV = {
    **os.environ,
    "PYTHONPATH": os.pathsep.join([str(Path(__file__).parents[1]), str(Path(__file__).parent)]),
}


def _scheduler(tmp_path, *extra):
    sfile = tmp_path / "scheduler.json"
    cmd = [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
    proc = subprocess.Popen(
        [*cmd, "--scheduler-file", str(sfile), *extra],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )
    for _ in range(400):
        if sfile.exists() and sfile.stat().st_size:
            return proc, json.loads(sfile.read_text())["address"]
        time.sleep(0.05)
    proc.kill()
    raise RuntimeError("the scheduler did not start")


def _worker_joined(address: str, timeout_s: float = 120.0) -> None:
    from distributed import Client

    with Client(address, timeout="30s") as c:
        c.wait_for_workers(1, timeout=timeout_s)


def test_batch_ends_with_summary_when_its_only_worker_is_killed(tmp_path, monkeypatch):
    sched, address = _scheduler(tmp_path)
    worker = subprocess.Popen(
        [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )
    out = tmp_path / "out"

    def kill_once_a_case_runs():
        for _ in range(2400):
            if out.is_dir() and list(out.glob("*.partial")):
                break
            time.sleep(0.05)
        worker.kill()  # kill -9 of the only worker, mid-case

    try:
        _worker_joined(address)
        monkeypatch.setattr(batch_mod, "WORKER_WAIT_S", 3.0)
        cases = [(n, (str(out / f"{n}.csv"), 30.0)) for n in ("slow", "next")]
        threading.Thread(target=kill_once_a_case_runs, daemon=True).start()
        t0 = time.monotonic()
        with pytest.raises(BatchLost, match="no worker left for 3 s with 2 case"):
            run_batch(cases, slow_writer, out, scheduler=address, progress=False)
        assert time.monotonic() - t0 < 25
        rows = json.loads((out / "summary.json").read_text())["cases"]
        assert [r["status"] for r in rows] == ["failed", "failed"]
        assert rows[0]["error"].startswith("BatchLost: ")
    finally:
        for p in (worker, sched):
            p.kill()
            p.wait()


def test_scheduler_port_that_accepts_but_never_answers_fails_within_the_timeout(tmp_path, monkeypatch):
    monkeypatch.setattr(batch_mod, "CONNECT_TIMEOUT_S", 2.0)
    srv = socket.create_server(("127.0.0.1", 0))
    held = []
    threading.Thread(target=lambda: held.append(srv.accept()), daemon=True).start()
    address = f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    t0 = time.monotonic()
    with pytest.raises(BatchSetupError, match="no answer from a Dask scheduler within 2 s"):
        run_batch(_cases(tmp_path / "o", [("a", 3, False)]), ramp_runner, tmp_path / "o", scheduler=address)
    assert time.monotonic() - t0 < 6
    assert not (tmp_path / "o").exists()  # a failed connect leaves no folder
    srv.close()


def test_http_port_as_scheduler_is_one_line(tmp_path, monkeypatch):
    import http.server

    monkeypatch.setattr(batch_mod, "CONNECT_TIMEOUT_S", 2.0)
    h = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    threading.Thread(target=h.serve_forever, daemon=True).start()
    try:
        with pytest.raises(
            BatchSetupError, match=r"--scheduler tcp://127\.0\.0\.1:\d+: (no answer|not a Dask)"
        ):
            run_batch(
                _cases(tmp_path, [("a", 3, False)]),
                ramp_runner,
                tmp_path,
                scheduler=f"tcp://127.0.0.1:{h.server_address[1]}",
            )
    finally:
        h.shutdown()


@pytest.mark.parametrize("address", ["tcp://10.0.0.5:8786", "10.0.0.5:8786", "tcp://cluster.example:8786"])
def test_plain_tcp_to_another_machine_refused_before_any_connection(tmp_path, monkeypatch, address):
    def no_connect(*a, **k):
        raise AssertionError("a connection was attempted")

    monkeypatch.setattr(socket.socket, "connect", no_connect)
    monkeypatch.setattr(socket.socket, "connect_ex", no_connect)
    monkeypatch.setattr(socket, "create_connection", no_connect)
    monkeypatch.setattr(socket, "getaddrinfo", no_connect)  # not even a name lookup
    monkeypatch.setattr(batch_mod, "_probe_scheduler", no_connect)
    with pytest.raises(BatchSetupError, match="plain TCP to another machine .*--insecure"):
        run_batch(_cases(tmp_path / "o", [("a", 3, False)]), ramp_runner, tmp_path / "o", scheduler=address)
    assert not (tmp_path / "o").exists()
    assert check_scheduler_address("tcp://127.0.0.1:8786") is None  # loopback stays plain
    assert check_scheduler_address(address, insecure=True) is None  # on purpose


def test_summary_path_that_is_a_link_refused_before_any_case_runs(tmp_path):
    (tmp_path / "elsewhere.csv").write_text("keep\n")
    (tmp_path / "summary.csv.partial").symlink_to(tmp_path / "elsewhere.csv")  # never used: names are unique
    (tmp_path / "summary.csv").symlink_to(tmp_path / "elsewhere.csv")
    with pytest.raises(ValueError, match="summary.csv: a symbolic link is there"):
        run_batch(_cases(tmp_path, [("a", 3, False)]), ramp_runner, tmp_path, n_workers=1, progress=False)
    assert not (tmp_path / "a.csv").exists() and (tmp_path / "elsewhere.csv").read_text() == "keep\n"


def slow_writer(case):
    """Opens its CSV (a .partial appears), then takes ``sleep_s`` to finish it."""
    path, sleep_s = case
    with SafeOutput(path) as out:
        out.write("time_s,x\n")
        time.sleep(sleep_s)
        out.write("0,0\n")
    return {"peaks": {"x": 0.0}}


def test_ctrl_c_on_a_cluster_records_the_case_its_worker_then_finishes(tmp_path):
    sched, address = _scheduler(tmp_path)
    worker = subprocess.Popen(
        [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )
    out = tmp_path / "out"
    cases = [(n, (str(out / f"{n}.csv"), 3.0)) for n in ("a", "b", "c")]

    def ctrl_c_once_a_case_runs():
        for _ in range(1200):
            if out.is_dir() and list(out.glob("*.partial")):
                break
            time.sleep(0.05)
        os.kill(os.getpid(), signal.SIGINT)

    try:
        _worker_joined(address)
        threading.Thread(target=ctrl_c_once_a_case_runs, daemon=True).start()
        with pytest.raises(BatchInterrupted):
            run_batch(cases, slow_writer, out, scheduler=address, progress=False)
        rows = json.loads((out / "summary.json").read_text())["cases"]
        status = sorted(r["status"] for r in rows)
        assert status == ["cancelled", "cancelled", "ok"], rows  # the running one finished on its worker
    finally:
        for p in (worker, sched):
            p.kill()
            p.wait()
