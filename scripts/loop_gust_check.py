"""A 1-cosine gust through the coupled loop (gust fed from Python) against the linear ROM.

For each gradient H the same gust (front at the gust reference point 0.5 s after trim) is flown
flexible and rigid in JSBSim (``FlexibleSimulation.set_gust_field``, flex737: the force path of
the gust zones, docs/method.md §11) and the increment flexible minus rigid of the vertical
acceleration at the CG and the right wing tip (paper Z up, ft/s^2) is compared with the linear
increment of the same ROM (the loop's body-axis ROM with its generalized-force inputs, driven by
the same force history): the full ROM's station acceleration minus that of its quasi-steady
rigid-body system (A_QS, B_QS, docs/method.md §7; rigid-body motion only, as the rigid run).

With ``--gust-path columns`` the loop uses the model's single nose-referenced gust column
instead (the path before the zones), against the same linear reference.

Usage: python scripts/loop_gust_check.py [--heights 30 100 350] [--amplitude-fps 5]
       [--duration-s 4] [--mach 0.6] [--altitude-ft 20000] [--gust-path auto|forces|columns]
"""

from __future__ import annotations

import argparse

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
from aeroelastic_jsbsim.gusts.response import loop_increment_reference

STATIONS = ("cg", "right_wing_tip")
START_S = 0.5


def run_loop(cfg, h_ft, amp, duration_s, alt, mach, rigid):
    sim = FlexibleSimulation(cfg, rigid=rigid, evaluate_every=1, publish_every=0, output_dir="/tmp")
    try:
        sim.trim(alt, mach=mach)
        u = sim.trim_point.vtrue_fps
        start = sim.time_s
        feed = sim.set_gust_field({"w": OneMinusCosineField(h_ft, amp, u * START_S)})
        idx = [list(cfg.stations_in).index(s) for s in STATIONS]
        t, az = [], []
        n = int(round(duration_s / sim.link.dt_s))
        for _ in range(n):
            sim.step()
            t.append(sim.time_s - start)
            az.append(-sim.station_accel[idx, 2])  # JSBSim z down -> paper Z up
        return np.array(t), np.array(az), sim, feed, start
    finally:
        sim.close()


def linear_increment(sim, feed, t, start):
    """Full minus quasi-steady station accelerations (paper Z up, ft/s^2) of the loop's ROM."""
    f = feed.input_table(start + t)[:, 0::3]
    lv = units.velocity_scale_to_model(sim.config.units)
    y = loop_increment_reference(
        sim.rom, sim.increments, sim.model, f, list(sim.coupler.fed_inputs), t, STATIONS
    )
    return y / lv


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--aircraft", default="aircraft/flex737")
    ap.add_argument("--heights", type=float, nargs="+", default=[30.0, 100.0, 350.0])
    ap.add_argument("--amplitude-fps", type=float, default=5.0)
    ap.add_argument("--duration-s", type=float, default=4.0)
    ap.add_argument("--altitude-ft", type=float, default=20000.0)
    ap.add_argument("--mach", type=float, default=0.6)
    a = ap.parse_args()
    cfg = load_aircraft_dir(a.aircraft)
    print("H ft | station | loop peak |d a_Z| ft/s^2 | linear peak | peak diff | largest diff / peak")
    for h in a.heights:
        args = (cfg, h, a.amplitude_fps, a.duration_s, a.altitude_ft, a.mach)
        t, flex, sim, feed, start = run_loop(*args, False)
        _, rig, *_ = run_loop(*args, True)
        d_loop = flex - rig
        d_lin = linear_increment(sim, feed, t, start)
        for j, s in enumerate(STATIONS):
            p_loop, p_lin = np.abs(d_loop[:, j]).max(), np.abs(d_lin[:, j]).max()
            worst = np.abs(d_loop[:, j] - d_lin[:, j]).max() / p_lin
            print(
                f"{h:5.0f} | {s:15s} | {p_loop:10.4f} | {p_lin:10.4f} | {(p_loop - p_lin) / p_lin:+7.1%} "
                f"| {worst:6.1%}"
            )


if __name__ == "__main__":
    main()
