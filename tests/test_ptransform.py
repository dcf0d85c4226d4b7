"""p-transform ROM: roots preserved, body axes as the paper's Table 1, invariances."""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.method.aero import Aerodynamics
from aeroelastic_jsbsim.method.body_axes import BodyAxisSystem
from aeroelastic_jsbsim.method.flutter import mfp_state_matrices, pk_sweep
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.sources.examples import strip_aircraft

RHO = 1.225
U = 60.0


def _rel_root_errors(eigs, roots):
    scale = max(1.0, np.max(np.abs(roots)))
    return [np.min(np.abs(eigs - r)) / max(abs(r), 1e-6 * scale) for r in roots]


@pytest.mark.parametrize("velocity", [100.0, 300.0, 394.0])
def test_bah_rom_eigenvalues_are_pk_roots(bah_model, velocity):
    """eig(A) equals the p-k roots of the flutter solver (independent call) to 1e-8."""
    rom = build_rom(bah_model, RHO, velocity)
    pk = pk_sweep(bah_model, RHO, [velocity]).roots[0]
    eigs = rom.eigenvalues()
    err = max(_rel_root_errors(eigs, pk[2:]))  # elastic modes; rigid ones compared below
    assert err < 1e-8
    assert rom.root_error() < 1e-8
    assert rom.n_states == 2 * bah_model.n_modes  # no aerodynamic lag states


@pytest.fixture(scope="module", params=["symmetric", "antisymmetric", "full"])
def strip_pair(request):
    model = strip_aircraft(request.param)
    return request.param, model, build_rom(model, RHO, U, axes="mfp"), build_rom(model, RHO, U, axes="body")


def test_strip_roots_preserved_both_axes(strip_pair):
    _, _, mfp, body = strip_pair
    assert mfp.root_error() < 1e-8
    assert body.root_error() < 1e-8


def _elastic_roots(rom, fmin_hz=1.0):
    r = rom.roots[rom.roots.imag / (2 * np.pi) > fmin_hz]
    return r[np.argsort(r.imag)]


def test_body_axes_keep_elastic_roots_table1(strip_pair):
    """The paper's Table 1: elastic roots alike in MFP and body axes (0.1 %, zeta 0.002)."""
    name, model, mfp, body = strip_pair
    a, b = _elastic_roots(mfp), _elastic_roots(body)
    n_el = len(model.elastic_indices)
    assert len(a) == len(b) == n_el
    fa, fb = a.imag / (2 * np.pi), b.imag / (2 * np.pi)
    za, zb = -a.real / np.abs(a), -b.real / np.abs(b)
    print(f"\n{name}: mode, MFP f Hz, zeta | body f Hz, zeta")
    for i in range(n_el):
        print(f"  {i + 1:2d} {fa[i]:8.4f} {za[i]:7.4f} | {fb[i]:8.4f} {zb[i]:7.4f}")
    assert np.max(np.abs(fa - fb) / fa) < 1e-3
    small = za < 0.2
    assert np.max(np.abs(za - zb)[small]) < 0.002


def test_body_axis_u_and_theta_roots_are_zero(strip_pair):
    name, model, _, body = strip_pair
    zeros = np.sum(np.abs(body.roots) < 1e-9)
    # symmetric: u and theta; antisymmetric: phi; full: u, theta, phi
    expected = {"symmetric": 2, "antisymmetric": 1, "full": 3}[name]
    assert zeros == expected
    # and the zero roots' eigenvectors are the u and theta (phi) states
    A = body.A
    for s in {"symmetric": ["u", "theta"], "antisymmetric": ["phi"], "full": ["u", "theta", "phi"]}[name]:
        col = body.state_names.index(s)
        assert np.allclose(A[:, col], 0.0, atol=1e-9 * np.abs(A).max())


def test_roots_invariant_under_modal_scaling():
    """Similarity invariance: rescaling the elastic coordinates (e = S e') changes mu, kappa,
    Q into S mu S etc. and must not change a single root."""
    model = strip_aircraft("symmetric")
    n = model.n_modes
    s = np.ones(n)
    s[model.elastic_indices] = np.linspace(0.3, 3.0, len(model.elastic_indices))
    S = np.diag(s)
    scaled = model.replace(
        mass=S @ model.mass @ S,
        stiffness=S @ model.stiffness @ S,
        damping=S @ model.damping @ S,
        gaf=S @ model.gaf @ S,
        control_gaf=np.einsum("i,kij->kij", s, model.control_gaf),
        control_mass=S @ model.control_mass,
        gust_gaf=np.einsum("i,kij->kij", s, model.gust_gaf),
        station_modes=model.station_modes * s,
    )
    for axes in ("mfp", "body"):
        r0 = np.sort_complex(build_rom(model, RHO, U, axes=axes).roots)
        r1 = np.sort_complex(build_rom(scaled, RHO, U, axes=axes).roots)
        assert np.allclose(r0, r1, rtol=1e-7, atol=1e-9)


