#!/usr/bin/env python
"""Measure aircraft/flex747 against JSBSim's B747 (issue 10): the README's results tables.

Prints, as Markdown tables:

1. mass, CG and the three moments of inertia of the rigid-body modes
   (:func:`aeroelastic_jsbsim.aircraft.mass_check.model_rigid_properties`) against JSBSim's B747 trimmed
   at the spec's condition (30,000 ft, 280 KCAS, default loading), read from JSBSim here;
2. the elastic mode list;
3. a p-k flutter scan (:func:`aeroelastic_jsbsim.method.flutter.pk_sweep`) at each Mach of the table,
   ISA 0 to 35,000 ft, 150 to 900 KEAS: no unstable root below 1.15 V_D, V_D = 445 KEAS;
4. the body-axis p-transform ROM at Mach 0.8, 30,000 ft: the paper's Table 1 form.

Usage::

    python scripts/flex747_report.py [--folder aircraft/flex747] [--skip-flutter]
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from flex737_report import RHO0_SLUGFT3, isa, section_flutter, section_modes, section_rom  # noqa: E402

from aeroelastic_jsbsim import load_model, units  # noqa: E402
from aeroelastic_jsbsim.aircraft.mass_check import model_rigid_properties  # noqa: E402
from aeroelastic_jsbsim.jsbsim_io.link import silenced_output, trimmed_mass_properties  # noqa: E402
from aeroelastic_jsbsim.units import FPS_PER_KT  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DIVE_KEAS = 445.0
"""V_D used for the margin: the upper end of the 420-445 KEAS usually quoted for the 747-400
(V_MO / M_MO 365 KCAS / 0.92); see aircraft/flex747/README.md."""
ALTITUDES_FT = (0.0, 10000.0, 20000.0, 30000.0, 35000.0)


def jsbsim_trim(name: str, altitude_ft: float, kcas: float):
    """JSBSim's mass (slug), CG (ft, structural frame) and inertia tensor (paper axes) at trim."""
    import jsbsim

    with silenced_output(stderr=True):
        fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
        fdm.set_debug_level(0)
        fdm.load_model(name)
    mp = trimmed_mass_properties(fdm, altitude_ft=altitude_ft, kcas=kcas)
    return float(mp.mass), np.asarray(mp.cg) / units.IN_PER_FT, units.inertia_jsbsim_to_paper(mp.inertia)


def section_mass(models, definition, spec):
    m0 = models[0]
    mass, cg, j = jsbsim_trim(
        definition["jsbsim"]["aircraft"], spec["trim"]["altitude_ft"], spec["trim"]["kcas"]
    )
    ours = model_rigid_properties(m0, np.array(definition["reference"]["point_ft"]))
    print(f"## 1. Mass, CG and inertia vs JSBSim {definition['jsbsim']['aircraft']}\n")
    print(
        f"JSBSim: default loading, trimmed at {spec['trim']['altitude_ft']:,.0f} ft, "
        f"{spec['trim']['kcas']:.0f} KCAS.\n"
    )
    print("| quantity | flex747 | JSBSim | error |")
    print("|---|---:|---:|---:|")
    print(
        f"| mass (slug) | {ours.mass_slug:,.1f} | {mass:,.1f} | {(ours.mass_slug / mass - 1) * 100:+.3f} % |"
    )
    for a, name in enumerate(("Ixx", "Iyy", "Izz")):
        o, t = ours.inertia_slugft2[a], j[a, a]
        print(f"| {name} (slug ft^2) | {o:,.0f} | {t:,.0f} | {(o / t - 1) * 100:+.3f} % |")
    for a, name in enumerate("xyz"):
        o, t = ours.cg_ft[a] * units.IN_PER_FT, cg[a] * units.IN_PER_FT
        print(f"| CG {name} (in) | {o:.3f} | {t:.3f} | {o - t:+.3f} in |")
    i = {lab: m0.index_of(lab) for lab in ("phi", "psi")}
    print(
        f"| Ixz tensor element (slug ft^2) | {m0.mass[i['phi'], i['psi']]:,.0f} | {j[0, 2]:,.0f} "
        "| not matched |"
    )
    print()


