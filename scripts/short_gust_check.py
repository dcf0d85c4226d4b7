"""The coupled loop's short-gust loads against the exact frequency-domain solution (issue 18 item 9).

flex737 at the CS-25 sweep's default condition (20,000 ft, Mach 0.6), the design gust U_ds
(TAS) of each gradient H, fed from Python (the force path of the gust zones), flown flexible
in JSBSim, up and down. The increments from trim of the right wing tip's vertical acceleration
(paper Z up, ft/s^2) and of the monitors' bending moments (lbf ft) against the exact solution of
the same gust (:func:`gust_response.exact_gust_response`: the model's own GAFs on the fine
table, free aircraft, no ROM), peak up and down.

Then, per case, the decomposition of the first monitor's rebound (its peak opposite to the
gust, after it): the load terms of the loop (:func:`loop_loads.loop_load_parts`, the direct
gust load) and of the exact solution (:func:`load_parts.exact_load_parts`) at the exact
solution's peak, and the two figures that separate the rigid-body motion from the rest:

- ``exact | loop rigid``: the exact solution with the loop's rigid-body motion (JSBSim's
  rigid aircraft) prescribed, every load term exact for that motion;
- ``loop, JSBSim acc``: the loop with the loads' rigid inertia from JSBSim's own accelerations
  (``loads_rigid_inertia='jsbsim'``) instead of the ROM's at JSBSim's state (the default).

And once per Mach number the rigid aircraft's quasi-steady derivatives: JSBSim's (central
differences, :func:`checks.jsbsim_fd_rigid`) against the ROM's quasi-steady system (A_QS).
docs/gusts.md ("The loop's short-gust loads against the exact solution") has the figures.

Usage:
    python scripts/short_gust_check.py                  # H = 30, 50, 75, 100 ft, Mach 0.6, up
    python scripts/short_gust_check.py --sweep          # H = 30-350 ft, up and down, Mach 0.6 and 0.7
    python scripts/short_gust_check.py --heights 75 --machs 0.6 0.7 --signs 1 -1
    python scripts/short_gust_check.py --monitors wing_root_right htail_root_right
    python scripts/short_gust_check.py --heights 75 --frame-hz 480 --no-decomposition
    python scripts/short_gust_check.py --critical gust_loads/peaks.csv --machs 0.6   # after gust-loads
"""

from __future__ import annotations

import argparse

import numpy as np

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns.gust_loads import (
    DEFAULT_GRADIENTS_FT,
    certification_from_config,
    design_gust_tas_fps,
)
from aeroelastic_jsbsim.coupling.loop_loads import run_load_terms
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
from aeroelastic_jsbsim.gusts.load_parts import EXACT_PARTS, exact_load_parts, rigid_motion_from_states
from aeroelastic_jsbsim.gusts.response import GustCase, exact_gust_response

START_S = 0.5
STATION = "right_wing_tip"
MONITORS = ("wing_root_right", "htail_root_right")
EXACT_DT_S = 0.002


FRAME_HZ = [120.0]  # JSBSim's frame rate (--frame-hz)


