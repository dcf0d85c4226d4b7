"""Report: Nastran decks through the deck route (structure + splines + the package's DLM).

Prints, for bah_plane (tests/data/bah_plane), the modal frequencies against the f06, the PK
table and flutter crossing against Nastran's FLUTTER SUMMARY for three choices of the k table
and its interpolation (the deck's MKAERO k with linear or smooth interpolation, and a dense
DLM table with linear interpolation), and, for any further decks given on the command line,
what the import does with each (the modes it finds, or the one line naming what is not read).

    PYTHONPATH=$PWD OMP_NUM_THREADS=1 python scripts/nastran_deck_report.py [DECK ...]
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.sources import nastran, nastran_dlm, nastran_fe

ROOT = Path(__file__).resolve().parents[1]
BAH = ROOT / "tests" / "data" / "bah_plane"


def nastran_table() -> dict:
    out = {}
    with open(BAH / "flutter_summary_f06.csv") as fh:
        for r in csv.DictReader(fh):
            if float(r["mach"]) == 0.2:
                out[(int(r["point"]), float(r["velocity"]))] = (float(r["frequency"]), float(r["damping"]))
    return out


def compare(res, vel, table, points=range(3, 9)) -> tuple[float, float]:
    wf = wg = 0.0
    for (p, v), (f, g) in table.items():
        if p not in points:
            continue
        iv = int(np.argmin(np.abs(vel - v)))
        if f > 0:
            wf = max(wf, abs(res.frequency_hz[iv, p - 1] / f - 1))
        wg = max(wg, abs(res.damping_g[iv, p - 1] - g))
    return wf, wg


def main(argv: list[str]) -> int:
    bulk = nastran.read_bulk(BAH / "bah_plane_qhh.bdf")
    modes = nastran_fe.structure_modes(bulk)
    f06 = nastran.read_f06_real_eigenvalues(BAH / "bah_plane_qhh.f06")
    err = np.abs(modes.frequency_hz[2:] / f06.cycles[2 : modes.frequency_hz.size] - 1)
    print(
        f"bah_plane modes: {np.round(modes.frequency_hz, 4).tolist()} Hz; worst elastic error {err.max():.2e}"
    )
    table = nastran_table()
    vel = np.array(sorted({v for _, v in table}))
    dense = np.geomspace(1e-3, 10.0, 60)
    for label, k, interp in (
        ("MKAERO k, linear", None, "linear"),
        ("MKAERO k, smooth", None, "smooth"),
        ("60 k (1e-3..10), linear", dense, "linear"),
    ):
        t0 = time.perf_counter()
        built = nastran_dlm.deck_model(bulk, k=k)
        res = pk_sweep(built.model, 1.225, vel, interpolation=interp)
        wf, wg = compare(res, vel, table)
        fl = [c for c in res.crossings if c.mode == 4 and c.kind == "flutter"]
        cross = f"{fl[0].velocity:.2f} m/s, {fl[0].frequency_hz:.4f} Hz" if fl else "none"
        print(
            f"  {label:26s}: points 3-8 worst |df/f| {wf:.4%}, |dg| {wg:.5f}; mode 4 crossing {cross} "
            f"(Nastran 394.0 m/s, 3.178 Hz) [{time.perf_counter() - t0:.0f} s]"
        )
    for deck in argv:
        try:
            b = nastran.read_bulk(deck)
            m = nastran_fe.structure_modes(b)
            line = f"reads it: {m.frequency_hz.size} modes, {np.round(m.frequency_hz[:6], 3).tolist()} Hz"
            try:
                ref = nastran_dlm.aero_reference(b)
                nastran_dlm.caero1_boxes(b, ref)
                line += f"; AERO ACSID frame, SYMXZ = {ref.symxz}"
            except nastran.NastranError as exc:
                line += f"; aerodynamics: {exc}"
        except nastran.NastranError as exc:
            line = str(exc)
        print(f"{deck}: {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
