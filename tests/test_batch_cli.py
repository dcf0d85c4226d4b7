"""maneuver --batch on Dask through the command line: a scheduler and a worker started
separately give the local run's CSVs byte for byte; Ctrl-C stops the batch (exit 130,
finished CSVs intact, pending cases never started) and --resume completes it to the
uninterrupted result byte for byte."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aeroelastic_jsbsim.cli import main

AC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"
ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def _csvs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.csv")) if not p.name.startswith("summary")}


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    """Eight short Fig. 3-style doublet cases (2 altitudes x 4 Mach, 1.5 s) and the local run."""
    d = tmp_path_factory.mktemp("batch")
    cases = [
        {"name": f"h{h // 1000}k_M{round(m * 100)}", "altitude_ft": h, "mach": m}
        for h in (15000, 25000)
        for m in (0.55, 0.6, 0.65, 0.7)
    ]
    spec = d / "cases.json"
    spec.write_text(
        json.dumps(
            {
                "defaults": {
                    "duration_s": 1.5,
                    "input": ["elevator-doublet:amplitude_deg=2,start_s=0.2,period_s=1,ramp_s=0.1"],
                },
                "cases": cases,
            }
        )
    )
    rc = main(["maneuver", str(AC), "--batch", str(spec), "-o", str(d / "local"), "--jobs", "2"])
    assert rc == 0
    ref = _csvs(d / "local")
    assert len(ref) == 8 and all(v.count(b"\n") == 182 for v in ref.values())  # header + 181 frames
    return spec, ref, d


def test_scheduler_and_worker_started_separately_give_identical_csvs(batch, tmp_path):
    spec, ref, _ = batch
    sfile = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": ENV}
    sched = subprocess.Popen(
        [
            *dask,
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(sfile),
        ],
        **quiet,
    )
    worker = None
    try:
        for _ in range(300):
            if sfile.exists() and sfile.stat().st_size:
                break
            time.sleep(0.05)
        address = json.loads(sfile.read_text())["address"]
        worker = subprocess.Popen(
            [*dask, "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard"], **quiet
        )
        rc = main(
            ["maneuver", str(AC), "--batch", str(spec), "-o", str(tmp_path / "out"), "--scheduler", address]
        )
        assert rc == 0
        assert _csvs(tmp_path / "out") == ref
        summary = json.loads((tmp_path / "out" / "summary.json").read_text())
        assert summary["n_workers"] == 1 and {c["status"] for c in summary["cases"]} == {"ok"}
    finally:
        for p in (worker, sched):
            if p is not None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()


def test_ctrl_c_stops_the_batch_and_resume_completes_it_byte_for_byte(batch, tmp_path):
    spec, ref, _ = batch
    out = tmp_path / "out"
    cmd = [
        sys.executable,
        "-m",
        "aeroelastic_jsbsim.cli",
        "maneuver",
        str(AC),
        "--batch",
        str(spec),
        "-o",
        str(out),
        "--jobs",
        "1",
    ]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV, start_new_session=True
    )
    while proc.poll() is None and len(_csvs(out) if out.exists() else {}) < 2:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    t0 = time.perf_counter()
    err = proc.communicate(timeout=60)[1].decode()
    exit_s = time.perf_counter() - t0
    assert proc.returncode == 130, err
    assert "interrupted" in err.strip().splitlines()[-1] and "Traceback" not in err
    assert exit_s < 15.0
    done = _csvs(out)
    assert 2 <= len(done) < 8 and all(ref[k] == v for k, v in done.items())  # finished ones intact
    for p in out.glob("*.partial"):  # a stopped case (NAME.csv.PID-RANDOM.partial): never the complete file
        assert p.read_bytes() != ref[p.name.rsplit(".", 2)[0]]
    rows = json.loads((out / "summary.json").read_text())["cases"]
    status = {r["case"]: r["status"] for r in rows}
    ok = {f"{k}.csv" for k, s in status.items() if s == "ok"}
    assert ok <= set(done)  # a CSV renamed just before the stop, without its record, is rerun
    assert all(
        status[k[:-4]] == "interrupted" and not (out / f"{k}.done.json").exists() for k in set(done) - ok
    )
    never = [k for k, s in status.items() if s == "cancelled"]
    assert never and all(
        not (out / f"{k}.csv").exists() and not list(out.glob(f"{k}.csv.*.partial")) for k in never
    )  # pending cases were not started
    before = {k: (out / k).stat().st_mtime_ns for k in ok}
    rc = main(["maneuver", str(AC), "--batch", str(spec), "-o", str(out), "--jobs", "2", "--resume"])
    assert rc == 0
    assert _csvs(out) == ref and not list(out.glob("*.partial"))
    assert all((out / k).stat().st_mtime_ns == t for k, t in before.items())  # skipped, not rerun
    rows = json.loads((out / "summary.json").read_text())["cases"]
    assert sorted(r["status"] for r in rows) == sorted(["skipped"] * len(ok) + ["ok"] * (8 - len(ok)))
