"""Tests of the free-free stick-model FE (aeroelastic_jsbsim.sources.beam)."""

import numpy as np
import pytest

from aeroelastic_jsbsim.model import rigid
from aeroelastic_jsbsim.sources import beam


def uniform_beam(n_el=40, length=10.0, EI=2.0e4, m_per_len=3.0, axis=(1.0, 0.0, 0.0)):
    """Free-free uniform beam along ``axis`` with lumped masses (a consistent test object)."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    s = np.linspace(0.0, length, n_el + 1)
    xyz = s[:, None] * axis[None, :] + np.array([1.0, -2.0, 0.5])
    yref = (0.0, 0.0, 1.0) if abs(axis[2]) < 0.9 else (1.0, 0.0, 0.0)
    els = tuple(beam.BeamElement(i, i + 1, 0.0, EI, EI, 0.8 * EI, yref, "beam") for i in range(n_el))
    dl = length / n_el
    masses = []
    for i in range(n_el + 1):
        w = 0.5 if i in (0, n_el) else 1.0
        m = m_per_len * dl * w
        J = np.eye(3) * m * dl**2 / 12  # isotropic: the same in any beam orientation
        masses.append(beam.LumpedMass(i, m, (0.0, 0.0, 0.0), tuple(map(tuple, J)), "beam"))
    return beam.StickModel(xyz, els, tuple(masses), ("beam",) * (n_el + 1))


def test_free_free_uniform_beam_matches_analytic_bending_frequency():
    L, EI, mu = 10.0, 2.0e4, 3.0
    model = uniform_beam(60, L, EI, mu)
    K, M = beam.stiffness_matrix(model), beam.mass_matrix(model)
    modes = beam.free_free_modes(K, M, n_elastic=6)
    # free-free Euler-Bernoulli beam: (beta L) = 4.7300, 7.8532; f = (beta L)^2/(2 pi L^2) sqrt(EI/mu)
    f1 = 4.730040745**2 / (2 * np.pi * L**2) * np.sqrt(EI / mu)
    f2 = 7.853204624**2 / (2 * np.pi * L**2) * np.sqrt(EI / mu)
    # bending in two planes (equal EI): the first two elastic modes are f1, then f1 again
    assert modes.frequency_hz[0] == pytest.approx(f1, rel=5e-3)
    assert modes.frequency_hz[1] == pytest.approx(f1, rel=5e-3)
    assert np.sort(modes.frequency_hz)[2] == pytest.approx(f2, rel=1e-2)


def test_oblique_beam_gives_same_frequencies():
    """The element frame transformation: a beam along an arbitrary axis has the same modes."""
    a = uniform_beam(30)
    b = uniform_beam(30, axis=(1.0, 2.0, -0.5))
    fa = beam.free_free_modes(beam.stiffness_matrix(a), beam.mass_matrix(a), 5).frequency_hz
    fb = beam.free_free_modes(beam.stiffness_matrix(b), beam.mass_matrix(b), 5).frequency_hz
    np.testing.assert_allclose(fa, fb, rtol=1e-8)


def test_rigid_body_modes_are_strain_free_and_give_mass_properties():
    model = uniform_beam(10)
    # add an offset mass with its own inertia to make the tensor non-trivial
    extra = beam.LumpedMass(3, 5.0, (0.2, 1.5, -0.7), ((2.0, 0.1, 0.0), (0.1, 1.0, 0.0), (0.0, 0.0, 3.0)))
    model = beam.StickModel(model.xyz, model.elements, model.masses + (extra,), model.node_component)
    K, M = beam.stiffness_matrix(model), beam.mass_matrix(model)
    mp = beam.mass_properties(model.masses, model.xyz)
    Phi = rigid.rigid_body_modes(model.xyz, mp.cg)
    assert np.max(np.abs(K @ Phi)) < 1e-9 * np.max(np.abs(K))
    Mrr = Phi.T @ M @ Phi
    np.testing.assert_allclose(Mrr[:3, :3], mp.mass * np.eye(3), rtol=1e-12)
    np.testing.assert_allclose(Mrr[:3, 3:], 0.0, atol=1e-9 * mp.mass)  # about the CG: no coupling
    np.testing.assert_allclose(Mrr[3:, 3:], mp.inertia, rtol=1e-10)
    # about another point the coupling is m * skew(cg - ref)
    ref = mp.cg + np.array([1.0, -0.5, 2.0])
    Phi2 = rigid.rigid_body_modes(model.xyz, ref)
    c = (Phi2.T @ M @ Phi2)[:3, 3:]
    np.testing.assert_allclose(c, -mp.mass * rigid.skew(mp.cg - ref), rtol=1e-10)


def test_rigid_mode_order_and_rotation_sense():
    """theta (rotation about +Y, X aft Z up) moves a point ahead of the reference up."""
    xyz = np.array([[-2.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    Phi = rigid.rigid_body_modes(xyz, np.zeros(3))
    assert rigid.RIGID_ORDER == ("f", "g", "h", "phi", "theta", "psi")
    theta = Phi[:, 4]
    assert theta[2] == pytest.approx(2.0)  # node 0 (2 ft forward) moves +Z by 2 per radian
    phi = Phi[:, 3]
    assert phi[6 + 2] == pytest.approx(3.0)  # node 1 (starboard) moves up for +phi
    psi = Phi[:, 5]
    assert psi[1] == pytest.approx(-2.0)  # nose goes to port for +psi


def test_mean_axes_and_mass_normalisation():
    model = uniform_beam(20)
    K, M = beam.stiffness_matrix(model), beam.mass_matrix(model)
    modes = beam.free_free_modes(K, M, n_elastic=8)
    mp = beam.mass_properties(model.masses, model.xyz)
    Phi_r = rigid.rigid_body_modes(model.xyz, mp.cg)
    Phi_e = beam.mean_axes(modes.shapes, Phi_r, M)
    assert np.max(np.abs(Phi_r.T @ M @ Phi_e)) < 1e-10
    np.testing.assert_allclose(np.diag(Phi_e.T @ M @ Phi_e), 1.0, rtol=1e-8)
    scaled = beam.scale_to_max_translation(Phi_e)
    trans = np.zeros(model.n_dof, bool)
    for i in range(0, model.n_dof, 6):
        trans[i : i + 3] = True
    np.testing.assert_allclose(np.max(np.abs(scaled[trans]), axis=0), 1.0)


def test_lumped_mass_matrix_kinetic_energy():
    m, rho = 4.0, np.array([0.5, -1.0, 2.0])
    J = np.diag([1.0, 2.0, 3.0])
    M6 = beam.lumped_mass_matrix(rho, m, J)
    u, th = np.array([0.1, 0.2, -0.3]), np.array([0.05, -0.02, 0.01])
    v = u + np.cross(th, rho)
    ke = 0.5 * m * v @ v + 0.5 * th @ J @ th
    x = np.r_[u, th]
    assert 0.5 * x @ M6 @ x == pytest.approx(ke, rel=1e-12)


def test_point_motion_matrices_follow_rigid_motion():
    model = uniform_beam(4)
    Phi = rigid.rigid_body_modes(model.xyz, np.zeros(3))
    P = np.array([3.0, 1.0, 2.0])
    G = beam.point_motion_matrix(model.xyz, 2, P, model.n_dof)
    np.testing.assert_allclose(G @ Phi, rigid.rigid_body_modes(P[None, :], np.zeros(3)), atol=1e-12)
    Gs = beam.segment_point_motion_matrix(model.xyz, 1, 2, 0.3, P, model.n_dof)
    np.testing.assert_allclose(Gs @ Phi, rigid.rigid_body_modes(P[None, :], np.zeros(3)), atol=1e-12)


def test_symmetry_detection_on_mirrored_structure():
    # a "T": a beam along Y through the origin, with a tail along X
    ys = np.linspace(-4, 4, 9)
    xyz = np.vstack([np.c_[np.zeros(9), ys, np.zeros(9)], np.c_[np.arange(1, 4), np.zeros(3), np.zeros(3)]])
    els = [beam.BeamElement(i, i + 1, 0.0, 1e4, 1e4, 1e4, (1.0, 0.0, 0.0), "wing") for i in range(8)]
    els += [beam.BeamElement(4, 9, 0.0, 1e4, 1e4, 1e4, (0.0, 1.0, 0.0), "fus")]
    els += [beam.BeamElement(9 + i, 10 + i, 0.0, 1e4, 1e4, 1e4, (0.0, 1.0, 0.0), "fus") for i in range(2)]
    J = ((0.01, 0, 0), (0, 0.01, 0), (0, 0, 0.01))
    masses = tuple(beam.LumpedMass(i, 1.0, (0, 0, 0), J) for i in range(12))
    model = beam.StickModel(xyz, tuple(els), masses, ("wing",) * 9 + ("fus",) * 3)
    K, M = beam.stiffness_matrix(model), beam.mass_matrix(model)
    modes = beam.free_free_modes(K, M, 6)
    mirror = beam.mirror_dofs(model)
    syms = [beam.symmetry_of(modes.shapes[:, j], mirror, M) for j in range(6)]
    assert all(abs(abs(s) - 1.0) < 1e-6 for s in syms)
    assert any(s > 0 for s in syms) and any(s < 0 for s in syms)
    en = beam.mode_energy(model, M, modes.shapes[:, 0])
    total = sum(v for parts in en.strain.values() for v in parts.values())
    assert total == pytest.approx(1.0)
    assert sum(en.kinetic.values()) == pytest.approx(1.0)


def test_wrong_rigid_mode_count_is_reported():
    model = uniform_beam(4)
    K, M = beam.stiffness_matrix(model), beam.mass_matrix(model)
    with pytest.raises(ValueError):
        beam.free_free_modes(K, M, n_elastic=2, n_rigid=7)


def test_rigid_links_match_a_stiff_joint_and_signs_cannot_tie():
    """A two-wing stick tied to a fuselage node by rigid links (constraints) has the modes of the
    same stick with a very stiff joint element (to the joint's flexibility, 2e-5), and the sign
    of an antisymmetric mode follows the first of its two mirror-image peaks."""
    from aeroelastic_jsbsim.sources import beam as bm

    xyz = [[0.0, 0.0, 0.0]]
    for side in (1, -1):
        xyz += [[0.0, side * y, 0.0] for y in (0.5, 2.0, 4.0, 6.0)]
    xyz = np.array(xyz)
    inertia = ((0.05, 0, 0), (0, 0.05, 0), (0, 0, 0.05))
    masses = tuple(bm.LumpedMass(i, 2.0 if i else 20.0, inertia=inertia) for i in range(9))

    def wing(first, stiff):
        els = [bm.BeamElement(0, first, 1e9, stiff, stiff, stiff, component="joint")]
        els += [bm.BeamElement(first + i, first + i + 1, 1e8, 2e5, 4e6, 1e5) for i in range(3)]
        return els

    stiff = 1e11
    joined = bm.StickModel(xyz, tuple(wing(1, stiff) + wing(5, stiff)), masses)
    ref = bm.free_free_modes(bm.stiffness_matrix(joined), bm.mass_matrix(joined), n_elastic=6)
    elastic = bm.StickModel(xyz, tuple(e for e in joined.elements if e.component != "joint"), masses)
    T, kept = bm.rigid_link_transformation(xyz, [(0, 1), (0, 5)], joined.n_dof)
    np.testing.assert_array_equal(T[kept], np.eye(kept.size))
    K = T.T @ bm.stiffness_matrix(elastic) @ T
    modes = bm.free_free_modes(K, T.T @ bm.mass_matrix(joined) @ T, n_elastic=6)
    np.testing.assert_allclose(modes.frequency_hz, ref.frequency_hz, rtol=2e-5)  # joint flexibility: 6e-6
    phi = bm.scale_to_max_translation(T @ modes.shapes)
    trans = np.zeros(phi.shape[0], bool)
    for n in range(9):
        trans[6 * n : 6 * n + 3] = True
    ties = 0
    for j in range(phi.shape[1]):
        a = np.where(trans, np.abs(phi[:, j]), 0.0)
        cand = np.flatnonzero(a >= a.max() * (1 - 1e-9))
        assert phi[cand[0], j] == pytest.approx(1.0, abs=1e-12)
        if cand.size > 1:  # mirror-image peaks: the first (right wing, nodes 1-4) is made +1
            ties += 1
            assert 1 <= cand[0] // 6 <= 4
    assert ties >= 2
