"""CS-25.341 gust inputs and von Karman synthesis against the regulation's numbers and identities."""

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from aeroelastic_jsbsim.gusts import fields as gf


def test_reference_gust_velocity_follows_cs25_table():
    # CS-25.341(a)(5)(i): 56 ft/s at sea level, 44 at 15,000 ft, 20.86 at 60,000 ft, linear between.
    assert gf.reference_gust_velocity_eas_fps(0.0) == pytest.approx(56.0)
    assert gf.reference_gust_velocity_eas_fps(15000.0) == pytest.approx(44.0)
    assert gf.reference_gust_velocity_eas_fps(60000.0) == pytest.approx(20.86)
    assert gf.reference_gust_velocity_eas_fps(37500.0) == pytest.approx(0.5 * (44.0 + 20.86))
    with pytest.raises(gf.GustInputError, match="altitude_ft"):
        gf.reference_gust_velocity_eas_fps(-10.0)


def test_design_gust_scales_with_sixth_root_of_gradient_and_halves_at_vd():
    u350 = gf.design_gust_velocity_eas_fps(350.0, 0.0, 1.0)
    u30 = gf.design_gust_velocity_eas_fps(30.0, 0.0, 1.0)
    assert u350 == pytest.approx(56.0)
    assert (u30 / u350) ** 6 == pytest.approx(30.0 / 350.0)
    assert gf.design_gust_velocity_eas_fps(100.0, 0.0, 0.8, at_vd=True) == pytest.approx(
        0.5 * gf.design_gust_velocity_eas_fps(100.0, 0.0, 0.8)
    )
    for bad in (29.0, 351.0, float("nan")):
        with pytest.raises(gf.GustInputError, match="gradient_ft"):
            gf.design_gust_velocity_eas_fps(bad, 0.0, 1.0)


def test_alleviation_factor_sea_level_value_and_rise_to_one_at_zmo():
    mtow, mlw, mzfw, zmo = 174200.0, 146300.0, 138300.0, 41000.0
    r1, r2 = mlw / mtow, mzfw / mtow
    f_sl = gf.flight_profile_alleviation(mtow, mlw, mzfw, zmo, 0.0)
    # CS-25.341(a)(6): the mean of F_gz and F_gm.
    assert f_sl == pytest.approx(0.5 * ((1 - zmo / 250000) + (r2 * np.tan(np.pi * r1 / 4)) ** 0.5))
    assert gf.flight_profile_alleviation(mtow, mlw, mzfw, zmo, zmo) == pytest.approx(1.0)
    assert gf.flight_profile_alleviation(mtow, mlw, mzfw, zmo, 2 * zmo) == pytest.approx(1.0)
    mid = gf.flight_profile_alleviation(mtow, mlw, mzfw, zmo, zmo / 2)
    assert mid == pytest.approx(0.5 * (f_sl + 1.0))
    with pytest.raises(gf.GustInputError, match="mlw_lb"):
        gf.flight_profile_alleviation(mtow, 2 * mtow, mzfw, zmo, 0.0)


def test_one_minus_cosine_peak_extent_and_area():
    s = np.linspace(-50.0, 450.0, 50001)
    u = gf.one_minus_cosine(s, 200.0, 3.0)
    assert u.max() == pytest.approx(3.0)
    assert s[np.argmax(u)] == pytest.approx(200.0, abs=0.02)
    assert np.all(u[(s < 0) | (s > 400)] == 0.0)
    # the area of (U/2)(1 - cos(pi s / H)) over 0..2H is U H
    assert scipy.integrate.trapezoid(u, s) == pytest.approx(3.0 * 200.0, rel=1e-6)


def test_von_karman_psd_integrates_to_variance_and_falls_as_minus_five_thirds():
    sigma, v = 6.0, 622.0

    def g(f):
        return gf.von_karman_psd(f, sigma, v)

    total = sum(scipy.integrate.quad(g, lo, hi, limit=400)[0] for lo, hi in ((0, 1), (1, 100), (100, np.inf)))
    # 1.339 is the rounded value of the exact constant (1.33904...): the integral is sigma^2 to ~1e-5
    assert total == pytest.approx(sigma**2, rel=1e-4)
    f1, f2 = 50.0, 100.0  # far above V / (2 pi a L)
    slope = np.log(g(f2) / g(f1)) / np.log(f2 / f1)
    assert slope == pytest.approx(-5.0 / 3.0, abs=2e-3)


def test_synthesised_field_has_the_von_karman_spectrum_from_0p05_to_20_hz():
    v, fs = 622.0, 100.0
    sigma = 5.0
    field = gf.synthesize_von_karman(length_ft=v * 8192.0, dx_ft=v / fs, sigma=sigma, seed=3)
    t = np.arange(field.x_ft.size) / fs
    w = field.time_history(t, v)
    f, pxx = scipy.signal.welch(w, fs=fs, nperseg=8192, noverlap=4096, window="hann")
    edges = 0.05 * 2.0 ** (np.arange(0, 9.0, 1.0 / 3.0))  # third-octave bands, 0.05 .. ~20 Hz
    worst = 0.0
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (f >= lo) & (f < hi)
        est = pxx[sel].mean()
        ref = gf.von_karman_psd(f[sel], sigma, v).mean()
        worst = max(worst, abs(est / ref - 1.0))
    assert worst < 0.05
    # same seed, same field; another seed, another field
    again = gf.synthesize_von_karman(length_ft=v * 8192.0, dx_ft=v / fs, sigma=sigma, seed=3)
    other = gf.synthesize_von_karman(length_ft=v * 8192.0, dx_ft=v / fs, sigma=sigma, seed=4)
    assert np.array_equal(again.velocity, field.velocity)
    assert not np.allclose(other.velocity, field.velocity)


def test_frozen_field_delay_is_distance_over_speed():
    field = gf.synthesize_von_karman(length_ft=20000.0, dx_ft=2.0, sigma=1.0, seed=1)
    v, lag_ft = 500.0, 100.0
    t = np.linspace(1.0, 10.0, 500)
    aft = field.time_history(t, v, delay_ft=lag_ft)
    ref = field.time_history(t - lag_ft / v, v)
    assert np.allclose(aft, ref, atol=1e-12)
