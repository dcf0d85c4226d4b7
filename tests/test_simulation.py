"""Flexible flex737 in JSBSim: loading, trim preserved, station loads, linearization, CSV safety.

Physical expectations (not values the code produced before): the increments vanish at trim
(docs/method.md §7) so trim and hands-off flight equal the rigid aircraft's; the specific
force at the CG in level flight is JSBSim's own Nz; elastic roots of the coupled
linearization equal the ROM's (the increments carry the ROM's elastic dynamics).
"""

import shutil
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, load_aircraft_dir
from aeroelastic_jsbsim.cli import main
from aeroelastic_jsbsim.coupling.checks import (
    integration_fidelity,
    jsbsim_fd_rigid,
    jsbsim_linear_rigid,
    linearize_coupled,
)
from aeroelastic_jsbsim.coupling.disturbances import InputSignal, parse_input
from aeroelastic_jsbsim.coupling.logs import CsvLog
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

AC = Path(__file__).resolve().parent.parent / "aircraft" / "flex737"


@pytest.fixture(scope="module")
def cfg():
    return load_aircraft_dir(AC)


def _sim(cfg, tmp_path, **kw):
    trim = {k: kw.pop(k) for k in ("bank_deg",) if k in kw}
    sim = FlexibleSimulation(cfg, output_dir=tmp_path, **kw)
    res = sim.trim(20000.0, mach=0.65, **trim)
    return sim, res


def test_aircraft_folder_errors(tmp_path):
    with pytest.raises(AircraftConfigError, match="does not exist"):
        load_aircraft_dir(tmp_path / "nope")
    bad = tmp_path / "bad"
    bad.mkdir()
    shutil.copy(AC / "flex737.toml", bad)
    with pytest.raises(AircraftConfigError, match="not found"):
        load_aircraft_dir(bad)
    assert main(["maneuver", str(bad)]) == 2


def test_inputs():
    d = InputSignal("elevator", "doublet", 2.0, start_s=1.0, period_s=4.0, ramp_s=0.0)
    t = np.arange(0.0, 8.0, 1e-3)
    v = np.array([d.value_deg(x) for x in t])
    assert v.max() == 2.0 and v.min() == -2.0 and abs(v.sum() * 1e-3) < 1e-2  # zero mean doublet
    assert d.value_deg(0.5) == 0.0 and d.value_deg(2.0) == 2.0 and d.value_deg(4.0) == -2.0
    s = parse_input("aileron-step:amplitude_deg=-1,start_s=0.5")
    assert (s.channel, s.kind, s.amplitude_deg, s.start_s) == ("aileron", "step", -1.0, 0.5)
    with pytest.raises(ValueError, match="canard"):
        parse_input("canard-doublet", channels=["elevator", "aileron", "rudder"])
    with pytest.raises(ValueError, match="KIND"):
        parse_input("elevator-wiggle")
    assert parse_input("canard-step").channel == "canard"  # checked against the aircraft later


def test_csv_partial_never_looks_complete(tmp_path):
    log = CsvLog(tmp_path / "a.csv", ["time_s", "x_ft"])
    log.row([0.0, 1.0])
    log.fail("diverged")
    assert not (tmp_path / "a.csv").exists()
    (partial,) = tmp_path.glob("a.csv.*.partial")  # NAME.PID-RANDOM.partial (outputs.temp_path)
    assert partial.read_text().endswith("# FAILED: diverged\n")
    log = CsvLog(tmp_path / "b.csv", ["time_s"])
    log.row([0.0])
    assert log.finish().read_text() == "time_s\n0\n"


