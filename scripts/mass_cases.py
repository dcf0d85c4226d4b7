"""Mass cases of an aircraft folder: each model against JSBSim at its loading, and the loads per case.

Two parts (docs/campaigns.md, "Mass cases"):

- every mass case of the folder (``default`` and each ``[[mass_cases]]``) is trimmed in JSBSim
  at its loading, as a simulation does (``FlexibleSimulation``), and each of its model files'
  rigid-body mass, CG and inertia (``aircraft.mass_check``) is printed against JSBSim's there,
  with JSBSim's tank contents and point-mass weights read back from its properties;
- with ``--envelope DIR`` (a ``gust-loads ... --mass-cases ...`` output folder), the critical
  loads of a monitor station per mass case (max and min of shear, bending, torque over every
  frame of every case, with the case and time) and the largest CG load-factor increment.

Rerun with one command::

    PYTHONPATH=$PWD python scripts/mass_cases.py aircraft/flex737 --envelope /tmp/mass/env
"""

from __future__ import annotations

import argparse

import numpy as np

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir, mass_case_names, with_mass_case
from aeroelastic_jsbsim.aircraft.mass_check import (
    compare_aircraft,
    jsbsim_rigid_properties,
    model_rigid_properties,
)
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.model.modal import load_model


def check_cases(folder: str, altitude_ft: float, mach: float) -> None:
    """Print each mass case's models against JSBSim's trimmed mass properties at its loading."""
    base = load_aircraft_dir(folder)
    print(
        f"mass, CG and inertia of each model against JSBSim's at the loading "
        f"({altitude_ft:g} ft, Mach {mach:g})"
    )
    print(
        f"{'case':8s} {'file':24s} {'mass slug':>10s} {'JSBSim':>10s} {'CG x ft':>8s} {'JSBSim':>8s} "
        f"{'CG z ft':>8s} {'JSBSim':>8s} {'dCG/c %':>8s} {'dIxx %':>7s} {'dIyy %':>7s} {'dIzz %':>7s}"
    )
    for name in mass_case_names(base):
        cfg = with_mass_case(base, name)
        sim = FlexibleSimulation(cfg)
        try:
            sim.trim(altitude_ft, mach=mach)
            link = sim.link
            jsb = jsbsim_rigid_properties(link.mass_properties())
            res = compare_aircraft(cfg, jsb, ref_chord_ft=link.get("metrics/cbarw-ft"))
            point = np.asarray(cfg.raw["reference"]["point_ft"], float)
            chord = res.ref_chord_ft
            tanks, pm = link.loading_lbf()
            for _, path in cfg.models:
                m = model_rigid_properties(load_model(path), point)
                d = res.differences[path.name]
                dcg = 100 * np.max(np.abs(m.cg_ft - jsb.cg_ft)) / chord
                print(
                    f"{name:8s} {path.name:24s} {m.mass_slug:10.1f} {jsb.mass_slug:10.1f} {m.cg_ft[0]:8.3f} "
                    f"{jsb.cg_ft[0]:8.3f} {m.cg_ft[2]:8.3f} {jsb.cg_ft[2]:8.3f} {dcg:8.3f} "
                    f"{100 * d['Ixx']:+7.2f} {100 * d['Iyy']:+7.2f} {100 * d['Izz']:+7.2f}"
                )
            j = jsb.inertia_slugft2
            print(
                f"{'':8s} JSBSim: tank contents {[round(t) for t in tanks]} lbf, point masses "
                f"{[round(p) for p in pm]} lbf; Ixx {j[0]:.0f} Iyy {j[1]:.0f} Izz {j[2]:.0f} slug ft^2; "
                f"mass check: {'pass' if not res.messages else res.messages[0]}"
            )
        finally:
            sim.close()


def envelope_table(out_dir: str, monitor: str) -> None:
    """Print the critical loads of ``monitor`` and the largest CG n_z increment per mass case."""
    import pyarrow.parquet as pq

    comps = ("shear_lbf", "bending_lbft", "torque_lbft")
    cols = ["case", "mass_case", "time_s", "nz_cg_g", *(f"{monitor}_{c}" for c in comps)]
    t = pq.read_table(f"{out_dir}/histories.parquet", columns=cols).to_pandas()
    print(
        f"\ncritical loads at {monitor} per mass case "
        f"({out_dir}/histories.parquet, {t['case'].nunique()} cases)"
    )
    print(f"{'case':8s} {'load':14s} {'extreme':7s} {'value':>14s}  {'at case':34s} {'t s':>6s}")
    for mc, g in t.groupby("mass_case", sort=False):
        for c in comps:
            col = f"{monitor}_{c}"
            for ext, idx in (("max", g[col].idxmax()), ("min", g[col].idxmin())):
                r = t.loc[idx]
                print(f"{mc:8s} {c:14s} {ext:7s} {r[col]:14.6g}  {r['case']:34s} {r['time_s']:6.3f}")
        inc = g.groupby("case")["nz_cg_g"].agg(lambda s: np.max(np.abs(s.to_numpy() - s.to_numpy()[0])))
        print(f"{mc:8s} {'nz_cg incr. g':14s} {'max':7s} {inc.max():14.4f}  {inc.idxmax():34s}")


def main() -> None:
    """The command line (module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("aircraft_dir")
    ap.add_argument("--altitude-ft", type=float, default=25000.0)
    ap.add_argument("--mach", type=float, default=0.6)
    ap.add_argument("--envelope", default=None, help="a gust-loads --mass-cases output folder")
    ap.add_argument("--monitor", default="wing_root_right")
    args = ap.parse_args()
    check_cases(args.aircraft_dir, args.altitude_ft, args.mach)
    if args.envelope:
        envelope_table(args.envelope, args.monitor)


if __name__ == "__main__":
    main()
