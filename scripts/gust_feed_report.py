"""A long 1-cosine gust fed from Python through the coupled flex737 loop against the linear ROM.

JSBSim flexible minus JSBSim rigid (the same gust fed to both) is the effect of the injected
dynamic increments; in the linear ROM the same quantity is the full ROM's response minus its
quasi-steady part's (``increments``: A - dGA, B - dGB, the elastic states held at zero, the
station accelerations from the rigid-body motion alone). Printed: the peak increments of the
CG and right-wing-tip vertical accelerations (ft/s^2, JSBSim z down) both ways.

Usage: python scripts/gust_feed_report.py [--gradient-ft 350] [--amplitude-fps 5]
       [--altitude-ft 20000] [--mach 0.6] [--png OUT.png]
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.signal

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, run_maneuver
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import GustSpec, OneMinusCosineField
from aeroelastic_jsbsim.method.aero import Aerodynamics
from aeroelastic_jsbsim.method.ptransform import _body_system

START_S = 0.5


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--aircraft", default="aircraft/flex737")
    ap.add_argument("--gradient-ft", type=float, default=350.0)
    ap.add_argument("--amplitude-fps", type=float, default=5.0)
    ap.add_argument("--altitude-ft", type=float, default=20000.0)
    ap.add_argument("--mach", type=float, default=0.6)
    ap.add_argument("--duration-s", type=float, default=4.0)
    ap.add_argument("--png", default=None)
    a = ap.parse_args()
    runs = {}
    for rigid in (False, True):
        runs[rigid] = run_maneuver(
            ManeuverCase(
                a.aircraft,
                altitude_ft=a.altitude_ft,
                mach=a.mach,
                inputs=[],
                duration_s=a.duration_s,
                rigid=rigid,
                gust=GustSpec(amplitude_fps=a.amplitude_fps, gradient_ft=a.gradient_ft, start_s=START_S),
            )
        )
    # the linear ROM at the same trim (the simulation's own build)
    sim = FlexibleSimulation(load_aircraft_dir(a.aircraft))
    sim.trim(a.altitude_ft, mach=a.mach)
    rom, inc, model = sim.rom, sim.increments, sim.model
    u = sim.trim_point.vtrue_fps
    gust = OneMinusCosineField(a.gradient_ft, a.amplitude_fps, u * START_S)
    feed = sim.set_gust_field({"w": gust}, t0_s=0.0)
    dt = 1.0 / 1200.0
    t = np.arange(0.0, a.duration_s, dt)
    tab = feed.input_table(t)
    d = np.zeros((t.size, rom.B.shape[1]))
    names = list(rom.input_names)
    for i, name in enumerate(feed.inputs):
        d[:, names.index(name)] = tab[:, 3 * i]
        if f"{name}_rate" in names:
            d[:, names.index(f"{name}_rate")] = tab[:, 3 * i + 1]
    bs = _body_system(model, Aerodynamics(model), rom.density, rom.velocity)
    phi = model.station_modes.reshape(-1, model.n_modes)
    ps, pk = phi @ bs.accel_S, phi @ bs.accel_K
    out = list(rom.output_names)
    rows = [out.index(f"{s}_acc_Z") for s in ("cg", "right_wing_tip")]
    acc_rows = [out.index(n) - out.index(f"{model.station_names[0]}_acc_X") for n in np.array(out)[rows]]
    ident = np.eye(rom.A.shape[0])
    full = scipy.signal.lsim((rom.A, rom.B, ident, np.zeros_like(rom.B)), d, t)[2]
    a_full = full @ rom.C[rows].T + d @ rom.D[rows].T
    aq, bq = rom.A - inc.dGA, rom.B - inc.dGB
    zq = scipy.signal.lsim((aq, bq, ident, np.zeros_like(bq)), d, t)[2]
    a_qs = (zq @ aq.T + d @ bq.T) @ ps[acc_rows].T + zq @ pk[acc_rows].T
    lin = -(a_full - a_qs)  # paper Z up -> JSBSim z down
    sim.close()
    print(
        f"1-cosine H = {a.gradient_ft:g} ft, {a.amplitude_fps:g} ft/s at {a.altitude_ft:.0f} ft, "
        f"Mach {a.mach}"
    )
    print(
        "station: peak |increment| (flexible - rigid), JSBSim loop | linear ROM (full - quasi-steady) | ratio"
    )
    curves = {}
    for k, st in enumerate(("cg", "right_wing_tip")):
        col = f"az_{st}_ft_s2"
        tj = runs[False].column("time_s")
        fl, rg = runs[False].column(col), runs[True].column(col)
        dj = (fl - fl[0]) - (rg - rg[0])
        pj, pl = np.abs(dj).max(), np.abs(lin[:, k]).max()
        print(f"  {st:>15}: {pj:9.4f} | {pl:9.4f} ft/s^2 | {pj / pl:.3f}")
        curves[st] = (tj, dj, t, lin[:, k])
    if a.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(len(curves), 1, figsize=(8, 5.5))
        for ax, (st, (tj, dj, tl, dl)) in zip(axes, curves.items(), strict=True):
            ax.plot(tj, dj, label="JSBSim flexible - rigid")
            ax.plot(tl, dl, "--", label="linear ROM full - quasi-steady")
            ax.set_title(f"{st} a_z increment (ft/s^2, z down)", fontsize=9)
            ax.legend(fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("time (s)")
        fig.tight_layout()
        fig.savefig(a.png, dpi=90)
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
