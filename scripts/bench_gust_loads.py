"""Wall time of a 20-case `gust-loads` sweep (flex737, 20,000 ft, Mach 0.6) on 2 workers against 1.

Runs the sweep alternately with ``--jobs 2`` and ``--jobs 1`` (``--repeats`` times each, in one
process tree) so machine load affects both alike, and prints each wall time (Dask start-up
included), the medians, their ratio and the load average before and after.

Usage: python scripts/bench_gust_loads.py [--repeats 2] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--aircraft", default="aircraft/flex737")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    times: dict[int, list[float]] = {1: [], 2: []}
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.repeats):
            for jobs in (2, 1):
                out = os.path.join(tmp, f"j{jobs}_{r}")
                t0 = time.perf_counter()
                subprocess.run(
                    [
                        sys.executable,
                        "-m",
                        "aeroelastic_jsbsim.cli",
                        "gust-loads",
                        a.aircraft,
                        "--jobs",
                        str(jobs),
                        "-o",
                        out,
                    ],
                    check=True,
                    capture_output=True,
                )
                times[jobs].append(time.perf_counter() - t0)
    med = {j: statistics.median(v) for j, v in times.items()}
    res = {
        "wall_s": times,
        "median_s": med,
        "speedup_2_over_1": med[1] / med[2],
        "load_average_before": load0,
        "load_average_after": os.getloadavg(),
        "cpus": os.cpu_count(),
    }
    print(json.dumps(res, indent=1) if a.json else "\n".join(f"{k}: {v}" for k, v in res.items()))


if __name__ == "__main__":
    main()
