"""Gust zones and monitor stations of the generator and the model file (docs/method.md §11, §12)."""

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.generator.panels import control_fields
from aeroelastic_jsbsim.gusts.loads import trim_loads
from aeroelastic_jsbsim.model.modal import ModelError, load_model
from aeroelastic_jsbsim.sources import dlm
from aeroelastic_jsbsim.units import G0_FTPS2

RHO, V = 0.0012673, 622.0  # 20,000 ft, Mach 0.6


def test_zones_split_the_surfaces_along_the_flight_path(flex737_coarse):
    res, m = flex737_coarse
    z = res.zones
    wing = [n for n in z.names if n.startswith("wing_")]
    tail = [n for n in z.names if n.startswith("tail_")]
    assert len(wing) >= 4 and len(tail) >= 2
    assert z.length.max() <= 30.0 / 5 + 1e-9  # H_min / 5
    xj = res.grid.downwash_point[:, 0]
    zb = z.zone_of_box
    assert np.all(zb >= 0)
    assert np.all(xj >= z.x[zb] - 1e-9) and np.all(xj <= z.x[zb] + z.length[zb] + 1e-9)
    assert m.gust_zone_names == z.names and np.array_equal(m.gust_zone_x, z.x)


def test_zone_gafs_with_their_delays_sum_to_the_nose_referenced_gust_gaf(flex737_coarse):
    _, m = flex737_coarse
    k, b = m.load_k, m.ref_length
    delay = np.exp(-1j * k[:, None] * (m.gust_zone_x - m.gust_reference_x)[None, :] / b)
    total = np.einsum("knz,kz->kn", m.gust_zone_gaf, delay)
    ref = m.fine_gust_gaf[:, :, m.gust_names.index("vertical")]
    assert np.abs(total - ref).max() <= 1e-12 * np.abs(ref).max()
    loads = np.einsum("kmcz,kz->kmc", m.monitor_gust_zone_gaf, delay)
    ref_l = m.monitor_gust_gaf[..., m.gust_names.index("vertical")]
    assert np.abs(loads - ref_l).max() <= 1e-12 * np.abs(ref_l).max()
    # the fine table holds the model's own GAF where the two tables share a k
    shared, i, j = np.intersect1d(m.k, m.fine_k, return_indices=True)
    assert shared.size >= 10
    assert np.array_equal(m.gaf[i], m.fine_gaf[j]) and np.array_equal(m.gust_gaf[i], m.fine_gust_gaf[j])


def test_monitor_inertia_of_a_unit_heave_is_the_outboard_mass_and_its_moments(flex737_coarse):
    res, m = flex737_coarse
    items = res.structure.model.masses
    xyz = res.structure.model.xyz
    pos = np.array([xyz[it.node] + np.asarray(it.offset) for it in items])
    mass = np.array([it.mass for it in items])
    ih = m.index_of("h")
    for i, name in enumerate(m.monitor_names):
        ob = res.monitors.outboard_masses[i]
        shear_dir, bend_axis, _ = m.monitor_axes[i]
        arm = pos[ob] - m.monitor_points[i]
        moment = np.cross(arm, mass[ob, None] * np.array([0.0, 0.0, 1.0])).sum(axis=0)
        assert m.monitor_inertia[i, 0, ih] == pytest.approx(
            mass[ob].sum() * shear_dir[2], rel=1e-12, abs=1e-9
        ), name
        assert m.monitor_inertia[i, 1, ih] == pytest.approx(moment @ bend_axis, rel=1e-12, abs=1e-6), name
    right, left = m.monitor_names.index("wing_root_right"), m.monitor_names.index("wing_root_left")
    assert m.monitor_inertia[right, :2, ih] == pytest.approx(m.monitor_inertia[left, :2, ih], rel=1e-9)


