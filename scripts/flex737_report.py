#!/usr/bin/env python
"""Measure aircraft/flex737 against JSBSim's 737 and run the core's solvers on it (issue 3).

Prints, as Markdown tables (the README's results section comes from this output):

1. mass, CG and inertia of the rigid-body modes against JSBSim's trimmed 737
   (20,000 ft, 280 KCAS, default loading);
2. the elastic mode list;
3. steady aerodynamics: lift-curve and pitching-moment slopes (about the CG) of the k -> 0
   GAFs, rigid and quasi-statically flexible at 20,000 ft, against JSBSim's 737 at the same
   Mach and altitude (finite differences of JSBSim's own forces and moments), plus the
   lateral and control derivatives;
4. a p-k flutter check (:func:`aeroelastic_jsbsim.method.flutter.pk_sweep`) at each Mach of the
   table and four altitudes (sea level to 30,000 ft ISA): no unstable root below
   1.15 x V_D, V_D = 400 KEAS;
5. the body-axis p-transform ROM (:func:`aeroelastic_jsbsim.method.ptransform.build_rom`) at Mach
   0.6, 20,000 ft: the paper's Table 1 form (mode, frequency, damping ratio, p-k vs ROM).

Usage::

    python scripts/flex737_report.py [--folder aircraft/flex737] [--skip-flutter]
"""

from __future__ import annotations

import argparse
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import load_model, units
from aeroelastic_jsbsim.jsbsim_io.link import silenced_output, trimmed_mass_properties
from aeroelastic_jsbsim.units import FPS_PER_KT, IN_PER_FT

REPO = Path(__file__).resolve().parents[1]
DIVE_KEAS = 400.0
IXZ = "Ixz tensor element (slug ft^2)"
MARGIN = 1.15
RHO0_SLUGFT3 = units.ISA_RHO0_SLUGFT3


def isa(altitude_ft: float) -> tuple[float, float]:
    """ISA density (slug/ft^3) and speed of sound (ft/s), troposphere and lower stratosphere."""
    T0, L, h11 = 518.67, 0.00356616, 36089.24
    T = T0 - L * min(altitude_ft, h11)
    rho = RHO0_SLUGFT3 * units.isa_density_ratio(altitude_ft)
    return float(rho), float(np.sqrt(1.4 * 1716.49 * T))


# ------------------------------------------------------------------------------ JSBSim


_FDM = None


def jsbsim_fdm():
    """One JSBSim instance with the 737 loaded (reused: loading it opens sockets)."""
    global _FDM
    if _FDM is None:
        import jsbsim

        with silenced_output(stderr=True):
            fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
            fdm.set_debug_level(0)
            fdm.load_model("737")
        _FDM = fdm
    return _FDM


def jsbsim_trim_mass_properties():
    mp = trimmed_mass_properties(jsbsim_fdm(), altitude_ft=20000.0, kcas=280.0)
    return float(mp.mass), mp.cg, units.inertia_jsbsim_to_paper(mp.inertia)


