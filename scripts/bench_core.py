"""Benchmark: p-transform ROM build and a 30-velocity p-k sweep of a 26-mode, 15-k model.

Usage: python scripts/bench_core.py [--json] [--repeat N]

Side by side on the same model (docs/method.md §13): ``ptransform_build_s`` (the MFP-axis
p-transform build) against ``minimum_state_fit_s`` (Karpel's minimum-state fit with N/2 lags,
its optimised roots and alternating least squares, plus its state-space model at the same
condition), and ``roger_fit_s`` (Roger, 4 optimised lags).

The model is the built-in free-free strip aircraft with its symmetric rigid-body modes and 23
elastic modes, tabulated at 15 reduced frequencies. Prints the median of N repeats of each
step, as CPU time of this process (run it with one BLAS thread, e.g. OMP_NUM_THREADS=1, for
one-core figures). Times are of this machine at this moment: compare ratios measured in one run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
import warnings

import numpy as np

from aeroelastic_jsbsim.method.aero import ExtrapolationWarning
from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.rfa import build_rfa_rom
from aeroelastic_jsbsim.sources.examples import strip_aircraft


def _median_time(fn, repeat):
    """Median CPU time of this process (less sensitive to other jobs than wall time)."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args(argv)
    warnings.simplefilter("ignore", ExtrapolationWarning)  # the model's upper modes are above k = 3
    model = strip_aircraft("symmetric", n_elastic=23, n_k=15)
    assert model.n_modes == 26 and model.k.size == 15
    rho, v = 1.225, 60.0
    velocities = np.linspace(20.0, 80.0, 30)
    build_rom(model, rho, v, axes="body")  # warm-up
    t_mfp = _median_time(lambda: build_rom(model, rho, v, axes="mfp"), args.repeat)
    t_body = _median_time(lambda: build_rom(model, rho, v, axes="body"), args.repeat)
    t_sweep = _median_time(lambda: pk_sweep(model, rho, velocities), max(1, args.repeat // 2))
    n_ms = model.n_modes // 2
    t_ms = _median_time(lambda: build_rfa_rom(model, rho, v, "minimum-state", n_ms), max(1, args.repeat // 2))
    t_roger = _median_time(lambda: build_rfa_rom(model, rho, v, "roger", 4), max(1, args.repeat // 2))
    out = {
        "n_modes": model.n_modes,
        "n_k": int(model.k.size),
        "rom_build_mfp_s": t_mfp,
        "rom_build_body_s": t_body,
        "pk_sweep_30_velocities_s": t_sweep,
        "ptransform_build_s": t_mfp,
        "minimum_state_fit_s": t_ms,
        "minimum_state_lags": n_ms,
        "roger_fit_s": t_roger,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"model: {model.n_modes} modes, {model.k.size} reduced frequencies")
        print(f"ROM build, MFP axes:   {t_mfp * 1e3:8.1f} ms (median of {args.repeat})")
        print(f"ROM build, body axes:  {t_body * 1e3:8.1f} ms")
        print(f"p-k sweep, 30 speeds:  {t_sweep:8.3f} s")
        print(f"minimum-state fit, {n_ms} lags: {t_ms * 1e3:8.1f} ms ({t_ms / t_mfp:.1f} x the p-transform)")
        print(f"Roger fit, 4 lags:     {t_roger * 1e3:8.1f} ms")


if __name__ == "__main__":
    main()
