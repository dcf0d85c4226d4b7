"""Batch engine figures on this machine: the 20-case Fig. 3 batch (4 altitudes x 5 Mach,
``aircraft/flex737/cases/fig3_altitude_mach.json``) through the command line.

1. Wall time on the local Dask cluster (all cores) against one worker (``--jobs 1``).
2. The same batch on a scheduler and a worker started separately on localhost
   (``dask scheduler``, ``dask worker``): CSVs byte-identical to the local run.
3. Ctrl-C (SIGINT to the process group, as a terminal sends it) after ``--interrupt-after``
   CSVs are written: time to exit, exit status, finished CSVs identical to the uninterrupted
   run, no ``.partial`` identical to a complete CSV, cases never started; then ``--resume``
   completes the rest and the final set equals the uninterrupted run byte for byte.

Usage: ``python scripts/bench_batch.py [--duration-s 15] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
AC = ROOT / "aircraft" / "flex737"
CASES = AC / "cases" / "fig3_altitude_mach.json"
CLI = [sys.executable, "-m", "aeroelastic_jsbsim.cli", "maneuver", str(AC), "--batch", str(CASES)]


def run(out: Path, *extra: str) -> float:
    for p in out.glob("*") if out.exists() else ():
        p.unlink()
    t0 = time.perf_counter()
    subprocess.run([*CLI, "-o", str(out), *extra], check=True, capture_output=True)
    return time.perf_counter() - t0


def csvs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.csv")) if not p.name.startswith("summary")}


def start(cmd: list[str], **kw) -> subprocess.Popen:
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **kw)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration-s", default="15", help="simulated time per case, s (default 15, Fig. 3)")
    ap.add_argument("--interrupt-after", type=int, default=6, help="CSVs written before Ctrl-C")
    ap.add_argument("--work", default="bench_batch_out", help="scratch folder")
    ap.add_argument("--repeat", type=int, default=3, help="local / one-worker runs, alternated")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    work = Path(a.work).resolve()
    work.mkdir(exist_ok=True)
    for p in work.rglob("*"):
        if p.is_file():
            p.unlink()
    dur = ["--duration-s", a.duration_s]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    os.environ.update(env)
    res: dict = {"cases": 20, "duration_s": float(a.duration_s), "cores": os.cpu_count()}
    local, one = [], []
    for _ in range(a.repeat):  # alternated: the machine's load changes under us
        local.append(run(work / "local", *dur))
        one.append(run(work / "one", *dur, "--jobs", "1"))
    res["wall_local_s"] = sorted(local)
    res["wall_one_worker_s"] = sorted(one)
    res["ratio_one_worker_over_local_min"] = min(one) / min(local)
    res["ratio_one_worker_over_local_median"] = statistics.median(one) / statistics.median(local)
    ref = csvs(work / "local")
    res["local_equals_one_worker"] = ref == csvs(work / "one")

    port = "8799"
    dask = [sys.executable, "-m", "dask"]
    sched = start([*dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"])
    worker = start(
        [*dask, "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1", "--nworkers", "1", "--no-dashboard"]
    )
    try:
        time.sleep(3.0)
        res["wall_scheduler_s"] = run(work / "sched", *dur, "--scheduler", f"tcp://127.0.0.1:{port}")
        res["scheduler_equals_local"] = csvs(work / "sched") == ref
    finally:
        for p in (worker, sched):
            p.send_signal(signal.SIGINT)
            p.wait(timeout=30)

    out = work / "interrupted"
    proc = subprocess.Popen(
        [*CLI, "-o", str(out), *dur],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    while proc.poll() is None and (not out.exists() or len(csvs(out)) < a.interrupt_after):
        time.sleep(0.05)
    t0 = time.perf_counter()
    os.killpg(proc.pid, signal.SIGINT)
    err = proc.communicate(timeout=60)[1].decode()
    res["sigint_exit_s"] = time.perf_counter() - t0
    res["sigint_status"] = proc.returncode
    res["sigint_message"] = err.strip().splitlines()[-1] if err.strip() else ""
    done = csvs(out)
    res["finished_csvs"] = len(done)
    res["finished_identical"] = all(ref[k] == v for k, v in done.items())
    partials = sorted(out.glob("*.partial"))
    res["partials"] = [p.name for p in partials]
    res["partial_looks_complete"] = any(p.read_bytes() == ref.get(p.name.rsplit(".", 2)[0]) for p in partials)
    summary = json.loads((out / "summary.json").read_text())
    st = [c["status"] for c in summary["cases"]]
    res["statuses"] = {s: st.count(s) for s in sorted(set(st))}
    never = [c["case"] for c in summary["cases"] if c["status"] == "cancelled"]
    res["cancelled_never_started"] = all(
        not (out / f"{n}.csv").exists() and not list(out.glob(f"{n}.csv.*.partial")) for n in never
    )
    res["wall_resume_s"] = run(out, *dur, "--resume")
    res["resumed_equals_uninterrupted"] = csvs(out) == ref and not list(out.glob("*.partial"))
    if a.json:
        json.dump(res, sys.stdout, indent=1)
        print()
    else:
        for k, v in res.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