def test_trim_preserved_and_hands_off(cfg, tmp_path):
    """Same trim with and without the flexible model; 60 s hands-off within 1 ft, 0.01 deg."""
    rig, r0 = _sim(cfg, tmp_path, rigid=True, publish_every=0)
    flx, r1 = _sim(cfg, tmp_path, publish_every=0)
    for k in ("alpha_rad", "elevator_rad", "throttle_norm", "pitch_trim_norm"):
        assert getattr(r0, k) == getattr(r1, k)
    for _ in range(60 * 120):
        rig.step()
        flx.step()
    dh = abs(rig.link.get("position/h-sl-ft") - flx.link.get("position/h-sl-ft"))
    dth = abs(rig.link.get("attitude/theta-deg") - flx.link.get("attitude/theta-deg"))
    print(f"\n60 s hands-off: |dh| = {dh:.2e} ft, |dtheta| = {dth:.2e} deg")
    assert dh < 1.0 and dth < 0.01
    rig.close()
    flx.close()


def test_station_load_factor_at_trim(cfg, tmp_path):
    """Level flight: n_z at the CG station equals JSBSim's Nz (specific force / g)."""
    sim, _ = _sim(cfg, tmp_path)
    i = list(cfg.stations_in).index("cg")
    assert sim.station_nz[i] == pytest.approx(sim.link.get("accelerations/Nz"), abs=1e-6)
    assert sim.link.get("aeroelastic/cg/nz-g") == pytest.approx(sim.station_nz[i])
    sim.close()


def test_linearization_level_and_turn(cfg, tmp_path):
    """Elastic roots of the coupled linearization within 1 % / 0.01 of the ROM's; the
    finite-difference rigid part equals JSBSim's FGLinearization in level flight."""
    sim, _ = _sim(cfg, tmp_path)
    _, a8_lin = jsbsim_linear_rigid(sim)
    a8_fd = jsbsim_fd_rigid(sim)
    e_lin = np.sort_complex(np.linalg.eigvals(a8_lin))
    e_fd = np.sort_complex(np.linalg.eigvals(a8_fd))
    np.testing.assert_allclose(e_fd, e_lin, atol=1e-4)
    for bank in (0.0, 30.0):
        s2, _ = _sim(cfg, tmp_path, bank_deg=bank)
        out = linearize_coupled(s2)
        print(
            f"\nbank {bank}: max df/f {out.max_frequency_error:.2e}, dzeta {out.max_damping_ratio_error:.2e}"
        )
        assert len(out.elastic_matches) == 20
        assert out.max_frequency_error < 0.01 and out.max_damping_ratio_error < 0.01
        js = out.to_json()
        assert js["max_frequency_error"] == out.max_frequency_error and len(js["elastic_matches"]) == 20
        s2.close()
    sim.close()


def test_maneuver_cli(tmp_path):
    csv = tmp_path / "m.csv"
    rc = main(
        [
            "maneuver",
            str(AC),
            "--duration-s",
            "4",
            "--input",
            "elevator-pulse:amplitude_deg=1,start_s=1",
            "-o",
            str(csv),
            "--jsbsim-output-dir",
            str(tmp_path),
        ]
    )
    assert rc == 0 and csv.is_file() and not list(tmp_path.glob("m.csv*.partial"))
    head = csv.read_text().splitlines()[0].split(",")
    assert head[0] == "time_s" and "nz_pilot_g" in head


@pytest.mark.parametrize("bank", [0.0, 30.0])
def test_integration_fidelity(cfg, tmp_path, bank):
    """Five lowest elastic modes as the coupled loop produces them at 120 Hz (ERA of its free
    response inside JSBSim, not the ROM's matrices) within 1 % / 0.005 of the ROM's roots."""
    sim, _ = _sim(cfg, tmp_path, bank_deg=bank, publish_every=0)
    q0 = sim.link.get("velocities/q-rad_sec")
    out = integration_fidelity(sim)
    for m in out.modes:
        print(
            f"\n{m.rom_frequency_hz:.4f} Hz zeta {m.rom_damping_ratio:.4f} -> "
            f"{m.simulated_frequency_hz:.4f} Hz zeta {m.simulated_damping_ratio:.4f}"
        )
    assert len(out.modes) == 5 and out.modes[0].rom_frequency_hz > 2.0
    assert out.max_frequency_error < 0.01 and out.max_damping_ratio_error < 0.005
    # the identification is a property of the loop, not of the fit: other amplitude, length
    other = integration_fidelity(sim, amplitude=1e-2, duration_s=3.0, seed=3)
    for a, b in zip(out.modes, other.modes, strict=True):
        assert b.simulated_frequency_hz == pytest.approx(a.simulated_frequency_hz, rel=1e-4)
        assert b.simulated_damping_ratio == pytest.approx(a.simulated_damping_ratio, abs=1e-4)
    # JSBSim is back at the trim point afterwards
    assert sim.link.get("velocities/q-rad_sec") == pytest.approx(q0, abs=1e-9)
    sim.close()


