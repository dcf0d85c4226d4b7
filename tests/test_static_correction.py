"""The 0 Hz correction of the ROM (docs/method.md §10) against independent truth.

Truth: the static aeroelastic solution with Theodorsen's Q at k = 0 exactly (C(0) = 1,
evaluated by theodorsen.section_gaf, not from the table), and the direct frequency-domain
solution with the full Q(k) (freqresp.direct_outputs) over the band.
"""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.method.aero import Aerodynamics
from aeroelastic_jsbsim.method.freqresp import direct_outputs, rom_response
from aeroelastic_jsbsim.method.increments import dynamic_increments
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.static_correction import correct_static, static_solution
from aeroelastic_jsbsim.sources.examples import HODGES_PIERCE, strip_aircraft, typical_section
from aeroelastic_jsbsim.sources.theodorsen import section_gaf

S = HODGES_PIERCE
OUTS = ["plunge", "pitch"]


@pytest.fixture(scope="module")
def flap_model():
    return typical_section(flap=True)


def _exact_static(model, speed):
    q0 = section_gaf(np.array([0.0]), S.b, S.a, S.flap_c)[0].real
    qbar = 0.5 * S.rho * speed**2
    return np.linalg.solve(model.stiffness - qbar * q0[:2, :2], qbar * q0[:2, 2])


@pytest.mark.parametrize("speed_index", [0.5, 1.0, 1.5, 2.0])
def test_flap_section_static_gain_by_default(flap_model, speed_index):
    """0 Hz with no flag: within 0.5 % of the static aeroelastic solution (measured 0.09-0.17 %
    in plunge, 0.28-0.36 % in pitch). The paper's pure form is asked for explicitly because
    its 39-42 % error in plunge is what the correction is measured against."""
    u = speed_index * S.b * S.omega_theta
    exact = _exact_static(flap_model, u)
    h0 = rom_response(build_rom(flap_model, S.rho, u, interpolation="smooth"), "flap", [1e-4], OUTS)[0]
    assert np.max(np.abs(h0 / exact - 1)) < 0.005
    pure = build_rom(flap_model, S.rho, u, interpolation="smooth", static_correction=False)
    assert np.abs(rom_response(pure, "flap", [1e-4], OUTS)[0][0] / exact[0] - 1) > 0.3


@pytest.mark.parametrize("speed_index", [1.5, 2.0])
def test_flap_section_resonances_near_flutter_no_worse(flap_model, speed_index):
    """Near flutter the p-transform's own mismatch at the resonances grows (pure form 7.7 % and
    26 % of the peak at 1.5 and 2.0); the correction does not add to it anywhere (measured
    2.5 % and 17.5 %: the 2 % of the lower speeds is not reached there, docs/static_correction.md).
    The pure form is asked for explicitly: it is the reference of this comparison."""
    u = speed_index * S.b * S.omega_theta
    pure = build_rom(flap_model, S.rho, u, interpolation="smooth", static_correction=False)
    rom = build_rom(flap_model, S.rho, u, interpolation="smooth")
    w = np.array([r.imag for r in pure.roots if r.imag > 0])
    band = np.geomspace(0.005, 2.0, 300) * S.omega_theta
    peak = np.max(np.abs(direct_outputs(flap_model, S.rho, u, "flap", band, OUTS, "smooth")), axis=0)
    h_dir = direct_outputs(flap_model, S.rho, u, "flap", w, OUTS, "smooth")
    err = np.max(np.abs(rom_response(rom, "flap", w, OUTS) - h_dir) / peak)
    err_pure = np.max(np.abs(rom_response(pure, "flap", w, OUTS) - h_dir) / peak)
    assert err < err_pure


