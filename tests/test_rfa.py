"""Roger and minimum-state RFAs (aeroelastic_jsbsim.method.rfa) against the table, the p-k roots and
the direct solution with the fitted Q."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.method.freqresp import rom_response
from aeroelastic_jsbsim.method.rfa import (
    build_rfa_rom,
    gaf_columns,
    minimum_state_fit,
    n_lag_states,
    roger_fit,
)
from aeroelastic_jsbsim.sources.examples import HODGES_PIERCE, strip_aircraft, typical_section
from aeroelastic_jsbsim.sources.theodorsen import section_gaf

RHO = 1.225


@pytest.fixture(scope="module")
def section():
    return typical_section(flap=True)


@pytest.fixture(scope="module")
def strip():
    return strip_aircraft("symmetric")


def _flutter_speed(model, velocities):
    res = pk_sweep(model, RHO, velocities)
    return min(c.velocity for c in res.crossings if c.kind == "flutter" and c.frequency_hz > 0.1)


def _oscillatory_pk_roots(model, velocity, rho=RHO):
    res = pk_sweep(model, rho, [velocity])
    lam = res.roots[0]
    keep = (res.damping_ratio[0] < 0.1) & (lam.imag > 1e-3 * np.max(lam.imag))
    return lam[keep]


def _match_roots(rom, pk):
    """Per p-k root: relative frequency error and damping-ratio error of the nearest RFA root."""
    eig = np.linalg.eigvals(rom.A)
    out = []
    for r in pk:
        e = eig[np.argmin(np.abs(eig - r))]
        out.append((abs(e.imag - r.imag) / r.imag, abs(-e.real / abs(e) + r.real / abs(r))))
    return np.array(out)


def test_fit_holds_k0_and_fits_section_within_2_percent(section):
    fit = roger_fit(section, 4, velocity=40.0)
    # k = 0 held: the fitted Q(0) is Theodorsen's steady value (C(0) = 1), up to the k^2 ln k
    # term the table's low-k expansion cannot follow (about 1e-3 here)
    exact0 = section_gaf(np.array([1e-8]), HODGES_PIERCE.b, HODGES_PIERCE.a, HODGES_PIERCE.flap_c)[0]
    q0 = fit(0.0)[:, :3]
    assert np.max(np.abs(q0 - exact0[:2, :3])) < 2e-3 * np.max(np.abs(exact0))
    assert fit.group_error("motion") < 0.02 and fit.group_error("control") < 0.02
    assert fit.fit_error < 0.05  # the Sears gust column with its e^{-ik} penetration phase
    assert fit.n_lag_states == 8
    assert np.all(fit.lags > 0)


def test_minimum_state_equals_roger_on_a_two_dimensional_section(section):
    """Theodorsen's lag terms all carry C(k): the Roger lag matrices are rank one, so the
    minimum-state form with the same roots reproduces Roger (notes/rfa.md)."""
    r = roger_fit(section, 4, velocity=40.0)
    ms = minimum_state_fit(section, 4, lags=r.lags, n_starts=2)
    q = r(section.k)
    assert np.max(np.abs(ms(section.k) - q)[..., :3]) < 1e-6 * np.max(np.abs(q))
    assert ms.n_lag_states == 4
    s = np.linalg.svd(r.lag_matrices[:, :, :3], compute_uv=False)
    assert np.all(s[:, 1] < 1e-8 * s[:, 0])


def test_constrained_k_is_matched_exactly(section):
    kc = float(section.k[20])
    for f in (
        roger_fit(section, 4, velocity=40.0, constrain_k=kc),
        minimum_state_fit(section, 4, velocity=40.0, constrain_k=kc),
    ):
        assert np.max(np.abs(f(kc) - gaf_columns(section)[20])) < 1e-9 * np.max(np.abs(gaf_columns(section)))


def test_section_roots_match_pk_at_three_speeds(section):
    vf = _flutter_speed(section, np.linspace(5.0, 120.0, 47))
    fit_r = roger_fit(section, 4, velocity=0.5 * vf)
    fit_m = minimum_state_fit(section, 2, velocity=0.5 * vf)
    for v in (0.4 * vf, 0.6 * vf, 0.8 * vf):
        pk = _oscillatory_pk_roots(section, v)
        assert pk.size >= 1
        for f in (fit_r, fit_m):
            rom, _ = build_rfa_rom(section, RHO, v, fit_result=f)
            err = _match_roots(rom, pk)
            assert np.all(err[:, 0] < 0.01) and np.all(err[:, 1] < 0.01), (f.method, v, err)


def test_strip_aircraft_fit_and_roots(strip):
    vf = _flutter_speed(strip, np.linspace(60.0, 240.0, 19))
    # minimum-state with 4 lags (N/2 of the 7 modes) puts one root 1.05 % off in frequency at
    # 0.7 V_F; 6 lags are used here
    fits = [roger_fit(strip, 4, velocity=0.7 * vf), minimum_state_fit(strip, 6, velocity=0.7 * vf)]
    for f in fits:
        assert f.group_error("motion") < 0.02 and f.group_error("control") < 0.02, f.method
    for v in (0.5 * vf, 0.7 * vf, 0.9 * vf):
        pk = _oscillatory_pk_roots(strip, v)
        for f in fits:
            rom, _ = build_rfa_rom(strip, RHO, v, fit_result=f)
            err = _match_roots(rom, pk)
            assert np.all(err[:, 0] < 0.01) and np.all(err[:, 1] < 0.01), (f.method, v, err)


@pytest.mark.parametrize("method", ["roger", "minimum-state"])
def test_state_space_realizes_the_fitted_q(strip, method):
    """The state-space model's frequency response equals the modal equations solved with the
    fitted Q(ik) itself: the lag states, the input rates and accelerations are realized right."""
    v = 120.0
    rom, f = build_rfa_rom(strip, RHO, v, method, 4)
    n = strip.n_modes
    assert rom.n_states == 2 * n + f.n_lag_states == 2 * n + n_lag_states(rom)
    omegas = np.array([3.0, 17.0, 41.0, 90.0])
    qbar = 0.5 * RHO * v**2
    c = strip.control_names.index("elevator")
    got = rom_response(rom, "elevator", omegas, ["cg_acc_Z", "pilot_acc_Z"])
    phi = strip.station_modes[[strip.station_names.index(s) for s in ("cg", "pilot")], 2]
    for i, w in enumerate(omegas):
        q = f(w * strip.ref_length / v)
        Z = -(w**2) * strip.mass + 1j * w * strip.damping + strip.stiffness - qbar * q[:, :n]
        e = np.linalg.solve(Z, qbar * q[:, n + c] + w**2 * strip.control_mass[:, c])
        ref = -(w**2) * (phi @ e)
        assert np.allclose(got[i], ref, rtol=1e-8, atol=1e-10 * np.max(np.abs(ref)))


def test_gust_input_realized_with_its_acceleration(section):
    rom, f = build_rfa_rom(section, RHO, 30.0, "roger", 4)
    assert {"gust_vertical", "gust_vertical_rate", "gust_vertical_accel"} <= set(rom.input_names)
    j = rom.input_names.index("gust_vertical_accel")
    assert np.any(rom.B[:2, j] != 0)  # the apparent mass of the gust column is kept


def test_negative_apparent_mass_is_an_error(section):
    import dataclasses

    f = roger_fit(section, 4, velocity=30.0)
    qbar_tau2 = 0.5 * RHO * section.ref_length**2  # qbar tau^2, independent of the speed
    bad = dataclasses.replace(f, A2=f.A2 + np.pad(2.0 * section.mass / qbar_tau2, ((0, 0), (0, 2))))
    with pytest.raises(ValueError, match="apparent mass"):
        build_rfa_rom(section, RHO, 30.0, fit_result=bad)


def test_bad_input(section):
    with pytest.raises(ValueError, match="lags"):
        roger_fit(section, 0)
    with pytest.raises(ValueError, match="RFA method"):
        build_rfa_rom(section, RHO, 30.0, "pade")
    with pytest.raises(ValueError, match="constrain_k"):
        roger_fit(section, 4, constrain_k=99.0)
    with pytest.raises(ValueError, match="lags must be 4"):
        roger_fit(section, 4, lags=[0.1, 0.2])


def test_bah_plane_roots_match_pk_fitted_to_the_modal_range(bah_model):
    """bah_plane's table runs to k = 10, five times its highest modal k; fitted to k <= 2 (zero
    weights above) the roots fall within the bars."""
    w = (bah_model.k <= 2.0) * 1.0
    fits = [roger_fit(bah_model, 4, 275.0, weights=w), minimum_state_fit(bah_model, 5, 275.0, weights=w)]
    assert all(f.k[-1] == 2.0 for f in fits)
    for v in (196.5, 353.8):  # 0.5 and 0.9 of the flutter speed 393
        pk = _oscillatory_pk_roots(bah_model, v)
        for f in fits:
            rom, _ = build_rfa_rom(bah_model, RHO, v, fit_result=f)
            err = _match_roots(rom, pk)
            assert np.all(err[:, 0] < 0.01) and np.all(err[:, 1] < 0.01), (f.method, v, err)


FLEX737_RHO, FLEX737_V = 0.0012673, 622.1  # Mach 0.6 at 20,000 ft


@pytest.fixture(scope="module")
def flex737():
    from aeroelastic_jsbsim import load_model

    model = load_model(Path(__file__).parents[1] / "aircraft" / "flex737" / "flex737_M060.npz")
    return model, roger_fit(model, 4, FLEX737_V)


def test_flex737_roger_roots_and_zero_roots(flex737):
    """Free-free flex737: the rigid-body zero roots stay zero (the k = 0 value and slope of the
    rigid columns are held), the elastic roots match p-k at the cruise condition."""
    model, f = flex737
    rho, v = FLEX737_RHO, FLEX737_V
    rom, _ = build_rfa_rom(model, rho, v, fit_result=f)
    assert rom.n_states == 2 * 26 + 4 * 26
    eig = np.linalg.eigvals(rom.A)
    assert np.max(eig.real) < 1e-8
    assert np.sum(np.abs(eig) < 1e-8) >= 5  # f (double), g, h, phi as in the p-k system
    pk = _oscillatory_pk_roots(model, v, rho)
    assert pk.size >= 15
    err = _match_roots(rom, pk)
    assert np.all(err[:, 0] < 0.01) and np.all(err[:, 1] < 0.01)


def test_flex737_body_axes_is_the_mfp_model_in_body_coordinates(flex737):
    """Body axes (the kinematics of docs/method.md §5 as a change of variables): the same roots
    as in MFP axes less the zero roots of f, g, h, psi, the same station accelerations, and the
    short period of the p-transform's body-axis model."""
    model, f = flex737
    rho, v = FLEX737_RHO, FLEX737_V
    mfp, _ = build_rfa_rom(model, rho, v, fit_result=f)
    body, _ = build_rfa_rom(model, rho, v, fit_result=f, axes="body")
    assert body.n_states == mfp.n_states - 4 == 48 + 4 * 26
    assert body.state_names[:8] == ("u", "v", "w", "p", "q", "r", "phi", "theta")
    e_m = np.linalg.eigvals(mfp.A)
    e_b = np.linalg.eigvals(body.A)
    assert np.sum(np.abs(e_m) < 1e-8) - np.sum(np.abs(e_b) < 1e-8) == 4
    for lam in e_b[np.abs(e_b) > 1e-8]:
        assert np.min(np.abs(e_m - lam)) < 1e-6 * abs(lam)
    om = np.array([1.0, 8.0, 50.0])
    outs = ["pilot_acc_Z", "cg_acc_Z", "right_wing_tip_acc_Z"]
    assert np.allclose(
        rom_response(body, "elevator", om, outs), rom_response(mfp, "elevator", om, outs), rtol=1e-6
    )
    from aeroelastic_jsbsim.method.ptransform import build_rom

    pt = build_rom(model, rho, v, axes="body")
    sp = [r for r in pt.roots if 0.5 < r.imag < 3.0]  # the short period
    assert len(sp) == 1
    lam = e_b[np.argmin(np.abs(e_b - sp[0]))]
    assert abs(lam.imag / sp[0].imag - 1) < 0.01 and abs(lam.real / abs(lam) - sp[0].real / abs(sp[0])) < 0.01