def linearised_loop_motion(sim, field):
    """The rigid motion of the linearised coupled loop (the brief's approach (c)).

    The loop's equations linearised at trim (as :func:`checks.linearize_coupled`): JSBSim's
    rigid A8 (central differences, :func:`checks.jsbsim_fd_rigid`) on the R rows plus the
    increments Delta_G_A, driven by the fed gust forces through Delta_G_B and by JSBSim's
    quasi-steady gust at its aerodynamic reference point (the A8 column of w, on w_g delayed
    by x_rp / U). Integrated exactly for inputs linear between the feed's samples. Returns
    (t, w, q): time (s, JSBSim's) and the heave velocity and pitch rate (paper axes).
    """
    from scipy.signal import lsim

    from aeroelastic_jsbsim.coupling.checks import jsbsim_fd_rigid
    from aeroelastic_jsbsim.coupling.coupler import input_columns

    inc, fc = sim.increments, sim.coupler
    s_map = fc.measurement_matrix
    a_r = s_map @ jsbsim_fd_rigid(sim) @ np.linalg.pinv(s_map)
    r = np.asarray(inc.r_idx, int)
    a = np.array(inc.dGA, float)
    a[np.ix_(r, r)] += a_r
    b0, b1, b2 = input_columns(np.asarray(inc.dGB, float), fc.channels)
    hist = sim.feed.history
    vals = np.asarray(hist.values)
    t = np.arange(vals.shape[0]) * hist.dt_s
    k_of = {c.name: k for k, c in enumerate(fc.channels)}
    sig = np.zeros((3, t.size, len(fc.channels)))
    for j, name in enumerate(hist.names):
        sig[:, :, k_of[name]] = vals[:, j, :].T
    u = sim.trim_point.vtrue_fps
    tau = sim._jsbsim_gust_offset_ft(1.0) / u
    w_g = np.asarray(field.derivatives(u * (hist.t0_s + t - tau))[0])
    rn = list(fc.rigid_names)
    b_g = np.zeros((a.shape[0], 1))
    b_g[r, 0] = -a_r[:, rn.index("w")]  # the aircraft's w relative to the air: w - w_g
    b = np.hstack([b0, b1, b2, b_g])
    rows = r[[rn.index("w"), rn.index("q")]]
    _, y, _ = lsim(
        (a, b, np.eye(a.shape[0])[rows], np.zeros((2, b.shape[1]))), np.hstack([*sig, w_g[:, None]]), t
    )
    return hist.t0_s + t, y[:, 0], y[:, 1]


def loop(cfg, h_ft, amp, duration_s, alt, mach, monitors, rigid_inertia="rom", linearised=False):
    """One flexible loop run: tip acceleration, the monitors' bending and its load terms.

    Returns a dict: ``t``, ``acc`` (tip, ft/s^2, Z up), per monitor ``bend`` (lbf ft) and
    ``parts`` (term -> history, :func:`loop_loads.run_load_terms`), the rigid states ``w``
    (ft/s, paper Z up), ``q`` (rad/s) and ``sim`` (closed by the caller); all increments from
    trim.
    """
    sim = FlexibleSimulation(
        cfg,
        evaluate_every=1,
        publish_every=0,
        loads=True,
        loads_rigid_inertia=rigid_inertia,
        dt_s=1.0 / FRAME_HZ[0],
    )
    sim.trim(alt, mach=mach)
    u = sim.trim_point.vtrue_fps
    field = OneMinusCosineField(h_ft, amp, u * START_S)
    sim.set_gust_field({"w": field})
    lin = linearised_loop_motion(sim, field) if linearised else None
    rec = run_load_terms(sim, duration_s)
    ist = list(cfg.stations_in).index(STATION)
    acc = -rec.station_accel[:, ist, 2]
    rn = list(rec.rigid_names)
    out = {
        "t": rec.t,
        "acc": acc - acc[0],
        "sim": sim,
        "w": rec.rigid_states[:, rn.index("w")],
        "q": rec.rigid_states[:, rn.index("q")],
        "linearised": lin,
    }
    for m in monitors:
        r = 3 * sim.monitor_names.index(m) + 1
        parts = {k: v[:, r] - v[0, r] for k, v in rec.parts.items()}
        total = rec.loads[:, r] - rec.loads[0, r]
        # the terms reproduce every published load after the first frame (the one published at
        # attach differs by about 1e-6 of the trim load: a constant offset of the increments)
        gap = np.ptp((sum(parts.values()) - total)[1:]) / max(np.max(np.abs(total)), 1.0)
        if gap > 1e-6:
            raise RuntimeError(f"{m}: the load terms do not sum to the published load ({gap:.1e})")
        out[m] = {"bend": total, "parts": parts}
    return out