@pytest.mark.parametrize("speed_index", [0.5, 1.0])
def test_flap_section_static_gain_and_band(flap_model, speed_index):
    """The corrected ROM (the default) against the paper's pure form, asked for explicitly
    (``static_correction=False``) because the test compares the two: same roots, and at the
    resonances within 2 % of each output's peak."""
    u = speed_index * S.b * S.omega_theta
    plain = build_rom(flap_model, S.rho, u, interpolation="smooth", static_correction=False)
    rom = build_rom(flap_model, S.rho, u, interpolation="smooth")
    exact = _exact_static(flap_model, u)

    # 0 Hz: within 0.5 % of the static aeroelastic solution (plain ROM: 39-42 % off in plunge)
    h0 = rom_response(rom, "flap", [1e-4], OUTS)[0]
    assert np.max(np.abs(h0 / exact - 1)) < 0.005
    assert np.abs(rom_response(plain, "flap", [1e-4], OUTS)[0][0] / exact[0] - 1) > 0.3

    # the aeroelastic eigenvalues are still the p-k roots; the filter poles are extra
    eig = np.linalg.eigvals(rom.A)
    n = plain.n_states
    assert np.allclose(
        np.sort_complex(np.linalg.eigvals(rom.A[:n, :n])), np.sort_complex(plain.eigenvalues())
    )
    assert len(rom.filter_states) == 2 and rom.n_states == n + 2
    for r in plain.roots:
        assert np.min(np.abs(eig - r)) < 1e-9 * abs(r)
    assert np.array_equal(rom.elastic_states, plain.elastic_states)
    assert np.array_equal(rom.roots, plain.roots) and np.array_equal(rom.A[:n, :n], plain.A)

    # band 0.005-2 omega_theta: largest error within 5 % of each output's peak; at the lightly
    # damped resonances within 2 % (measured 1.1-1.3 %; the plain ROM: 3.2 % in pitch at 1.0)
    roots = [r for r in plain.roots if r.imag > 0 and -r.real / abs(r) < 0.1]
    band = np.unique(np.concatenate([np.geomspace(0.005, 2.0, 300) * S.omega_theta, [r.imag for r in roots]]))
    h_dir = direct_outputs(flap_model, S.rho, u, "flap", band, OUTS, "smooth")
    peak = np.max(np.abs(h_dir), axis=0)
    err = np.abs(rom_response(rom, "flap", band, OUTS) - h_dir) / peak
    assert np.max(err) < 0.05
    at_res = err[np.searchsorted(band, [r.imag for r in roots])]
    assert len(roots) == 2
    assert np.max(at_res) < 0.02
    # station accelerations stay consistent with the states: zero at 0 Hz, as the exact solution
    acc = [o for o in rom.output_names if o.endswith("_acc_Z")]
    low = rom_response(rom, "flap", [0.0], acc)[0]
    near = rom_response(rom, "flap", [0.3 * S.omega_theta], acc)[0]
    assert np.max(np.abs(low)) < 1e-9 * np.max(np.abs(near))
    # without the force refit the filter alone leaves them untouched
    filt = correct_static(flap_model, Aerodynamics(flap_model, "smooth"), S.rho, u, plain, refit_force=False)
    w = band[::30]
    assert np.allclose(rom_response(filt, "flap", w, acc), rom_response(plain, "flap", w, acc))


def test_constant_feedthrough_is_exact_at_0hz_but_spoils_resonances(flap_model):
    """Why the filter: the same correction as a constant D is exact at 0 Hz but adds its full
    size at the resonances (measured at U = b omega_theta: plunge 11.5 % of its peak; through
    the filter alone 2.2 %)."""
    u = S.b * S.omega_theta
    plain = build_rom(flap_model, S.rho, u, interpolation="smooth", static_correction=False)  # to correct
    aero = Aerodynamics(flap_model, "smooth")
    rom = correct_static(flap_model, aero, S.rho, u, plain, refit_force=False)
    delta = rom.C[:2, rom.filter_states[0]]
    w = np.array([r.imag for r in plain.roots])
    h_dir = direct_outputs(flap_model, S.rho, u, "flap", w, OUTS, "smooth")
    band = np.geomspace(0.005, 2.0, 200) * S.omega_theta
    peak = np.max(np.abs(direct_outputs(flap_model, S.rho, u, "flap", band, OUTS, "smooth")), axis=0)
    const = rom_response(plain, "flap", w, OUTS) + delta
    filt = rom_response(rom, "flap", w, OUTS)
    assert np.max(np.abs(const - h_dir) / peak) > 0.08
    assert np.max(np.abs(filt - h_dir) / peak) < 0.025


