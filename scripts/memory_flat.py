"""Peak memory of a manoeuvre against its simulated time: the history is streamed to the CSV.

Runs ``maneuver aircraft/flex737 --duration-s T -o OUT.csv`` in a fresh subprocess for each
T (default 60 and 2400 s, side by side in one run) and reads the child's peak resident set
(``ru_maxrss`` of ``os.wait4``). Flat memory: the ratio is near 1 (before the streaming it
grew by about 0.19 MB per simulated second, 562 MB at 2,400 s).

    OMP_NUM_THREADS=1 python scripts/memory_flat.py [--durations 60 2400] [--trees OLD NEW]

``--trees`` runs the same durations with each source tree first on PYTHONPATH (side by side
in one run: e.g. the main branch against this one). Each child runs in a temporary folder, so
that ``python -m`` does not import the package from the current folder instead.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

AC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"


def peak_rss_mb(duration_s: float, folder: Path, tree: str | None = None) -> tuple[float, float, int]:
    """(peak RSS in MB, wall time in s, CSV rows) of one run in a fresh process."""
    out = folder / f"run_{duration_s:g}.csv"
    cmd = [sys.executable, "-m", "aeroelastic_jsbsim", "maneuver", str(AC), "--duration-s", f"{duration_s:g}"]
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = os.pathsep.join([tree, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [*cmd, "-o", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=folder, env=env
    )
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode()
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"run of {duration_s:g} s failed: {err.strip()}")
    rows = sum(1 for _ in open(out)) - 1
    return usage.ru_maxrss / 1024.0, wall, rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--durations", type=float, nargs="+", default=[60.0, 2400.0])
    ap.add_argument(
        "--trees", nargs="+", default=[None], help="source trees to compare (default: as installed)"
    )
    args = ap.parse_args()
    print(f"{'tree':>24} {'simulated s':>12} {'rows':>9} {'peak RSS MB':>12} {'ratio':>7} {'wall s':>8}")
    for tree in args.trees:
        with tempfile.TemporaryDirectory() as d:
            res = {t: peak_rss_mb(t, Path(d), tree) for t in args.durations}
        base = res[args.durations[0]][0]
        for t, (mb, wall, rows) in res.items():
            print(
                f"{str(tree)[-24:]:>24} {t:12g} {rows:9d} {mb:12.1f} {mb / base:7.3f} {wall:8.1f}", flush=True
            )


if __name__ == "__main__":
    main()
