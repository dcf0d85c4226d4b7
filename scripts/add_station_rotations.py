#!/usr/bin/env python
"""Add ``station_rotations`` to the committed flex737 model files, and nothing else.

    PYTHONPATH=$PWD python scripts/add_station_rotations.py            # aircraft/flex737
    PYTHONPATH=$PWD python scripts/add_station_rotations.py --check    # compare only, write nothing

The stick model and its modes are rebuilt from ``aircraft/flex737/spec.toml`` with the
generator's own structure and mode code (:func:`build_structure`, :func:`build_modes`,
:func:`station_motions`: no aerodynamics, a few seconds). Each recomputed mode is matched to the
stored one by its station translations (the largest normalised correlation) and sign; the
translations must agree (largest difference relative to the mode's largest station translation
below 1e-5; measured 9e-7, the trim and eigensolver round-off) or nothing is written.
The rotations of the matched, sign-corrected modes are then
added as ``station_rotations`` (ns, 3, N); every other array is copied unchanged (the script
re-reads each file and checks that all the old arrays are bit-identical).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.aircraft.generator.build import station_motions, station_points
from aeroelastic_jsbsim.aircraft.generator.geometry import build_geometry
from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import read_jsbsim_aircraft
from aeroelastic_jsbsim.aircraft.generator.modes import build_modes
from aeroelastic_jsbsim.aircraft.generator.spec import load_spec
from aeroelastic_jsbsim.aircraft.generator.structure import build_structure

REPO = Path(__file__).resolve().parents[1]


def matched_rotations(trans_new, rot_new, trans_old, tol=1e-5):
    """Rotations (ns, 3, N) in the stored mode order and sign; raises when a mode has no match."""
    n = trans_old.shape[2]
    a = trans_new.reshape(-1, trans_new.shape[2])
    b = trans_old.reshape(-1, n)
    out = np.zeros((rot_new.shape[0], 3, n))
    worst = 0.0
    for j in range(n):
        bj = b[:, j]
        corr = (a.T @ bj) / (np.linalg.norm(a, axis=0) * np.linalg.norm(bj) + 1e-300)
        i = int(np.argmax(np.abs(corr)))
        sign = float(np.sign(corr[i]))
        err = np.max(np.abs(sign * a[:, i] - bj)) / np.max(np.abs(bj))
        worst = max(worst, err)
        if err > tol:
            raise SystemExit(
                f"mode {j}: station translations differ by {err:.2e} (relative) from the stored ones"
            )
        out[:, :, j] = sign * rot_new[:, :, i]
    return out, worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dir", type=Path, default=REPO / "aircraft" / "flex737")
    ap.add_argument("--check", action="store_true", help="compare only, write nothing")
    args = ap.parse_args(argv)
    spec = load_spec(args.dir / "spec.toml")
    jsb = read_jsbsim_aircraft(spec)
    geo = build_geometry(spec, jsb)
    st, _ = build_structure(spec, jsb, geo)
    ms = build_modes(st, jsb.cg_ft, spec.max_frequency_hz, spec.min_elastic_modes, spec.modal_damping_ratio)
    stations = station_points(jsb, geo)
    trans, rot = station_motions(st, stations, ms.phi)
    for path in sorted(args.dir.glob("*.npz")):
        with np.load(path, allow_pickle=False) as npz:
            old = {k: npz[k] for k in npz.files}
        names = tuple(str(s) for s in old["station_names"])
        if names != tuple(stations):
            raise SystemExit(f"{path}: stations {names} are not the generator's {tuple(stations)}")
        rots, worst = matched_rotations(trans, rot, old["station_modes"])
        print(f"{path.name}: {rots.shape[2]} modes matched, largest translation difference {worst:.2e}")
        if args.check:
            continue
        new = {k: v for k, v in old.items() if k != "station_rotations"}
        new["station_rotations"] = rots
        tmp = path.with_name(path.name + ".partial")
        with open(tmp, "wb") as fh:
            np.savez(fh, **new)
        tmp.replace(path)
        with np.load(path, allow_pickle=False) as npz:
            same = all(
                np.array_equal(npz[k], v) and npz[k].dtype == v.dtype for k, v in old.items() if k in new
            )
            if not same or set(npz.files) != set(new):
                raise SystemExit(f"{path}: an array changed on rewrite")
        print(f"  wrote station_rotations {rots.shape}; every other array bit-identical")
    return 0


if __name__ == "__main__":
    sys.exit(main())
