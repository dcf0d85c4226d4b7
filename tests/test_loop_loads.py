"""Section loads in the coupled JSBSim loop (loop_loads.py) on flex737."""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, load_aircraft_dir
from aeroelastic_jsbsim.coupling.logs import history_columns
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
from aeroelastic_jsbsim.gusts.response import (
    GustCase,
    convolution_gust_response,
    force_input_rom,
    gust_force_histories,
)

FLEX737 = "aircraft/flex737"
ROOT = "wing_root_right"


@pytest.fixture(scope="module")
def cfg():
    return load_aircraft_dir(FLEX737)


def _trimmed(cfg, **kw):
    sim = FlexibleSimulation(cfg, output_dir="/tmp", **kw)
    sim.trim(20000.0, mach=0.6)
    return sim


@pytest.mark.parametrize("rigid, expected", [(True, 590_454.0), (False, 551_703.0)])
def test_hands_off_trim_gives_the_1g_loads(cfg, rigid, expected):
    # 1 g wing-root bending of trim_loads at this trim (20,000 ft, Mach 0.6), the figures the
    # loads slice reported; the hand check of trimmed lift and outboard weights is in
    # docs/validation.md. A hands-off run must stay there: the increments vanish at trim.
    sim = _trimmed(cfg, rigid=rigid, loads=True, publish_every=1, evaluate_every=1)
    try:
        im = sim.monitor_names.index(ROOT)
        bend = []
        while sim.time_s < 1.0:
            sim.step()
            bend.append(sim.loads[im, 1])
        assert np.max(np.abs(np.array(bend) / expected - 1.0)) < 0.01
        # the JSBSim property carries the same value (published each frame)
        assert sim.link.get(f"aeroelastic/loads/{ROOT}/bending-lbft") == pytest.approx(bend[-1], rel=1e-9)
        # left and right roots of the symmetric aircraft carry the same bending
        assert sim.loads[sim.monitor_names.index("wing_root_left"), 1] == pytest.approx(bend[-1], rel=1e-6)
    finally:
        sim.close()


def test_load_columns_only_with_the_option(cfg):
    sim = _trimmed(cfg)
    try:
        plain, _ = history_columns(sim)
    finally:
        sim.close()
    sim = _trimmed(cfg, loads=True)
    try:
        cols, row = history_columns(sim)
        assert cols[: len(plain)] == plain
        assert cols[len(plain) :][:3] == [f"{ROOT}_shear_lbf", f"{ROOT}_bending_lbft", f"{ROOT}_torque_lbft"]
        assert len(row()) == len(cols)
    finally:
        sim.close()


def test_loads_reject_an_unknown_rigid_inertia(cfg):
    sim = FlexibleSimulation(cfg, output_dir="/tmp", loads=True, loads_rigid_inertia="nonsense")
    try:
        with pytest.raises(ValueError, match="rigid_inertia"):
            sim.trim(20000.0, mach=0.6)
    finally:
        sim.close()


def test_long_gust_bending_increment_against_the_linear_rom(cfg):
    # H = 350 ft 1-cosine gust fed on the force path: the loop's peak increment of wing-root
    # bending over the trim value against the linear mean-flight-path ROM's load output on the
    # same zone forces (the convolution path)
    # (loads.add_load_outputs), driven by the same gust; and the physical check: peak
    # increment / 1 g bending against the peak Delta n_z at the CG (issue: within 15 %).
    h, amp, start = 350.0, 10.0, 0.5
    sim = FlexibleSimulation(cfg, loads=True, evaluate_every=1, publish_every=0, output_dir="/tmp")
    try:
        sim.trim(20000.0, mach=0.6)
        u = sim.trim_point.vtrue_fps
        t0 = sim.time_s
        l0 = sim.loads.copy()
        sim.set_gust_field({"w": OneMinusCosineField(h, amp, u * start)})
        im = sim.monitor_names.index(ROOT)
        icg = list(cfg.stations_in).index("cg")
        d, nz = [], []
        while sim.time_s - t0 < 3.0:
            sim.step()
            d.append(sim.loads[im, 1] - l0[im, 1])
            nz.append(sim.station_nz[icg])
        model, rho = sim.model, sim._rho_trim
    finally:
        sim.close()
    case = GustCase(h, amp, 3.0, 0.002, start)
    forces = gust_force_histories(model, rho, u, case)
    lin = convolution_gust_response(
        model, force_input_rom(model, rho, u), forces, rho, u, (f"{ROOT}_bending_lbft",)
    )
    peak_lin = lin.y[:, 0].max()
    assert max(d) == pytest.approx(peak_lin, rel=0.10)
    ratio = max(d) / l0[im, 1]
    assert ratio == pytest.approx(max(nz) - 1.0, rel=0.15)


def test_loads_need_us_monitors_and_stations(cfg):
    import dataclasses

    bare = dataclasses.replace(cfg, stations_in={})
    with pytest.raises(AircraftConfigError, match="section loads"):
        FlexibleSimulation(bare, loads=True)


def test_maneuver_loads_on_a_model_without_monitors_is_one_line(tmp_path, capsys):
    import shutil
    from pathlib import Path

    from aeroelastic_jsbsim.cli import main
    from aeroelastic_jsbsim.model.modal import load_model

    ac = tmp_path / "nomon"  # flex737 with its monitor stations removed from every model file
    ac.mkdir()
    shutil.copy(Path(FLEX737) / "flex737.toml", ac)
    for f in Path(FLEX737).glob("*.npz"):
        m = load_model(f)
        fields = {k: None for k in ("monitor_points", "monitor_axes", "monitor_inertia", "monitor_gaf")}
        fields.update(monitor_control_gaf=None, monitor_gust_gaf=None, monitor_gust_zone_gaf=None)
        m.replace(monitor_names=(), **fields).save(ac / f.name)
    rc = main(["maneuver", str(ac), "--duration-s", "1", "--loads", "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "\n" not in err and "monitor stations" in err and "has 0" in err
