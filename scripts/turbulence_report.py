"""Von Karman turbulence fed from Python to flex737 in JSBSim: PSDs, A-bar, variance above the modes.

Runs the same seeded record flexible and rigid (``maneuver --von-karman-sigma-fps``, no control
input) and prints: the PSD of the gust JSBSim applied at the reference point against von
Karman (band averages, 0.05 to 20 Hz), the fraction of the CG n_z variance above 1.5 x the
highest mode frequency, the flexible/rigid CG n_z standard deviation ratio and A-bar per
output. With ``--severity S`` the turbulence of a MIL-F-8785C severity (``maneuver
--turbulence S``: its sigma_w at the altitude, Fig. 7) instead of ``--sigma-fps``.

Usage: python scripts/turbulence_report.py [--sigma-fps 10] [--duration-s 300] [--seed 7]
       [--png turbulence_psd.png] [--severity SEVERITY]
"""

from __future__ import annotations

import argparse

import numpy as np

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns.gust_loads import psd_welch, turbulence_statistics
from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, run_maneuver
from aeroelastic_jsbsim.gusts.fields import GustSpec, severity_sigma_fps, von_karman_psd


def band_ratio(f, g, ref, edges):
    """Ratio of band-integrated PSDs (measured / reference) in each band."""
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = (f >= lo) & (f < hi)
        out.append(g[m].sum() / ref[m].sum() if m.any() else np.nan)
    return np.array(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--aircraft", default="aircraft/flex737")
    ap.add_argument("--sigma-fps", type=float, default=10.0)
    ap.add_argument("--duration-s", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--altitude-ft", type=float, default=20000.0)
    ap.add_argument("--mach", type=float, default=0.6)
    ap.add_argument("--severity", type=int, default=0, help="MIL-F-8785C severity (instead of --sigma-fps)")
    ap.add_argument("--png", default=None)
    a = ap.parse_args()
    if a.severity:
        a.sigma_fps = severity_sigma_fps(a.severity, a.altitude_ft)
        print(f"severity {a.severity} at {a.altitude_ft:g} ft: sigma_w {a.sigma_fps:.4g} ft/s (MIL-F-8785C)")
    cfg = load_aircraft_dir(a.aircraft)
    f_mode = float(max(cfg.raw["modes"]["elastic_frequency_hz"]))
    runs = {}
    for rigid in (False, True):
        case = ManeuverCase(
            a.aircraft,
            altitude_ft=a.altitude_ft,
            mach=a.mach,
            inputs=[],
            duration_s=a.duration_s,
            rigid=rigid,
            gust=GustSpec(
                von_karman_sigma_fps=0.0 if a.severity else a.sigma_fps,
                turbulence_severity=a.severity,
                seed=a.seed,
            ),
        )
        runs["rigid" if rigid else "flexible"] = run_maneuver(case)
    flex, rig = runs["flexible"], runs["rigid"]
    t = flex.column("time_s")
    dt = float(np.median(np.diff(t)))
    keep = t >= 2.0
    u = float(np.mean(flex.column("vtrue_fps")))
    print(f"U = {u:.2f} ft/s, dt = {dt:.6f} s, {keep.sum()} frames analysed")
    gust = flex.column("gust_up_fps")[keep]
    f, g = psd_welch(gust, dt, segment_s=40.0)
    ref = von_karman_psd(f, a.sigma_fps, u)
    edges = np.geomspace(0.05, 20.0, 13)
    r = band_ratio(f, g, ref, edges)
    print("JSBSim gust input PSD / von Karman, bands (Hz):")
    for lo, hi, x in zip(edges[:-1], edges[1:], r, strict=True):
        print(f"  {lo:7.3f}-{hi:7.3f}: {x:.4f}")
    print(f"  largest |ratio - 1| = {np.nanmax(np.abs(r - 1)):.4f}; gust sigma {gust.std():.4f} ft/s")
    cut = 1.5 * f_mode
    curves = {}
    for name, res in runs.items():
        nz = res.column("nz_cg_g")[keep]
        f, g = psd_welch(nz, dt, segment_s=20.0)
        df = f[1] - f[0]
        frac = g[f > cut].sum() / g.sum()
        print(f"{name}: CG n_z sigma {nz.std():.5f} g; variance above {cut:.2f} Hz: {100 * frac:.3f} %")
        curves.setdefault("CG n_z PSD (g^2/Hz)", {})[name] = (f, g)
        for st in ("right_wing_tip", "right_htail_tip"):
            col = f"az_{st}_ft_s2"
            if col in res.columns:
                fs, gs = psd_welch(res.column(col)[keep], dt, segment_s=20.0)
                curves.setdefault(f"{st} a_z PSD ((ft/s^2)^2/Hz)", {})[name] = (fs, gs)
        del df
    ratio = flex.column("nz_cg_g")[keep].std() / rig.column("nz_cg_g")[keep].std()
    print(f"flexible/rigid CG n_z sigma ratio: {ratio:.4f}")
    for name, res in runs.items():
        st = turbulence_statistics(res, a.sigma_fps)
        print(
            f"{name} A-bar per ft/s: "
            + ", ".join(f"{c} {v['a_bar']:.4g}" for c, v in st.items() if c.startswith(("nz_", "az_")))
        )
    if a.png:
        from aeroelastic_jsbsim.campaigns.plotting import plot_psds

        curves["gust at the JSBSim input ((ft/s)^2/Hz)"] = {
            "JSBSim input": psd_welch(flex.column("gust_up_fps")[keep], dt, segment_s=40.0),
            "von Karman": (
                f := psd_welch(flex.column("gust_up_fps")[keep], dt, segment_s=40.0)[0],
                von_karman_psd(f, a.sigma_fps, u),
            ),
        }
        plot_psds(curves, a.png, marks_hz=(f_mode, cut))
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
