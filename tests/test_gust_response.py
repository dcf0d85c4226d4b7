"""The linear gust command: the ROM on the zones' gust forces, and the zone-input ROM (a test
reference, tests/zone_inputs.py), against the exact frequency-domain solution (docs/method.md §11-14)."""

import json

import numpy as np
import pytest
from zone_inputs import rom_gust_response, zoned_rom

from aeroelastic_jsbsim.cli import main
from aeroelastic_jsbsim.gusts import response as gr
from aeroelastic_jsbsim.gusts.loads import load_output_names
from aeroelastic_jsbsim.sources.examples import typical_section

RHO, V = 0.0012673, 622.0


@pytest.fixture(scope="module")
def zoned(flex737_coarse):
    _, m = flex737_coarse
    return m, zoned_rom(m, RHO, V)


def test_long_gust_rom_matches_the_exact_solution_at_the_cg_and_the_wing_root(zoned):
    m, rom = zoned
    case = gr.GustCase(350.0, 30.0, duration_s=3.0, dt_s=0.004)
    r = rom_gust_response(m, rom, case, V)
    e = gr.exact_gust_response(m, RHO, V, case)
    c = gr.compare(r, e)
    for name in ("cg_acc_Z", "wing_root_right_bending_lbft"):
        assert abs(c["peak_error"][name]) < 0.01, (name, c["peak_error"][name])
    # a long gust: quasi-static, the CG acceleration peaks near the gust's own peak (front + H/U at the CG)
    t_peak = e.time[np.argmax(e.output("cg_acc_Z"))]
    assert 0.5 + 350.0 / V < t_peak < 0.5 + 2 * 350.0 / V
    assert e.energy_above_table < 1e-6


def test_short_gust_convolution_rom_matches_the_exact_solution(flex737_coarse):
    """H = 30 ft: the gust's own forces by convolution, the motion-induced aerodynamics from the ROM."""
    _, m = flex737_coarse
    case = gr.GustCase(30.0, 30.0, duration_s=1.5, dt_s=0.002)
    rom = gr.force_input_rom(m, RHO, V)
    r = gr.convolution_gust_response(m, rom, gr.gust_force_histories(m, RHO, V, case), RHO, V)
    e = gr.exact_gust_response(m, RHO, V, case)
    c = gr.compare(r, e)
    for name in ("cg_acc_Z", "pilot_acc_Z", "right_wing_tip_acc_Z", "wing_root_right_bending_lbft"):
        assert abs(c["peak_error"][name]) < 0.05, (name, c["peak_error"][name])
    assert c["largest_error"]["e01_sym_wing_bending_1"] < 0.05


def test_exact_solution_is_converged_in_time_step_and_record(zoned):
    m, _ = zoned
    names = ("cg_acc_Z", "right_wing_tip_acc_Z", "wing_root_right_bending_lbft")
    base = gr.exact_gust_response(m, RHO, V, gr.GustCase(100.0, 30.0, 2.0, 0.004), record_s=60.0)
    fine = gr.exact_gust_response(m, RHO, V, gr.GustCase(100.0, 30.0, 2.0, 0.002), record_s=120.0)
    for name in names:
        a, b = base.output(name), fine.output(name)[::2]
        assert np.max(np.abs(a - b)) < 0.005 * np.max(np.abs(b)), name


