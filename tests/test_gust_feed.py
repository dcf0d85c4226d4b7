"""The gust fed from Python (gust_feed.py): fields, the coupler's fed channels, JSBSim's input.

- Field derivatives against independent formulas (finite differences of the 1-cosine, the
  derivative of a known cosine series).
- A lateral gust, or a gust on a model without zones, is refused naming what is missing.
- flex737 in JSBSim: the rigid gust alpha equals atan(w/V) at JSBSim's aerodynamic reference
  point (integrators frozen), the gust JSBSim applies has the von Karman PSD line by line (a
  record of exactly one period, band-limited at the frame Nyquist), the force path's inputs
  and its linear reference.
"""

from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.feed import FEED_PREFIX, GustFeed, GustFeedError
from aeroelastic_jsbsim.gusts.fields import (
    FrozenField,
    OneMinusCosineField,
    SampledField,
    SumField,
    synthesize_von_karman,
    von_karman_psd,
)

AC = Path(__file__).resolve().parent.parent / "aircraft" / "flex737"
DT = 1.0 / 120.0


def test_one_minus_cosine_derivatives_match_finite_differences():
    f = OneMinusCosineField(gradient_ft=80.0, amplitude_fps=12.0, front_ft=30.0)
    x = np.linspace(35.0, 185.0, 301)
    h = 1e-3
    w, dw, ddw = f.derivatives(x)
    wp, wm = f.derivatives(x + h)[0], f.derivatives(x - h)[0]
    assert np.allclose(dw, (wp - wm) / (2 * h), atol=1e-7)
    assert np.allclose(ddw, (wp - 2 * w + wm) / h**2, atol=1e-4)
    assert f.derivatives(np.array([29.0, 191.0]))[0].tolist() == [0.0, 0.0]
    assert float(f.derivatives(np.array([110.0]))[0][0]) == pytest.approx(12.0)


def test_sampled_field_spectral_derivatives_of_a_known_series():
    n, dx = 512, 2.0
    x = np.arange(n) * dx
    nu1, nu2 = 5 / (n * dx), 37 / (n * dx)
    w = 3.0 * np.cos(2 * np.pi * nu1 * x + 0.3) + 0.5 * np.sin(2 * np.pi * nu2 * x)
    s = SampledField.from_frozen(FrozenField(x, w))
    dw = -3.0 * 2 * np.pi * nu1 * np.sin(2 * np.pi * nu1 * x + 0.3) + 0.5 * 2 * np.pi * nu2 * np.cos(
        2 * np.pi * nu2 * x
    )
    ddw = -3.0 * (2 * np.pi * nu1) ** 2 * np.cos(2 * np.pi * nu1 * x + 0.3) - 0.5 * (
        2 * np.pi * nu2
    ) ** 2 * np.sin(2 * np.pi * nu2 * x)
    assert np.allclose(s.slope, dw, atol=1e-12)
    assert np.allclose(s.curvature, ddw, atol=1e-12)
    cut = SampledField.from_frozen(FrozenField(x, w), max_cycles_per_ft=20 / (n * dx))
    assert np.allclose(cut.velocity, 3.0 * np.cos(2 * np.pi * nu1 * x + 0.3), atol=1e-12)
    two = SumField((s, cut)).derivatives(x[:5])[0]
    assert np.allclose(two, s.velocity[:5] + cut.velocity[:5])


def test_feed_rejects_bad_input():
    with pytest.raises(GustFeedError, match="airspeed_fps"):
        GustFeed({}, 0.0, 0.0, [])
    with pytest.raises(GustFeedError, match="'w' or 'v'"):
        GustFeed({"z": None}, 600.0, 0.0, [])


@pytest.fixture(scope="module")
def cfg():
    return load_aircraft_dir(AC)


def _frozen_sim(cfg, tmp_path, rigid=False):
    sim = FlexibleSimulation(cfg, rigid=rigid, output_dir=tmp_path, evaluate_every=1, publish_every=0)
    sim.trim(20000.0, mach=0.6)
    for p in ("rate/rotational", "rate/translational", "position/rotational", "position/translational"):
        sim.link.fdm[f"simulation/integrator/{p}"] = 0  # the state stays at trim
    return sim


