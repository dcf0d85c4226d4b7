"""RFA baselines against the p-k roots, and every linear model against the exact reference.

Usage: python scripts/rfa_compare.py [--json] [--skip-time]

For the flap typical section, the symmetric strip aircraft, bah_plane (Mach 0.2) and flex737
(Mach 0.6, 20,000 ft): the fit errors of Roger (4 lags) and minimum-state (max(4, ceil(N/2))
lags), and their roots against the p-k roots (damping ratio under 0.1, oscillatory) at three
speeds below flutter (docs/method.md §13). For flex737: the state counts, and the response to
the paper's elevator doublet (+-2 deg, 5 s period, from 2.5 s, C2 ramps of 0.1 s) of the
p-transform, Roger and minimum-state models against the exact IFFT reference (docs/method.md
§14): largest error of the pilot, CG and right wing-tip vertical accelerations relative to
each one's peak.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import load_model
from aeroelastic_jsbsim.campaigns.maneuvers import FIG3_INPUT
from aeroelastic_jsbsim.method.exact import peak_error, rom_time_response, time_response
from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.rfa import build_rfa_rom, column_errors, minimum_state_fit, roger_fit
from aeroelastic_jsbsim.sources.examples import strip_aircraft, typical_section
from aeroelastic_jsbsim.sources.nastran import import_nastran

ROOT = Path(__file__).resolve().parents[1]
BAH = ROOT / "tests" / "data" / "bah_plane"
RHO_20KFT = 0.0012673  # slug/ft^3, standard atmosphere at 20,000 ft
U_M060 = 0.6 * 1036.9  # ft/s


def _flutter_speed(model, rho, velocities):
    res = pk_sweep(model, rho, velocities)
    fl = [c.velocity for c in res.crossings if c.kind == "flutter" and c.frequency_hz > 0.1]
    return min(fl) if fl else None


def _root_errors(model, rho, v, rom):
    res = pk_sweep(model, rho, [v])
    lam = res.roots[0]
    keep = (res.damping_ratio[0] < 0.1) & (lam.imag > 1e-3 * np.max(lam.imag))
    eig = np.linalg.eigvals(rom.A)
    rows = []
    for r in lam[keep]:
        e = eig[np.argmin(np.abs(eig - r))]
        rows.append(
            (r.imag / (2 * np.pi), abs(e.imag - r.imag) / r.imag, abs(-e.real / abs(e) + r.real / abs(r)))
        )
    return rows


def _cases():
    ts = typical_section(flap=True)
    vf = _flutter_speed(ts, 1.225, np.linspace(5.0, 120.0, 47))
    yield "typical_section(flap)", ts, 1.225, [0.4 * vf, 0.6 * vf, 0.8 * vf], vf, None
    st = strip_aircraft("symmetric")
    vf = _flutter_speed(st, 1.225, np.linspace(60.0, 240.0, 19))
    yield "strip_aircraft(symmetric)", st, 1.225, [0.5 * vf, 0.7 * vf, 0.9 * vf], vf, None
    bah = import_nastran(
        BAH / "bah_plane_qhh.bdf", BAH / "bah_plane_qhh.op4", 0.2, f06_path=BAH / "bah_plane_qhh.f06"
    )
    vf = _flutter_speed(bah, 1.225, np.linspace(30.0, 450.0, 30))
    yield "bah_plane(M0.2)", bah, 1.225, [0.5 * vf, 0.7 * vf, 0.9 * vf], vf, None
    # the table runs to k = 10, five times the highest modal k at these speeds: fitted to k <= 2
    yield "bah_plane(M0.2), k <= 2", bah, 1.225, [0.5 * vf, 0.7 * vf, 0.9 * vf], vf, (bah.k <= 2.0) * 1.0
    fx = load_model(ROOT / "aircraft" / "flex737" / "flex737_M060.npz")
    yield "flex737(M0.6, 20000 ft)", fx, RHO_20KFT, [400.0, U_M060, 900.0], None, None


def fits_and_roots():
    out = []
    for name, model, rho, speeds, vf, weights in _cases():
        n_ms = max(4, -(-model.n_modes // 2))
        v_ref = speeds[1]
        t0 = time.process_time()
        fr = roger_fit(model, 4, velocity=v_ref, weights=weights)
        t1 = time.process_time()
        fm = minimum_state_fit(model, n_ms, velocity=v_ref, weights=weights)
        t2 = time.process_time()
        entry = {"model": name, "n_modes": model.n_modes, "flutter_speed": vf, "speeds": speeds, "fits": []}
        for f, t in ((fr, t1 - t0), (fm, t2 - t1)):
            e = {
                "method": f.method,
                "n_lags": f.n_lags,
                "n_lag_states": f.n_lag_states,
                "fit_error": f.fit_error,
                "fit_k_max": float(f.k[-1]),
                "table_error": float(np.max(column_errors(model, f(model.k)))),
                "fit_error_motion": f.group_error("motion"),
                "fit_error_control": f.group_error("control"),
                "fit_error_gust": f.group_error("gust"),
                "fit_time_s": t,
                "lags": [float(b) for b in f.lags],
                "roots": [],
            }
            for v in speeds:
                try:
                    rom, _ = build_rfa_rom(model, rho, v, fit_result=f)
                except ValueError as exc:  # an unphysical fit (negative apparent mass)
                    e["roots"].append({"velocity": v, "error": str(exc)})
                    continue
                rows = _root_errors(model, rho, v, rom)
                eig = np.linalg.eigvals(rom.A)
                e["roots"].append(
                    {
                        "velocity": v,
                        "n_roots": len(rows),
                        "max_freq_error": max(r[1] for r in rows),
                        "max_zeta_error": max(r[2] for r in rows),
                        "max_real_part": float(np.max(eig.real)),
                        "misses": [
                            {"freq_hz": r[0], "freq_error": r[1], "zeta_error": r[2]}
                            for r in rows
                            if r[1] > 0.01 or r[2] > 0.01
                        ],
                    }
                )
            entry["fits"].append(e)
        out.append(entry)
    return out


def flex737_time_and_states():
    model = load_model(ROOT / "aircraft" / "flex737" / "flex737_M060.npz")
    rho, v = RHO_20KFT, U_M060
    n_ms = -(-model.n_modes // 2)
    pt = build_rom(model, rho, v, axes="mfp")
    pt_body = build_rom(model, rho, v, axes="body")
    rg, fr = build_rfa_rom(model, rho, v, "roger", 4)
    ms, fm = build_rfa_rom(model, rho, v, "minimum-state", n_ms)
    rg_body, _ = build_rfa_rom(model, rho, v, fit_result=fr, axes="body")
    ms_body, _ = build_rfa_rom(model, rho, v, fit_result=fm, axes="body")
    states = {
        "p-transform (body)": pt_body.n_states,
        "Roger 4 lags (body)": rg_body.n_states,
        f"minimum-state {n_ms} lags (body)": ms_body.n_states,
        "p-transform (MFP)": pt.n_states,
        "Roger 4 lags (MFP)": rg.n_states,
        f"minimum-state {n_ms} lags (MFP)": ms.n_states,
        "lag states": {"p-transform": 0, "Roger": fr.n_lag_states, "minimum-state": fm.n_lag_states},
    }
    outs = ("pilot_acc_Z", "cg_acc_Z", "right_wing_tip_acc_Z")
    t_end = 12.0

    def ref_at(dt, record):
        t = np.arange(0.0, t_end, dt)
        u = np.radians(FIG3_INPUT.values_deg(t))  # the product's Fig. 3 doublet
        return t, u, time_response(model, rho, v, "elevator", u, dt, record, interpolation="smooth")

    dt, rec = 0.005, 160.0
    t, u, ref = ref_at(dt, rec)
    _, _, fine = ref_at(dt / 2, rec)
    _, _, long = ref_at(dt, 2 * rec)
    conv = {
        o: {
            "dt_halved": peak_error(ref.output(o), fine.output(o)[::2]),
            "record_doubled": peak_error(ref.output(o), long.output(o)),
        }
        for o in outs
    }
    errors = {}
    models = (
        ("ptransform", pt),
        ("roger", rg),
        ("minimum-state", ms),
        ("ptransform body", pt_body),
        ("roger body", rg_body),
        ("minimum-state body", ms_body),
    )
    for name, rom in models:
        y = rom_time_response(rom, "elevator", u, dt, rec, outputs=outs)
        errors[name] = {o: peak_error(ref.output(o), y.output(o)) for o in outs}
    return {
        "state_counts": states,
        "time_response": {
            "input": "elevator doublet +-2 deg, 5 s period from 2.5 s, C2 ramps 0.1 s",
            "dt_s": dt,
            "record_s": rec,
            "window_s": t_end,
            "energy_above_table": ref.energy_above_table,
            "reference_convergence": conv,
            "peak_relative_error": errors,
            "peaks": {o: float(np.max(np.abs(ref.output(o)))) for o in outs},
        },
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--skip-time", action="store_true")
    args = p.parse_args(argv)
    out = {"fits": fits_and_roots()}
    if not args.skip_time:
        out["flex737"] = flex737_time_and_states()
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return
    for e in out["fits"]:
        print(f"\n{e['model']}: {e['n_modes']} modes, flutter speed {e['flutter_speed']}")
        for f in e["fits"]:
            print(
                f"  {f['method']:14s} {f['n_lags']:2d} lags ({f['n_lag_states']} states): fit error "
                f"{f['fit_error']:.2%} (motion {f['fit_error_motion']:.2%}, control "
                f"{f['fit_error_control']:.2%}, gust {f['fit_error_gust']:.2%}), {f['fit_time_s']:.2f} s"
            )
            for r in f["roots"]:
                if "error" in r:
                    print(f"    V {r['velocity']:9.2f}: {r['error']}")
                    continue
                print(
                    f"    V {r['velocity']:9.2f}: {r['n_roots']} roots, max freq error "
                    f"{r['max_freq_error']:.3%}, max zeta error {r['max_zeta_error']:.4f}, misses "
                    f"{len(r['misses'])}"
                )
    if "flex737" in out:
        fx = out["flex737"]
        print("\nflex737 state counts:", fx["state_counts"])
        tr = fx["time_response"]
        print("exact reference convergence:", tr["reference_convergence"])
        for name, err in tr["peak_relative_error"].items():
            print(f"  {name:14s}", {k: f"{v:.2%}" for k, v in err.items()})


if __name__ == "__main__":
    main()
