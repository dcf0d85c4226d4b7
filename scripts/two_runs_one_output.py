"""Two runs on one output, N times: every final file is whole and from one run, and a run
that finds its output being written by the other is told so clearly (exit 2, one line).

Each round starts run A (``--duration-s 0.5``) and run B (``--duration-s 0.7``) at once with
the same ``-o same.csv`` (and, with ``--batch``, two batches into one folder), then checks:

- the final ``same.csv`` is byte for byte A's or B's reference file (made first, alone);
- each run exits 0, or 2 with ``being written by another run (pid N)`` as its only line;
- no traceback, and no file but ``same.csv`` (and a refused run's nothing) is left.

    OMP_NUM_THREADS=1 python scripts/two_runs_one_output.py [--rounds 50] [--batch-rounds 5]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

AC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"
CMD = [sys.executable, "-m", "aeroelastic_jsbsim", "maneuver", str(AC)]
BUSY = "being written by another"


def _start(extra: list[str]) -> subprocess.Popen:
    return subprocess.Popen([*CMD, *extra], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _verdict(proc: subprocess.Popen) -> str:
    err = proc.communicate()[1]
    lines = [ln for ln in err.splitlines() if not ln.startswith("aeroelastic-jsbsim: warning:")]
    if "Traceback" in err:
        return "traceback"
    if proc.returncode == 0:
        return "ok"
    if proc.returncode == 2 and len(lines) == 1 and BUSY in lines[0]:
        return "told"
    return f"bad rc {proc.returncode}: {err.strip()[:200]}"


def single_rounds(n: int, d: Path) -> Counter:
    ref = {}
    for name, dur in (("A", "0.5"), ("B", "0.7")):
        p = _start(["--duration-s", dur, "-o", str(d / f"ref{name}.csv")])
        assert _verdict(p) == "ok"
        ref[name] = (d / f"ref{name}.csv").read_bytes()
    tally: Counter = Counter()
    for i in range(n):
        r = d / f"round{i}"
        r.mkdir()
        out = r / "same.csv"
        a = _start(["--duration-s", "0.5", "-o", str(out)])
        b = _start(["--duration-s", "0.7", "-o", str(out)])
        va, vb = _verdict(a), _verdict(b)
        final = out.read_bytes() if out.exists() else b""
        whole = final in (ref["A"], ref["B"])
        left = sorted(q.name for q in r.iterdir())
        ok = whole and {va, vb} <= {"ok", "told"} and "ok" in (va, vb) and left == ["same.csv"]
        tally["pass" if ok else "FAIL"] += 1
        tally[
            f"A {va}, B {vb}, final from {'A' if final == ref['A'] else 'B' if final == ref['B'] else '?'}"
        ] += 1
        if not ok:
            print(f"round {i}: A {va}; B {vb}; whole {whole}; left {left}", file=sys.stderr)
    return tally


def batch_rounds(n: int, d: Path) -> Counter:
    spec = d / "cases.json"
    spec.write_text(json.dumps({"defaults": {"duration_s": 0.5}, "cases": [{"name": "a"}, {"name": "b"}]}))
    tally: Counter = Counter()
    for i in range(n):
        out = d / f"batch{i}"
        a = _start(["--batch", str(spec), "-o", str(out), "--jobs", "1"])
        b = _start(["--batch", str(spec), "-o", str(out), "--jobs", "1"])
        va, vb = _verdict(a), _verdict(b)
        rows = json.loads((out / "summary.json").read_text())["cases"]
        ok = {va, vb} <= {"ok", "told"} and "ok" in (va, vb) and [r["status"] for r in rows] == ["ok", "ok"]
        tally["pass" if ok else "FAIL"] += 1
        tally[f"A {va}, B {vb}"] += 1
    return tally


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=50)
    ap.add_argument("--batch-rounds", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        for what, tally in (
            ("maneuver -o same.csv", single_rounds(args.rounds, Path(d))),
            ("two batches into one folder", batch_rounds(args.batch_rounds, Path(d))),
        ):
            print(f"{what}:")
            for k, v in sorted(tally.items()):
                print(f"  {v:3d}  {k}")


if __name__ == "__main__":
    main()