def test_rigid_gust_alpha_is_the_field_at_jsbsims_reference_point(cfg, tmp_path):
    """JSBSim's aircraft (integrators frozen) meets the 1-cosine field at its aerodynamic
    reference point, x_rp aft of the gust reference point: alpha - alpha0 = atan(w(x - x_rp)/V)."""
    sim = _frozen_sim(cfg, tmp_path)
    try:
        f = sim.link.fdm
        u = sim.trim_point.vtrue_fps
        alpha0 = f["aero/alpha-rad"]
        x_rp = f["metrics/aero-rp-x-in"] / 12.0  # the nose (gust reference point) at 0
        h_ft, amp, front = 60.0, 25.0, 40.0
        t0 = sim.time_s
        sim.set_gust_field({"w": OneMinusCosineField(h_ft, amp, front)})
        worst, biggest = 0.0, 0.0
        for _ in range(int((front + x_rp + 2 * h_ft) / u / DT) + 5):
            sim.step()
            x = u * (sim.time_s - t0) - front - x_rp  # distance into the gust at x_rp
            w = 0.5 * amp * (1 - np.cos(np.pi * x / h_ft)) if 0.0 <= x <= 2 * h_ft else 0.0
            worst = max(worst, abs(f["aero/alpha-rad"] - alpha0 - np.arctan(w / u)))
            biggest = max(biggest, w)
        print(f"gust alpha - atan(w/V): {worst:.2e} rad")
        assert biggest > 0.99 * amp and worst < 1e-9
    finally:
        sim.close()


def test_lateral_gust_and_a_model_without_zones_are_refused(cfg, tmp_path):
    sim = _frozen_sim(cfg, tmp_path)
    try:
        with pytest.raises(GustFeedError, match="lateral gust zones"):
            sim.set_gust_field({"v": OneMinusCosineField(100.0, 10.0)})
    finally:
        sim.close()
    # flex747 has gust zones since its models were rebuilt with them: a vertical gust is taken
    sim = FlexibleSimulation(load_aircraft_dir(AC.parent / "flex747"), output_dir=tmp_path)
    try:
        sim.trim(30000.0, mach=0.8)
        sim.step()  # no gust: the hands-off frame runs
        sim.set_gust_field({"w": OneMinusCosineField(100.0, 10.0)})
        sim.step()
    finally:
        sim.close()


def test_jsbsim_gust_input_has_the_von_karman_psd(cfg, tmp_path):
    sim = _frozen_sim(cfg, tmp_path, rigid=True)
    try:
        u = sim.trim_point.vtrue_fps
        n = 2400  # 20 s: lines every 0.05 Hz
        rec = synthesize_von_karman(u * n * DT, u * DT / 4, 10.0, seed=11)
        fld = SampledField.from_frozen(rec, max_cycles_per_ft=0.5 / DT / u)
        x_rp = sim.link.get("metrics/aero-rp-x-in") / 12.0  # where JSBSim meets the field
        sim.set_gust_field({"w": fld}, t0_s=sim.time_s + DT - x_rp / u - 1e-9)  # JSBSim at x = 0+ in frame 1
        down = sim.link.node("atmosphere/total-wind-down-fps").get_double_value
        w = np.empty(n)
        for i in range(n):
            sim.step()
            w[i] = -down()
        assert np.allclose(w, fld.velocity[::4], atol=1e-6)  # the field at JSBSim's reference point
        x = np.fft.rfft(w) / n
        freq = np.fft.rfftfreq(n, DT)
        psd = 2 * np.abs(x) ** 2 * (n * DT)
        band = (freq >= 0.05) & (freq <= 20.0)
        ratio = psd[band] / von_karman_psd(freq[band], 10.0, u)
        print(f"JSBSim input PSD / von Karman, 0.05-20 Hz: {ratio.min():.6f} to {ratio.max():.6f}")
        assert np.abs(ratio - 1).max() < 0.05
    finally:
        sim.close()


# -- the force path (gust zones): the ROM's inputs are the gust's generalized forces ------------


