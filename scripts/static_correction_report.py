"""Measure the 0 Hz correction (docs/method.md §10) against the direct solution with the full Q(k).

    python scripts/static_correction_report.py [--json] [--no-flex737]

Flap section (examples.typical_section(flap=True), smooth interpolation) at U/(b omega_theta)
= 0.5, 1.0, 1.5, 2.0, flap to plunge and pitch: the gain at 1e-4 rad/s against the static
aeroelastic solution with Theodorsen's Q at k = 0 exactly; over 0.005-2 omega_theta the worst
pointwise error |H_rom/H - 1| and the worst error relative to each output's peak |H|; and at
the roots with damping ratio < 0.1 the error relative to the peak. Four forms: the plain ROM,
a constant feedthrough, the input filter alone, and the filter with the elastic input force
refitted (what ``build_rom`` does by default).

flex737 (aircraft/flex737/flex737_M060.npz, body axes, Mach 0.6, 20,000 ft: 0.0012673 slug/ft^3,
622.14 ft/s): elevator to pilot and CG Z acceleration (paper axes) at the roots with damping
ratio < 0.1 that the elevator excites (the root's own term is at least half of the response at
the pilot or the CG), error relative to each output's peak over 0.05-25 Hz; and the elastic
coordinates: the quasi-static (inertia-relieved) deflection against the exact one, and the
band error relative to each coordinate's peak.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.method.aero import Aerodynamics
from aeroelastic_jsbsim.method.freqresp import direct_outputs, rom_response
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.static_correction import correct_static, static_input_names, static_solution
from aeroelastic_jsbsim.sources.examples import HODGES_PIERCE as S
from aeroelastic_jsbsim.sources.examples import typical_section
from aeroelastic_jsbsim.sources.theodorsen import section_gaf

ROOT = Path(__file__).resolve().parents[1]
FORMS = ("plain", "constant", "filter", "filter+force")


def _forms(model, aero, rho, u, rom):
    filt = correct_static(model, aero, rho, u, rom, refit_force=False)
    rows = [i for i, n in enumerate(rom.output_names) if "_acc_" not in n]
    D = rom.D.copy()
    for i in filt.filter_states:
        j = rom.input_names.index(filt.state_names[i].removesuffix("_static_filter"))
        D[rows, j] += filt.C[rows, i]
    return {
        "plain": rom,
        "constant": dataclasses.replace(rom, D=D),
        "filter": filt,
        "filter+force": correct_static(model, aero, rho, u, rom),
    }


def _errors(h, h_dir, at):
    peak = np.max(np.abs(h_dir), axis=0)
    err = np.abs(h - h_dir)
    return {
        "worst_pointwise": [float(x) for x in np.max(err / np.abs(h_dir), axis=0)],
        "worst_relative_to_peak": [float(x) for x in np.max(err / peak, axis=0)],
        "at_resonances_relative_to_peak": [
            float(x) for x in (np.max(err[at] / peak, axis=0) if at.size else 0 * peak)
        ],
    }


def flap_section() -> list[dict]:
    model = typical_section(flap=True)
    aero = Aerodynamics(model, "smooth")
    q0 = section_gaf(np.array([0.0]), S.b, S.a, S.flap_c)[0].real
    outs = ["plunge", "pitch"]
    rows = []
    for si in (0.5, 1.0, 1.5, 2.0):
        u = si * S.b * S.omega_theta
        qbar = 0.5 * S.rho * u**2
        exact = np.linalg.solve(model.stiffness - qbar * q0[:2, :2], qbar * q0[:2, 2])
        try:
            # the base of the forms: the pure p-transform
            rom = build_rom(model, S.rho, u, interpolation="smooth", static_correction=False)
        except ValueError as exc:
            rows.append({"speed_index": si, "error": str(exc)})
            continue
        res = [r for r in rom.roots if r.imag > 0 and -r.real / abs(r) < 0.1]
        band = np.unique(
            np.concatenate([np.geomspace(0.005, 2.0, 800) * S.omega_theta, [r.imag for r in res]])
        )
        at = np.searchsorted(band, [r.imag for r in res])
        h_dir = direct_outputs(model, S.rho, u, "flap", band, outs, "smooth")
        entry = {
            "speed_index": si,
            "roots_over_omega_theta": [
                [float(r.real / S.omega_theta), float(r.imag / S.omega_theta)] for r in rom.roots
            ],
            "damping_ratios": [float(-r.real / abs(r)) for r in rom.roots],
            "static_exact": [float(x) for x in exact],
        }
        for name, r in _forms(model, aero, S.rho, u, rom).items():
            h0 = rom_response(r, "flap", [1e-4], outs)[0]
            entry[name] = {
                "static_error": [float(x) for x in np.abs(h0 / exact - 1)],
                **_errors(rom_response(r, "flap", band, outs), h_dir, at),
            }
        rows.append(entry)
    return rows


def flex737() -> dict:
    from aeroelastic_jsbsim import load_model

    model = load_model(ROOT / "aircraft/flex737/flex737_M060.npz")
    rho, u = 0.0012673, 622.14
    aero = Aerodynamics(model, "linear")
    rom = build_rom(model, rho, u, axes="body", static_correction=False)  # the forms' base
    outs = ["pilot_acc_Z", "cg_acc_Z"]
    band = 2 * np.pi * np.geomspace(0.05, 25.0, 600)
    h_dir_band = direct_outputs(model, rho, u, "elevator", band, outs, "linear")
    peak = np.max(np.abs(h_dir_band), axis=0)
    # lightly damped roots the elevator excites (the root's own term dominates there)
    cols = [rom.input_names.index(n) for n in ("elevator", "elevator_rate", "elevator_accel")]
    rows_out = [rom.output_names.index(o) for o in outs]
    starts = np.concatenate([[0], np.cumsum(rom.block_sizes)[:-1]])
    res = []
    for n, r in enumerate(rom.roots):
        if rom.block_sizes[n] != 2 or r.imag <= 0 or -r.real / abs(r) >= 0.1:
            continue
        s_ = 1j * r.imag
        blk = slice(starts[n], starts[n] + 2)
        b_n = rom.B_hat[blk][:, cols] @ np.array([1.0, s_, s_ * s_])
        term = (
            rom.C[rows_out] @ rom.T_hat[:, blk] @ np.linalg.solve(s_ * np.eye(2) - rom.A_hat[blk, blk], b_n)
        )
        total = rom_response(rom, "elevator", [r.imag], outs)[0]
        if np.max(np.abs(term) / np.abs(total)) >= 0.5:
            res.append(r)
    w = np.array([r.imag for r in res])
    h_dir = direct_outputs(model, rho, u, "elevator", w, outs, "linear")
    out = {
        "resonances_hz": [float(r.imag / 2 / np.pi) for r in res],
        "damping_ratios": [float(-r.real / abs(r)) for r in res],
    }
    elastic = [o for o in rom.output_names if "_acc_" not in o]
    h_el = direct_outputs(model, rho, u, "elevator", band, elastic, "linear")
    el_peak = np.max(np.abs(h_el), axis=0)
    live = el_peak > 1e-9 * np.max(el_peak)  # the symmetric modes (the elevator moves no other)
    exact = static_solution(model, aero, rho, u)[:, static_input_names(rom).index("elevator")]
    out["elastic_outputs"] = [o for o, keep in zip(elastic, live, strict=True) if keep]
    for name, r in _forms(model, aero, rho, u, rom).items():
        e, j = r.elastic_states, r.input_names.index("elevator")
        rows = [r.output_names.index(o) for o in elastic]
        y = r.C[np.ix_(rows, e)] @ -np.linalg.solve(r.A[np.ix_(e, e)], r.B[e, j]) + r.D[rows, j]
        for i in r.filter_states:
            if r.state_names[i] == "elevator_static_filter":
                y = y + r.C[rows, i]
        hel = rom_response(r, "elevator", band, elastic)
        out.setdefault("elastic", {})[name] = {
            "quasi_static_error_relative_to_largest": float(
                np.max(np.abs(y - exact)) / np.max(np.abs(exact))
            ),
            "band_worst_relative_to_peak": float(np.max(np.abs(hel - h_el)[:, live] / el_peak[live])),
        }
        h = rom_response(r, "elevator", w, outs)
        hb = rom_response(r, "elevator", band, outs)
        out[name] = {
            o: {
                "at_resonances_relative_to_peak": [float(x) for x in np.abs(h[:, j] - h_dir[:, j]) / peak[j]],
                "at_resonances_pointwise": [float(x) for x in np.abs(h[:, j] / h_dir[:, j] - 1)],
                "band_worst_relative_to_peak": float(np.max(np.abs(hb[:, j] - h_dir_band[:, j])) / peak[j]),
            }
            for j, o in enumerate(outs)
        }
    return out


def _pct(v):
    return " ".join(f"{100 * x:6.2f}%" for x in v)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--no-flex737", action="store_true")
    args = p.parse_args(argv)
    sec = flap_section()
    f7 = None if args.no_flex737 else flex737()
    if args.json:
        json.dump({"flap_section": sec, "flex737": f7}, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print("flap section, flap to (plunge, pitch); errors relative to each output's peak over 0.005-2 w_theta")
    for e in sec:
        if "error" in e:
            print(f"\nU/(b w_theta) = {e['speed_index']}: the ROM does not build: {e['error']}")
            continue
        z = ", ".join(f"{x:.3f}" for x in e["damping_ratios"])
        print(f"\nU/(b w_theta) = {e['speed_index']} (root damping ratios {z})")
        print(
            f"{'form':>13} {'0 Hz error':>17} {'band pointwise':>17} {'band / peak':>17} "
            f"{'resonances / peak':>17}"
        )
        for f in FORMS:
            d = e[f]
            print(
                f"{f:>13} {_pct(d['static_error'])} {_pct(d['worst_pointwise'])} "
                f"{_pct(d['worst_relative_to_peak'])} {_pct(d['at_resonances_relative_to_peak'])}"
            )
    if f7:
        print("\nflex737 M0.6 20,000 ft body axes, elevator: error at the excited resonances / output peak")
        print(f"{'Hz':>7} {'zeta':>7}  " + "  ".join(f"{f + ' pilot,cg':>22}" for f in FORMS))
        for k, (hz, zt) in enumerate(zip(f7["resonances_hz"], f7["damping_ratios"], strict=True)):
            cells = [
                f"{100 * f7[f]['pilot_acc_Z']['at_resonances_relative_to_peak'][k]:9.2f}% "
                f"{100 * f7[f]['cg_acc_Z']['at_resonances_relative_to_peak'][k]:9.2f}%"
                for f in FORMS
            ]
            print(f"{hz:7.3f} {zt:7.4f}  " + "  ".join(f"{c:>22}" for c in cells))
        print(
            "band 0.05-25 Hz worst / peak: "
            + "; ".join(
                f"{f} pilot {100 * f7[f]['pilot_acc_Z']['band_worst_relative_to_peak']:.2f}% "
                f"cg {100 * f7[f]['cg_acc_Z']['band_worst_relative_to_peak']:.2f}%"
                for f in FORMS
            )
        )
        print(
            "elastic coordinates (symmetric modes), quasi-static deflection error / largest "
            "and band worst / peak: "
            + "; ".join(
                f"{f} {100 * f7['elastic'][f]['quasi_static_error_relative_to_largest']:.2f}% "
                f"{100 * f7['elastic'][f]['band_worst_relative_to_peak']:.2f}%"
                for f in FORMS
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