def test_one_g_wing_root_bending_equals_the_hand_check_from_trimmed_lift_and_weights(flex737_coarse):
    """Hand check: the steady (VLM) box forces of the rigid trim and the masses outboard."""
    res, m = flex737_coarse
    qbar = 0.5 * RHO * V**2
    tl = trim_loads(m, RHO, V, G0_FTPS2, flexible=False)
    grid, i = res.grid, m.monitor_names.index("wing_root_right")
    qjj = dlm.aic_matrices(grid, m.mach, [0.0], m.ref_length)[0]
    ct, cr, _ = control_fields(grid, res.geometry)
    w = tl.theta * np.cross(grid.normal, [1.0, 0.0, 0.0])[:, 1]
    w = w + tl.elevator * dlm.motion_normalwash(grid.normal, ct, cr, 0.0, m.ref_length)[:, 0]
    force = qbar * ((qjj @ w).real * grid.area)[:, None] * grid.normal
    assert force[:, 2].sum() == pytest.approx(m.mass[0, 0] * G0_FTPS2, rel=1e-6)  # lift = weight
    p = m.monitor_points[i]
    ob = res.monitors.outboard_boxes[i]
    r = grid.load_point[ob] - p
    lift_moment = (force[ob, 2] * r[:, 1]).sum() - (force[ob, 1] * r[:, 2]).sum()  # dihedral side force
    items = res.structure.model.masses
    xyz = res.structure.model.xyz
    obm = res.monitors.outboard_masses[i]
    wy = sum(
        it.mass * G0_FTPS2 * (xyz[it.node][1] + it.offset[1] - p[1])
        for it, o in zip(items, obm, strict=True)
        if o
    )
    hand = lift_moment - wy
    assert tl.loads[i, 1] == pytest.approx(hand, rel=1e-4)
    assert 4e5 < hand < 8e5  # lbf ft


def test_model_file_round_trips_the_zone_and_monitor_arrays_and_names_a_bad_one(flex737_coarse, tmp_path):
    _, m = flex737_coarse
    m.save(tmp_path / "m.npz")
    back = load_model(tmp_path / "m.npz")
    for name in (
        "gust_zone_gaf",
        "gust_zone_x",
        "monitor_gaf",
        "monitor_inertia",
        "monitor_axes",
        "fine_gaf",
    ):
        assert np.array_equal(getattr(back, name), getattr(m, name)), name
    assert back.gust_zone_names == m.gust_zone_names and back.monitor_names == m.monitor_names
    with np.load(tmp_path / "m.npz") as z:
        data = dict(z)
    data["gust_zone_gaf"] = data["gust_zone_gaf"][:, :, :-1]
    np.savez(tmp_path / "bad.npz", **data)
    with pytest.raises(ModelError, match="'gust_zone_gaf'.*shape"):
        load_model(tmp_path / "bad.npz")
    data = {k: v for k, v in np.load(tmp_path / "m.npz").items() if k != "fine_k"}
    np.savez(tmp_path / "bad2.npz", **data)
    with pytest.raises(ModelError, match="fine_k"):
        load_model(tmp_path / "bad2.npz")


def test_committed_flex737_files_carry_zones_monitors_and_the_fine_table():
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"
    for path in sorted(folder.glob("flex737_M*.npz")):
        m = load_model(path)
        assert sum(n.startswith("wing_") for n in m.gust_zone_names) >= 4, path
        assert sum(n.startswith("tail_") for n in m.gust_zone_names) >= 2, path
        assert {"wing_root_right", "wing_root_left", "wing_mid_right", "htail_root_right", "fin_root"} <= set(
            m.monitor_names
        )
        k, b = m.load_k, m.ref_length
        delay = np.exp(-1j * k[:, None] * (m.gust_zone_x - m.gust_reference_x)[None, :] / b)
        total = np.einsum("knz,kz->kn", m.gust_zone_gaf, delay)
        ref = m.fine_gust_gaf[:, :, m.gust_names.index("vertical")]
        assert np.abs(total - ref).max() <= 1e-12 * np.abs(ref).max(), path
        assert np.diff(m.fine_k).max() <= 0.05 + 1e-12 and m.fine_k[-1] >= m.k[-1]