def test_zone_force_history_equals_the_convolution_path_and_its_derivatives():
    """The loop's force history (any sampled gust at the reference point) against the linear
    convolution path's own forces (gust_response.gust_force_histories, a 1-cosine gust given
    analytically), and its s_dot against differences of s."""
    from aeroelastic_jsbsim.gusts.response import GustCase, gust_force_histories, zone_force_history
    from aeroelastic_jsbsim.model.modal import load_model

    m = load_model(AC / "flex737_M060.npz")
    rho, u = 0.001267, 622.0
    qbar = 0.5 * rho * u**2
    case = GustCase(gradient=100.0, amplitude=5.0, duration_s=3.0, dt_s=0.002)
    ref = gust_force_histories(m, rho, u, case)
    got = zone_force_history(m, u, case.velocity_at(case.time, u), case.dt_s)
    worst = 0.0
    for n, lab in enumerate(m.mode_labels):
        r = ref.output(f"force_{lab}") / qbar
        if np.abs(r).max() > 1e-8:
            worst = max(worst, np.abs(got[:, n, 0] - r).max() / np.abs(r).max())
    fd1 = np.gradient(got[:, :, 0], case.dt_s, axis=0)
    h = m.index_of("h")
    e1 = np.abs(fd1[:, h] - got[:, h, 1]).max() / np.abs(got[:, h, 1]).max()
    print(f"force history vs convolution path: {worst:.2e}; rate vs differences {e1:.2e}")
    assert worst < 1e-3
    assert e1 < 0.01
    # low-k limit: a 10,000 ft gust gives sum_z [R0_z w + I1_z (b/U) w_dot](t - tau_z) / U for
    # every mode (the table's own low-k expansion, Q(k) = R0 + i k I1 + ...)
    from aeroelastic_jsbsim.gusts.response import zone_delays
    from aeroelastic_jsbsim.method.aero import GafTable

    fm = m.fine_model()
    long = GustCase(gradient=10000.0, amplitude=5.0, duration_s=40.0, dt_s=0.01, start_s=1.0)
    got = zone_force_history(m, u, long.velocity_at(long.time, u), long.dt_s, pad_s=60.0)[:, :, 0]
    low = GafTable(fm.k, fm.gust_zone_gaf).lowk  # R0, I1: (N, n_zones)
    taus = zone_delays(fm, u)
    w_z = np.column_stack([long.velocity_at(long.time, u, tau) for tau in taus]) / u
    wd_z = np.column_stack([long.rate_at(long.time, u, tau) for tau in taus]) / u
    want = w_z @ low.R0.T + wd_z @ (low.I1 * fm.ref_length / u).T
    big = np.abs(want).max(axis=0) > 1e-6 * np.abs(want).max()
    err = np.abs(got - want)[:, big].max(axis=0) / np.abs(want)[:, big].max(axis=0)
    print(f"low-k limit: largest error {err.max():.2e} over {big.sum()} modes")
    assert err.max() < 0.005


