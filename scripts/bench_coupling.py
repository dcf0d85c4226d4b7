"""Time rigid JSBSim against the coupled flexible simulation on the same trimmed flex737 case.

    python scripts/bench_coupling.py [--json] [--seconds 30] [--publish-every N]

Both runs: flex737 (JSBSim 737 + all 20 elastic modes of the ROM), trimmed level at
20000 ft, Mach 0.65, 120 Hz frames, hands-off, in one process, alternating rigid and
flexible blocks so that machine load affects both alike. ``rigid`` = ``FGFDMExec.run()``
alone; ``flexible`` = :meth:`FlexibleSimulation.step` (fused coupling map, one matrix
product per frame; ``--publish-every`` N also publishes the ``aeroelastic/`` properties
every N frames, 0 = never). Prints {"rigid_steps_per_s", "flexible_steps_per_s", "ratio"}
with ratio = flexible time / rigid time (plus the publishing cost).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only cost

from aeroelastic_jsbsim.simulation import FlexibleSimulation, load_aircraft_dir  # noqa: E402

HERE = Path(__file__).resolve().parent.parent


def _sim(cfg, rigid, publish_every, out):
    sim = FlexibleSimulation(cfg, rigid=rigid, publish_every=publish_every, output_dir=out)
    sim.trim(altitude_ft=20000.0, mach=0.65)
    return sim


def bench(seconds: float = 30.0, publish_every: int = 0, blocks: int = 6) -> dict:
    cfg = load_aircraft_dir(HERE / "aircraft" / "flex737")
    out = "/tmp"
    rigid = _sim(cfg, True, 0, out)
    flex = _sim(cfg, False, publish_every, out)
    n = int(seconds * 120 / blocks)
    t_r = t_f = 0.0
    run = rigid.link.fdm.run
    step = flex.step
    for _ in range(blocks):
        t0 = time.perf_counter()
        for _ in range(n):
            run()
        t1 = time.perf_counter()
        for _ in range(n):
            step()
        t2 = time.perf_counter()
        t_r += t1 - t0
        t_f += t2 - t1
    frames = n * blocks
    res = {
        "rigid_steps_per_s": frames / t_r,
        "flexible_steps_per_s": frames / t_f,
        "ratio": t_f / t_r,
        "frames": frames,
        "publish_every": publish_every,
        "n_elastic_states": int(flex.fused.n_elastic),
        "fused_matrix_shape": list(flex.fused.F.shape),
        "rigid_us_per_frame": 1e6 * t_r / frames,
        "coupling_us_per_frame": 1e6 * (t_f - t_r) / frames,
        "altitude_difference_ft": abs(flex.link.get("position/h-sl-ft") - rigid.link.get("position/h-sl-ft")),
    }
    rigid.close()
    flex.close()
    return res


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--seconds", type=float, default=30.0, help="simulated seconds per run (default 30)")
    p.add_argument(
        "--publish-every", type=int, default=0, help="publish aeroelastic/ every N frames (0 never)"
    )
    a = p.parse_args(argv)
    res = bench(a.seconds, a.publish_every)
    if a.json:
        json.dump(res, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        for k, v in res.items():
            print(f"{k:>24}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