def test_inertia_relieved_static_solution_free_free():
    """Free-free strip aircraft: with mass-orthogonal modes the inertia-relieved solution is
    (kappa_EE - qbar Re Q_EE(0))^-1 f_E (rigid accelerations decouple); and the corrected
    body-axis ROM keeps its rigid/elastic bookkeeping: the rigid rows are unchanged and the
    quasi-steady split still holds (docs/method.md §7)."""
    m = strip_aircraft("symmetric")
    rho, u = 1.225, 60.0
    aero = Aerodynamics(m)
    el = m.elastic_indices
    assert np.max(np.abs(m.mass[np.ix_(m.rigid_indices, el)])) < 1e-9 * np.max(np.abs(m.mass))
    qbar = 0.5 * rho * u**2
    f0 = qbar * aero.control.lowk.R0[el, 0]
    ref = np.linalg.solve(m.stiffness[np.ix_(el, el)] - qbar * aero.motion.lowk.R0[np.ix_(el, el)], f0)
    assert np.allclose(static_solution(m, aero, rho, u)[:, 0], ref, rtol=1e-10, atol=1e-14)

    plain = build_rom(m, rho, u, axes="body", static_correction=False)  # the form it corrects
    rom = correct_static(m, aero, rho, u, plain)
    a, b = dynamic_increments(plain), dynamic_increments(rom)
    assert np.allclose(a.A_QS, b.A_QS)
    r, s = b.r_idx, b.s_idx
    assert np.array_equal(rom.B[np.ix_(r, s)], plain.B[np.ix_(r, s)])
    # elastic states quasi-static, filter states at their static value: no rigid increment
    z_r = np.linspace(0.1, 0.4, r.size)
    d_s = np.linspace(0.01, 0.02, s.size)
    z = np.zeros(rom.n_states)
    z[r] = z_r
    z[b.d_idx] = b.quasi_static_elastic(rom.A, rom.B, z_r, d_s)
    for i in rom.filter_states:  # a filter state's static value is its input
        z[i] = d_s[list(s).index(rom.input_names.index(rom.state_names[i].removesuffix("_static_filter")))]
    delta = np.zeros(len(rom.input_names))
    delta[s] = d_s
    inc = b.dGA @ z + b.dGB @ delta
    assert np.max(np.abs(inc[r])) < 1e-9 * np.max(np.abs(rom.A[r] @ z))
    assert all(rom.state_names[i].endswith("_static_filter") for i in rom.filter_states)
    assert not set(rom.filter_states) & (set(rom.rigid_states) | set(rom.elastic_states))


def test_bad_corner_ratio(flap_model):
    rom = build_rom(flap_model, S.rho, 0.5 * S.b * S.omega_theta, static_correction=False)
    with pytest.raises(ValueError, match="corner_ratio"):
        correct_static(flap_model, Aerodynamics(flap_model), S.rho, 0.5 * S.b * S.omega_theta, rom, 1.5)


