"""The loop's short-gust loads against the exact solution, term by term (issue 18 item 9).

gusts/load_parts.py against the exact solution it splits, and the coupled loop on flex737 at
20,000 ft, Mach 0.6 (coupling/loop_loads.py run_load_terms) against the exact solution with
the loop's own rigid-body motion (docs/gusts.md, "The loop's short-gust loads against the
exact solution").
"""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.coupling.loop_loads import run_load_terms
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
from aeroelastic_jsbsim.gusts.load_parts import exact_load_parts, rigid_motion_from_states
from aeroelastic_jsbsim.gusts.response import GustCase, exact_gust_response
from aeroelastic_jsbsim.model.modal import load_model

FLEX737 = "aircraft/flex737"
ROOT = "wing_root_right_bending_lbft"
TAIL = "htail_root_right_bending_lbft"
RHO, U = 0.0012673, 622.16  # 20,000 ft ISA, Mach 0.6 (slug/ft^3, ft/s)
H, AMP, START, DUR = 50.0, 10.0, 0.5, 2.7


@pytest.fixture(scope="module")
def model():
    cfg = load_aircraft_dir(FLEX737)
    return load_model(dict(cfg.models)[0.6])


def test_exact_terms_sum_to_the_exact_solution_and_a_prescribed_own_motion_gives_it_back(model):
    case = GustCase(H, AMP, DUR, 0.002, START)
    ex = exact_gust_response(model, RHO, U, case)
    free = exact_load_parts(model, RHO, U, case)
    for name in (ROOT, TAIL):
        ref = ex.output(name)
        peak = np.max(np.abs(ref))
        assert np.max(np.abs(free.load(name) - ref)) < 1e-9 * peak
    # the free solution's own rigid motion, prescribed: the same loads to 1e-4 of the peak away
    # from the window's ends (the extension beyond the window rings there: 1.3e-3 of the peak
    # at the last sample, 3e-4 at the first, before the gust)
    own = {"h_dot": free.rigid["h_dot"], "theta": free.rigid["theta"]}
    again = exact_load_parts(model, RHO, U, case, rigid_motion=own)
    inside = (case.time >= 0.05) & (case.time <= DUR - 0.05)
    for name in (ROOT, TAIL):
        ref = free.load(name)
        assert np.max(np.abs(again.load(name) - ref)[inside]) < 1e-4 * np.max(np.abs(ref))
    # no rigid motion at all: the rigid terms vanish, the direct gust load is unchanged
    still = exact_load_parts(
        model, RHO, U, case, rigid_motion={"h_dot": 0 * case.time, "theta": 0 * case.time}
    )
    assert np.max(np.abs(still.load(ROOT, "rigid_aero"))) == 0.0
    np.testing.assert_array_equal(still.load(ROOT, "gust"), free.load(ROOT, "gust"))
    with pytest.raises(InputError, match="unknown keys"):
        exact_load_parts(model, RHO, U, case, rigid_motion={"q": case.time})
    with pytest.raises(InputError, match="finite samples"):
        exact_load_parts(model, RHO, U, case, rigid_motion={"theta": case.time[:10]})


def _loop(rigid_inertia):
    cfg = load_aircraft_dir(FLEX737)
    sim = FlexibleSimulation(
        cfg,
        evaluate_every=1,
        publish_every=0,
        loads=True,
        loads_rigid_inertia=rigid_inertia,
        output_dir="/tmp",
    )
    try:
        sim.trim(20000.0, mach=0.6)
        u = sim.trim_point.vtrue_fps
        sim.set_gust_field({"w": OneMinusCosineField(H, AMP, u * START)})
        rec = run_load_terms(sim, DUR)
        return rec, sim.model, sim._rho_trim, u, list(cfg.stations_in)
    finally:
        sim.close()


def test_loop_short_gust_against_the_exact_solution_with_the_loop_rigid_motion():
    rec, model, rho, u, stations = _loop("rom")
    names = list(model.monitor_names)
    r = 3 * names.index("wing_root_right") + 1
    total = rec.loads[:, r] - rec.loads[0, r]
    parts = {k: v[:, r] - v[0, r] for k, v in rec.parts.items()}
    # the terms are the published load (after the attach frame's constant round-off offset)
    assert np.ptp((sum(parts.values()) - total)[1:]) < 1e-6 * np.max(np.abs(total))
    case = GustCase(H, AMP, DUR, 0.002, START)
    ex = exact_gust_response(model, rho, u, case)
    # the gust's own peaks, where the motion is still the gust's: tip acceleration and root
    # bending within 3 % of the exact free aircraft (measured +0.6 % and -1.6 % with U_ds)
    ist = stations.index("right_wing_tip")
    acc = -rec.station_accel[:, ist, 2]
    assert (acc - acc[0]).max() == pytest.approx(ex.output("right_wing_tip_acc_Z").max(), rel=0.03)
    assert total.max() == pytest.approx(ex.output(ROOT).max(), rel=0.03)
    # the rebound with the rigid motion made the same: the exact solution with the loop's
    # rigid-body motion (JSBSim's aircraft) prescribed
    rn = list(rec.rigid_names)
    w, q = rec.rigid_states[:, rn.index("w")], rec.rigid_states[:, rn.index("q")]
    presc = exact_load_parts(
        model, rho, u, case, rigid_motion=rigid_motion_from_states(rec.t, w, q, u, case.time)
    )
    i = int(np.argmin(presc.load(ROOT)))
    # its rigid aerodynamic term at the rebound: the loop's quasi-steady one within 2 % (0.2 %)
    assert np.interp(case.time[i], rec.t, parts["rigid_aero"]) == pytest.approx(
        presc.load(ROOT, "rigid_aero")[i], rel=0.02
    )
    # the loop with the loads' rigid inertia from JSBSim's own accelerations: the rebound
    # within 3 % of that exact solution (measured 1.3-1.9 % for H = 30-100 ft)
    rec_j, *_ = _loop("jsbsim")
    reb_j = (rec_j.loads[:, r] - rec_j.loads[0, r]).min()
    assert reb_j == pytest.approx(presc.load(ROOT).min(), rel=0.03)