def jsbsim_derivatives(mach: float, altitude_ft: float = 20000.0, alpha0_deg: float = 2.0) -> dict:
    """JSBSim 737 static derivatives about its CG (per rad), by central differences of its
    aerodynamic forces and moments (JSBSim axes; reported in the usual body-axis signs)."""
    fdm = jsbsim_fdm()

    def ev(alpha, beta=0.0, de=0.0, da=0.0, dr=0.0):
        fdm["ic/h-sl-ft"] = altitude_ft
        fdm["ic/mach"] = mach
        fdm["ic/alpha-deg"] = alpha
        fdm["ic/beta-deg"] = beta
        for p in ("ic/p-rad_sec", "ic/q-rad_sec", "ic/r-rad_sec"):
            fdm[p] = 0.0
        fdm["fcs/elevator-cmd-norm"] = de
        fdm["fcs/aileron-cmd-norm"] = da
        fdm["fcs/rudder-cmd-norm"] = dr
        with silenced_output(stderr=True):
            fdm.run_ic()
        return {
            "L": fdm["forces/fwz-aero-lbs"],  # lift, positive up in JSBSim's wind axes output
            "Y": fdm["forces/fby-aero-lbs"],
            "l": fdm["moments/l-aero-lbsft"],
            "m": fdm["moments/m-aero-lbsft"],
            "n": fdm["moments/n-aero-lbsft"],
            "q": fdm["aero/qbar-psf"],
            "de": fdm["fcs/elevator-pos-rad"],
            "da": fdm["fcs/left-aileron-pos-rad"],
            "dr": fdm["fcs/rudder-pos-rad"],
        }

    S, c, b = 1171.0, 12.31, 94.7
    d = np.radians(1.0)
    a1, a2 = ev(alpha0_deg - 0.5), ev(alpha0_deg + 0.5)
    q = a1["q"]
    b1, b2 = ev(alpha0_deg, -0.5), ev(alpha0_deg, 0.5)
    e1, e2 = ev(alpha0_deg, de=-0.1), ev(alpha0_deg, de=0.1)
    r1, r2 = ev(alpha0_deg, dr=-0.1), ev(alpha0_deg, dr=0.1)
    l1, l2 = ev(alpha0_deg, da=-0.1), ev(alpha0_deg, da=0.1)
    dde, ddr, dda = e2["de"] - e1["de"], r2["dr"] - r1["dr"], l2["da"] - l1["da"]
    return {
        "CL_alpha": (a2["L"] - a1["L"]) / (q * S * d),
        "Cm_alpha": (a2["m"] - a1["m"]) / (q * S * c * d),
        "CY_beta": (b2["Y"] - b1["Y"]) / (q * S * d),
        "Cl_beta": (b2["l"] - b1["l"]) / (q * S * b * d),
        "Cn_beta": (b2["n"] - b1["n"]) / (q * S * b * d),
        "CL_de": (e2["L"] - e1["L"]) / (q * S * dde),
        "Cm_de": (e2["m"] - e1["m"]) / (q * S * c * dde),
        "Cl_da": (l2["l"] - l1["l"]) / (q * S * b * dda),
        "Cn_dr": (r2["n"] - r1["n"]) / (q * S * b * ddr),
        "Cl_dr": (r2["l"] - r1["l"]) / (q * S * b * ddr),
    }


# ------------------------------------------------------------------------------ model derivatives
def model_derivatives(model, qbar_psf: float | None = None, S=1171.0, c=12.31, b=94.7) -> dict:
    """Static derivatives from the k -> 0 GAFs (smallest tabulated k), about the reference
    point, in JSBSim's body-axis sign conventions.

    Paper axes (X aft, Z up) to JSBSim body axes: rolling and yawing moments change sign;
    beta = +psi for a yaw rotation (nose to port) at fixed flight path (docs/method.md §5).
    With ``qbar_psf`` the elastic modes are residualized quasi-statically first:
    Q_rr + qbar Q_re (K_ee - qbar Q_ee)^-1 Q_er (the flexible airplane's static derivatives).
    """
    idx = {lab: model.index_of(lab) for lab in ("f", "g", "h", "phi", "theta", "psi")}
    Q = model.gaf[0].real
    Qc = model.control_gaf[0].real
    if qbar_psf is not None:
        e = model.elastic_indices
        r = model.rigid_indices
        Kee = model.stiffness[np.ix_(e, e)] - qbar_psf * Q[np.ix_(e, e)]
        corr = qbar_psf * Q[np.ix_(np.arange(model.n_modes), e)] @ np.linalg.solve(Kee, np.eye(len(e)))
        Qc = Qc + corr @ Qc[e]
        Q = Q.copy()
        Q[:, r] = Q[:, r] + corr @ Q[np.ix_(e, r)]
    ci = {n: j for j, n in enumerate(model.control_names)}
    h, th, g, ph, ps = idx["h"], idx["theta"], idx["g"], idx["phi"], idx["psi"]
    return {
        "CL_alpha": Q[h, th] / S,
        "Cm_alpha": Q[th, th] / (S * c),
        "CY_beta": Q[g, ps] / S,
        "Cl_beta": -Q[ph, ps] / (S * b),
        "Cn_beta": -Q[ps, ps] / (S * b),
        "CL_de": Qc[h, ci["elevator"]] / S,
        "Cm_de": Qc[th, ci["elevator"]] / (S * c),
        "Cl_da": -Qc[ph, ci["aileron"]] / (S * b),
        "Cn_dr": -Qc[ps, ci["rudder"]] / (S * b),
        "Cl_dr": -Qc[ph, ci["rudder"]] / (S * b),
    }