def rigid_derivatives(sim) -> str:
    """JSBSim's rigid quasi-steady derivatives against the ROM's A_QS (paper axes, w up)."""
    from aeroelastic_jsbsim.coupling.checks import jsbsim_fd_rigid

    s = sim.coupler.measurement_matrix
    a_j = s @ jsbsim_fd_rigid(sim) @ np.linalg.pinv(s)
    rn = list(sim.coupler.rigid_names)
    w, q = rn.index("w"), rn.index("q")
    lines = []
    for name, a in (("JSBSim (its tables)", a_j), ("ROM A_QS (DLM)", sim.increments.A_QS)):
        ev = np.linalg.eigvals(a[np.ix_([w, q], [w, q])])
        ev = ev[np.argmax(ev.imag)]
        lines.append(
            f"  {name:20s} Z_w {a[w, w]:+.3f} 1/s  M_w {a[q, w]:+.5f} rad/s/ft  M_q {a[q, q]:+.3f} 1/s"
            f"  short period {abs(ev) / 2 / np.pi:.2f} Hz, zeta {-ev.real / abs(ev):.2f}"
        )
    return "\n".join(lines)


def pct(a, b):
    return f"{a / b - 1:+6.1%}" if abs(b) > 0 else "   n/a"


def check_case(cfg, h, sign, alt, mach, monitors, decompose):
    w = certification_from_config(cfg)
    amp = sign * design_gust_tas_fps(w, h, alt)
    dur = START_S + 2 * h / 600.0 + 2.0
    run = loop(cfg, h, amp, dur, alt, mach, monitors, linearised=bool(decompose))
    sim = run["sim"]
    u, rho, model = sim.trim_point.vtrue_fps, sim._rho_trim, sim.model
    case = GustCase(h, amp, dur, EXACT_DT_S, START_S)
    ex = exact_gust_response(model, rho, u, case)
    ea = ex.output(f"{STATION}_acc_Z")
    rows = {"H": h, "sign": sign, "amp": amp, "tip": (run["acc"].max(), run["acc"].min(), ea.max(), ea.min())}
    for m in monitors:
        eb = ex.output(f"{m}_bending_lbft")
        lb = run[m]["bend"]
        rows[m] = (lb.max(), lb.min(), eb.max(), eb.min())
    if decompose:
        m = monitors[0]
        name = f"{m}_bending_lbft"
        free = exact_load_parts(model, rho, u, case)
        motion = rigid_motion_from_states(run["t"], run["w"], run["q"], u, case.time)
        presc = exact_load_parts(model, rho, u, case, rigid_motion=motion)
        lt, lw, lq = run["linearised"]
        lin = exact_load_parts(
            model, rho, u, case, rigid_motion=rigid_motion_from_states(lt, lw, lq, u, case.time)
        )
        point = exact_load_parts(model, rho, u, case, point_gust_delay_s=sim._jsbsim_gust_offset_ft(1.0) / u)
        run_j = loop(cfg, h, amp, dur, alt, mach, monitors, rigid_inertia="jsbsim")
        run_j["sim"].close()
        eb = free.load(name)
        i = int(np.argmin(eb) if sign > 0 else np.argmax(eb))  # the rebound: opposite to the gust
        ti = case.time[i]
        lines = [
            f"  rebound of {m} bending at t = {ti:.3f} s (exact, free aircraft); terms, lbf ft:",
            f"    {'term':16s} {'loop':>10s} {'exact':>10s} {'exact|loop rigid':>17s}",
        ]
        for k in (*EXACT_PARTS, "inputs"):
            lv = np.interp(ti, run["t"], run[m]["parts"][k]) if k in run[m]["parts"] else 0.0
            ev = free.load(name, k)[i] if k in free.parts else 0.0
            pv = presc.load(name, k)[i] if k in presc.parts else 0.0
            lines.append(f"    {k:16s} {lv:10,.0f} {ev:10,.0f} {pv:17,.0f}")
        lines.append(
            "    peaks (gust's sense / rebound), lbf ft: exact free DLM aircraft | exact with the "
            "loop's rigid motion | loop (default, ROM rigid acc) | loop with JSBSim's rigid acc | "
            "exact with the loop's rigid gust force (quasi-steady, at JSBSim's reference point) | "
            "exact with the motion of the linearised loop (JSBSim's rigid A8)"
        )
        closure = {}
        for mm in monitors:
            nm = f"{mm}_bending_lbft"
            cols = (
                free.load(nm),
                presc.load(nm),
                run[mm]["bend"],
                run_j[mm]["bend"],
                point.load(nm),
                lin.load(nm),
            )
            same = [np.max(c) if sign > 0 else np.min(c) for c in cols]
            reb = [np.min(c) if sign > 0 else np.max(c) for c in cols]
            closure[mm] = (same, reb)
            lines.append(
                f"    {mm:18s} {' | '.join(f'{v:9,.0f}' for v in same)}  /  "
                f"{' | '.join(f'{v:9,.0f}' for v in reb)}  [loop-JSBSim-acc / exact-loop-rigid - 1: "
                f"{pct(same[3], same[1])}, rebound {pct(reb[3], reb[1])}]"
            )
        rq = np.interp(case.time, run["t"], run["q"])
        lines.append(
            f"    peak pitch rate: loop (JSBSim) {rq[np.argmax(np.abs(rq))]:+.4f} rad/s, "
            f"exact {free.rigid['theta_dot'][np.argmax(np.abs(free.rigid['theta_dot']))]:+.4f} rad/s"
        )
        rows["decomposition"] = "\n".join(lines)
        rows["closure"] = closure
    sim_info = rigid_derivatives(sim) if decompose == "derivatives" else None
    sim.close()
    return rows, sim_info


