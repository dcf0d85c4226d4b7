#!/usr/bin/env python
"""The ``ase`` linear analysis against the coupled JSBSim run (docs/ase.md, "Measured").

    PYTHONPATH=$PWD python scripts/ase_check.py [--loop pitch_sas] [--kcas 280] [--json]

1. Broken-loop frequency response: the loop opened at its break in the coupled flexible run,
   a sine dwell injected there (amplitude 1e-3, 6 s settling then 6 s fitted: sine, cosine,
   constant and a linear trend by least squares) at 5 frequencies around the critical mode and
   2 in the rigid-body band; L = -returned / injected against ``ase``'s L(jw) (dB, deg).
2. The critical gain: the loop closed with 0.9 and 1.1 times ``ase``'s critical factor, a
   0.1 s pulse of 0.2 deg on the loop's surface; growth of the oscillation at the critical frequency
   measured as the slope of log(envelope) of the sensor signal band-passed around it
   (4th-order Butterworth, +-25 %), fitted from 2 s to the end (negative: it decays).
3. Sensors: the elastic part of the gyro in a doublet against the coupled linear plant's
   prediction (the plant's elastic output row driven by the recorded surface and its central
   difference), relative to its peak, the loop open; everywhere, and away from the doublet's
   kinks (+-2 frames), where the coupler's frame-differenced surface rate is one frame late.
4. 20 s run at the nominal gain with the loop closed (``--bounded``): largest elastic
   displacement and sensor signal.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import scipy.signal

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.ase.loop import analyse_loop, coupled_plant
from aeroelastic_jsbsim.coupling.disturbances import InputSignal
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

AC = "aircraft/flex737"


def _sim(cfg, loop, kcas, open_loop, factor=1.0):
    sim = FlexibleSimulation(
        cfg, loops=[loop], open_loops=[loop] if open_loop else [], loop_gains={loop: factor}
    )
    sim.trim(altitude_ft=20000, kcas=kcas)
    return sim


def dwell(cfg, loop, kcas, f_hz, amp=1e-3, settle_s=6.0, fit_s=6.0):
    sim = _sim(cfg, loop, kcas, True)
    f = sim.link.fdm
    inj = f"aeroelastic/loops/{loop}/inject"
    ret = sim.loop_returns[loop]
    dt = sim.link.dt_s
    w = 2 * np.pi * f_hz
    t0 = sim.time_s
    n = int(round((settle_s + fit_s) / dt))
    u, y, t = np.zeros(n), np.zeros(n), np.zeros(n)
    r0 = f[ret]
    for k in range(n):
        tk = sim.time_s + dt - t0
        u[k] = amp * np.sin(w * tk)
        f[inj] = u[k]
        sim.step()
        y[k] = f[ret] - r0
        t[k] = tk
    sim.close()
    m = t >= settle_s
    basis = np.column_stack([np.sin(w * t[m]), np.cos(w * t[m]), np.ones(m.sum()), t[m] - t[m].mean()])
    cy = np.linalg.lstsq(basis, y[m], rcond=None)[0]
    cu = np.linalg.lstsq(basis, u[m], rcond=None)[0]
    return -complex(cy[0], cy[1]) / complex(cu[0], cu[1])


def growth(cfg, loop, kcas, factor, f_c, sensor_prop, channel, t_end=10.0):
    sim = _sim(cfg, loop, kcas, False, factor)
    sim.set_inputs([InputSignal(channel, "pulse", 0.2, 0.5, duration_s=0.1, ramp_s=0.02)])
    f = sim.link.fdm
    dt = sim.link.dt_s
    sig = []
    ok = True
    try:
        while sim.time_s < t_end:
            sim.step()
            sig.append(f[sensor_prop])
    except Exception:
        ok = False
    finally:
        sim.close()
    x = np.array(sig)
    sos = scipy.signal.butter(4, [0.75 * f_c, 1.25 * f_c], btype="band", fs=1 / dt, output="sos")
    xb = scipy.signal.sosfiltfilt(sos, x)
    env = np.abs(scipy.signal.hilbert(xb))
    tt = dt * np.arange(1, x.size + 1)
    m = (tt > 2.0) & (tt < tt[-1] - 0.5)
    slope = np.polyfit(tt[m], np.log(env[m] + 1e-300), 1)[0]
    return float(slope), ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--loop", default="pitch_sas")
    ap.add_argument("--kcas", type=float, default=280.0)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--skip-dwell", action="store_true")
    ap.add_argument("--ramp-s", type=float, default=0.05, help="edge ramp of the sensor doublet")
    ap.add_argument("--skip-growth", action="store_true")
    args = ap.parse_args(argv)
    cfg = load_aircraft_dir(AC)
    sim = _sim(cfg, args.loop, args.kcas, True)
    res = analyse_loop(sim, args.loop)
    out = {
        "loop": args.loop,
        "ase": {
            k: res.margins["flexible"][k]
            for k in ("gain_margin_db", "critical_gain_factor", "critical_frequency_hz", "critical_mode")
        },
    }
    out["ase_rigid_critical_gain_factor"] = res.margins["rigid"]["critical_gain_factor"]
    sensor = next(s for s in sim.sensors if s.name == res.trim["sensor"])
    surface = res.trim["surface"]
    # 3. the elastic part of the sensor against the linear plant, doublet, loop open
    f = sim.link.fdm
    ctl = next(k for k, c in cfg.controls.items() if c.prop == surface)
    sim.set_inputs([InputSignal(ctl, "doublet", 0.5, 0.5, 1.0, ramp_s=args.ramp_s)])
    s0 = f[surface]
    el, d = [], []
    while sim.time_s < 4.0:
        sim.step()
        el.append(f[f"{sensor.prop}-elastic"])
        d.append(f[surface] - s0)
    plant = coupled_plant(sim, surface, sensor, rigid=False)
    sim.close()
    c_el = np.zeros_like(plant.c)
    r_idx = [
        plant.labels.index(x) for x in ("u", "v", "w", "p", "q", "r", "phi", "theta") if x in plant.labels
    ]
    c_el[:] = plant.c
    c_el[r_idx] = 0.0
    import control

    p_el = type(plant)(plant.A, plant.b, c_el, plant.labels, plant.elastic).state_space()
    dt = sim.link.dt_s
    d = np.array(d)
    dd = np.gradient(d, dt)
    tt = dt * np.arange(1, d.size + 1)
    lin = np.ravel(control.forced_response(p_el, T=tt, U=np.vstack([d, dd])).outputs)
    el = np.array(el)
    # the written value at frame k is the prediction for frame k + 1
    err = np.max(np.abs(el[:-1] - lin[1:])) / np.max(np.abs(lin))
    kinks = np.flatnonzero(np.abs(np.diff(d, 2)) > 1e-9 * np.max(np.abs(d))) + 1
    away = np.ones(el.size - 1, bool)
    for k in kinks:
        away[max(0, k - 2) : k + 3] = False
    out["sensor_elastic_vs_linear_away_from_kinks"] = float(
        np.max(np.abs(el[:-1] - lin[1:])[away]) / np.max(np.abs(lin))
    )
    out["sensor_elastic_vs_linear_rel_to_peak"] = float(err)
    out["sensor_elastic_peak_rad_s"] = float(np.max(np.abs(lin)))
    # 1. sine dwells
    fc = out["ase"]["critical_frequency_hz"] or 5.0
    if not args.skip_dwell:
        freqs = [0.3, 1.0] + [fc * r for r in (0.85, 0.93, 1.0, 1.07, 1.15)]
        rows = []
        for fz in freqs:
            L_meas = dwell(cfg, args.loop, args.kcas, fz)
            L_lin = np.interp(2 * np.pi * fz, res.omega, res.response["flexible"].real) + 1j * np.interp(
                2 * np.pi * fz, res.omega, res.response["flexible"].imag
            )
            rows.append(
                {
                    "frequency_hz": fz,
                    "jsbsim_db": float(20 * np.log10(abs(L_meas))),
                    "ase_db": float(20 * np.log10(abs(L_lin))),
                    "diff_db": float(20 * np.log10(abs(L_meas) / abs(L_lin))),
                    "diff_deg": float(np.degrees(np.angle(L_meas / L_lin))),
                }
            )
        out["dwells"] = rows
    # 2. critical gain in the coupled run
    kc = out["ase"]["critical_gain_factor"]
    if np.isfinite(kc) and not args.skip_growth:
        out["growth_per_s"] = {}
        for fac in (0.9, 1.1):
            g, ok = growth(cfg, args.loop, args.kcas, fac * kc, fc, sensor.prop, ctl)
            out["growth_per_s"][f"{fac:g}"] = {"slope_per_s": g, "completed": ok}
    # 4. 20 s at nominal gain
    sim = _sim(cfg, args.loop, args.kcas, False)
    sim.set_inputs([InputSignal(ctl, "doublet", 1.0, 1.0, 2.0)])
    qmax, smax = 0.0, 0.0
    try:
        while sim.time_s < 20.0:
            sim.step()
            smax = max(smax, abs(f2 := sim.link.fdm[sensor.prop]))
        sim._evaluate(sim._x, False)
        qmax = float(np.max(np.abs(sim.q)))
        done = True
    except Exception as exc:  # a divergence ends the run
        done = repr(exc)
    finally:
        sim.close()
    del f2
    out["run_20s"] = {"completed": done, "max_sensor_rad_s": smax, "final_max_elastic_ft": qmax}
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        print()
    else:
        for k, v in out.items():
            print(k, v)
    return 0


if __name__ == "__main__":
    sys.exit(main())