# ------------------------------------------------------------------------------ report
def section_mass(models, definition):
    m0 = models[0]
    mass, cg_in, J = jsbsim_trim_mass_properties()
    mu = m0.mass
    i = {lab: m0.index_of(lab) for lab in ("f", "g", "h", "phi", "theta", "psi")}
    ours = {
        "mass (slug)": mu[i["f"], i["f"]],
        "Ixx (slug ft^2)": mu[i["phi"], i["phi"]],
        "Iyy (slug ft^2)": mu[i["theta"], i["theta"]],
        "Izz (slug ft^2)": mu[i["psi"], i["psi"]],
        "Ixz tensor element (slug ft^2)": mu[i["phi"], i["psi"]],
    }
    ref_in = np.array(definition["reference"]["point_ft"]) * IN_PER_FT
    trans_rot = np.abs(mu[np.ix_([i["f"], i["g"], i["h"]], [i["phi"], i["theta"], i["psi"]])]).max()
    theirs = {
        "mass (slug)": mass,
        "Ixx (slug ft^2)": J[0, 0],
        "Iyy (slug ft^2)": J[1, 1],
        "Izz (slug ft^2)": J[2, 2],
        "Ixz tensor element (slug ft^2)": J[0, 2],
    }
    print("## 1. Mass, CG and inertia (rigid-body generalized mass) vs JSBSim 737\n")
    print("JSBSim: default loading (empty 83,000 lbf + 24,000 lbf fuel), trimmed at 20,000 ft, 280 KCAS.\n")
    print("| quantity | flex737 | JSBSim | error |")
    print("|---|---:|---:|---:|")
    for key in ours:
        err = (ours[key] - theirs[key]) / abs(theirs[key]) * 100
        print(f"| {key} | {ours[key]:,.1f} | {theirs[key]:,.1f} | {err:+.3f} % |")
    for a, name in enumerate("xyz"):
        print(f"| CG {name} (in) | {ref_in[a]:.3f} | {cg_in[a]:.3f} | {ref_in[a] - cg_in[a]:+.3f} in |")
    print(
        f"\nRigid modes are about the CG: max |mu(translation, rotation)| = {trans_rot:.2e} slug ft; "
        f"max |mu(rigid, elastic)| = {np.abs(mu[np.ix_(m0.rigid_indices, m0.elastic_indices)]).max():.2e}."
    )
    print(
        f"Ixz / sqrt(Ixx Izz): flex737 {ours[IXZ] / np.sqrt(J[0, 0] * J[2, 2]):+.4f}, "
        f"JSBSim {J[0, 2] / np.sqrt(J[0, 0] * J[2, 2]):+.4f}\n"
    )


def section_modes(models):
    m0 = models[0]
    f = m0.in_vacuo_frequencies() / (2 * np.pi)
    zeta = np.diag(m0.damping) / (2 * np.sqrt(np.maximum(np.diag(m0.stiffness), 1e-300) * np.diag(m0.mass)))
    print("## 2. Elastic modes (in vacuo), modal damping ratio\n")
    print("| # | label | frequency (Hz) | description | zeta |")
    print("|---:|---|---:|---|---:|")
    for n, j in enumerate(m0.elastic_indices, start=1):
        lab = m0.mode_labels[j]
        desc = lab.split("_", 1)[1].rsplit("_", 1)[0].replace("_", "-")
        print(f"| {n} | {lab} | {f[j]:.3f} | {desc} | {zeta[j]:.3f} |")
    print()


def section_steady(models):
    print("## 3. Steady aerodynamics (k = 0.001 GAFs) vs JSBSim 737 at 20,000 ft, per rad, about the CG\n")
    print("rigid: the GAFs as they are; flexible: elastic modes residualized quasi-statically at the")
    print("dynamic pressure of that Mach at 20,000 ft. Ratio = flex737 rigid / JSBSim.\n")
    rho, a = isa(20000.0)
    keys = [
        "CL_alpha",
        "Cm_alpha",
        "CY_beta",
        "Cl_beta",
        "Cn_beta",
        "CL_de",
        "Cm_de",
        "Cl_da",
        "Cn_dr",
        "Cl_dr",
    ]
    print("| Mach | qbar (psf) | derivative | flex737 rigid | flex737 flexible | JSBSim | ratio |")
    print("|---:|---:|---|---:|---:|---:|---:|")
    for m in models:
        qbar = 0.5 * rho * (m.mach * a) ** 2
        rig = model_derivatives(m)
        flx = model_derivatives(m, qbar)
        js = jsbsim_derivatives(m.mach)
        for k in keys:
            ratio = rig[k] / js[k] if abs(js[k]) > 1e-9 else float("nan")
            print(
                f"| {m.mach:.2f} | {qbar:.0f} | {k} | {rig[k]:+.3f} | {flx[k]:+.3f} | {js[k]:+.3f} "
                f"| {ratio:.2f} |"
            )
    print()