def critical_check(peaks_csv, cfg, alt, mach, monitors) -> None:
    """The CS-25 sweep's critical H (``gust-loads`` peaks.csv) against the exact solution there.

    For the tip acceleration and each monitor's bending: the sweep's critical H and peak
    |increment| against the exact solution's largest |increment| (both senses: the exact
    solution is linear) at that H, and the exact solution's own critical H over the sweep's
    gradients.
    """
    import csv

    rows = list(csv.reader(open(peaks_csv)))
    head, body = rows[0], [r for r in rows[1:] if r[0] != "critical_H_ft"]
    crit = dict(zip(head, next(r for r in rows if r[0] == "critical_H_ft"), strict=True))
    hs = [float(r[0]) for r in body]
    w = certification_from_config(cfg)
    sim = FlexibleSimulation(cfg, publish_every=0)
    sim.trim(alt, mach=mach)
    u, rho, model = sim.trim_point.vtrue_fps, sim._rho_trim, sim.model
    sim.close()
    outs = {"daz_right_wing_tip_ft_s2": f"{STATION}_acc_Z"}
    outs.update({f"d{m}_bending_lbft": f"{m}_bending_lbft" for m in monitors})
    exact = {}
    for h in hs:
        amp = design_gust_tas_fps(w, h, alt, mach=mach)
        ex = exact_gust_response(
            model, rho, u, GustCase(h, amp, START_S + 2 * h / u + 2.5, EXACT_DT_S, START_S)
        )
        exact[h] = {c: float(np.max(np.abs(ex.output(n)))) for c, n in outs.items()}
    print(f"\nthe CS-25 sweep's critical H ({peaks_csv}) against the exact solution, {alt:g} ft, Mach {mach}")
    for c in outs:
        hc = float(crit[c])
        loop_pk = float(body[hs.index(hc)][head.index(c)])
        e = exact[hc][c]
        h_ex = max(hs, key=lambda h, c=c: exact[h][c])
        print(
            f"  {c[1:]:32s} critical H {hc:5g} ft: sweep {loop_pk:12,.1f}, exact {e:12,.1f} "
            f"({pct(loop_pk, e)}); the exact solution's critical H {h_ex:g} ft: {exact[h_ex][c]:,.1f}"
        )


