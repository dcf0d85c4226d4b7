"""Sensors on the structure, loops through JSBSim's FCS, the FCS's linear model (docs/ase.md)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, load_aircraft_dir
from aeroelastic_jsbsim.model.modal import ModelError, load_model

AIRCRAFT = "aircraft/flex737"


def test_station_rotations_validated():
    m = load_model(f"{AIRCRAFT}/flex737_M060.npz")
    assert m.station_rotations.shape == m.station_modes.shape
    with pytest.raises(ModelError, match="station_rotations"):
        m.replace(station_rotations=np.zeros((2, 3, m.n_modes)))


def test_gyro_refused_without_station_rotations():
    from aeroelastic_jsbsim.coupling.simulation import _sensors_and_loops

    cfg = load_aircraft_dir(AIRCRAFT)
    m = load_model(cfg.models[0][1]).replace(station_rotations=None)
    with pytest.raises(AircraftConfigError, match="'station_rotations'"):
        _sensors_and_loops(cfg, m, (), None, ())


def test_rotation_is_the_slope_of_the_fuselage_and_nose_up_reads_positive_q():
    """First principles: a rotation theta about the paper's +Y moves a point ahead (-X) of the
    node up (+Z): theta x r with r = (-1, 0, 0) is (0, 0, theta), nose-up. The stick model's
    nodal rotation equals -dZ/dX of the fuselage translations (Euler-Bernoulli beam), and the
    gyro on the body y axis reads +theta_dot (JSBSim's q is nose-up positive)."""
    from aeroelastic_jsbsim.aircraft.generator.build import station_motions, station_points
    from aeroelastic_jsbsim.aircraft.generator.geometry import build_geometry
    from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import read_jsbsim_aircraft
    from aeroelastic_jsbsim.aircraft.generator.modes import build_modes
    from aeroelastic_jsbsim.aircraft.generator.spec import load_spec
    from aeroelastic_jsbsim.aircraft.generator.structure import build_structure
    from aeroelastic_jsbsim.coupling.simulation import sensor_rows

    assert np.allclose(np.cross([0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]), [0.0, 0.0, 1.0])
    spec = load_spec(f"{AIRCRAFT}/spec.toml")
    jsb = read_jsbsim_aircraft(spec)
    geo = build_geometry(spec, jsb)
    st, _ = build_structure(spec, jsb, geo)
    ms = build_modes(st, jsb.cg_ft, spec.max_frequency_hz, spec.min_elastic_modes, spec.modal_damping_ratio)
    j = ms.labels.index("e04_sym_fuselage_vertical_1")
    nodes = np.asarray(st.fus_nodes)
    x = st.model.xyz[nodes, 0]
    order = np.argsort(x)
    nodes, x = nodes[order], x[order]
    z = ms.phi[6 * nodes + 2, j]
    ry = ms.phi[6 * nodes + 4, j]
    slope = np.gradient(z, x)
    inner = slice(2, -2)
    assert np.max(np.abs(ry[inner] + slope[inner])) < 0.15 * np.max(np.abs(ry))
    _, rot = station_motions(st, station_points(jsb, geo), ms.phi)
    cfg = load_aircraft_dir(AIRCRAFT)
    model = load_model(cfg.models[0][1])
    gyro = next(s for s in cfg.sensors if s.name == "fwd_pitch_gyro")
    labels = [model.mode_labels[i] for i in model.elastic_indices]
    d_names = [f"{lab}_rate" for lab in labels]
    ((_, row),) = sensor_rows([gyro], model, d_names, labels)
    i = model.station_names.index(gyro.station)
    k = labels.index("e04_sym_fuselage_vertical_1")
    assert row[k] == pytest.approx(model.station_rotations[i, 1, model.elastic_indices[k]])
    assert units.PAPER_TO_JSBSIM[1, 1] == 1.0
    assert abs(rot[i, 1, j]) == pytest.approx(abs(model.station_rotations[i, 1, j]), rel=1e-4)


@pytest.fixture(scope="module")
def runs():
    from aeroelastic_jsbsim.coupling.disturbances import InputSignal
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    cfg = load_aircraft_dir(AIRCRAFT)
    out = {}
    for rigid in (True, False):
        sim = FlexibleSimulation(cfg, rigid=rigid)
        sim.trim(altitude_ft=20000, kcas=280)
        sim.set_inputs(
            [
                InputSignal("elevator", "doublet", 1.0, 0.2, 0.5),
                InputSignal("rudder", "doublet", 1.0, 0.2, 0.5),
            ]
        )
        f = sim.link.fdm
        rows = []
        while sim.time_s < 1.5:
            sim.step()
            rows.append(
                [
                    f["aeroelastic/sensors/fwd_pitch_gyro"],
                    f["velocities/q-rad_sec"],
                    f["aeroelastic/sensors/fwd_pitch_gyro-elastic"],
                    f["aeroelastic/sensors/yaw_gyro"],
                    f["velocities/r-rad_sec"],
                    f["aeroelastic/sensors/yaw_gyro-elastic"],
                ]
            )
        out[rigid] = np.array(rows)
        sim.close()
    return out


def test_rigid_sensors_equal_jsbsim_rates(runs):
    r = runs[True]
    assert np.max(np.abs(r[:, 0] - r[:, 1])) < 1e-9
    assert np.max(np.abs(r[:, 3] - r[:, 4])) < 1e-9
    assert np.max(np.abs(r[:, 1])) > 1e-3


def test_flexible_sensor_is_rigid_plus_elastic_part(runs):
    r = runs[False]
    # the elastic part written after frame k is what JSBSim's FCS reads in frame k + 1
    assert np.max(np.abs(r[1:, 0] - r[1:, 1] - r[:-1, 2])) < 1e-12
    assert np.max(np.abs(r[1:, 3] - r[1:, 4] - r[:-1, 5])) < 1e-12
    assert np.max(np.abs(r[:, 2])) > 0.05 * np.max(np.abs(r[:, 1]))


def test_fcs_linear_model_matches_jsbsim_response():
    """The FCS's linear model (fcs_linear) in Tustin form at the frame dt against JSBSim's own
    run of the notched pitch SAS, opened at its break: injection -> elevator and sensor -> the
    return."""
    control = pytest.importorskip("control")
    import xml.etree.ElementTree as ET

    from aeroelastic_jsbsim.ase.fcs_linear import components, path_system
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
    from aeroelastic_jsbsim.jsbsim_io.fcs_patch import SENSOR_SYSTEM

    cfg = load_aircraft_dir(AIRCRAFT)
    loop = "pitch_sas_notch"
    sim = FlexibleSimulation(cfg, loops=[loop], open_loops=[loop])
    try:
        sim.trim(altitude_ft=20000, kcas=280)
        f = sim.link.fdm
        comps = components(ET.parse(sim.aircraft.xml_path).getroot(), lambda p: f[p], [SENSOR_SYSTEM])
        inject = f"aeroelastic/loops/{loop}/inject"
        fw = path_system(comps, [inject], ["fcs/elevator-pos-rad"])
        bk = path_system(comps, ["aeroelastic/sensors/fwd_pitch_gyro"], [sim.loop_returns[loop]])
        rng = np.random.default_rng(3)
        n = 240
        u = 0.02 * rng.standard_normal(n)
        e0 = f["fcs/elevator-pos-rad"]
        rec = []
        for k in range(n):
            f[inject] = u[k]
            sim.step()
            ret = f[sim.loop_returns[loop]]
            rec.append([f["fcs/elevator-pos-rad"] - e0, f["aeroelastic/sensors/fwd_pitch_gyro"], ret])
        rec = np.array(rec)
    finally:
        sim.close()
    dt = units.SEC_PER_FRAME_120HZ
    y_fw = control.forced_response(control.sample_system(fw, dt, "bilinear"), U=u).outputs
    y_bk = control.forced_response(control.sample_system(bk, dt, "bilinear"), U=rec[:, 1]).outputs
    assert np.max(np.abs(y_fw - rec[:, 0])) < 1e-9 * max(1.0, np.max(np.abs(rec[:, 0]))) + 1e-12
    assert np.max(np.abs(y_bk - rec[:, 2])) < 1e-9 * np.max(np.abs(rec[:, 2])) + 1e-12


def test_ase_cli_pitch_sas(capsys, tmp_path):
    """The broken pitch SAS: the frequency-response gain margin (python-control on frd) and the
    root-locus critical factor (eigenvalues) agree; a symmetric loop is limited by a symmetric
    mode; the rigid loop has more margin; the SAS damps the short period."""
    pytest.importorskip("control")
    import json

    from cli_helpers import run_cli

    png = tmp_path / "pitch.png"
    rc, out, err = run_cli(
        ["ase", AIRCRAFT, "--loop", "pitch_sas", "--kcas", "280", "--json", "--plot", png], capsys
    )
    assert rc == 0, err
    res = json.loads(out)
    for key in (
        "gain_margin_db",
        "phase_margin_deg",
        "critical_gain_factor",
        "critical_frequency_hz",
        "critical_mode",
    ):
        assert key in res and key in res["rigid"]
    assert res["frequency_response_gain_margin_db"] == pytest.approx(
        20 * np.log10(res["critical_gain_factor"]), abs=1e-3
    )
    assert "_sym_" in res["critical_mode"]
    assert res["rigid"]["critical_gain_factor"] > res["critical_gain_factor"]
    assert res["short_period_damping_ratio"] > res["short_period_damping_ratio_open"]
    assert png.stat().st_size > 10000


def test_ase_cli_refuses_unknown_loop(capsys):
    from cli_helpers import one_line_error, run_cli

    rc, _, err = run_cli(["ase", AIRCRAFT, "--loop", "nope"], capsys)
    one_line_error(rc, err, "nope")


def test_loop_gain_parsed_and_refused():
    from aeroelastic_jsbsim.campaigns.maneuvers import parse_loop_gains

    assert parse_loop_gains(["pitch_sas=1.1"]) == {"pitch_sas": 1.1}
    with pytest.raises(ValueError, match="NAME=FACTOR"):
        parse_loop_gains(["pitch_sas"])


def test_exported_coupled_model(tmp_path, capsys):
    """linearize -o: the exported model's eigenvalues are the coupled linearization's roots, and
    its frequency response at the forward gyro is the ase plant's (two evaluations: the ROM's
    frequency_response with the input-derivative columns, the ase plant's own solve)."""
    pytest.importorskip("control")
    from cli_helpers import run_cli

    from aeroelastic_jsbsim.ase.linear_model import coupled_linear_model
    from aeroelastic_jsbsim.ase.loop import coupled_plant
    from aeroelastic_jsbsim.coupling.checks import linearize_coupled
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
    from aeroelastic_jsbsim.method.statespace import load_rom

    out = tmp_path / "lin.npz"
    rc, _, err = run_cli(["linearize", AIRCRAFT, "--kcas", "280", "--json", "-o", out], capsys)
    assert rc == 0, err
    lin = load_rom(out)
    assert "sensor_fwd_pitch_gyro" in lin.output_names and "elevator_rate" in lin.input_names
    cfg = load_aircraft_dir(AIRCRAFT)
    sim = FlexibleSimulation(cfg)
    try:
        sim.trim(altitude_ft=20000, kcas=280)
        model = coupled_linear_model(sim)
        roots = linearize_coupled(sim).coupled_roots
        gyro = next(s for s in sim.sensors if s.name == "fwd_pitch_gyro")
        plant = coupled_plant(sim, "fcs/elevator-pos-rad", gyro, rigid=False)
    finally:
        sim.close()
    lam = np.linalg.eigvals(lin.A)
    dist = max(np.min(np.abs(lam - z)) / max(abs(z), 1e-3) for z in roots)
    assert dist < 1e-8
    w = 2 * np.pi * np.array([0.1, 1.0, 5.3, 12.0])
    h_rom = model.frequency_response("elevator", w, outputs=["sensor_fwd_pitch_gyro"]).reshape(-1)
    h_ase = plant.response(1j * w)
    assert np.max(np.abs(h_rom - h_ase) / np.abs(h_ase)) < 1e-8
    h_file = lin.frequency_response("elevator", w, outputs=["sensor_fwd_pitch_gyro"]).reshape(-1)
    assert np.max(np.abs(h_file - h_ase) / np.abs(h_ase)) < 1e-6  # another trim of the same point


def test_accelerometer_sensor_against_the_station_acceleration():
    """An accelerometer at the pilot station (z axis) against the package's own station
    specific force (F/m + w_dot x r + w x (w x r) from JSBSim's forces, plus the ROM's elastic
    part): JSBSim's <accelerometer> reads the previous frame's accelerations, so sensor[k]
    matches station[k-1]."""
    import dataclasses

    from aeroelastic_jsbsim.aircraft.config import SensorSpec
    from aeroelastic_jsbsim.coupling.disturbances import InputSignal
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    cfg = load_aircraft_dir(AIRCRAFT)
    acc = SensorSpec("pilot_acc", "accelerometer", "pilot", "z")
    cfg = dataclasses.replace(cfg, sensors=(*cfg.sensors, acc))
    ist = list(cfg.stations_in).index("pilot")
    for rigid, tol in ((True, 2e-3), (False, 0.02)):
        sim = FlexibleSimulation(cfg, rigid=rigid, evaluate_every=1)
        try:
            sim.trim(altitude_ft=20000, kcas=280)
            sim.set_inputs([InputSignal("elevator", "doublet", 1.0, 0.2, 0.5)])
            f = sim.link.fdm
            rows = []
            while sim.time_s < 1.5:
                sim.step()
                rows.append(
                    [f[acc.prop], f[f"{acc.prop}-rigid"], f[f"{acc.prop}-elastic"], sim.station_accel[ist, 2]]
                )
        finally:
            sim.close()
        r = np.array(rows)
        pert = np.max(np.abs(r[:, 3] - r[0, 3]))
        assert np.max(np.abs(r[1:, 0] - r[:-1, 3])) < tol * pert, rigid
        assert np.max(np.abs(r[1:, 0] - r[1:, 1] - r[:-1, 2])) < 1e-12


def test_maneuver_loop_gain(tmp_path, capsys):
    from cli_helpers import one_line_error, run_cli

    out = tmp_path / "m.csv"
    args = ["maneuver", AIRCRAFT, "--kcas", "280", "--duration-s", "1", "-o", out]
    rc, _, err = run_cli([*args, "--loop-gain", "pitch_sas=1.1"], capsys)
    assert rc == 0, err
    assert out.stat().st_size > 0
    rc, _, err = run_cli([*args, "--loop-gain", "nope=1.1"], capsys)
    one_line_error(rc, err, "nope")


@pytest.fixture(scope="module")
def pitch_sas_analysis():
    pytest.importorskip("control")
    from aeroelastic_jsbsim.ase.loop import analyse_loop
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    sim = FlexibleSimulation(load_aircraft_dir(AIRCRAFT), loops=["pitch_sas"], open_loops=["pitch_sas"])
    try:
        sim.trim(altitude_ft=20000, kcas=280)
        return analyse_loop(sim, "pitch_sas")
    finally:
        sim.close()


def _pitch_sas_sim(factor=1.0, open_loop=False):
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    sim = FlexibleSimulation(
        load_aircraft_dir(AIRCRAFT),
        loops=["pitch_sas"],
        open_loops=["pitch_sas"] if open_loop else [],
        loop_gains={"pitch_sas": factor},
    )
    sim.trim(altitude_ft=20000, kcas=280)
    return sim


def test_broken_loop_matches_a_sine_dwell_in_the_coupled_run(pitch_sas_analysis):
    """JSBSim's coupled run, the loop opened at its break, a sine at the critical frequency
    injected there: -returned/injected within 1 dB and 5 deg of ase's L(jw)."""
    res = pitch_sas_analysis
    f_hz = res.margins["flexible"]["critical_frequency_hz"]
    w = 2 * np.pi * f_hz
    sim = _pitch_sas_sim(open_loop=True)
    try:
        f = sim.link.fdm
        inj, ret = "aeroelastic/loops/pitch_sas/inject", sim.loop_returns["pitch_sas"]
        dt, t0, r0 = sim.link.dt_s, sim.time_s, f[ret]
        t, u, y = [], [], []
        while sim.time_s - t0 < 8.0:
            tk = sim.time_s + dt - t0
            f[inj] = 1e-3 * np.sin(w * tk)
            sim.step()
            t.append(tk)
            u.append(f[inj])
            y.append(f[ret] - r0)
    finally:
        sim.close()
    t, u, y = map(np.array, (t, u, y))
    m = t > 4.0
    basis = np.column_stack([np.sin(w * t[m]), np.cos(w * t[m]), np.ones(m.sum()), t[m]])
    cy, cu = (np.linalg.lstsq(basis, v[m], rcond=None)[0] for v in (y, u))
    measured = -complex(cy[0], cy[1]) / complex(cu[0], cu[1])
    L = res.response["flexible"]
    linear = np.interp(w, res.omega, L.real) + 1j * np.interp(w, res.omega, L.imag)
    assert abs(20 * np.log10(abs(measured / linear))) < 1.0
    assert abs(np.degrees(np.angle(measured / linear))) < 5.0


def test_critical_gain_found_in_the_coupled_run(pitch_sas_analysis):
    """The loop closed in JSBSim at 0.9 and 1.1 times ase's critical factor: after a pulse the
    oscillation at the critical frequency (band-passed +-25 %, log of its Hilbert envelope
    fitted from 2 s) decays at 0.9 and grows at 1.1."""
    import scipy.signal

    from aeroelastic_jsbsim.coupling.disturbances import InputSignal

    res = pitch_sas_analysis
    kc = res.margins["flexible"]["critical_gain_factor"]
    fc = res.margins["flexible"]["critical_frequency_hz"]
    slopes = []
    for factor in (0.9 * kc, 1.1 * kc):
        sim = _pitch_sas_sim(factor)
        try:
            sim.set_inputs([InputSignal("elevator", "pulse", 0.2, 0.5, duration_s=0.1, ramp_s=0.02)])
            x = []
            while sim.time_s < 8.0:
                sim.step()
                x.append(sim.link.fdm["aeroelastic/sensors/fwd_pitch_gyro"])
            dt = sim.link.dt_s
        finally:
            sim.close()
        sos = scipy.signal.butter(4, [0.75 * fc, 1.25 * fc], btype="band", fs=1 / dt, output="sos")
        env = np.abs(scipy.signal.hilbert(scipy.signal.sosfiltfilt(sos, np.array(x))))
        tt = dt * np.arange(1, env.size + 1)
        m = (tt > 2.0) & (tt < tt[-1] - 0.5)
        slopes.append(np.polyfit(tt[m], np.log(env[m]), 1)[0])
    assert slopes[0] < -0.05 and slopes[1] > 0.05, slopes


def test_generator_carries_sensors_and_loops(tmp_path):
    """The spec's [[sensors]] and [loops] are checked and written into the aircraft TOML as the
    aircraft loader reads them (the committed flex737.toml holds the same)."""
    from pathlib import Path

    from aeroelastic_jsbsim.aircraft.generator.build import _ase_lines
    from aeroelastic_jsbsim.aircraft.generator.spec import SpecError, load_spec

    spec = load_spec(f"{AIRCRAFT}/spec.toml")
    assert "\n".join(_ase_lines(spec)) in Path(f"{AIRCRAFT}/flex737.toml").read_text()
    cfg = load_aircraft_dir(AIRCRAFT)
    assert [s.name for s in cfg.sensors] == [t["name"] for t in spec.sensors]
    assert cfg.loops["yaw_damper"].reroute == {"velocities/r-aero-rad_sec": "yaw_gyro"}
    bad = tmp_path / "spec.toml"
    bad.write_text(
        Path(f"{AIRCRAFT}/spec.toml").read_text().replace('station = "pilot"', 'station = "nowhere"', 1)
    )
    with pytest.raises(SpecError, match="nowhere"):
        load_spec(bad)
