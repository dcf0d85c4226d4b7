"""Benchmark: cost of JSBSim property access from Python, and of one JSBSim frame.

Usage: python scripts/bench_jsbsim_access.py [--json] [--n N]

JSBSim's stock 737, trimmed level at 20,000 ft and 280 KCAS (the aircraft patched at run time
as the coupling uses it). Times, per call, the read of a property through a bound property
node (``get_double_value``), the read through ``fdm[name]`` (a name lookup every call), the
write through a bound node (``set_double_value``), and one ``run()``. The coupling reads and
writes bound nodes because the lookup is the larger cost: compare the ratios of one run, not
lone absolute times (the machine may be shared).
"""

from __future__ import annotations

import argparse
import json
import time

from aeroelastic_jsbsim.jsbsim_io.link import FORCE_NAME, JSBSimLink, build_augmented_aircraft


def _best(fn, n, repeat=5):
    """Smallest mean wall time per call over ``repeat`` blocks of ``n`` calls (s)."""
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        out.append((time.perf_counter() - t) / n)
    return min(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--n", type=int, default=20000, help="calls per timed block")
    args = p.parse_args(argv)
    aug = build_augmented_aircraft("737")
    try:
        link = JSBSimLink(aug)
        link.set_initial_conditions(altitude_ft=20000.0, kcas=280.0)
        link.trim("level")
        node = link.node("velocities/u-fps")
        fnode = link.node(f"external_reactions/{FORCE_NAME}/x")
        out = {
            "node_get_s": _best(node.get_double_value, args.n),
            "fdm_item_get_s": _best(lambda: link.fdm["velocities/u-fps"], args.n),
            "node_set_s": _best(lambda: fnode.set_double_value(0.0), args.n),
        }
        t0 = time.perf_counter()
        link.step(1200)
        out["run_s"] = (time.perf_counter() - t0) / 1200
        out["fdm_item_over_node_get"] = out["fdm_item_get_s"] / out["node_get_s"]
    finally:
        aug.cleanup()
    if args.json:
        print(json.dumps(out))
    else:
        print(f"node get     {out['node_get_s'] * 1e9:8.0f} ns")
        ratio = out["fdm_item_over_node_get"]
        print(f"fdm[name]    {out['fdm_item_get_s'] * 1e9:8.0f} ns  ({ratio:.1f} x node get)")
        print(f"node set     {out['node_set_s'] * 1e9:8.0f} ns")
        print(f"run()        {out['run_s'] * 1e6:8.1f} us")


if __name__ == "__main__":
    main()
