"""Does the p-transform ROM build at every speed? One root per mode, roots checked independently.

Usage: python scripts/sweep_rom_builds.py [--json] [--only NAME ...]

For every model and flight condition below, the ROM is built (MFP axes, and body axes where
the model has rigid-body modes) and checked:

- it builds (no error), its state is filled by one root (a pair, or real roots) per mode;
- its eigenvalues equal the roots of an independent p-k continuation
  (:func:`aeroelastic_jsbsim.method.ptransform.independent_roots`, a fixed path of speeds from the
  in-vacuo roots, not the build's adaptive one) to 1e-8 relative, both ways; a root whose
  eigenvalue condition number kappa (of the ROM's A) makes 1e-8 unresolvable in double
  precision passes when its distance is within 10 kappa eps ||A|| (counted as
  "conditioning-limited" and reported).

Models and points:

- ``hodges_pierce``: the built-in typical section, U/(b omega_theta) = 0.2 to 2.3 step 0.1;
- ``flap_section``: the same with Theodorsen's trailing-edge flap, same speeds;
- ``goland``: the Goland wing (4 bending + 4 torsion Ritz modes, Theodorsen strips), 0.3 to 1.3
  times 137 m/s step 0.05, at 1.225, 0.7364 and 0.4135 kg/m^3 (ISA sea level, 5 km, 10 km);
- ``bah_plane``: tests/data/bah_plane at the 30 deck velocities (FLFACT 6), 1.225 kg/m^3;
- ``flex737``: aircraft/flex737 at Mach 0.5, 0.6, 0.78 and 10,000, 20,000, 30,000 ft (ISA
  density in slug/ft^3, V = Mach times the ISA speed of sound in ft/s), MFP and body axes.

Prints points tried and failed per model, and the worst root distance.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.method.aero import ExtrapolationWarning
from aeroelastic_jsbsim.method.ptransform import build_rom, independent_roots, root_distance
from aeroelastic_jsbsim.sources.examples import HODGES_PIERCE, typical_section
from aeroelastic_jsbsim.sources.goland import GOLAND_FLUTTER_SPEED, goland_wing

ROOT = Path(__file__).resolve().parent.parent
TOL = 1e-8

ISA_FT = {  # altitude ft: (density slug/ft^3, speed of sound ft/s), US standard atmosphere 1976
    10_000: (0.0017556, 1077.39),
    20_000: (0.0012673, 1036.94),
    30_000: (0.00089068, 994.85),
}
FLEX737_MACHS = {0.5: "flex737_M050.npz", 0.6: "flex737_M060.npz", 0.78: "flex737_M078.npz"}
GOLAND_DENSITIES = (1.225, 0.7364, 0.4135)


def section_points(flap: bool, speed_indices=None):
    s = HODGES_PIERCE
    model = typical_section(flap=flap)
    idx = np.round(np.arange(0.2, 2.3001, 0.1), 1) if speed_indices is None else speed_indices
    return [(model, s.rho, float(i) * s.b * s.omega_theta, "mfp", f"U/(b w_theta)={i:.1f}") for i in idx]


def goland_points(ratios=None, densities=GOLAND_DENSITIES):
    model = goland_wing()
    r = np.round(np.arange(0.3, 1.3001, 0.05), 2) if ratios is None else ratios
    return [
        (model, rho, float(x) * GOLAND_FLUTTER_SPEED, "mfp", f"rho={rho:g} V={x:.2f} V_F")
        for rho in densities
        for x in r
    ]


def bah_points(velocities=None):
    from aeroelastic_jsbsim.sources.nastran import import_nastran

    d = ROOT / "tests" / "data" / "bah_plane"
    model = import_nastran(
        d / "bah_plane_qhh.bdf", d / "bah_plane_qhh.op4", 0.2, f06_path=d / "bah_plane_qhh.f06"
    )
    v = np.linspace(30.0, 450.0, 30) if velocities is None else velocities
    return [(model, 1.225, float(x), "mfp", f"V={x:.1f}") for x in v]


def flex737_points(machs=FLEX737_MACHS, altitudes=ISA_FT, axes=("mfp", "body")):
    from aeroelastic_jsbsim.model.modal import load_model

    out = []
    for mach in machs:
        model = load_model(ROOT / "aircraft" / "flex737" / FLEX737_MACHS[mach])
        for alt in altitudes:
            rho, a = ISA_FT[alt]
            for ax in axes:
                out.append((model, rho, mach * a, ax, f"M{mach:g} {alt} ft {ax}"))
    return out


def check_point(model, density, velocity, axes):
    """(ok, message, distance, conditioning-limited roots) for one point.

    The p-transform's own roots: the pure form (``static_correction=False``), whose states are
    all filled by roots (the correction's filter poles are not roots, docs/method.md §10).
    """
    try:
        rom = build_rom(model, density, velocity, axes=axes, static_correction=False)
    except Exception as exc:  # noqa: BLE001 - every failure is reported, with its message
        return False, f"build: {exc}", np.inf, 0
    if int(np.sum(rom.block_sizes)) != rom.n_states:
        return False, "roots do not fill the state", np.inf, 0
    try:
        ref = independent_roots(model, density, velocity, axes=axes)
    except Exception as exc:  # noqa: BLE001
        return False, f"independent continuation: {exc}", np.inf, 0
    d = root_distance(rom.eigenvalues(), ref)
    if ref.size != rom.roots.size:
        return False, f"{rom.roots.size} ROM roots, {ref.size} independent ones", d, 0
    if d <= TOL:
        return True, "", d, 0
    limited = _conditioning_limited(rom.A, ref)
    if limited is None:
        return False, f"root distance {d:.2e}", d, 0
    return True, f"root distance {d:.2e}, conditioning-limited", d, limited


def _conditioning_limited(A, ref):
    """Number of roots off by more than 1e-8 but within 10 kappa eps ||A||; None if any is not."""
    import scipy.linalg

    w, vl, vr = scipy.linalg.eig(A, left=True)
    kappa = 1.0 / np.maximum(np.abs(np.sum(vl.conj() * vr, axis=0)), 1e-300)
    bound = 10 * kappa * np.finfo(float).eps * np.linalg.norm(A, 2)
    scale = max(1.0, float(np.max(np.abs(ref))))
    count = 0
    for r in ref:
        j = int(np.argmin(np.abs(w - r)))
        e = abs(w[j] - r)
        if e <= TOL * max(abs(r), 1e-3 * scale):
            continue
        if e > bound[j]:
            return None
        count += 1
    return count


MODELS = {
    "hodges_pierce": lambda: section_points(False),
    "flap_section": lambda: section_points(True),
    "goland": goland_points,
    "bah_plane": bah_points,
    "flex737": flex737_points,
}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--only", nargs="+", choices=sorted(MODELS))
    args = p.parse_args(argv)
    warnings.simplefilter("ignore", ExtrapolationWarning)
    summary = {}
    for name in args.only or MODELS:
        tried = failed = 0
        worst = 0.0
        notes = []
        for model, rho, v, axes, label in MODELS[name]():
            ok, msg, d, _ = check_point(model, rho, v, axes)
            tried += 1
            worst = max(worst, d) if np.isfinite(d) else worst
            failed += not ok
            if msg:
                notes.append(f"{label}: {'' if ok else 'FAILED '}{msg}")
        summary[name] = {"tried": tried, "failed": failed, "worst_root_distance": worst, "notes": notes}
        if not args.json:
            print(f"{name:14s} points tried {tried:3d}, failed {failed:3d}, worst root distance {worst:.2e}")
            for f in notes:
                print(f"    {f}")
    if args.json:
        json.dump(summary, sys.stdout, indent=1)
        sys.stdout.write("\n")
    return 1 if any(s["failed"] for s in summary.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