def test_flex737_resonances_keep_their_accuracy():
    """flex737 (body axes, Mach 0.6, 20,000 ft), elevator to pilot and CG Z acceleration: at the
    lightly damped resonances the elevator excites, the corrected ROM stays within 5 % of each
    output's peak (measured 0.05-0.50 % pilot, 0.96-4.77 % CG; plain 0.05-0.49 %, 1.59-4.73 %)."""
    from pathlib import Path

    from aeroelastic_jsbsim import load_model

    m = load_model(Path(__file__).resolve().parents[1] / "aircraft/flex737/flex737_M060.npz")
    rho, u = 0.0012673, 622.14
    plain = build_rom(m, rho, u, axes="body", static_correction=False)  # the comparison's reference
    rom = build_rom(m, rho, u, axes="body")
    outs = ["pilot_acc_Z", "cg_acc_Z"]
    band = 2 * np.pi * np.geomspace(0.05, 25.0, 150)
    peak = np.max(np.abs(direct_outputs(m, rho, u, "elevator", band, outs, "linear")), axis=0)
    hz = np.array([5.926, 8.319, 10.744, 14.847, 17.716, 20.473])  # the excited resonances
    w = np.array([r.imag for r in plain.roots if np.min(np.abs(r.imag / 2 / np.pi - hz)) < 5e-3])
    assert w.size == hz.size
    h_dir = direct_outputs(m, rho, u, "elevator", w, outs, "linear")
    err = np.abs(rom_response(rom, "elevator", w, outs) - h_dir) / peak
    err_plain = np.abs(rom_response(plain, "elevator", w, outs) - h_dir) / peak
    assert np.max(err) < 0.05
    assert np.max(err - err_plain) < 0.002
    # the elastic quasi-static deflection is the inertia-relieved solution
    from aeroelastic_jsbsim.method.static_correction import rom_static_response

    exact = static_solution(m, Aerodynamics(m), rho, u)[:, 0]
    zE = rom_static_response(plain)[:, 0]
    assert np.max(np.abs(zE - exact)) > 0.05 * np.max(np.abs(exact))  # the plain ROM is off
    e, j = rom.elastic_states, rom.input_names.index("elevator")
    rows = [i for i, o in enumerate(rom.output_names) if "_acc_" not in o]
    z_e = -np.linalg.solve(rom.A[np.ix_(e, e)], rom.B[e, j])  # rigid states held at zero
    x_f = rom.filter_states[rom.state_names[rom.filter_states[0] :].index("elevator_static_filter")]
    y = rom.C[np.ix_(rows, e)] @ z_e + rom.C[rows, x_f] * 1.0  # filter state at its input
    assert np.allclose(y, exact, rtol=1e-8, atol=1e-10 * np.max(np.abs(exact)))


def test_load_rows_carry_the_static_correction():
    """The monitor loads' rows take the static correction's displacement (gusts.loads.root_load_rows).

    Truth: the static aeroelastic solution of flex737's elastic modes held clamped (the rigid
    modes removed), e = (kappa - qbar Re Q(0))^-1 qbar Re Qc(0), and its loads
    qbar (Re Q_L(0) e + Re Q_Lc(0)), all from the table's k -> 0 limit. At 0 Hz the corrected
    ROM's elastic coordinates are exact and its loads within 2 % of the largest load (measured
    1.7 %; the pure form 3.1 %): what is left is the ROM's own deflection loaded by each root's
    first-order fit instead of Q_L(0)."""
    from pathlib import Path

    from aeroelastic_jsbsim import load_model
    from aeroelastic_jsbsim.gusts.loads import add_load_outputs, load_output_names
    from aeroelastic_jsbsim.method.aero import GafTable

    m0 = load_model(Path(__file__).resolve().parents[1] / "aircraft/flex737/flex737_M060.npz").fine_model()
    el = m0.elastic_indices
    ee = np.ix_(el, el)
    m = m0.replace(
        mass=m0.mass[ee],
        stiffness=m0.stiffness[ee],
        damping=None if m0.damping is None else m0.damping[ee],
        gaf=m0.gaf[:, el][:, :, el],
        mode_labels=tuple(m0.mode_labels[i] for i in el),
        control_gaf=m0.control_gaf[:, el],
        control_mass=None if m0.control_mass is None else m0.control_mass[el],
        gust_gaf=m0.gust_gaf[:, el],
        station_modes=m0.station_modes[:, :, el],
        fine_k=None,
        fine_gaf=None,
        fine_control_gaf=None,
        fine_gust_gaf=None,
        gust_zone_names=(),
        gust_zone_x=None,
        gust_zone_gaf=None,
        monitor_inertia=m0.monitor_inertia[:, :, el],
        monitor_gaf=m0.monitor_gaf[..., el],
        monitor_gust_zone_gaf=None,
        real_root_k=None,
        station_rotations=None if m0.station_rotations is None else m0.station_rotations[:, :, el],
    )
    assert m.rigid_indices.size == 0
    rho, u = 0.0012673, 622.14
    qbar = 0.5 * rho * u * u
    nl = 3 * m.n_monitors
    j = m.control_names.index("elevator")
    r0 = GafTable(m.k, m.gaf).lowk.R0
    rc = GafTable(m.k, m.control_gaf).lowk.R0[:, j]
    rl = GafTable(m.load_k, m.monitor_gaf.reshape(m.n_load_k, nl, m.n_modes)).lowk.R0
    rlc = GafTable(m.load_k, m.monitor_control_gaf.reshape(m.n_load_k, nl, -1)).lowk.R0[:, j]
    e = np.linalg.solve(m.stiffness - qbar * r0, qbar * rc)
    loads = qbar * (rl @ e + rlc)
    names = load_output_names(m)
    err = {}
    for sc in (False, True):  # the pure form asked for: it is the comparison's reference
        rom = add_load_outputs(build_rom(m, rho, u, axes="mfp", static_correction=sc), m)
        h = rom.frequency_response("elevator", [1e-5], [*m.mode_labels, *names])[0]
        err[sc] = (
            np.max(np.abs(h[: m.n_modes] - e)) / np.max(np.abs(e)),
            np.max(np.abs(h[m.n_modes :] - loads)) / np.max(np.abs(loads)),
        )
    assert err[True][0] < 1e-6 and err[False][0] > 0.01
    assert err[True][1] < 0.02 and err[True][1] < 0.7 * err[False][1]


