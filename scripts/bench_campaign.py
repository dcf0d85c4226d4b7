"""A gust-loads envelope campaign against one single-case ``maneuver`` process, side by side.

In one run: the machine's load and busiest processes, one single-case ``maneuver`` process
(a fed 1-cosine gust with section loads, the envelope's own kind of case) timed before and
after, the envelope (``gust-loads --altitudes-ft ... --machs ...``) on ``--jobs 2`` and, with
``--one-worker``, on ``--jobs 1``; the ratio of each envelope to the mean single case, the 2/1
speed-up and parallel efficiency, and the per-case cost breakdown: of the single case in a
fresh process, stage by stage (``--breakdown``), and of the campaign (its timings.json).

With ``--one-worker`` it also splits the command into its serial and parallel parts by the
model T1 = S + P, T2 = S + P/2 (``model_serial_s``, ``model_parallel_s``); the client's own
time per stage is in each run's ``timings.json`` (``client_s``).

Usage: python scripts/bench_campaign.py [--altitudes-ft 25000,28000,31000,34000]
       [--machs 0.60,0.64,0.68,0.72,0.76] [--one-worker] [--breakdown] [--repeat N] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
AC = str(ROOT / "aircraft" / "flex737")

FRESH_BREAKDOWN = r"""
import json, sys, time
t0 = time.perf_counter()
from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns import maneuvers as mv
from aeroelastic_jsbsim.campaigns.gust_loads import gust_cases
from aeroelastic_jsbsim.coupling.logs import CsvLog, history_columns
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
T = {"imports": time.perf_counter() - t0}
cfg = load_aircraft_dir(sys.argv[1])
case = gust_cases(cfg, sys.argv[2], 25000.0, 0.7, gradients_ft=(130.0,))[0][1]
t = time.perf_counter()
sim = FlexibleSimulation(cfg, evaluate_every=1, publish_every=0, loads=True, rom_schedule=False)
T["jsbsim_load"] = time.perf_counter() - t
sim.trim(case.altitude_ft, mach=case.mach)
T["trim"] = sim.setup_timings["trim_s"]
T["rom_build"] = sim.setup_timings["rom_s"]
T["attach_other"] = sim.setup_timings["attach_s"] - sim.setup_timings["rom_s"]
sim.set_inputs([])
t = time.perf_counter()
sim.set_gust_field(mv.case_gust_fields(case, sim)[0])
T["gust_force_precompute"] = time.perf_counter() - t
cols, row = history_columns(sim, 4)
t = time.perf_counter()
rows = [row()]
while sim.time_s < case.duration_s - 1e-9:
    sim.step()
    rows.append(row())
T["frames"] = time.perf_counter() - t
t = time.perf_counter()
log = CsvLog(sys.argv[2] + "/case.csv", cols)
for r in rows:
    log.row(r)
