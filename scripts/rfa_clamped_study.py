#!/usr/bin/env python
"""Minimum-state against Roger on clamped models the tests never used (issue 16, item 6).

    PYTHONPATH=$PWD python scripts/rfa_clamped_study.py [--json] [--flex737] [--own-roots]

Models: a Goland-type wing on a coarse 14-point table (k 1e-3..2, as a doublet-lattice run;
elastic axis 35 %, mass centre 45 %, 40 kg/m), a high-aspect-ratio Goland-type wing (10 m
semi-span, 5 + 5 Ritz functions, 30 points to k = 3), a typical section of other parameters
(a = -0.4, x_theta = 0.2, mu = 40, flap); ``--flex737`` adds flex737 at Mach 0.6 (slow). Each
is fitted by Roger and by the minimum-state method with N/2 and N lags (at least 2) at the
middle speed, and the roots of each RFA model compared with the p-k roots (damping ratio under
0.1, reduced frequency inside the table: beyond it the p-k extrapolates the table linearly) at
0.5, 0.7, 0.9 of the flutter speed: largest relative frequency error and damping-ratio
difference. Times (process time, this run): each fit, and the p-transform ROM build at the middle
speed for scale. ``--own-roots``: also the minimum-state fit with its lag roots optimised for
the minimum-state error itself (Nelder-Mead on log beta around the alternating least squares,
a prototype here, not in the package), to show what the roots inherited from Roger cost.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from aeroelastic_jsbsim import load_model
from aeroelastic_jsbsim.method import rfa
from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.sources.examples import TypicalSection, typical_section
from aeroelastic_jsbsim.sources.goland import GolandWing, goland_wing

ROOT = Path(__file__).resolve().parents[1]


def models(flex737: bool):
    yield (
        "goland-type, coarse table",
        goland_wing(4, 4, n_k=14, k_min=1e-3, k_max=2.0, wing=GolandWing(ea=0.35, cg=0.45, mass=40.0)),
        1.225,
        np.linspace(40.0, 300.0, 27),
    )
    yield (
        "goland-type, high aspect ratio",
        goland_wing(5, 5, n_k=30, k_min=1e-3, k_max=3.0, wing=GolandWing(semi_span=10.0)),
        1.225,
        np.linspace(20.0, 250.0, 24),
    )
    sec = TypicalSection(a=-0.4, x_theta=0.2, mu=40.0)
    yield (
        "typical section (a -0.4, x 0.2, mu 40, flap)",
        typical_section(flap=True, section=sec),
        1.225,
        np.linspace(5.0, 200.0, 40),
    )
    if flex737:
        yield "flex737 M0.6", load_model(ROOT / "aircraft/flex737/flex737_M060.npz"), 0.0012673, None


def flutter_speed(model, rho, speeds):
    res = pk_sweep(model, rho, speeds)
    fl = [c.velocity for c in res.crossings if c.kind == "flutter" and c.frequency_hz > 0.1]
    return min(fl) if fl else None


def root_errors(model, rho, v, rom):
    res = pk_sweep(model, rho, [v])
    lam = res.roots[0]
    k_root = lam.imag * model.ref_length / v
    keep = (res.damping_ratio[0] < 0.1) & (lam.imag > 1e-3 * np.max(lam.imag)) & (k_root <= model.k[-1])
    eig = np.linalg.eigvals(rom.A)
    fe, ze = 0.0, 0.0
    for r in lam[keep]:
        e = eig[np.argmin(np.abs(eig - r))]
        fe = max(fe, abs(e.imag - r.imag) / r.imag)
        ze = max(ze, abs(-e.real / abs(e) + r.real / abs(r)))
    return fe, ze


def own_roots_fit(model, n_lags, velocity):
    """Minimum-state with lag roots optimised for its own weighted error (prototype)."""
    s0 = rfa.minimum_state_fit(model, n_lags, velocity=velocity)
    prob, q, a0, k_fit = rfa._problem(model, None, None)
    cols = rfa._lag_columns(model)
    wd = np.zeros_like(prob.colw)
    wd[cols] = prob.colw[cols]
    state = {"D": s0.D.copy()}

    def als(lags, D, iters, tol=1e-10):
        Gt, yt, recover = prob.eliminated(lags)
        na, n, m = yt.shape
        groups = [g for g in (np.flatnonzero(prob.slope), np.flatnonzero(~prob.slope)) if g.size]
        y_e = [yt[:, :, g].transpose(1, 0, 2).reshape(n * na, g.size) for g in groups]
        y_d = (yt * wd).transpose(2, 0, 1).reshape(m * na, n)
        prev, cost, done, E = np.inf, np.inf, 0, None
        for it in range(1, iters + 1):
            done = it
            E = np.empty((n_lags, m))
            for g, ye in zip(groups, y_e, strict=True):
                me = (Gt[g[0]][None, :, :] * D[:, None, :]).reshape(n * na, n_lags)
                E[:, g] = np.linalg.lstsq(me, ye, rcond=None)[0]
            md = (wd[:, None, None] * Gt * E.T[:, None, :]).reshape(m * na, n_lags)
            dt = np.linalg.lstsq(md, y_d, rcond=None)[0]
            D = dt.T
            sc = np.maximum(np.max(np.abs(D), axis=0), 1e-300)
            D, E = D / sc, E * sc[:, None]
            cost = float(np.sum((md @ dt - y_d) ** 2))
            if np.isfinite(prev) and prev - cost <= tol * prev:
                break
            prev = cost
        return cost, D, E, recover, done

    def objective(x):
        lags = np.sort(np.exp(x))
        if lags.size > 1 and np.min(np.diff(lags) / lags[:-1]) < 0.05:
            return 1e30
        cost, D, *_ = als(lags, state["D"], 60)
        state["D"] = D
        return cost

    r = minimize(objective, np.log(s0.lags), method="Nelder-Mead", options={"maxiter": 300, "xatol": 1e-4})
    lags = np.sort(np.exp(r.x))
    _, D, E, recover, it = als(lags, state["D"], 5000)
    c = np.einsum("il,lj->lij", D, E)
    A1, A2 = recover(c)
    fit = rfa.RationalFit(
        "minimum-state", lags, a0, A1, A2, c, D, E, k_fit, np.zeros(q.shape[2]), model.n_modes,
        model.n_controls, model.n_gusts, it,
    )  # fmt: skip
    return rfa._with_error(model, fit, q)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--flex737", action="store_true")
    ap.add_argument("--own-roots", action="store_true")
    ap.add_argument("--only-flex737", action="store_true", help="flex737 alone")
    args = ap.parse_args(argv)
    out = []
    for name, model, rho, grid in models(args.flex737 or args.only_flex737):
        if args.only_flex737 and not name.startswith("flex737"):
            continue
        if grid is None:
            speeds = [400.0, 622.0, 900.0]
            vf = None
        else:
            vf = flutter_speed(model, rho, grid)
            speeds = [f * vf for f in (0.5, 0.7, 0.9)]
        v_mid = speeds[1]
        t0 = time.process_time()
        build_rom(model, rho, v_mid)
        t_pt = time.process_time() - t0
        entry = {
            "model": name,
            "n_modes": model.n_modes,
            "flutter_speed": vf,
            "ptransform_build_s": t_pt,
            "fits": [],
        }
        n = model.n_modes
        for n_lags in sorted({max(2, -(-n // 2)), n}):
            kinds = [("roger", None), ("minimum-state", None)] + (
                [("minimum-state", "own")] if args.own_roots else []
            )
            for method, variant in kinds:
                t0 = time.process_time()
                if variant == "own":
                    f = own_roots_fit(model, n_lags, v_mid)
                elif method == "roger":
                    f = rfa.roger_fit(model, n_lags, velocity=v_mid)
                else:
                    f = rfa.minimum_state_fit(model, n_lags, velocity=v_mid)
                t_fit = time.process_time() - t0
                row = {
                    "method": method + (" (own roots)" if variant else ""),
                    "n_lags": n_lags,
                    "fit_error": f.fit_error,
                    "iterations": f.iterations,
                    "fit_time_s": t_fit,
                    "roots": [],
                }
                for v in speeds:
                    try:
                        rom, _ = rfa.build_rfa_rom(model, rho, v, fit_result=f)
                        fe, ze = root_errors(model, rho, v, rom)
                        row["roots"].append({"velocity": v, "freq_error": fe, "zeta_error": ze})
                    except ValueError as exc:
                        row["roots"].append({"velocity": v, "error": str(exc)})
                entry["fits"].append(row)
        out.append(entry)
        if not args.json:
            print(f"{name}: N {n}, flutter {vf}, p-transform build {t_pt:.3f} s")
            for r in entry["fits"]:
                errs = [x for x in r["roots"] if "freq_error" in x]
                fe = max((x["freq_error"] for x in errs), default=float("nan"))
                ze = max((x["zeta_error"] for x in errs), default=float("nan"))
                print(
                    f"  {r['method']:<28} {r['n_lags']:>3} lags: fit {r['fit_error']:.2%}, "
                    f"roots freq {fe:.2%}, zeta {ze:.4f}, {r['iterations']} it, {r['fit_time_s']:.2f} s"
                )
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
