"""The two-mode plate from its Nastran deck (package doublet lattice) against Simcenter's tables.

Usage: python scripts/two_mode_plate_report.py [--interpolation smooth|linear] [--sensitivity]

Prints the worst frequency error and |dg| against Simcenter's FLUTTER SUMMARY
(tests/data/two_mode_plate/flutter_summary_simcenter.csv) over the 93 PKNL points, the
sensitive points 55-58 (coalescence) and 71-73 (mode 2 about to split into two real roots)
one by one, the flutter point (g = 0 interpolated along the PKNL path, docs/method.md §15),
and every point computed on its own against the sweep. ``--sensitivity`` also prints how far a
0.3 % change of the whole GAF table moves each sensitive point.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.method import flutter
from aeroelastic_jsbsim.sources import nastran, nastran_dlm

PLATE = Path(__file__).resolve().parent.parent / "tests" / "data" / "two_mode_plate"
SENSITIVE = [*range(54, 58), *range(70, 73)]  # 0-based rows of points 55-58 and 71-73


def simcenter_table():
    rows = list(csv.DictReader(open(PLATE / "flutter_summary_simcenter.csv")))
    f = np.array([[float(r["frequency"]) for r in rows if r["point"] == str(m)] for m in (1, 2)]).T
    g = np.array([[float(r["damping"]) for r in rows if r["point"] == str(m)] for m in (1, 2)]).T
    return f, g


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--interpolation", default="smooth", choices=["smooth", "linear"])
    ap.add_argument("--sensitivity", action="store_true")
    args = ap.parse_args()
    interp = args.interpolation

    bulk = nastran.read_bulk(PLATE / "0012_flutter.bdf")
    model = nastran_dlm.dlm_model(bulk)
    pts = nastran_dlm.flutter_points(bulk)
    fr, gr = simcenter_table()
    res = flutter.pk_sweep(model, pts.density, pts.velocity, interpolation=interp)
    order = np.argsort(model.in_vacuo_frequencies())  # Nastran's mode order
    f, g = res.frequency_hz[:, order], res.damping_g[:, order]
    real = fr == 0.0
    ef = np.where(real, np.abs(f), np.abs(f / np.where(real, 1.0, fr) - 1.0) * 100)
    eg = np.abs(g - gr)

    print(f"interpolation in k: {interp}; {model.k.size} k from the deck, Mach {model.mach:g}")
    for name, idx in (
        ("all but 55-58 and 71-73", np.setdiff1d(np.arange(93), SENSITIVE)),
        ("all but 71-73", np.setdiff1d(np.arange(93), SENSITIVE[4:])),
    ):
        i_f, i_g = idx[np.argmax(ef[idx].max(1))], idx[np.argmax(eg[idx].max(1))]
        print(
            f"{name}: worst frequency error {ef[i_f].max():.3f} % (point {i_f + 1}), "
            f"worst |dg| {eg[i_g].max():.4f} (point {i_g + 1})"
        )
    print(
        f"real roots (frequency 0) at all {int(real.sum())} points where Nastran prints them: "
        f"{bool(np.all(f[real] == 0))}"
    )
    sens = None
    if args.sensitivity:
        scaled = model.replace(gaf=1.003 * model.gaf)
        r3 = flutter.pk_sweep(scaled, pts.density, pts.velocity, interpolation=interp)
        f3, g3 = r3.frequency_hz[:, order], r3.damping_g[:, order]
        with np.errstate(invalid="ignore", divide="ignore"):
            sens = (np.abs(f3 / f - 1) * 100, np.abs(g3 - g))
    for i in SENSITIVE:
        line = f"  point {i + 1}:"
        for m in range(2):
            line += (
                f" mode {m + 1} {f[i, m]:.4f}/{fr[i, m]:.4f} Hz ({ef[i, m]:.3f} %), "
                f"g {g[i, m]:+.4f}/{gr[i, m]:+.4f} ({eg[i, m]:.4f});"
            )
        if sens is not None:
            line += f" 0.3 % table change moves it by {np.nanmax(sens[0][i]):.3f} % / {sens[1][i].max():.4f}"
        print(line)
    for c in res.crossings:
        print(
            f"crossing: mode {c.mode} {c.kind} at {c.velocity:.3f} m/s "
            f"({(c.velocity / 148.75 - 1) * 100:+.3f} % of 148.75), {c.frequency_hz:.4f} Hz "
            f"({(c.frequency_hz / 5.81 - 1) * 100:+.2f} % of 5.81)"
        )
    worst, differ = 0.0, []
    for i in range(93):
        one = flutter.pk_sweep(model, pts.density[i], [pts.velocity[i]], interpolation=interp)
        d = float((np.abs(one.roots[0] - res.roots[i]) / np.abs(res.roots[i])).max())
        if d > 1e-8:
            differ.append((i + 1, one.frequency_hz[0][order], one.damping_g[0][order]))
        else:
            worst = max(worst, d)
    print(f"single points vs sweep: worst relative root difference {worst:.2e} at {93 - len(differ)} points")
    for p, fo, go in differ:
        print(
            f"  point {p} differs: alone f {np.round(fo, 4).tolist()} g {np.round(go, 4).tolist()}; "
            f"sweep f {np.round(f[p - 1], 4).tolist()} g {np.round(g[p - 1], 4).tolist()}"
        )


if __name__ == "__main__":
    main()
