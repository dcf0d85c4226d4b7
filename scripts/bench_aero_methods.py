#!/usr/bin/env python
"""Benchmark: p-transform, Roger and minimum-state side by side in the coupled JSBSim loop.

Usage: python scripts/bench_aero_methods.py [--json] [--frames N] [--rounds R] [--aircraft DIR]

flex737 trimmed at Mach 0.65, 20,000 ft (the table's Mach 0.6 model for every method, so the
three differ by their aerodynamic model only, aircraft.rom_at): per method the state count
(lag states), the ROM build time (aircraft.rom_at at the trim point: the p-transform build,
the RFA fit plus its state space), and the cost of one coupled frame (FlexibleSimulation.step,
no publishing, no evaluation: JSBSim's run() plus the coupler's product), against the rigid
frame (JSBSim alone). The frames are timed in R rounds that alternate the methods (each round
N frames of each, the simulations kept side by side), and the median per round is printed,
so the ratios are of one run on one machine at one moment. CPU time of this process (run it
with OMP_NUM_THREADS=1).
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir, rom_at
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.method.methods import AERO_METHODS as METHODS
from aeroelastic_jsbsim.method.rfa import n_lag_states

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--frames", type=int, default=1200, help="frames per method per round (default 1200)")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--aircraft", default=str(ROOT / "aircraft" / "flex737"))
    args = p.parse_args(argv)
    cfg = load_aircraft_dir(args.aircraft)
    tmp = tempfile.mkdtemp()
    sims, build_s, states, lags = {}, {}, {}, {}
    for name in ("rigid", *METHODS):
        kw = {"rigid": True} if name == "rigid" else {"aero": name, "mach_policy": "nearest"}
        sim = FlexibleSimulation(cfg, output_dir=tmp, publish_every=0, evaluate_every=10**9, **kw)
        sim.trim(20000.0, mach=0.65)
        sims[name] = sim
        if name != "rigid":
            rom = sim.rom
            t0 = time.process_time()  # the build again, timed alone, at the same trim point
            rom_at(cfg, rom.mach, rom.density, rom.velocity, "nearest", name)
            build_s[name] = time.process_time() - t0
            states[name], lags[name] = rom.n_states, n_lag_states(rom)
    per_frame: dict[str, list[float]] = {k: [] for k in sims}
    for _ in range(args.rounds):
        for name, sim in sims.items():
            step = sim.step
            t0 = time.process_time()
            for _ in range(args.frames):
                step()
            per_frame[name].append((time.process_time() - t0) / args.frames)
    for sim in sims.values():
        sim.close()
    med = {k: statistics.median(v) for k, v in per_frame.items()}
    out = {
        "aircraft": Path(args.aircraft).name,
        "condition": "Mach 0.65, 20000 ft (model of Mach 0.6 for every method)",
        "frames_per_round": args.frames,
        "rounds": args.rounds,
        "n_states": states,
        "n_lag_states": lags,
        "build_s": build_s,
        "frame_us": {k: 1e6 * v for k, v in med.items()},
        "coupling_us": {k: 1e6 * (med[k] - med["rigid"]) for k in METHODS},
        "frame_ratio_to_ptransform": {k: med[k] / med["ptransform"] for k in METHODS},
        "build_ratio_to_ptransform": {k: build_s[k] / build_s["ptransform"] for k in METHODS},
        "frame_us_rounds": {k: [1e6 * x for x in v] for k, v in per_frame.items()},
    }
    if args.json:
        print(json.dumps(out))
        return
    print(f"{out['aircraft']}, {out['condition']}; {args.rounds} rounds of {args.frames} frames, CPU time")
    print(
        f"{'method':>14} {'states':>7} {'lag':>5} {'build s':>9} {'frame us':>9} {'coupling us':>12} "
        f"{'frame / pt':>10}"
    )
    print(
        f"{'rigid':>14} {'-':>7} {'-':>5} {'-':>9} {out['frame_us']['rigid']:9.1f} {'-':>12} "
        f"{med['rigid'] / med['ptransform']:10.2f}"
    )
    for k in METHODS:
        print(
            f"{k:>14} {states[k]:7d} {lags[k]:5d} {build_s[k]:9.3f} {out['frame_us'][k]:9.1f} "
            f"{out['coupling_us'][k]:12.1f} {out['frame_ratio_to_ptransform'][k]:10.2f}"
        )
    spread = {k: (min(v) * 1e6, max(v) * 1e6) for k, v in per_frame.items()}
    print("per-round range (us): " + ", ".join(f"{k} {a:.1f}-{b:.1f}" for k, (a, b) in spread.items()))
    print(
        f"frame cost Roger / p-transform: {out['frame_ratio_to_ptransform']['roger']:.2f}; "
        f"build minimum-state / p-transform: {out['build_ratio_to_ptransform']['minimum-state']:.0f}"
    )


if __name__ == "__main__":
    main()