def _print_worst(key: str, rows: list) -> None:
    """One summary line: the largest |ratio - 1| of rows (mach, sign, H, key, peak, rebound)."""
    big = max(rows, key=lambda s: abs(s[4]))
    reb = max(rows, key=lambda s: abs(s[5]))
    print(
        f"  {key:18s} peak in the gust's sense {big[4]:+.1%} (Mach {big[0]}, H {big[2]:g}, "
        f"{'up' if big[1] > 0 else 'down'}); rebound {reb[5]:+.1%} (Mach {reb[0]}, H {reb[2]:g}, "
        f"{'up' if reb[1] > 0 else 'down'})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--heights", type=float, nargs="+", default=None, help="gust gradients H, ft")
    ap.add_argument("--machs", type=float, nargs="+", default=None)
    ap.add_argument("--signs", type=float, nargs="+", default=None, help="1 up, -1 down")
    ap.add_argument("--altitude-ft", type=float, default=20000.0)
    ap.add_argument("--monitors", nargs="+", default=list(MONITORS))
    ap.add_argument("--sweep", action="store_true", help="H 30-350 ft, up and down, Mach 0.6 and 0.7")
    ap.add_argument("--no-decomposition", action="store_true")
    ap.add_argument("--frame-hz", type=float, default=120.0, help="JSBSim's frame rate (default 120)")
    ap.add_argument(
        "--critical",
        metavar="PEAKS_CSV",
        help="only compare a gust-loads sweep's critical H (its peaks.csv; at --altitude-ft and the "
        "first of --machs)",
    )
    a = ap.parse_args()
    FRAME_HZ[0] = a.frame_hz
    heights = a.heights or (list(DEFAULT_GRADIENTS_FT) if a.sweep else [30.0, 50.0, 75.0, 100.0])
    machs = a.machs or ([0.6, 0.7] if a.sweep else [0.6])
    signs = a.signs or ([1.0, -1.0] if a.sweep else [1.0])
    cfg = load_aircraft_dir("aircraft/flex737")
    mons = list(a.monitors)
    if a.critical:
        critical_check(a.critical, cfg, a.altitude_ft, machs[0], mons)
        return
    print(f"flex737, {a.altitude_ft:g} ft: loop (flexible, fed) against the exact solution, increments")
    print(
        "peaks up/down: tip acc ft/s^2 (Z up), bending lbf ft; [loop/exact - 1 of the peak in the "
        "gust's sense | of the rebound]"
    )
    summary, closures = [], []
    for mach in machs:
        print(f"\nMach {mach}")
        for sign in signs:
            for n, h in enumerate(heights):
                first = n == 0 and sign == signs[0]
                mode = False if a.no_decomposition else ("derivatives" if first else True)
                r, deriv = check_case(cfg, h, sign, a.altitude_ft, mach, mons, mode)
                if deriv:
                    print("rigid aircraft's quasi-steady derivatives (paper axes, w up):\n" + deriv)
                cells = []
                for key in ("tip", *mons):
                    lu, ld, eu, ed = r[key]
                    main_, reb = ((lu, eu), (ld, ed)) if sign > 0 else ((ld, ed), (lu, eu))
                    fmt = "6.1f" if key == "tip" else "9,.0f"
                    cells.append(
                        f"{key}: loop {lu:{fmt}} {ld:{fmt}} exact {eu:{fmt}} {ed:{fmt}} "
                        f"[{pct(*main_)} | rebound {pct(*reb)}]"
                    )
                    summary.append((mach, sign, h, key, main_[0] / main_[1] - 1, reb[0] / reb[1] - 1))
                sense = "up" if sign > 0 else "down"
                print(f"H {h:5g} {sense} U {r['amp']:+6.2f} ft/s | " + " | ".join(cells))
                if "decomposition" in r:
                    print(r["decomposition"])
                    for mm, (same, reb) in r["closure"].items():
                        closures.append((mach, sign, h, mm, same[3] / same[1] - 1, reb[3] / reb[1] - 1))
    print("\nsummary: largest |loop/exact - 1| over the cases, per output")
    for key in ("tip", *mons):
        _print_worst(key, [s for s in summary if s[3] == key])
    if closures:
        print(
            "with the rigid motion made the same: loop (JSBSim's rigid acc) / exact with the loop's "
            "motion - 1"
        )
        for mm in mons:
            _print_worst(mm, [s for s in closures if s[3] == mm])


if __name__ == "__main__":
    main()
