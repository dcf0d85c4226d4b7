"""Time rigid JSBSim against the coupled flexible simulation on the same trimmed flex737 case.

    python scripts/bench_coupling.py [--json] [--seconds 30] [--publish-every N] [--profile] [--properties]
                                     [--gust-feed] [--chunk N]

Both runs: flex737 (JSBSim 737 + all 20 elastic modes of the ROM), trimmed level at
20000 ft, Mach 0.65, 120 Hz frames, hands-off, in one process, alternating rigid and
flexible blocks so that machine load affects both alike. ``rigid`` = ``FGFDMExec.run()``
alone; ``flexible`` = :meth:`FlexibleSimulation.step` (the coupler's frame map, one matrix
product per frame; ``--publish-every`` N also publishes the ``aeroelastic/`` properties
every N frames, 0 = never). Prints {"rigid_steps_per_s", "flexible_steps_per_s", "ratio"}
with ratio = median over the blocks of flexible time / rigid time (machine load varies from
block to block on a shared machine: medians, and the quartiles of the per-block ratio).
``--profile`` adds the in-situ cost (us per frame over a rigid ``run()``) of frame functions
with parts left out (:func:`frame_variant`, written here from the frame's parts): ``run_only`` is the skeleton
(the flexible instance's ``run()`` and the empty loops), so a part's cost is its line minus
``run_only``; ``step`` is the real frame (which always sets JSBSim's gust and the fed gust readings,
zero without a gust). ``--gust-feed`` adds a third instance in the same blocks, the
flexible frame with a gust field (:mod:`aeroelastic_jsbsim.gusts.feed`: a 1 ft/s
von Karman field, JSBSim's gust set before every ``run()``, the fed ROM inputs from the
precomputed table): ``fed_steps_per_s``, ``fed_ratio`` (fed time / rigid time) and
``fed_us_over_flexible`` (its extra cost per frame over the flexible frame).
``--chunk N`` instead times a campaign's per-case cost in-process: N gust cases of one
condition (flex737, 25,000 ft, Mach 0.7, the envelope's gradients up and down, with loads)
through :func:`campaigns.envelope.run_chunk` twice (the first call builds the simulation, the
second is all warm), then the mean of each stage of the second call's ``timings``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only cost

import numpy as np  # noqa: E402

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir  # noqa: E402
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation  # noqa: E402

HERE = Path(__file__).resolve().parent.parent


def _sim(cfg, rigid, publish_every, out):
    sim = FlexibleSimulation(cfg, rigid=rigid, publish_every=publish_every, output_dir=out)
    sim.trim(altitude_ft=20000.0, mach=0.65)
    return sim


def _fed(cfg, publish_every, out, seconds):
    from aeroelastic_jsbsim.gusts.fields import SampledField, synthesize_von_karman

    sim = _sim(cfg, False, publish_every, out)
    u = sim.trim_point.vtrue_fps
    rec = synthesize_von_karman(u * (seconds + 5.0) + 10000.0, u / 480.0, 1.0, seed=3)
    sim.set_gust_field({"w": SampledField.from_frozen(rec, 60.0 / u)})
    return sim


def frame_variant(sim, reads: bool = True, product: bool = True, writes: bool = True):
    """The coupled frame's parts of a trimmed flexible simulation, some left out (profiling):
    ``run()``, then the per-frame reads, the matrix product and the six wrench writes where
    asked, without inputs, the gust feed, the frame count or evaluation (the simulation's
    bound internals, as :meth:`FlexibleSimulation._make_frame` binds them)."""
    run = sim._run
    r = memoryview(sim._x_raw)
    gets = [(j, sim._getters_all[j]) for j in sim._fast_slots] if reads else []
    dot = sim._F.dot if product else None
    xin, out = sim._x_in, sim._out
    wrench = out[sim.coupler.n_aug - sim._n_dead :]
    puts = sim._wsetters if writes else []

    def frame() -> bool:
        ok = run()
        for j, get in gets:
            r[j] = get()
        if dot is not None:
            dot(xin, out)
        for put, value in zip(puts, wrench.tolist(), strict=False):
            put(value)
        return ok

    return frame


def bench(
    seconds: float = 30.0,
    publish_every: int = 0,
    blocks: int = 20,
    profile: bool = False,
    gust_feed: bool = False,
) -> dict:
    cfg = load_aircraft_dir(HERE / "aircraft" / "flex737")
    out = "/tmp"
    rigid = _sim(cfg, True, 0, out)
    flex = _sim(cfg, False, publish_every, out)
    fed = _fed(cfg, publish_every, out, seconds) if gust_feed else None
    n = max(1, int(seconds * 120 / blocks))
    t_r, t_f, t_g, c_r, c_f = [], [], [], [], []
    run = rigid.link.fdm.run
    step = flex.step
    cpu = time.process_time
    for _ in range(blocks):
        c0, t0 = cpu(), time.perf_counter()
        for _ in range(n):
            run()
        c1, t1 = cpu(), time.perf_counter()
        for _ in range(n):
            step()
        c2, t2 = cpu(), time.perf_counter()
        t_r.append(t1 - t0)
        t_f.append(t2 - t1)
        c_r.append(c1 - c0)
        c_f.append(c2 - c1)
        if fed is not None:
            fstep = fed.step
            t3 = time.perf_counter()
            for _ in range(n):
                fstep()
            t_g.append(time.perf_counter() - t3)
    t_r, t_f = np.array(t_r) / n, np.array(t_f) / n
    frames = n * blocks
    res = {
        "rigid_steps_per_s": 1.0 / float(np.median(t_r)),
        "flexible_steps_per_s": 1.0 / float(np.median(t_f)),
        "ratio": float(np.median(t_f / t_r)),
        "ratio_of_totals": float(t_f.sum() / t_r.sum()),
        "ratio_quartiles": [float(q) for q in np.percentile(t_f / t_r, [25, 75])],
        "cpu_ratio_of_totals": float(sum(c_f) / max(sum(c_r), 1e-12)),  # process CPU time: less load-bound
        "frames": frames,
        "blocks": blocks,
        "publish_every": publish_every,
        "n_elastic_states": int(flex.coupler.n_elastic),
        "fused_matrix_shape": list(flex.coupler.F.shape),
        "reads_per_frame": flex.reads_per_frame,
        "rigid_us_per_frame": 1e6 * float(np.median(t_r)),
        "coupling_us_per_frame": 1e6 * float(np.median(t_f - t_r)),
        "altitude_difference_ft": abs(flex.link.get("position/h-sl-ft") - rigid.link.get("position/h-sl-ft")),
    }
    if fed is not None:
        t_g = np.array(t_g) / n
        res["fed_steps_per_s"] = 1.0 / float(np.median(t_g))
        res["fed_ratio"] = float(np.median(t_g / t_r))
        res["fed_us_over_flexible"] = 1e6 * float(np.median(t_g - t_f))
        res["fed_reads_per_frame"] = fed.reads_per_frame
        fed.close()
    if profile:
        # where the time goes: frame functions with parts left out, alternated with rigid run()
        parts = {
            "run_only": (False, False, False),
            "run_reads": (True, False, False),
            "run_dot": (False, True, False),
            "run_writes": (False, False, True),
            "run_reads_dot_writes": (True, True, True),
        }
        fns = {k: frame_variant(flex, *v) for k, v in parts.items()}
        acc = {k: [] for k in [*fns, "step"]}
        for _ in range(blocks):
            t0 = time.perf_counter()
            for _ in range(n):
                run()
            tr = time.perf_counter() - t0
            for k, f in [*fns.items(), ("step", step)]:
                t0 = time.perf_counter()
                for _ in range(n):
                    f()
                acc[k].append((time.perf_counter() - t0 - tr) / n)
        res["profile_us_over_rigid_run"] = {k: 1e6 * float(np.median(v)) for k, v in acc.items()}
    rigid.close()
    flex.close()
    return res


def bench_properties(n: int = 20000) -> dict:
    """ns per property access on a trimmed JSBSimLink: a bound node's get and set against
    ``fdm[name]`` (why the frame loop binds every node in advance), and us per ``run()``."""
    from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import FORCE_NAME, build_augmented_aircraft
    from aeroelastic_jsbsim.jsbsim_io.link import JSBSimLink

    aug = build_augmented_aircraft("737")
    link = JSBSimLink(aug)
    link.set_initial_conditions(altitude_ft=20000.0, kcas=280.0)
    link.trim("level")
    node = link.node("velocities/u-fps")
    fnode = link.node(f"external_reactions/{FORCE_NAME}/x")

    def best(fn):
        out = []
        for _ in range(5):
            t = time.perf_counter()
            for _ in range(n):
                fn()
            out.append((time.perf_counter() - t) / n)
        return min(out)

    res = {
        "node_get_ns": 1e9 * best(node.get_double_value),
        "fdm_item_get_ns": 1e9 * best(lambda: link.fdm["velocities/u-fps"]),
        "node_set_ns": 1e9 * best(lambda: fnode.set_double_value(0.0)),
    }
    t0 = time.perf_counter()
    link.step(1200)
    res["run_us"] = 1e6 * (time.perf_counter() - t0) / 1200
    link.close()
    aug.cleanup()
    return res


def bench_chunk(n_cases: int = 20) -> dict:
    """Per-case cost of :func:`campaigns.envelope.run_chunk` on a warm worker (s per case)."""
    from aeroelastic_jsbsim.campaigns.envelope import pack_aircraft, run_chunk
    from aeroelastic_jsbsim.campaigns.gust_loads import gust_cases

    folder = HERE / "aircraft" / "flex737"
    cfg = load_aircraft_dir(folder)
    cases = gust_cases(cfg, "/tmp", 25000.0, 0.7)
    cases = (cases * (1 + n_cases // max(1, len(cases))))[:n_cases]
    payload = pack_aircraft(folder)
    t0 = time.perf_counter()
    run_chunk(payload, cases)  # builds the worker's simulation
    t1, c1 = time.perf_counter(), time.process_time()
    outs = run_chunk(payload, cases)
    t2, c2 = time.perf_counter(), time.process_time()
    bad = [o.error for o in outs if o.status != "ok"]
    if bad:
        raise SystemExit(f"run_chunk failed: {bad[0]}")
    keys = sorted({k for o in outs for k in o.timings})
    res = {
        "cases": n_cases,
        "first_call_s": t1 - t0,
        "warm_call_s": t2 - t1,
        "per_case_s": (t2 - t1) / n_cases,
        "per_case_cpu_s": (c2 - c1) / n_cases,  # process CPU time: less bound to the machine's load
        "frames_per_case": float(np.mean([o.history.shape[0] for o in outs])),
    }
    res["stages_mean_s"] = {k: float(np.mean([o.timings.get(k, 0.0) for o in outs])) for k in keys}
    res["frame_us"] = 1e6 * res["stages_mean_s"].get("frames_s", 0.0) / res["frames_per_case"]
    return res


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--seconds", type=float, default=30.0, help="simulated seconds per run (default 30)")
    p.add_argument(
        "--publish-every", type=int, default=0, help="publish aeroelastic/ every N frames (0 never)"
    )
    p.add_argument("--blocks", type=int, default=20, help="alternated rigid/flexible blocks (default 20)")
    p.add_argument("--profile", action="store_true", help="also time the parts of the frame in situ")
    p.add_argument("--properties", action="store_true", help="also time bound-node against fdm[name] access")
    p.add_argument(
        "--gust-feed", action="store_true", help="also time the flexible frame with the gust fed from Python"
    )
    p.add_argument("--chunk", type=int, default=0, help="time N campaign cases through run_chunk instead")
    a = p.parse_args(argv)
    if a.chunk:
        json.dump(bench_chunk(a.chunk), sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    res = bench(a.seconds, a.publish_every, a.blocks, a.profile, a.gust_feed)
    if a.properties:
        res["property_access"] = bench_properties()
    if a.json:
        json.dump(res, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        for k, v in res.items():
            print(f"{k:>24}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