def section_flutter(models, vd=DIVE_KEAS, altitudes_ft=(0.0, 10000.0, 20000.0, 30000.0), keas=None):
    """p-k scan of every model at each altitude over ``keas`` (default 150-910 KEAS); True if
    no root is unstable below 1.15 ``vd`` (KEAS)."""
    from aeroelastic_jsbsim.method.flutter import pk_sweep

    req = MARGIN * vd
    keas = np.arange(150.0, 921.0, 20.0) if keas is None else np.asarray(keas, float)
    print(f"## 4. p-k flutter check: V_D = {vd:.0f} KEAS, required {req:.0f} KEAS (1.15 V_D)\n")
    print("p-k (Nastran PK equations) at each Mach of the table, ISA density at each altitude, velocities")
    print(
        f"{keas[0]:.0f}-{keas[-1]:.0f} KEAS. Unstable: an elastic root with damping g > 0, or any other root "
        "with"
    )
    print("Re(lambda) > 1e-6 rad/s and |lambda| > 0.01 rad/s (the MFP zero roots of the rigid modes are")
    print("neutral). Margin = (first unstable KEAS) / V_D - 1 (none found: more than the sweep's end).\n")
    print(
        "| Mach | altitude (ft) | first unstable (KEAS) | mode | margin over V_D "
        f"| min elastic zeta <= {req:.0f} KEAS (mode) |"
    )
    print("|---:|---:|---:|---|---:|---|")
    ok = True
    for m in models:
        for alt in altitudes_ft:
            rho, _ = isa(alt)
            sig = rho / RHO0_SLUGFT3
            vt = keas * FPS_PER_KT / np.sqrt(sig)
            t0 = time.time()
            res = pk_sweep(m, rho, vt)
            el = m.elastic_indices
            unstable = np.zeros(res.roots.shape, bool)
            unstable[:, el] = res.damping_g[:, el] > 0
            # rigid-body roots: zero roots (|lambda| < 0.01 rad/s, a time constant over 100 s,
            # numerically +-1e-4) are neutral flight-mechanics roots, not flutter or divergence
            unstable |= (res.roots.real > 1e-6) & (np.abs(res.roots) > 1e-2)
            first, mode = None, ""
            rows = np.nonzero(unstable.any(axis=1))[0]
            if rows.size:
                iv = rows[0]
                first = keas[iv]
                j = int(np.nonzero(unstable[iv])[0][0])
                mode = m.mode_labels[j]
            below = keas <= req
            z = res.damping_ratio[np.ix_(below, el)]
            jmin = int(np.argmin(z.min(axis=0)))
            zmin = float(z.min())
            if first is not None and first <= req:
                ok = False
            fs = f"{first:.0f}" if first is not None else f"> {keas[-1]:.0f}"
            marg = f"{first / vd - 1:+.0%}" if first is not None else f"> {keas[-1] / vd - 1:+.0%}"
            print(
                f"| {m.mach:.2f} | {alt:.0f} | {fs} | {mode} | {marg} "
                f"| {zmin:.4f} ({m.mode_labels[el[jmin]]}) |"
            )
            sys.stdout.flush()
            del t0
    print(f"\nFlutter requirement met at every Mach and altitude: {'YES' if ok else 'NO'}\n")
    return ok


