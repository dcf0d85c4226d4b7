"""Quasi-steady part and dynamic increments (docs/method.md §7)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.method.increments import dynamic_increments, lag_states
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.rfa import build_rfa_rom
from aeroelastic_jsbsim.model.modal import load_model
from aeroelastic_jsbsim.sources.examples import strip_aircraft

FLEX737 = Path(__file__).resolve().parent.parent / "aircraft" / "flex737" / "flex737_M060.npz"


@pytest.fixture(scope="module", params=["roger", "minimum-state"])
def rfa_rom(request):
    """An RFA model in body axes (docs/method.md §13): the strip aircraft, 4 lag roots."""
    rom, _ = build_rfa_rom(strip_aircraft("symmetric"), 1.225, 60.0, request.param, 4, axes="body")
    return rom


@pytest.fixture(
    scope="module", params=["symmetric", "antisymmetric", "full", "flex737", "rfa-roger", "rfa-minimum-state"]
)
def rom_inc(request):
    if request.param == "flex737":  # Mach 0.6 at 20,000 ft, US units
        rom = build_rom(load_model(FLEX737), 0.0012673, 0.6 * 1036.9, axes="body")
    elif request.param.startswith("rfa-"):
        rom, _ = build_rfa_rom(strip_aircraft("symmetric"), 1.225, 60.0, request.param[4:], 4, axes="body")
    else:
        rom = build_rom(strip_aircraft(request.param), 1.225, 60.0, axes="body")
    return rom, dynamic_increments(rom)


def test_rigid_rows_vanish_at_quasi_static_elastic_states(rom_inc):
    """Random rigid states and static inputs, elastic states quasi-static, no dynamic input:
    the R rows of Delta_G_A z + Delta_G_B delta are zero (relative 1e-10)."""
    rom, inc = rom_inc
    rng = np.random.default_rng(1)
    for _ in range(20):
        z = np.zeros(rom.n_states)
        d = np.zeros(rom.B.shape[1])
        z[inc.r_idx] = rng.normal(size=inc.r_idx.size)
        d[inc.s_idx] = rng.normal(size=inc.s_idx.size)
        z[inc.d_idx] = inc.quasi_static_elastic(inc.A, inc.B, z[inc.r_idx], d[inc.s_idx])
        full = inc.A @ z + inc.B @ d
        assert np.allclose(full[inc.d_idx], 0.0, atol=1e-9 * np.abs(full).max())  # truly static
        inc_r = (inc.dGA @ z + inc.dGB @ d)[inc.r_idx]
        scale = (
            np.abs(full[inc.r_idx]).max() + np.abs(inc.A[np.ix_(inc.r_idx, inc.r_idx)] @ z[inc.r_idx]).max()
        )
        assert np.max(np.abs(inc_r)) <= 1e-10 * scale


def test_dynamic_inputs_do_reach_the_rigid_rows(rom_inc):
    """The increment is not trivially zero: elastic motion away from equilibrium, or a
    control rate, gives a rigid-body acceleration increment."""
    rom, inc = rom_inc
    z = np.zeros(rom.n_states)
    z[inc.d_idx[0]] = 1.0
    assert np.max(np.abs((inc.dGA @ z)[inc.r_idx])) > 0


def test_quasi_steady_matrices_by_definition(rom_inc):
    """A_QS by Eq. 25-26 from the ROM's own matrices (for an RFA too: the rigid-lag split is
    exact at zero frequency), and the D rows of the increment are those of the split's A."""
    rom, inc = rom_inc
    r, d = inc.r_idx, inc.d_idx
    A = rom.A
    expected = A[np.ix_(r, r)] - A[np.ix_(r, d)] @ np.linalg.solve(A[np.ix_(d, d)], A[np.ix_(d, r)])
    assert np.allclose(inc.A_QS, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
    assert np.allclose(inc.dGA[d], inc.A[d])
    assert np.allclose(inc.dGB[d], rom.B[d])


def test_ptransform_split_is_the_rom_itself():
    """No lag states: the lag split changes nothing (bit for bit), inc.A is the ROM's A."""
    rom = build_rom(strip_aircraft("symmetric"), 1.225, 60.0, axes="body")
    assert lag_states(rom).size == 0
    a, b = dynamic_increments(rom), dynamic_increments(rom, lag_split="none")
    assert a.A is rom.A and np.array_equal(a.dGA, b.dGA) and np.array_equal(a.dGB, b.dGB)


def _rigid_transfer(inc, f_hz):
    """Increment in the rigid rows per unit rigid state at f_hz: the elastic and lag states
    driven by the rigid motion through the increment's own D rows (R x R, complex)."""
    r, d = inc.r_idx, inc.d_idx
    g, s = inc.dGA, 2j * np.pi * f_hz
    lag = np.linalg.solve(s * np.eye(d.size) - g[np.ix_(d, d)], g[np.ix_(d, r)])
    return g[np.ix_(r, r)] + g[np.ix_(r, d)] @ lag


def test_rfa_increment_holds_no_pitch_attitude_term(rfa_rom):
    """Pitch attitude is no aerodynamic state (only through w = h_dot - U theta): with the
    rigid-driven lags quasi-static, the increment's rigid rows take no theta at a
    short-period frequency, as the p-transform's; without the split they do (the lags'
    lag behind U theta), which is what the split is for."""
    th = rfa_rom.state_names.index("theta")
    inc, raw = dynamic_increments(rfa_rom), dynamic_increments(rfa_rom, lag_split="none")
    ri = list(inc.r_idx).index(th)
    h, h_raw = _rigid_transfer(inc, 0.3), _rigid_transfer(raw, 0.3)
    assert np.abs(h_raw[:, ri]).max() > 1e3 * np.abs(h[:, ri]).max()
    assert np.abs(h[:, ri]).max() < 1e-8 * np.abs(rfa_rom.A[np.ix_(inc.r_idx, inc.r_idx)]).max()
    # the lag states hold only their elastic and input-driven part
    lg = inc.l_idx
    assert lg.size and np.array_equal(inc.A[np.ix_(lg, inc.r_idx)], np.zeros((lg.size, inc.r_idx.size)))


def test_rfa_elastic_response_to_steady_rigid_motion_is_kept(rfa_rom):
    """Steady rigid motion: the split's elastic and lag states settle where the ROM's
    elastic states do (the same static aeroelastic deformation)."""
    inc = dynamic_increments(rfa_rom)
    raw = dynamic_increments(rfa_rom, lag_split="none")
    rng = np.random.default_rng(3)
    z_r, d_s = rng.normal(size=inc.r_idx.size), rng.normal(size=inc.s_idx.size)
    e = [i for i in inc.d_idx if i not in set(inc.l_idx)]
    pos = [list(inc.d_idx).index(i) for i in e]
    a = inc.quasi_static_elastic(inc.A, inc.B, z_r, d_s)[pos]
    b = raw.quasi_static_elastic(rfa_rom.A, rfa_rom.B, z_r, d_s)[pos]
    assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())


def test_bad_lag_split_is_named(rfa_rom):
    with pytest.raises(ValueError, match="lag_split"):
        dynamic_increments(rfa_rom, lag_split="elastic")


def test_increment_needs_rigid_states(bah_model):
    rom = build_rom(bah_model, 1.225, 100.0)
    with pytest.raises(ValueError, match="rigid-body states"):
        dynamic_increments(rom)