def section_flutter_speeds(models, keas=None):
    """The first damping crossing (pk_sweep's interpolated crossing) at each Mach and altitude,
    over ``keas`` (default 150-1200 KEAS in steps of 5)."""
    from aeroelastic_jsbsim.method.flutter import pk_sweep

    keas = np.arange(150.0, 1201.0, 5.0) if keas is None else np.asarray(keas, float)
    print(
        f"### Flutter speeds: first crossing, {keas[0]:.0f}-{keas[-1]:.0f} KEAS "
        f"in steps of {keas[1] - keas[0]:g}\n"
    )
    print(f"KEAS (mode, frequency; margin over V_D = {DIVE_KEAS:.0f} KEAS)\n")
    print("| Mach | " + " | ".join(f"{a:,.0f} ft" for a in ALTITUDES_FT) + " |")
    print("|---:|" + "---:|" * len(ALTITUDES_FT))
    for m in models:
        cells = []
        for alt in ALTITUDES_FT:
            rho, _ = isa(alt)
            sigma_sqrt = np.sqrt(rho / RHO0_SLUGFT3)
            res = pk_sweep(m, rho, keas * FPS_PER_KT / sigma_sqrt)
            if res.crossings:
                c = res.crossings[0]
                v = c.velocity / FPS_PER_KT * sigma_sqrt
                lab = m.mode_labels[c.mode - 1][4:].replace("_", " ")
                cells.append(f"{v:.0f} ({lab}, {c.frequency_hz:.2f} Hz; {v / DIVE_KEAS - 1:+.0%})")
            else:
                cells.append(f"> {keas[-1]:.0f} (> {keas[-1] / DIVE_KEAS - 1:+.0%})")
        print(f"| {m.mach:.2f} | " + " | ".join(cells) + " |")
        sys.stdout.flush()
    print()


def section_rom_crossing(models, mach=0.8, altitude_ft=35000.0, keas=(860.0, 880.0, 900.0, 920.0)):
    """Cross-check of the p-k flutter crossing: the body-axis ROM's roots near it (6.5-7 Hz)."""
    from aeroelastic_jsbsim.method.ptransform import build_rom

    m = min(models, key=lambda mm: abs(mm.mach - mach))
    rho, _ = isa(altitude_ft)
    sigma_sqrt = np.sqrt(rho / RHO0_SLUGFT3)
    print(f"### Body-axis ROM roots near the crossing, Mach {m.mach:.2f}, {altitude_ft:,.0f} ft\n")
    for v_keas in keas:
        # the roots only: the pure form (no static correction, which refuses past static divergence)
        rom = build_rom(m, rho, v_keas * FPS_PER_KT / sigma_sqrt, axes="body", static_correction=False)
        r = np.asarray(rom.roots)
        near = r[(np.abs(r.imag) > 2 * np.pi * 6.5) & (np.abs(r.imag) < 2 * np.pi * 7.0)]
        print(f"- {v_keas:.0f} KEAS: " + ", ".join(f"{z.real:+.4f} {z.imag:+.4f}i" for z in near) + " (1/s)")
    print()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--folder", type=Path, default=REPO / "aircraft" / "flex747")
    ap.add_argument("--skip-flutter", action="store_true")
    args = ap.parse_args(argv)
    name = args.folder.name
    definition = tomllib.loads((args.folder / f"{name}.toml").read_text())
    spec = tomllib.loads((args.folder / "spec.toml").read_text())
    models = [load_model(args.folder / entry["file"]) for entry in definition["models"]]
    section_mass(models, definition, spec)
    section_modes(models)
    ok = True
    if not args.skip_flutter:
        ok = section_flutter(models, DIVE_KEAS, ALTITUDES_FT, np.arange(150.0, 901.0, 25.0))
        section_flutter_speeds(models)
        section_rom_crossing(models)
    section_rom(models, mach=0.8, altitude_ft=30000.0)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