def section_rom(models, mach=0.6, altitude_ft=20000.0):
    """The paper's Table 1 form at the model nearest ``mach``, ISA ``altitude_ft``."""
    from aeroelastic_jsbsim.method.flutter import pk_sweep
    from aeroelastic_jsbsim.method.ptransform import build_rom

    m = min(models, key=lambda mm: abs(mm.mach - mach))
    rho, a = isa(altitude_ft)
    v = m.mach * a
    rom = build_rom(m, rho, v, axes="body", static_correction=False)  # the paper's Table 1 form
    pk = pk_sweep(m, rho, [v])
    print(
        f"## 5. Body-axis p-transform ROM, Mach {m.mach:.2f}, {altitude_ft:,.0f} ft "
        f"(rho {rho:.6f} slug/ft^3, "
        f"U {v:.1f} ft/s, qbar {0.5 * rho * v * v:.1f} psf)\n"
    )
    print(
        f"{rom.n_states} states; largest neglected off-diagonal coupling {rom.max_offdiagonal_coupling:.3g}; "
        f"eigenvalues of A vs converged roots: {rom.root_error():.2e}.\n"
    )
    print("Paper's Table 1 form: p-k = MFP-axes p-k roots (Nastran's solution), ROM = body-axis p-transform.")
    print("Rigid-body rows: roots of the body-axis ROM's rigid states (u, w, q, theta, v, p, r, phi), named")
    print("from their eigenvectors; no gravity (docs/method.md §5), so u, theta and phi give zero roots and")
    print("the spiral is neutral. The MFP p-k roots of the rigid modes are listed under the table.\n")
    print("| mode | p-k frequency (Hz) | p-k damping ratio | ROM frequency (Hz) | ROM damping ratio |")
    print("|---|---:|---:|---:|---:|")
    roots = list(rom.roots)
    used = set()
    rows = []
    for j in m.elastic_indices:
        lam = pk.roots[0, j]
        _, n = min((abs(r - lam), n) for n, r in enumerate(roots) if n not in used)
        used.add(n)
        rows.append((m.mode_labels[j], lam, roots[n]))
    # name the remaining (rigid-body) ROM roots from their eigenvectors of A (physical body
    # coordinates, docs/method.md §6): symmetric (u, w, q, theta) or antisymmetric (v, p, r, phi)
    w_a, V_a = np.linalg.eig(rom.A)
    U = rom.velocity
    sym_set = [rom.state_names.index(s) for s in ("u", "w", "q", "theta") if s in rom.state_names]
    anti_set = [rom.state_names.index(s) for s in ("v", "p", "r", "phi") if s in rom.state_names]
    scale = np.ones(rom.n_states)
    for s_name in ("u", "v", "w"):
        if s_name in rom.state_names:
            scale[rom.state_names.index(s_name)] = 1.0 / U
    rigid_rows = []
    for n, r in enumerate(roots):
        if n in used:
            continue
        mag = np.abs(V_a[:, int(np.argmin(np.abs(w_a - r)))]) * scale
        sym = mag[sym_set].sum() > mag[anti_set].sum()
        if abs(r) < 1e-3:
            name = "zero root (u, theta, phi: no gravity, no drag)"
        elif abs(r.imag) > 0:
            name = "short period" if sym else "Dutch roll"
        else:
            p, rr = rom.state_names.index("p"), rom.state_names.index("r")
            name = ("roll subsidence" if mag[p] > mag[rr] else "spiral") if not sym else "symmetric real"
            name += f" ({r.real:.3f} 1/s)"
        rigid_rows.append((f"rigid: {name}", None, r))
    rigid_rows.sort(key=lambda t: (abs(t[2].imag), abs(t[2].real)))

    def fz(lam):
        f = abs(lam.imag) / (2 * np.pi)
        z = -lam.real / abs(lam) if abs(lam) > 1e-9 else 0.0
        return f, z

    for name, lam, r in rigid_rows + rows:
        f2, z2 = fz(r)
        if lam is None:
            print(f"| {name} | - | - | {f2:.3f} | {z2:.4f} |")
        else:
            f1, z1 = fz(lam)
            print(f"| {name} | {f1:.3f} | {z1:.4f} | {f2:.3f} | {z2:.4f} |")
    print(
        "\nMFP p-k roots of the rigid-body modes at the same condition (rad/s): "
        + ", ".join(f"{m.mode_labels[j]} {complex(np.round(pk.roots[0, j], 5))}" for j in m.rigid_indices)
    )
    print()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--folder", type=Path, default=REPO / "aircraft" / "flex737")
    ap.add_argument("--skip-flutter", action="store_true")
    args = ap.parse_args(argv)
    definition = tomllib.loads((args.folder / "flex737.toml").read_text())
    models = [load_model(args.folder / entry["file"]) for entry in definition["models"]]
    section_mass(models, definition)
    section_modes(models)
    section_steady(models)
    ok = True
    if not args.skip_flutter:
        ok = section_flutter(models)
    section_rom(models)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
