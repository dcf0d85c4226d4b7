"""The ROM schedule's cost: frame cost with and without it, side by side; a build; a grid's size.

    python scripts/bench_schedule.py [--seconds 20] [--json]

1. Frame cost: two coupled flex737 instances trimmed level at 20,000 ft, Mach 0.65,
   hands-off, in alternating blocks of frames in one process (machine load affects both
   alike, as in scripts/bench_coupling.py): ``frozen`` (``rom_schedule=False``) and
   ``scheduled`` (the default: Mach and qbar read and compared every 4 frames; the condition
   stays nearly put, a switch or two from the hands-off drift land in one block each).
   Medians over the blocks of us per frame and of the ratio, in wall time and in the frame
   thread's CPU time (``time.thread_time``: less sensitive to a loaded machine; a build in
   the worker thread is not in it).
2. Build: the time of one scheduled build off the frame path (:func:`schedule.scheduled_rom`,
   the coupler and the published map: what the worker thread does), median of ``--builds``,
   at Mach 0.55 to 0.656, 25,000 ft (the dive's range).
3. Grid: the nodes a grid made before the run would need to keep every frame within 0.01 in
   Mach and 2 % in qbar (a node every 0.02 in Mach, every 4 % in qbar) over the dive's range
   and over flex737's table (Mach 0.3 to 0.78, qbar 50 to 450 psf), and what building them
   would cost at the measured build time.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir  # noqa: E402
from aeroelastic_jsbsim.coupling.schedule import FlightCondition  # noqa: E402
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation  # noqa: E402

HERE = Path(__file__).resolve().parent.parent


def _grid_nodes(m0, m1, q0, q1, dm=0.02, dq=0.04) -> int:
    return (math.ceil((m1 - m0) / dm) + 1) * (math.ceil(math.log(q1 / q0) / math.log(1 + dq)) + 1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per instance")
    ap.add_argument("--builds", type=int, default=10)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cfg = load_aircraft_dir(HERE / "aircraft" / "flex737")
    out = "/tmp"
    sims = {}
    for name, sched in (("frozen", False), ("scheduled", True)):
        s = FlexibleSimulation(cfg, rom_schedule=sched, output_dir=out, publish_every=0)
        s.trim(altitude_ft=20000.0, mach=0.65)
        sims[name] = s
    block = 600
    n_blocks = max(2, int(args.seconds * 120 / block))
    cost = {k: [] for k in sims}
    cpu = {k: [] for k in sims}
    for _ in range(n_blocks):
        for name, s in sims.items():
            step = s.step
            t, c = time.perf_counter(), time.thread_time()
            for _ in range(block):
                step()
            cpu[name].append((time.thread_time() - c) / block * 1e6)
            cost[name].append((time.perf_counter() - t) / block * 1e6)
    ratio = np.array(cost["scheduled"]) / np.array(cost["frozen"])
    cpu_ratio = np.array(cpu["scheduled"]) / np.array(cpu["frozen"])
    sch = sims["scheduled"].schedule
    switches = len(sch.switches)  # hands-off drift may switch once or twice: medians over the blocks
    times = []
    for m in np.linspace(0.55, 0.656, args.builds):
        cond = FlightCondition(m, 0.5 * 1.066e-3 * (m * 1016.1) ** 2, 1.066e-3, m * 1016.1)
        t = time.perf_counter()
        sch._build(cond)
        times.append(time.perf_counter() - t)
    for s in sims.values():
        s.close()
    build_ms = float(np.median(times) * 1e3)
    dive = _grid_nodes(0.55, 0.656, 166.0, 261.0)
    table = _grid_nodes(0.3, 0.78, 50.0, 450.0)
    rep = {
        "frame_us": {k: float(np.median(v)) for k, v in cost.items()},
        "ratio_scheduled_over_frozen": {
            "median": float(np.median(ratio)),
            "quartiles": [float(np.percentile(ratio, 25)), float(np.percentile(ratio, 75))],
        },
        "frame_cpu_us": {k: float(np.median(v)) for k, v in cpu.items()},
        "cpu_ratio_scheduled_over_frozen": {
            "median": float(np.median(cpu_ratio)),
            "quartiles": [float(np.percentile(cpu_ratio, 25)), float(np.percentile(cpu_ratio, 75))],
        },
        "blocks": n_blocks,
        "switches_in_scheduled_run": switches,
        "build_ms": {"median": build_ms, "min": float(min(times) * 1e3), "max": float(max(times) * 1e3)},
        "grid_nodes": {"dive": dive, "table": table},
        "grid_build_s": {"dive": dive * build_ms / 1e3, "table": table * build_ms / 1e3},
        "load_average": os.getloadavg(),
    }
    print(json.dumps(rep, indent=None if args.json else 1))


if __name__ == "__main__":
    main()