def test_gust_command_json_and_bad_input(flex737_coarse, tmp_path, capsys):
    _, m = flex737_coarse
    path = tmp_path / "m.npz"
    m.save(path)
    args = [
        "gust",
        str(path),
        "--density",
        str(RHO),
        "--velocity",
        str(V),
        "--gradient",
        "200",
        "--amplitude",
        "20",
    ]
    assert main([*args, "--duration-s", "1.5", "--dt-s", "0.005", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"time_s", "outputs", "exact", "peak_error"} <= set(out)
    assert len(out["time_s"]) == 301 and out["time_s"][-1] == pytest.approx(1.5)
    for name in ("cg_acc_Z", "pilot_acc_Z", "e01_sym_wing_bending_1", "wing_root_right_bending_lbft"):
        assert len(out["outputs"][name]) == len(out["exact"][name]) == 301 and name in out["peak_error"]
    assert out["load_1g"]["wing_root_right_bending_lbft"] > 0 and out["method"] == "convolution"
    sym = (
        "cg_acc_Z",
        "pilot_acc_Z",
        "left_wing_tip_acc_Z",
        "e01_sym_wing_bending_1",
        "wing_mid_right_bending_lbft",
    )
    assert max(abs(out["peak_error"][n]) for n in sym) < 0.05
    # before the front reaches the nose (0.5 s) nothing moves (but for the padded record's wrap-around)
    assert max(abs(v) for v in out["exact"]["cg_acc_Z"][:90]) < 1e-3 * max(map(abs, out["exact"]["cg_acc_Z"]))
    assert max(abs(v) for v in out["outputs"]["cg_acc_Z"][:90]) < 1e-3 * max(
        map(abs, out["outputs"]["cg_acc_Z"])
    )
    assert main([*args[:-4], "--gradient", "-5", "--amplitude", "20"]) == 2
    err = capsys.readouterr().err
    assert "gradient" in err and err.count("\n") == 1
    plain = tmp_path / "plain.npz"
    typical_section(flap=True).save(plain)
    assert (
        main(
            [
                "gust",
                str(plain),
                "--density",
                "1.2",
                "--velocity",
                "40",
                "--gradient",
                "10",
                "--amplitude",
                "1",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "gust_zone_names" in err and err.count("\n") == 1


def test_load_rows_equal_force_summation_of_the_direct_solution_for_first_order_aerodynamics(flex737_coarse):
    """With the motion and load GAFs exactly first order in k every root's fit is exact at every
    frequency: the ROM's load rows (per-root projection, inertial sign, the steady-translation
    columns) must equal qbar Q_L e + omega^2 M_L e of the direct solution to round-off.

    The paper's pure form (``static_correction=False``): the bar is the round-off of the
    projection itself; the correction's least-squares refit adds terms of its own (2.7e-6 of
    the peak here)."""
    _, model = flex737_coarse
    m = model.fine_model()
    j = int(np.argmin(np.abs(m.k - 0.3)))
    kk = m.k[:, None, None]
    zero = [m.index_of(s) for s in ("f", "g", "h", "phi")]
    q0, q1 = m.gaf[j].real.copy(), m.gaf[j].imag / m.k[j]
    q0[:, zero] = 0.0
    nl = 3 * m.n_monitors
    ml = m.monitor_gaf.reshape(m.k.size, nl, m.n_modes)
    l0, l1 = ml[j].real.copy(), ml[j].imag / m.k[j]
    l0[:, zero] = 0.0
    first = m.replace(gaf=q0 + 1j * kk * q1, monitor_gaf=(l0 + 1j * kk * l1).reshape(m.monitor_gaf.shape))
    rom = gr.force_input_rom(first, RHO, V, interpolation="linear", static_correction=False)
    names = load_output_names(first)
    qbar = 0.5 * RHO * V**2
    w = np.array([2.0, 16.0, 40.0, 90.0])
    M_L = first.monitor_inertia.reshape(nl, first.n_modes)
    for mode in ("h", "theta", "e01_sym_wing_bending_1"):
        h_rom = rom.frequency_response(f"gust_force_{mode}", w, names)
        f = np.zeros(first.n_modes)
        f[first.index_of(mode)] = qbar  # a unit input is a generalized force qbar
        for i, om in enumerate(w):
            Q = q0 + 1j * (om * first.ref_length / V) * q1
            Z = -(om**2) * first.mass + 1j * om * first.damping + first.stiffness - qbar * Q
            e = np.linalg.solve(Z, f)
            QL = l0 + 1j * (om * first.ref_length / V) * l1
            ref = qbar * QL @ e + om**2 * M_L @ e
            assert np.max(np.abs(h_rom[i] - ref)) < 1e-8 * np.max(np.abs(ref)), (mode, om)