def test_flex737_body_rfa_quasi_steady_split_with_lag_states(flex737):
    """docs/method.md §7 on the RFA model: the lag states are dynamic states; with them and the
    elastic states at their quasi-static values, the rigid rows of the increment vanish (with
    the rigid-driven lag part quasi-static, docs/method.md §13, and without the split)."""
    from aeroelastic_jsbsim.method.increments import dynamic_increments

    model, f = flex737
    rom, _ = build_rfa_rom(model, FLEX737_RHO, FLEX737_V, fit_result=f, axes="body")
    inc = dynamic_increments(rom)
    lags = [i for i, s in enumerate(rom.state_names) if s.startswith("lag")]
    assert set(lags) <= set(inc.d_idx.tolist()) and len(lags) == 4 * 26
    assert "gust_vertical_accel" in [rom.input_names[i] for i in inc.y_idx]
    rng = np.random.default_rng(2)
    z = np.zeros(rom.n_states)
    d = np.zeros(rom.B.shape[1])
    z[inc.r_idx] = rng.normal(size=inc.r_idx.size)
    d[inc.s_idx] = rng.normal(size=inc.s_idx.size) * 0.01
    # in the split's matrices: the lag states hold their elastic-driven part (docs/method.md §13)
    z[inc.d_idx] = inc.quasi_static_elastic(inc.A, inc.B, z[inc.r_idx], d[inc.s_idx])
    full = inc.A @ z + inc.B @ d
    inc_r = (inc.dGA @ z + inc.dGB @ d)[inc.r_idx]
    assert np.max(np.abs(inc_r)) <= 1e-9 * np.abs(full[inc.r_idx]).max()
    z2 = np.zeros(rom.n_states)
    z2[lags[0]] = 1.0  # a lag state away from equilibrium does reach the rigid rows
    assert np.max(np.abs((inc.dGA @ z2)[inc.r_idx])) > 0
    raw = dynamic_increments(rom, lag_split="none")
    z[inc.d_idx] = raw.quasi_static_elastic(rom.A, rom.B, z[inc.r_idx], d[inc.s_idx])
    full = rom.A @ z + rom.B @ d
    inc_r = (raw.dGA @ z + raw.dGB @ d)[inc.r_idx]
    assert np.max(np.abs(inc_r)) <= 1e-9 * np.abs(full[inc.r_idx]).max()