def test_recorded_frames_equal_the_per_frame_evaluation(cfg, tmp_path):
    """The published vector a log evaluates for a chunk of recorded frames (one stacked
    product after them, FlexibleSimulation.record_frames) is, bit for bit, the one the frame
    evaluates every frame (evaluate_every=1): with a fed gust, its direct loads, an input and
    the ROM schedule switching during the run."""
    from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField

    sim = FlexibleSimulation(cfg, output_dir=tmp_path, evaluate_every=1, publish_every=0, loads=True)
    sim.trim(20000.0, mach=0.65)
    sim.set_inputs([InputSignal("elevator", "step", amplitude_deg=-4.0, start_s=0.05)])
    u = sim.trim_point.vtrue_fps
    sim.set_gust_field({"w": OneMinusCosineField(80.0, 25.0, front_ft=0.1 * u)})
    sim.record_frames(50)
    per_frame, recorded, times = [], [], []
    for k in range(300):
        sim.step()
        per_frame.append(sim.published.copy())
        times.append(sim.time_s)
        if k % 50 == 49:
            pub, t = sim.take_recorded()
            recorded.append(pub)
            np.testing.assert_array_equal(t, times[-50:])
    assert sim.schedule.builds >= 1  # a ROM switch happened within a chunk
    np.testing.assert_array_equal(np.vstack(recorded), np.array(per_frame))
    assert np.abs(np.array(per_frame)[:, -60:]).max() > 0  # the loads are there
    sim.close()


def test_divergence_found_at_the_same_frame_per_chunk(cfg, tmp_path):
    """A case's divergence is reported at the frame the per-frame check finds (the log checks
    its chunk of recorded frames; the simulation checks every evaluate_every frames)."""
    from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, run_on, trimmed_simulation
    from aeroelastic_jsbsim.coupling.simulation import SimulationDiverged

    case = ManeuverCase(
        str(AC),
        altitude_ft=20000.0,
        mach=0.65,
        duration_s=1.5,
        inputs=[InputSignal("elevator", "step", amplitude_deg=2.0, start_s=0.2)],
        divergence_bound=1e-5,
        output_dir=str(tmp_path),
        csv=str(tmp_path / "x.csv"),
    )
    sim, _ = trimmed_simulation(case)
    with pytest.raises(SimulationDiverged) as chunked:
        run_on(sim, case)
    sim.close()
    sim = FlexibleSimulation(
        cfg, output_dir=tmp_path, evaluate_every=1, publish_every=0, divergence_bound=1e-5
    )
    sim.trim(20000.0, mach=0.65)
    sim.set_inputs(case.inputs)
    with pytest.raises(SimulationDiverged) as per_frame:
        while sim.time_s < 1.5:
            sim.step()
    sim.close()
    assert str(chunked.value) == str(per_frame.value)
    partial = next(tmp_path.glob("x.csv*.partial")).read_text().splitlines()
    t_fail = float(str(chunked.value).rsplit("t = ", 1)[1].split()[0])
    # the rows up to the frame before it, then the FAILED line
    assert abs(float(partial[-2].split(",")[0]) - (t_fail - sim.link.dt_s)) < 1e-3
