"""The campaign engine's robustness (campaigns/envelope.run_campaign on campaigns/batch's cluster
and records), on short real flex737 cases: a failing case isolated and named, the summaries,
resume from the case records, the folder lock, SIGTERM, a lost worker, Ctrl-C on a cluster,
scheduler addresses refused or silent, and no file written through a link."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.campaigns import batch as batch_mod
from aeroelastic_jsbsim.campaigns.batch import (
    BatchInterrupted,
    BatchLost,
    BatchSetupError,
    check_scheduler_address,
    verify_case_csv,
)
from aeroelastic_jsbsim.campaigns.envelope import run_campaign
from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, run_maneuver
from aeroelastic_jsbsim.outputs import OutputBusyError, OutputLock, partials_of

AC = str(Path(__file__).resolve().parents[1] / "aircraft" / "flex737")
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(Path(__file__).resolve().parents[1])}


def _case(altitude_ft: float = 20000.0, duration_s: float = 0.5, **kw) -> ManeuverCase:
    return ManeuverCase(AC, altitude_ft=altitude_ft, duration_s=duration_s, **kw)


def _run(cases, out, **kw):
    return run_campaign(cases, out, progress=False, **{"n_workers": 1, **kw})


@pytest.fixture(scope="module")
def two_cases(tmp_path_factory):
    """Two finished cases (a: 241 frames) and their folder, copied by the tests that damage it."""
    out = tmp_path_factory.mktemp("two")
    cases = [("a", _case(duration_s=2.0)), ("b", _case(25000.0))]
    _run(cases, out)
    return cases, out


def _copy(src: Path, dst: Path) -> Path:
    dst.mkdir(parents=True, exist_ok=True)
    for p in src.iterdir():
        (dst / p.name).write_bytes(p.read_bytes())
    return dst


def test_failure_isolated_named_and_summaries_written(tmp_path):
    cases = [("a", _case()), ("b", _case(25000.0, divergence_bound=1e-12)), ("c", _case(30000.0))]
    seen = []
    rep = _run(cases, tmp_path, n_workers=2, on_failure=seen.append).report
    assert [r.status for r in rep.results] == ["ok", "failed", "ok"]
    assert [r.case for r in seen] == ["b"] and "elastic response beyond the bound" in seen[0].error
    assert "\n" not in seen[0].error
    # the client wrote c.csv from the worker's history: the same case run on its own, here. Equal
    # to round-off, not byte for byte: the worker's BLAS runs one thread (Dask's default) and may
    # sum in another order, and a CSV's 9 digits show that in values that are round-off-sized
    # themselves (the elastic coordinates at the trim, ~1e-19 ft; the increments of this steady
    # flight, ~1e-3 lbf, differences of ~1e4 lbf terms): to 1e-7 of each column's largest value
    ref = run_maneuver(dataclasses.replace(cases[2][1], csv=str(tmp_path / "ref.csv")))
    got_text, ref_text = ((tmp_path / n).read_text().splitlines() for n in ("c.csv", "ref.csv"))
    assert got_text[0] == ref_text[0] and len(got_text) == len(ref_text)
    got, want = (np.loadtxt(tmp_path / n, delimiter=",", skiprows=1) for n in ("c.csv", "ref.csv"))
    np.testing.assert_array_equal(got[:, 0], want[:, 0])  # the same frames
    scale = np.abs(want).max(axis=0)
    assert np.all(np.abs(got - want) <= 1e-7 * scale + 1e-12), "c.csv differs from the case run alone"
    assert not (tmp_path / "b.csv").exists()
    js = json.loads((tmp_path / "summary.json").read_text())
    assert [c["case"] for c in js["cases"]] == ["a", "b", "c"]
    assert js["cases"][2]["peaks"]["nz_cg_g"] == pytest.approx(ref.peaks()["nz_cg_g"], rel=1e-12)
    assert js["cases"][2]["trim"]["altitude_ft"] == pytest.approx(30000.0, abs=1.0)
    lines = (tmp_path / "summary.csv").read_text().splitlines()
    assert lines[0].startswith("case,status,wall_s,error,warnings,trim_alpha_deg,")
    assert lines[2].startswith("b,failed,") and lines[3].startswith("c,ok,")
    assert verify_case_csv(tmp_path / "c.csv", cases[2][1])[0] is not None  # its record is in


def test_duplicate_names_and_empty_refused(tmp_path):
    with pytest.raises(ValueError, match=r"duplicate case names \['same'\]"):
        _run([("same", _case()), ("same", _case(25000.0))], tmp_path)
    with pytest.raises(ValueError, match="no cases"):
        _run([], tmp_path)
    assert list(tmp_path.iterdir()) == []  # refused before anything ran


def test_resume_skips_complete_csvs_and_reruns_partial_ones(two_cases, tmp_path):
    cases, done = two_cases
    out = _copy(done, tmp_path / "o")
    a_bytes, b_bytes = (out / "a.csv").read_bytes(), (out / "b.csv").read_bytes()
    a_mtime = (out / "a.csv").stat().st_mtime_ns
    (out / "b.csv").unlink()
    (out / "b.csv.123-0badf00d.partial").write_bytes(b_bytes[:1000])  # an interrupted write
    rep = _run(cases, out, resume=True).report
    assert [r.status for r in rep.results] == ["skipped", "ok"]
    assert rep.results[0].peaks == json.loads((done / "summary.json").read_text())["cases"][0]["peaks"]
    assert (out / "a.csv").stat().st_mtime_ns == a_mtime and (out / "a.csv").read_bytes() == a_bytes
    assert (out / "b.csv").read_bytes() == b_bytes
    assert not partials_of(out / "b.csv")


@pytest.mark.parametrize("damage", ["truncated", "garbage_line", "other_case", "no_record", "no_summary"])
def test_resume_reruns_a_csv_that_is_not_its_cases_finished_one(two_cases, tmp_path, damage):
    cases, done = two_cases
    out = _copy(done, tmp_path / "o")
    whole = (done / "a.csv").read_bytes()
    a = out / "a.csv"
    if damage == "truncated":  # cut to 49 of 241 rows, still ending in a newline
        a.write_bytes(b"".join(whole.splitlines(keepends=True)[:50]))
    elif damage == "garbage_line":
        lines = whole.splitlines(keepends=True)
        a.write_bytes(b"".join(lines[:100] + [b"\xff\xfe garbage,\n"] + lines[101:]))
    elif damage == "other_case":
        cases = [("a", _case(duration_s=1.5)), cases[1]]  # the case changed since
    elif damage == "no_record":
        (out / "a.csv.done.json").unlink()
    else:  # header-only CSV, no summary.json: rerun, no traceback
        a.write_bytes(whole.splitlines(keepends=True)[0])
        (out / "summary.json").unlink()
    rep = _run(cases, out, resume=True).report
    assert [r.status for r in rep.results] == ["ok", "skipped"]
    rows = 181 if damage == "other_case" else 241
    assert a.read_bytes().count(b"\n") == rows + 1
    if damage != "other_case":
        assert a.read_bytes() == whole  # the same case again: the same bytes


def test_second_batch_into_one_folder_refused_and_first_untouched(tmp_path):
    cases = [("a", _case())]
    with OutputLock(tmp_path / "batch", what="batch"):  # as a running batch holds it
        with pytest.raises(OutputBusyError, match=rf"being written by another batch \(pid {os.getpid()}\)"):
            _run(cases, tmp_path)
        assert sorted(q.name for q in tmp_path.iterdir()) == ["batch.lock"]  # nothing else written
    _run(cases, tmp_path)
    assert "batch.lock" not in {q.name for q in tmp_path.iterdir()}


def test_sigterm_stops_the_batch_and_writes_the_summary(tmp_path):
    cases = [(f"c{i}", _case(15000.0 + 1000.0 * i, duration_s=3.0)) for i in range(8)]

    def term_after_first_case():
        for _ in range(2400):
            if (tmp_path / "c0.csv.done.json").exists():
                break
            time.sleep(0.05)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=term_after_first_case, daemon=True).start()
    with pytest.raises(BatchInterrupted) as info:
        _run(cases, tmp_path)
    assert info.value.signal_number == signal.SIGTERM
    rows = json.loads((tmp_path / "summary.json").read_text())["cases"]
    status = [r["status"] for r in rows]
    assert status[0] == "ok" and "cancelled" in status and len(rows) == 8
    for r in rows:  # a case is 'ok' with its CSV and record, or it left no CSV
        assert (r["status"] == "ok") == (tmp_path / f"{r['case']}.csv").exists()


def _scheduler(tmp_path):
    sfile = tmp_path / "scheduler.json"
    cmd = [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
    proc = subprocess.Popen(
        [*cmd, "--scheduler-file", str(sfile)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=ENV
    )
    for _ in range(400):
        if sfile.exists() and sfile.stat().st_size:
            return proc, json.loads(sfile.read_text())["address"]
        time.sleep(0.05)
    proc.kill()
    raise RuntimeError("the scheduler did not start")


def _worker(address):
    return subprocess.Popen(
        [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )


def _when_a_case_task_runs(address: str, then, timeout_s: float = 300.0) -> threading.Thread:
    """Call ``then()`` from a thread once a worker holds a case task (a second client watches)."""

    def watch():
        from distributed import Client

        with Client(address, timeout="30s", set_as_default=False) as c:
            deadline = time.time() + timeout_s
            while time.time() < deadline:
                if any(str(k).startswith("cases-") for ks in c.processing().values() for k in ks):
                    break
                time.sleep(0.05)
        then()

    t = threading.Thread(target=watch, daemon=True)
    t.start()
    return t


def _joined(address: str) -> None:
    from distributed import Client

    with Client(address, timeout="30s", set_as_default=False) as c:
        c.wait_for_workers(1, timeout=120)


def test_batch_ends_with_summary_when_its_only_worker_is_killed(tmp_path, monkeypatch):
    sched, address = _scheduler(tmp_path)
    worker = _worker(address)
    out = tmp_path / "out"
    try:
        _joined(address)
        monkeypatch.setattr(batch_mod, "WORKER_WAIT_S", 3.0)
        cases = [("slow", _case(duration_s=300.0)), ("next", _case(25000.0))]
        _when_a_case_task_runs(address, lambda: (time.sleep(0.5), worker.kill()))  # kill -9, mid-case
        t0 = time.monotonic()
        with pytest.raises(BatchLost, match="no worker left for 3 s with 2 case"):
            run_campaign(cases, out, scheduler=address, progress=False)
        assert time.monotonic() - t0 < 60
        rows = json.loads((out / "summary.json").read_text())["cases"]
        assert [r["status"] for r in rows] == ["failed", "failed"]
        assert rows[0]["error"].startswith("BatchLost: ")
    finally:
        for p in (worker, sched):
            p.kill()
            p.wait()


def test_ctrl_c_on_a_cluster_writes_the_task_its_worker_then_finishes(tmp_path):
    sched, address = _scheduler(tmp_path)
    worker = _worker(address)
    out = tmp_path / "out"
    cases = [(n, _case(h, duration_s=20.0)) for n, h in (("a", 15000.0), ("b", 20000.0), ("c", 25000.0))]
    try:
        _joined(address)
        _when_a_case_task_runs(address, lambda: os.kill(os.getpid(), signal.SIGINT))
        with pytest.raises(BatchInterrupted):
            run_campaign(cases, out, scheduler=address, progress=False)
        rows = json.loads((out / "summary.json").read_text())["cases"]
        status = {r["case"]: r["status"] for r in rows}
        assert status["a"] == "ok" and "cancelled" in status.values(), rows  # a finished on its worker
        assert set(status.values()) <= {"ok", "cancelled", "interrupted"}
        for n, s in status.items():  # written whole with its record, or not at all
            row, _ = verify_case_csv(out / f"{n}.csv", dict(cases)[n])
            assert (row is not None) == (s == "ok")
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
        run_campaign([("a", _case())], tmp_path / "o", scheduler=address)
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
            run_campaign([("a", _case())], tmp_path, scheduler=f"tcp://127.0.0.1:{h.server_address[1]}")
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
        run_campaign([("a", _case())], tmp_path / "o", scheduler=address)
    assert not (tmp_path / "o").exists()
    assert check_scheduler_address("tcp://127.0.0.1:8786") is None  # loopback stays plain
    assert check_scheduler_address(address, insecure=True) is None  # on purpose


def test_summary_path_that_is_a_link_refused_before_any_case_runs(tmp_path):
    (tmp_path / "elsewhere.csv").write_text("keep\n")
    (tmp_path / "summary.csv").symlink_to(tmp_path / "elsewhere.csv")
    with pytest.raises(ValueError, match="summary.csv: a symbolic link is there"):
        _run([("a", _case())], tmp_path)
    assert not (tmp_path / "a.csv").exists() and (tmp_path / "elsewhere.csv").read_text() == "keep\n"