log.finish()
T["writing"] = time.perf_counter() - t
T["total"] = time.perf_counter() - t0
print(json.dumps(T))
"""


def machine() -> dict:
    top = subprocess.run(
        ["ps", "-eo", "pcpu,etimes,args", "--sort=-pcpu"], capture_output=True, text=True
    ).stdout.splitlines()[:8]
    return {"uptime": subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip(), "top": top}


def timed(cmd: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if r.returncode:
        raise SystemExit(f"{' '.join(cmd[:6])} ... failed: {r.stderr[-800:]}")
    return time.perf_counter() - t0


def cpu_model(wall_s: float, t: dict) -> dict:
    """The 2-vs-1 efficiency a quiet 2-core machine would give, from one --jobs 2 run's CPU times.

    On a loaded machine the walls say little; CPU times much less depend on the load. The
    command's serial part S is its wall outside the workers' run (``wall_s`` less the
    campaign's ``wait``, the client's writing between results included: an over-estimate);
    the workers' CPU W and the client's CPU while they run C share 2 cores with 2 workers
    and one core each with 1 worker: T1 = S + max(W, C), T2 = S + (W + C) / 2.
    """
    c = t["client_s"]
    serial = wall_s - c["wait"] - c["csv_write"] - c["store_write"]
    w, cl = t["worker_cpu_s"], c.get("client_cpu_while_running", 0.0)
    t1, t2 = serial + max(w, cl), serial + (w + cl) / 2.0
    return {
        "serial_s": serial,
        "worker_cpu_s": w,
        "client_cpu_while_running_s": cl,
        "t1_s": t1,
        "t2_s": t2,
        "efficiency": t1 / (2.0 * t2),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--altitudes-ft", default="25000,28000,31000,34000")
    ap.add_argument("--machs", default="0.60,0.64,0.68,0.72,0.76")
    ap.add_argument("--one-worker", action="store_true", help="also the envelope on --jobs 1")
    ap.add_argument("--breakdown", action="store_true", help="the single case's stages in a fresh process")
    ap.add_argument("--keep", default=None, help="keep the outputs in this folder")
    ap.add_argument("--repeat", type=int, default=1, help="run the envelope(s) this many times")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    py = [sys.executable, "-m", "aeroelastic_jsbsim"]
    res: dict = {"machine_before": machine()}
    tmp_ctx = tempfile.TemporaryDirectory()
    tmp = Path(a.keep or tmp_ctx.name)
    tmp.mkdir(parents=True, exist_ok=True)
    # the envelope's own kind of case: H = 130 ft at 25,000 ft, Mach 0.7, fed, with loads
    single = [
        *py,
        "maneuver",
        AC,
        "--altitude-ft",
        "25000",
        "--mach",
        "0.7",
        "--gust-fps",
        "30",
        "--gust-length-ft",
        "130",
        "--gust-start-s",
        "0.5",
        "--loads",
        "--duration-s",
        "3.37",
        "--input",
        "elevator-step:amplitude_deg=0",
        "-o",
    ]
    grid = ["--altitudes-ft", a.altitudes_ft, "--machs", a.machs]
    singles = [timed([*single, str(tmp / "single0.csv")], env)]
    rounds = []
    for k in range(a.repeat):
        r: dict = {}
        d2, d1 = tmp / f"j2_{k}" if k else tmp / "j2", tmp / f"j1_{k}" if k else tmp / "j1"
        t2 = timed([*py, "gust-loads", AC, *grid, "--jobs", "2", "-o", str(d2)], env)
        r["envelope_jobs2"] = {"wall_s": t2, "timings": json.loads((d2 / "timings.json").read_text())}
        r["cpu_model_jobs2"] = cpu_model(t2, r["envelope_jobs2"]["timings"])
        singles.append(timed([*single, str(tmp / "single1.csv")], env))
        if a.one_worker:
            t1 = timed([*py, "gust-loads", AC, *grid, "--jobs", "1", "-o", str(d1)], env)
            r["envelope_jobs1"] = {"wall_s": t1, "timings": json.loads((d1 / "timings.json").read_text())}
            singles.append(timed([*single, str(tmp / "single2.csv")], env))
            r["speedup_2_over_1"] = t1 / t2
            r["parallel_efficiency"] = t1 / t2 / 2.0
            # the model T1 = S + P, T2 = S + P/2: the serial and the parallel part of the command
            r["model_parallel_s"] = 2.0 * (t1 - t2)
            r["model_serial_s"] = 2.0 * t2 - t1
        rounds.append(r)
    res.update(rounds[0])
    if a.repeat > 1:
        res["rounds"] = [
            {k: v for k, v in r.items() if k not in ("envelope_jobs2", "envelope_jobs1")}
            | {f"{k}_wall_s": r[k]["wall_s"] for k in ("envelope_jobs2", "envelope_jobs1") if k in r}
            for r in rounds
        ]
    s = sum(singles) / len(singles)
    res["single_maneuver_s"] = singles
    res["envelope_over_single"] = t2 / s
    if a.one_worker:
        res["envelope_jobs1_over_single"] = res["envelope_jobs1"]["wall_s"] / s
    n = res["envelope_jobs2"]["timings"]["n_cases"]
    sizes = {p.name: p.stat().st_size for p in (tmp / "j2").iterdir()}
    res["outputs_bytes"] = {
        "case_csvs": sum(v for k, v in sizes.items() if k.startswith("h") and k.endswith(".csv")),
        "histories.parquet": sizes.get("histories.parquet"),
        "n_cases": n,
    }
    if a.breakdown:
        (tmp / "fresh").mkdir(exist_ok=True)
        r = subprocess.run(
            [sys.executable, "-c", FRESH_BREAKDOWN, AC, str(tmp / "fresh")],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        res["single_case_fresh_process_breakdown_s"] = json.loads(r.stdout)
    res["machine_after"] = machine()
    print(json.dumps(res, indent=1) if a.json else "\n".join(f"{k}: {v}" for k, v in res.items()))


if __name__ == "__main__":
    main()
