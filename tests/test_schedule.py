"""The ROM follows the flight (coupling/schedule.py): tolerance at every frame, p-k roots, Mach table."""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir, model_at_mach
from aeroelastic_jsbsim.coupling.disturbances import InputSignal
from aeroelastic_jsbsim.coupling.schedule import FlightCondition, ScheduleSettings, scheduled_rom
from aeroelastic_jsbsim.model.modal import ModelError, blend_mach, load_model

FLEX = "aircraft/flex737"


@pytest.fixture(scope="module")
def cfg():
    return load_aircraft_dir(FLEX)


def test_blend_mach_ends_and_refusal(cfg):
    m5, m6 = (load_model(cfg.models[i][1]) for i in (1, 2))
    b0 = blend_mach(m5, m6, 0.0)
    assert np.array_equal(b0.gaf, m5.gaf) and np.array_equal(b0.monitor_gaf, m5.monitor_gaf)
    b = blend_mach(m5, m6, 0.3)
    assert b.mach == pytest.approx(0.53)
    np.testing.assert_allclose(b.gaf, 0.7 * m5.gaf + 0.3 * m6.gaf, rtol=0, atol=1e-14)
    with pytest.raises(ModelError, match="stiffness"):
        blend_mach(m5, m6.replace(stiffness=m6.stiffness * 1.01), 0.5)
    with pytest.raises(ValueError, match="carry"):
        ScheduleSettings(carry="eta")


def test_scheduled_rom_roots_are_pk_roots_of_its_condition(cfg):
    """Every elastic eigenvalue lambda of the scheduled ROM's A (Mach 0.55, between two table
    models; 25,000 ft) is an eigenvalue of the body-axis system matrix A(omega) of the blended
    model at its own omega = Im lambda (the p-k condition, docs/method.md §4) to 1e-8."""
    from aeroelastic_jsbsim.method.aero import Aerodynamics
    from aeroelastic_jsbsim.method.body_axes import BodyAxisSystem

    rho, v = 1.0663e-3, 0.55 * 1016.1
    cond = FlightCondition(0.55, 0.5 * rho * v**2, rho, v)
    rom, model, note = scheduled_rom(cfg, cond)
    assert "blended between Mach 0.5 and 0.6" in note and model.mach == pytest.approx(0.55)
    assert model_at_mach(cfg, 0.2)[0].mach == 0.3  # beyond the table's end: the end model
    bs = BodyAxisSystem(model, Aerodynamics(model), rho, v)
    checked = 0
    for lam in np.linalg.eigvals(rom.A):
        if lam.imag / (2 * np.pi) < 0.5:
            continue
        ev = np.linalg.eigvals(bs.state_matrices(np.array([lam.imag]))[0])
        assert np.min(np.abs(ev - lam)) / abs(lam) < 1e-8
        checked += 1
    assert checked >= 15


def _dive(cfg, seconds, mach=0.55):
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    sim = FlexibleSimulation(cfg, evaluate_every=1, publish_every=0, output_dir="/tmp")
    try:
        sim.trim(altitude_ft=25000.0, mach=mach)
        sim.set_inputs([InputSignal("elevator", "step", amplitude_deg=2.0, start_s=1.0)])
        f = sim.link.fdm
        rows = []
        while sim.time_s < seconds - 1e-9:
            sim.step()
            c = sim.rom_condition
            rows.append([f["velocities/mach"], f["aero/qbar-psf"], c.mach, c.qbar_psf, sim.station_nz[0]])
        return np.array(rows), sim.schedule.switches, list(sim.warnings)
    finally:
        sim.close()


def test_schedule_keeps_every_frame_within_tolerance_reproducibly(cfg):
    """The dive of issue 17 for 12 s: the ROM switches, and at every frame the ROM in use is
    within 0.01 in Mach and 2 % in qbar of JSBSim's condition; a second run switches at the
    same frames and gives the same history (the build runs in a thread, the switch frame
    does not depend on it)."""
    h, sw, _ = _dive(cfg, 12.0)
    assert len(sw) >= 3
    assert np.max(np.abs(h[:, 0] - h[:, 2])) <= 0.01
    assert np.max(np.abs(h[:, 1] / h[:, 3] - 1.0)) <= 0.02
    assert h[-1, 3] > 1.05 * h[0, 3]  # the ROM's qbar followed the dive
    h2, sw2, _ = _dive(cfg, 12.0)
    assert [s.frame for s in sw2] == [s.frame for s in sw]
    assert np.array_equal(h, h2)


def test_leaving_the_mach_table_warns_once(cfg):
    h, _, warnings = _dive(cfg, 10.0, mach=0.775)
    assert h[:, 0].max() > 0.781
    assert sum("outside the model table" in w for w in warnings) == 1
