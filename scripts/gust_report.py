#!/usr/bin/env python
"""flex737 gust and loads figures: the ROM on the zones' gust forces against the exact solution, loads checks.

    python scripts/gust_report.py [--model aircraft/flex737/flex737_M060.npz] [--finer-k OTHER.npz]

Mach 0.6 at 20,000 ft (density 0.0012673 slug/ft^3, U = 622 ft/s), 1-cosine gusts H = 30, 50,
100, 200, 350 ft (amplitude 30 ft/s; every figure is relative, the response linear). Prints:
the zones; per H and per method the peak errors of the CG, pilot and wing-tip accelerations and
the wing-root bending moment, and the elastic coordinates' largest error relative to their
peak; the exact solution's changes with dt halved, the record doubled and (``--finer-k``, a
model built with a finer ``aero.gust_k``) a finer k table; the 1 g wing-root bending moment
(rigid and flexible trim) and, for H = 350 ft, (peak increment of wing-root bending) /
(1 g wing-root bending) against the peak Delta n_z at the CG. docs/method.md §11, §12, §14.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.gusts import response as gr
from aeroelastic_jsbsim.gusts.loads import trim_loads
from aeroelastic_jsbsim.model.modal import load_model
from aeroelastic_jsbsim.units import G0_FTPS2

REPO = Path(__file__).resolve().parents[1]
RHO, V, W = 0.0012673, 622.0, 30.0
GRADIENTS = (30.0, 50.0, 100.0, 200.0, 350.0)
KEYS = ("cg_acc_Z", "pilot_acc_Z", "right_wing_tip_acc_Z", "wing_root_right_bending_lbft")


def _sym_elastic(model, exact):
    """Symmetric elastic coordinates that respond (peak above 1 % of the largest)."""
    el = [model.mode_labels[i] for i in model.elastic_indices if "_sym_" in model.mode_labels[i]]
    peaks = {n: np.max(np.abs(exact.output(n))) for n in el}
    top = max(peaks.values())
    return [n for n in el if peaks[n] > 0.01 * top]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", type=Path, default=REPO / "aircraft" / "flex737" / "flex737_M060.npz")
    ap.add_argument("--finer-k", type=Path, default=None, help="the same model with a finer aero.gust_k")
    ap.add_argument("--dt-s", type=float, default=0.002)
    args = ap.parse_args(argv)
    m = load_model(args.model)
    print(f"model {args.model}: {m.n_modes} modes, fine table {m.n_load_k} k up to {m.load_k[-1]:g}")
    print(
        "zones: "
        + ", ".join(f"{n} x={x:.2f} ft" for n, x in zip(m.gust_zone_names, m.gust_zone_x, strict=True))
    )
    roms = {"convolution": gr.force_input_rom(m, RHO, V)}
    finer = load_model(args.finer_k) if args.finer_k else None
    for H in GRADIENTS:
        case = gr.GustCase(H, W, duration_s=3.0, dt_s=args.dt_s)
        exact = gr.exact_gust_response(m, RHO, V, case)
        el = _sym_elastic(m, exact)
        print(f"\nH = {H:g} ft (exact: input energy above the k table {exact.energy_above_table:.1e})")
        print(f"  {'output':32s} {'exact peak':>12s} " + " ".join(f"{k + ' peak err':>22s}" for k in roms))
        res = {}
        for method, rom in roms.items():
            r = gr.convolution_gust_response(m, rom, gr.gust_force_histories(m, RHO, V, case), RHO, V)
            res[method] = gr.compare(r, exact)
        for k in KEYS:
            line = f"  {k:32s} {np.max(np.abs(exact.output(k))):12.5g} "
            print(line + " ".join(f"{res[meth]['peak_error'][k]:+22.2%}" for meth in roms))
        for meth in roms:
            worst = max(el, key=lambda n, meth=meth: res[meth]["largest_error"][n])
            print(
                f"  elastic coordinates, {meth}: largest error / peak "
                f"{res[meth]['largest_error'][worst]:.2%} "
                f"({worst}); first wing bending {res[meth]['largest_error']['e01_sym_wing_bending_1']:.2%}"
            )
        # the exact solution's own convergence
        half = gr.exact_gust_response(m, RHO, V, gr.GustCase(H, W, 3.0, args.dt_s / 2), record_s=120.0)
        checks = {"dt/2 and record x2": {k: half.output(k)[::2] for k in KEYS}}
        if finer is not None:
            fk = gr.exact_gust_response(finer, RHO, V, case)
            checks[f"finer k ({finer.n_load_k} values)"] = {k: fk.output(k) for k in KEYS}
        for label, other in checks.items():
            worst = max(
                np.max(np.abs(other[k] - exact.output(k))) / np.max(np.abs(exact.output(k))) for k in KEYS
            )
            print(f"  exact changes with {label}: largest {worst:.3%} of peak (CG, pilot, tip, wing root)")
        if H == 350.0:
            tl = trim_loads(m.fine_model(), RHO, V, G0_FTPS2)
            i = m.monitor_names.index("wing_root_right")
            m1g = tl.loads[i, 1]
            dm = np.max(np.abs(exact.output("wing_root_right_bending_lbft")))
            dnz = np.max(np.abs(exact.output("cg_acc_Z"))) / G0_FTPS2
            print(
                f"  1 g wing-root bending (flexible trim) {m1g:.0f} lbf ft; peak increment {dm:.0f} lbf ft; "
                f"ratio {dm / m1g:.4f} against peak Delta n_z {dnz:.4f} ({dm / m1g / dnz - 1:+.1%})"
            )
    rig = trim_loads(m, RHO, V, G0_FTPS2, flexible=False)
    flex = trim_loads(m, RHO, V, G0_FTPS2, flexible=True)
    i = m.monitor_names.index("wing_root_right")
    print(
        f"\n1 g wing-root bending: rigid trim {rig.loads[i, 1]:.0f} lbf ft (aero {rig.aero_loads[i, 1]:.0f}, "
        f"weight {rig.gravity_loads[i, 1]:.0f}; theta {np.degrees(rig.theta):.3f} deg, elevator "
        f"{np.degrees(rig.elevator):.3f} deg), flexible trim {flex.loads[i, 1]:.0f} lbf ft"
    )
    for name, loads in (("rigid", rig), ("flexible", flex)):
        print(f"  {name} 1 g loads (shear lbf, bending lbf ft, torque lbf ft):")
        for j, mon in enumerate(m.monitor_names):
            print(f"    {mon:20s} " + " ".join(f"{v:12.0f}" for v in loads.loads[j]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