def test_refit_on_reduced_rows_equals_the_refit_on_every_row(monkeypatch):
    """The force refit's least squares on each output's thin-QR factor gives the least squares on
    every row (frequency x output, real and imaginary parts) to round-off: flex737's simulation
    ROM (body axes, one generalized-force gust input per mode: 29 static inputs). With QR
    replaced by (I, the rows themselves) the code solves the least squares on every row."""
    from pathlib import Path

    from aeroelastic_jsbsim import load_model
    from aeroelastic_jsbsim.gusts.response import force_input_model

    m = force_input_model(
        load_model(Path(__file__).resolve().parents[1] / "aircraft/flex737/flex737_M060.npz")
    )
    rho, u = 0.0012673, 622.14
    plain = build_rom(m, rho, u, axes="body", static_correction=False)
    aero = Aerodynamics(m)
    reduced = correct_static(m, aero, rho, u, plain)

    def every_row(a):
        eye = np.broadcast_to(np.eye(a.shape[-2]), (*a.shape[:-2], a.shape[-2], a.shape[-2]))
        return eye, a

    monkeypatch.setattr(np.linalg, "qr", every_row)
    full = correct_static(m, aero, rho, u, plain)
    assert not np.allclose(full.B[: plain.B.shape[0]], plain.B)  # the refit is active: it moved B
    for key in ("B", "C", "D", "B_hat"):
        a, b = getattr(full, key), getattr(reduced, key)
        assert np.max(np.abs(a - b)) <= 1e-13 * np.max(np.abs(a)), key
    assert np.array_equal(full.A, reduced.A)


def test_refit_resolvents_in_chunks_are_the_batch(monkeypatch):
    """The force refit's resolvents solved a frequency at a time give the all-at-once batch bit for
    bit (flex737, body axes: 53 states, every frequency in one batch by default)."""
    from pathlib import Path

    from aeroelastic_jsbsim import load_model
    from aeroelastic_jsbsim.method import static_correction as sc

    m = load_model(Path(__file__).resolve().parents[1] / "aircraft/flex737/flex737_M060.npz")
    rho, u = 0.0012673, 622.14
    plain = build_rom(m, rho, u, axes="body", static_correction=False)
    batch = correct_static(m, Aerodynamics(m), rho, u, plain)
    monkeypatch.setattr(sc, "RESOLVENT_CHUNK_BYTES", 1.0)  # one frequency per solve
    single = correct_static(m, Aerodynamics(m), rho, u, plain)
    for key in ("A", "B", "C", "D", "B_hat"):
        assert np.array_equal(getattr(batch, key), getattr(single, key)), key