def _first_order_in_k(m):
    """The strip model with Q = Q0 + i k Q1 exactly (Q0, Q1 from one tabulated k)."""
    j = 30
    q0, q1 = m.gaf[j].real.copy(), m.gaf[j].imag / m.k[j]
    rig = [i for i in (m.index_of(lab) for lab in ("f", "g", "h", "phi")) if i is not None]
    q0[:, rig] = 0.0  # a steady translation or roll makes no force
    # pitching while climbing at U theta (yawing while side-slipping at U psi) changes no
    # flow angle: Re Q_theta + b Im Q_h / k = 0, Re Q_psi - b Im Q_g / k = 0
    b = m.ref_length
    for rot, tr, sign in (("theta", "h", 1.0), ("psi", "g", -1.0)):
        if m.index_of(rot) is not None and m.index_of(tr) is not None:
            q0[:, m.index_of(rot)] = -sign * b * q1[:, m.index_of(tr)]
    c0, c1 = m.control_gaf[j].real, m.control_gaf[j].imag / m.k[j]
    kk = m.k[:, None, None]
    return m.replace(
        gaf=q0 + 1j * kk * q1, control_gaf=c0 + 1j * kk * c1, real_root_k=None, gust_gaf=None, gust_names=()
    )


@pytest.mark.parametrize("rigid_set", ["symmetric", "antisymmetric"])
@pytest.mark.parametrize("axes", ["mfp", "body"])
def test_offdiagonal_coupling_vanishes_for_first_order_aerodynamics(rigid_set, axes):
    """With Q exactly first order in k, A_bar(omega) does not depend on omega: the columns of
    T_hat are eigenvectors of one matrix, the p-transform is exact and nothing is neglected."""
    rom = build_rom(_first_order_in_k(strip_aircraft(rigid_set)), RHO, U, axes=axes)
    assert rom.max_offdiagonal_coupling < 1e-10


def _system_matrices(model, axes, omegas):
    aero = Aerodynamics(model)
    if axes == "body":
        return BodyAxisSystem(model, aero, RHO, U).state_matrices(omegas)
    return mfp_state_matrices(model, aero, RHO, U, omegas)


def test_offdiagonal_coupling_bounds_the_root_shift_it_neglects(strip_pair):
    """The reported coupling c_n is what the p-transform drops from block row n of
    T_hat^-1 A_bar(omega_n) T_hat. Keeping it (each block row at its own fit frequency)
    moves root n by at most about c_n^2 |lambda_n - lambda_m| (first-order perturbation):
    the figure must bound the effect it reports, and be nonzero where the fit frequencies
    differ (Theodorsen strips are not first order in k)."""
    _, model, mfp, body = strip_pair
    for axes, rom in (("mfp", mfp), ("body", body)):
        T = rom.T_hat
        Ti = np.linalg.inv(T)
        starts = np.concatenate([[0], np.cumsum(rom.block_sizes)[:-1]])
        mats = _system_matrices(model, axes, rom.fit_omegas)
        kept = np.vstack(
            [Ti[c : c + s] @ a @ T for c, s, a in zip(starts, rom.block_sizes, mats, strict=True)]
        )
        eig = np.linalg.eigvals(kept)
        pairs = np.flatnonzero(rom.block_sizes == 2)
        assert np.all(rom.offdiagonal_coupling[pairs] > 1e-4)
        for n in pairs:
            lam = rom.roots[n]
            shift = np.min(np.abs(eig - lam))
            bound = rom.offdiagonal_coupling[n] ** 2 * np.max(np.abs(rom.roots - lam))
            assert shift <= bound, (axes, n, shift, bound)


def test_station_acceleration_rows_rigid_kinematics():
    """Body axes: a pure pitch rate at speed U gives the CG a normal acceleration U q
    (h_ddot = w_dot + U q), the identity of docs/method.md §6."""
    model = strip_aircraft("symmetric")
    rom = build_rom(model, RHO, U, axes="body")
    z = np.zeros(rom.n_states)
    z[rom.state_names.index("q")] = 1.0
    zdot = rom.A @ z
    acc = rom.C[rom.output_names.index("cg_acc_Z")] @ z
    w_dot = zdot[rom.state_names.index("w")]
    x_dot = zdot[rom.state_names.index("u")]
    q_dot = zdot[rom.state_names.index("q")]
    cg = model.station_names.index("cg")
    ih, it, i_f = model.index_of("h"), model.index_of("theta"), model.index_of("f")
    phi = model.station_modes[cg]
    expected = phi[2, ih] * (w_dot + U * 1.0) + phi[2, it] * q_dot + phi[2, i_f] * x_dot
    el = model.elastic_indices
    expected += phi[2, el] @ zdot[[rom.state_names.index(f"{model.mode_labels[i]}_rate") for i in el]]
    assert acc == pytest.approx(expected, rel=1e-10, abs=1e-12)
