"""The coupled loop's short-gust peaks against the exact frequency-domain solution (issue 18 item 9).

flex737 at the CS-25 sweep's default condition (20,000 ft, Mach 0.6), the design gust U_ds
(TAS) of each gradient H (default 30, 50, 75, 100 ft: the wing tip's critical H is 75 ft), fed
from Python (the force path of the gust zones), flown flexible in JSBSim. The increments from
trim of the right wing tip's vertical acceleration (paper Z up, ft/s^2) and of the right
wing-root bending moment (lbf ft) are compared with the exact solution of the same gust
(:func:`gust_response.exact_gust_response`: the model's own GAFs on the fine table, free
aircraft, no ROM), peak up and down.

Usage: python scripts/short_gust_check.py [--heights 30 50 75 100] [--mach 0.6] [--altitude-ft 20000]
"""

from __future__ import annotations

import argparse

import numpy as np

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns.gust_loads import certification_from_config, design_gust_tas_fps
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
from aeroelastic_jsbsim.gusts.response import GustCase, exact_gust_response

START_S = 0.5
STATION = "right_wing_tip"
MONITOR = "wing_root_right"


def loop(cfg, h_ft, amp, duration_s, alt, mach):
    sim = FlexibleSimulation(cfg, evaluate_every=1, publish_every=0, loads=True)
    sim.trim(alt, mach=mach)
    u = sim.trim_point.vtrue_fps
    sim.set_gust_field({"w": OneMinusCosineField(h_ft, amp, u * START_S)})
    ist = list(cfg.stations_in).index(STATION)
    im = sim.monitor_names.index(MONITOR)
    t, acc, bend = [sim.time_s], [-sim.station_accel[ist, 2]], [sim.loads[im, 1]]
    while sim.time_s < duration_s - 1e-9:
        sim.step()
        t.append(sim.time_s)
        acc.append(-sim.station_accel[ist, 2])
        bend.append(sim.loads[im, 1])
    out = (np.array(t), np.array(acc) - acc[0], np.array(bend) - bend[0], sim)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--heights", type=float, nargs="+", default=[30.0, 50.0, 75.0, 100.0])
    ap.add_argument("--mach", type=float, default=0.6)
    ap.add_argument("--altitude-ft", type=float, default=20000.0)
    a = ap.parse_args()
    cfg = load_aircraft_dir("aircraft/flex737")
    w = certification_from_config(cfg)
    print(f"flex737, {a.altitude_ft:g} ft, Mach {a.mach}: loop (flexible, fed) against the exact solution")
    print(
        f"{'H ft':>5} {'U_ds':>6} | {'tip acc up/down (ft/s^2)':>33} | {'root bending up/down (lbf ft)':>41}"
    )
    for h in a.heights:
        amp = design_gust_tas_fps(w, h, a.altitude_ft)
        dur = START_S + 2 * h / 600.0 + 2.0
        t, acc, bend, sim = loop(cfg, h, amp, dur, a.altitude_ft, a.mach)
        u, rho = sim.trim_point.vtrue_fps, sim._rho_trim
        ex = exact_gust_response(sim.model, rho, u, GustCase(h, amp, dur, 0.002, START_S))
        ea, eb = ex.output(f"{STATION}_acc_Z"), ex.output(f"{MONITOR}_bending_lbft")
        sim.close()
        cells = (
            f"loop {acc.max():6.1f} {acc.min():6.1f} exact {ea.max():6.1f} {ea.min():6.1f}",
            f"loop {bend.max():9,.0f} {bend.min():9,.0f} exact {eb.max():9,.0f} {eb.min():9,.0f}",
        )
        ratio = (acc.max() / ea.max() - 1, bend.max() / eb.max() - 1)
        print(
            f"{h:5g} {amp:6.2f} | {cells[0]} | {cells[1]} | "
            f"loop/exact - 1: tip {ratio[0]:+.1%}, root {ratio[1]:+.1%}"
        )


if __name__ == "__main__":
    main()
