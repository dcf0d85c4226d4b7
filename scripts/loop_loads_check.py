"""Section loads in the coupled loop against the linear references (docs/method.md §12).

flex737 (or AIRCRAFT), trimmed level: (1) a hands-off run, whose loads must stay at the 1 g
trim loads of :func:`loads.trim_loads`; (2) a 1-cosine vertical gust fed from Python (the
force path of the gust zones), front at the gust reference point 0.5 s after trim, flown
flexible and rigid. The loop's increment over the trim loads of the right wing-root bending
moment (and the other loads) is compared with the linear references on the same time grid:
the mean-flight-path p-transform ROM on the zones' gust forces with its load outputs
(:func:`gust_response.convolution_gust_response`,
:func:`loads.add_load_outputs`) and the exact frequency-domain solution
(:func:`gust_response.exact_gust_response`). Also printed: the ratio (peak bending increment)
/ (1 g bending) against the peak Delta n_z at the CG.

Usage: python scripts/loop_loads_check.py [AIRCRAFT_DIR] [--gradient-ft 350] [--amplitude-fps 10]
       [--duration-s 4] [--mach 0.6] [--altitude-ft 20000] [--monitor wing_root_right]
       [--rigid-inertia rom|jsbsim]
"""

from __future__ import annotations

import argparse

import numpy as np

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
from aeroelastic_jsbsim.gusts.loads import load_output_names
from aeroelastic_jsbsim.gusts.response import (
    GustCase,
    convolution_gust_response,
    exact_gust_response,
    force_input_rom,
    gust_force_histories,
)

START_S = 0.5


def run_loop(cfg, h_ft, amp, duration_s, alt, mach, rigid, rigid_inertia="rom"):
    """(t, loads (nt, nm, 3), nz_cg (nt,), trim loads (nm, 3), sim) of one loop run."""
    sim = FlexibleSimulation(
        cfg,
        rigid=rigid,
        loads=True,
        evaluate_every=1,
        publish_every=0,
        output_dir="/tmp",
        loads_rigid_inertia=rigid_inertia,
    )
    try:
        sim.trim(alt, mach=mach)
        u = sim.trim_point.vtrue_fps
        start = sim.time_s
        l0 = sim.loads.copy()
        field = {"w": OneMinusCosineField(h_ft, amp, u * START_S)} if amp else {}
        sim.set_gust_field(field)
        icg = list(cfg.stations_in).index("cg")
        t, ld, nz = [], [], []
        for _ in range(int(round(duration_s / sim.link.dt_s))):
            sim.step()
            t.append(sim.time_s - start)
            ld.append(sim.loads.copy())
            nz.append(sim.station_nz[icg])
        return np.array(t), np.array(ld), np.array(nz), l0, sim
    finally:
        sim.close()


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("aircraft", nargs="?", default="aircraft/flex737")
    ap.add_argument("--gradient-ft", type=float, default=350.0)
    ap.add_argument("--amplitude-fps", type=float, default=10.0)
    ap.add_argument("--duration-s", type=float, default=4.0)
    ap.add_argument("--mach", type=float, default=0.6)
    ap.add_argument("--altitude-ft", type=float, default=20000.0)
    ap.add_argument("--monitor", default="wing_root_right")
    ap.add_argument(
        "--rigid-inertia",
        choices=("rom", "jsbsim"),
        default="rom",
        help="the loads' rigid-body inertia: the ROM's accelerations or JSBSim's",
    )
    a = ap.parse_args(argv)
    cfg = load_aircraft_dir(a.aircraft)
    for rigid in (True, False):
        t, ld, _, l0, sim = run_loop(cfg, a.gradient_ft, 0.0, 2.0, a.altitude_ft, a.mach, rigid)
        im = sim.monitor_names.index(a.monitor)
        drift = np.max(np.abs(ld[:, im, 1] - l0[im, 1])) / abs(l0[im, 1])
        kind = "rigid" if rigid else "flexible"
        print(
            f"hands-off {kind}: {a.monitor} 1 g bending {l0[im, 1]:,.0f} lbf ft, "
            f"largest drift over 2 s {100 * drift:.3f} %"
        )
    runs = {
        r: run_loop(
            cfg, a.gradient_ft, a.amplitude_fps, a.duration_s, a.altitude_ft, a.mach, r, a.rigid_inertia
        )
        for r in (False, True)
    }
    t, ld, nz, l0, sim = runs[False]
    model, rho, u = sim.model, sim._rho_trim, sim.trim_point.vtrue_fps
    case = GustCase(a.gradient_ft, a.amplitude_fps, a.duration_s, 0.002, START_S)
    names = load_output_names(model)
    forces = gust_force_histories(model, rho, u, case)
    lin = convolution_gust_response(model, force_input_rom(model, rho, u), forces, rho, u, names)
    ex = exact_gust_response(model, rho, u, case)
    im = sim.monitor_names.index(a.monitor)
    print(f"gust H = {a.gradient_ft:g} ft, W = {a.amplitude_fps:g} ft/s, Mach {a.mach}, {a.altitude_ft:g} ft")
    head = ("loop flex", "loop rigid", "linear ROM", "exact")
    cols = " ".join(f"{h:>19s}" for h in head)
    print(f"{'largest increment (up, down)':34s} {cols}  max loop/lin - 1")
    for m in range(len(sim.monitor_names)):
        for c in range(3):
            name = names[3 * m + c]
            d = ld[:, m, c] - l0[m, c]
            dr = runs[True][1][:, m, c] - runs[True][3][m, c]
            yl = lin.output(name)
            ye = ex.output(name)

            cells = " ".join(f"{y.max():9,.0f} {y.min():9,.0f}" for y in (d, dr, yl, ye))
            rel = 100 * (d.max() / yl.max() - 1) if yl.max() > 0 else float("nan")
            print(f"{name:34s} {cells}  {rel:+7.1f} %")
    d = ld[:, im, 1] - l0[im, 1]
    dnz = np.max(np.abs(nz - 1.0))
    print(
        f"ratio peak bending increment / 1 g bending {np.max(np.abs(d)) / abs(l0[im, 1]):.4f}, "
        f"peak Delta n_z at CG {dnz:.4f}"
    )
    yl = lin.output(names[3 * im + 1])
    print(f"linear ROM: peak bending increment / 1 g bending {yl.max() / abs(l0[im, 1]):.4f}")


if __name__ == "__main__":
    main()