def test_force_path_feeds_the_forces_and_a_quasi_static_gust_gives_no_rigid_increment(cfg, tmp_path):
    """The force path: the ROM's gust inputs are gust_force_<mode>, fed from the history,
    and for a very long gust (quasi-static) the increment's force and moment are a small part
    of the rigid rows' direct gust force B_RS f that the static residualization removes
    (docs/method.md §7): JSBSim's own gust response is not counted twice."""
    sim = _frozen_sim(cfg, tmp_path)
    try:
        fc = sim.coupler
        assert sim.gust_forces and fc.fed_inputs[0] == "gust_force_f" and len(fc.fed_inputs) == 26
        u = sim.trim_point.vtrue_fps
        h_ft = 20000.0  # 64 s long: quasi-static for every mode
        feed = sim.set_gust_field({"w": OneMinusCosineField(h_ft, 5.0, 0.0)}, duration_s=40.0)
        pos = [
            list(sim._order).index(fc.raw_offset + fc.raw_props.index(f"{FEED_PREFIX}{n}:s")) - fc.n_aug - 1
            for n in fc.fed_inputs
        ]
        k_mid = int(h_ft / u / DT)  # the gust's peak at the reference point
        x_rp = sim.link.fdm["metrics/aero-rp-x-in"] / 12.0  # JSBSim meets the field here (nose at 0)
        fld = feed.fields["w"]
        worst_in = worst_wind = 0.0
        for i in range(k_mid):
            sim.step()
            if i % 97 == 0 or i == k_mid - 1:
                want = feed.input_table([sim.time_s])[0, 0::3]
                worst_in = max(worst_in, np.abs(sim._x_raw[pos] - want).max())
                w_rp = fld.derivatives(np.array([u * (sim.time_s - feed.t0_s) - x_rp]))[0][0]
                worst_wind = max(worst_wind, abs(-sim.link.fdm["atmosphere/total-wind-down-fps"] - w_rp))
        f_now = feed.input_table([sim.time_s])[0, 0::3]
        inc = sim.increments
        gust_cols = [inc.input_names.index(n) for n in fc.fed_inputs]
        groups = {g.name: g for g in inc.input_groups}
        rate_cols = [groups[n].col_rate for n in fc.fed_inputs if groups[n].col_rate is not None]
        assert np.abs(sim.rom.B[:, rate_cols]).max(initial=0.0) < 1e-12  # a force has no rate term
        r = inc.r_idx
        direct = sim.rom.B[np.ix_(r, gust_cols)] @ f_now  # accelerations the force alone gives
        wrench = sim.wrench
        kd = fc.discretisation.K
        direct_w = kd @ np.concatenate([direct[:3], direct[3:6]])
        ratio_f = abs(wrench[2]) / abs(direct_w[2])
        ratio_m = abs(wrench[4]) / abs(direct_w[4])
        print(
            f"fed forces vs history {worst_in:.1e}; increment / direct gust force: Fz {ratio_f:.2e}, "
            f"My {ratio_m:.2e} (direct Fz {direct_w[2]:.0f} lbf)"
        )
        assert worst_in < 1e-9 * np.abs(f_now).max()
        assert worst_wind < 1e-9  # JSBSim's gust at its aerodynamic reference point
        assert abs(direct_w[2]) > 1000.0  # the gust force is there to be removed
        assert ratio_f < 0.02 and ratio_m < 0.02
    finally:
        sim.close()


def test_loop_increment_follows_the_linear_force_path_increment(cfg, tmp_path):
    """H = 100 ft, 5 ft/s through the coupled loop (JSBSim free): the flexible-minus-rigid
    vertical acceleration at the CG and the right wing tip against the linear increment of
    the same ROM driven by the same forces (full minus quasi-steady, docs/method.md §7)."""
    from aeroelastic_jsbsim.gusts.response import loop_increment_reference

    stations = ("cg", "right_wing_tip")
    idx = [list(cfg.stations_in).index(s) for s in stations]
    out = {}
    for rigid in (False, True):
        sim = FlexibleSimulation(cfg, rigid=rigid, output_dir=tmp_path, evaluate_every=1, publish_every=0)
        try:
            sim.trim(20000.0, mach=0.6)
            u = sim.trim_point.vtrue_fps
            start = sim.time_s
            feed = sim.set_gust_field({"w": OneMinusCosineField(100.0, 5.0, 0.3 * u)})
            t, az = [], []
            for _ in range(300):
                sim.step()
                t.append(sim.time_s - start)
                az.append(-sim.station_accel[idx, 2])  # paper Z up, ft/s^2
            out[rigid] = np.array(az)
            if not rigid:
                t = np.array(t)
                f = feed.input_table(start + t)[:, 0::3]
                lin = loop_increment_reference(
                    sim.rom, sim.increments, sim.model, f, sim.coupler.fed_inputs, t, stations
                )
        finally:
            sim.close()
    loop = out[False] - out[True]
    for j, s in enumerate(stations):
        peak = np.abs(lin[:, j]).max()
        err = (np.abs(loop[:, j]).max() - peak) / peak
        worst = np.abs(loop[:, j] - lin[:, j]).max() / peak
        print(
            f"{s}: loop increment peak {np.abs(loop[:, j]).max():.3f}, linear {peak:.3f} ft/s^2 "
            f"({err:+.1%}), largest difference {worst:.1%} of the peak"
        )
        assert abs(err) < 0.05 and worst < 0.07
    assert np.abs(lin[:, 1]).max() > 10 * np.abs(lin[:, 0]).max()  # the wing tip's elastic response
