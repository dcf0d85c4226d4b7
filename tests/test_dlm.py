"""Tests of the PanelAero wrapper (aeroelastic_jsbsim.sources.dlm): signs, conventions, Theodorsen."""

import copy

import numpy as np
import pytest

pytest.importorskip("panelaero")

from aeroelastic_jsbsim.sources import dlm  # noqa: E402
from aeroelastic_jsbsim.sources.theodorsen import theodorsen_function  # noqa: E402


def rect_wing(span, chord, span_fractions, n_chord, z=0.0):
    return dlm.surface_panels(
        [0.0, -span / 2, z],
        [0.0, span / 2, z],
        chord,
        chord,
        span_fractions,
        np.linspace(0, 1, n_chord + 1),
        "w",
    )


def rigid_motions(grid, ref, frac):
    """Translations (n,3,4) and rotations of unit h, theta (about ref), g, psi at box points."""
    p = grid.point(frac) - np.asarray(ref)
    n = grid.n
    t = np.zeros((n, 3, 4))
    r = np.zeros((n, 3, 4))
    t[:, 2, 0] = 1.0  # h
    r[:, 1, 1] = 1.0  # theta: u = theta x p
    t[:, :, 1] = np.cross(np.array([0.0, 1.0, 0.0]), p)
    t[:, 1, 2] = 1.0  # g
    r[:, 2, 3] = 1.0  # psi
    t[:, :, 3] = np.cross(np.array([0.0, 0.0, 1.0]), p)
    return t, r


def small_config():
    """A swept wing plus a fin: enough to exercise vertical panels."""
    w_r = dlm.surface_panels(
        [0, 0, 0], [2.0, 6.0, 0.3], 2.0, 1.0, np.linspace(0, 1, 5), np.linspace(0, 1, 5), "wr"
    )
    w_l = dlm.surface_panels(
        [2.0, -6.0, 0.3], [0, 0, 0], 1.0, 2.0, np.linspace(0, 1, 5), np.linspace(0, 1, 5), "wl"
    )
    fin = dlm.surface_panels(
        [5, 0, 0.5], [6, 0, 3.0], 1.5, 1.0, np.linspace(0, 1, 4), np.linspace(0, 1, 4), "fin"
    )
    return dlm.concat_grids([w_l, w_r, fin])


def test_panelaero_sign_convention_and_grid_not_modified():
    """w = +1 (angle of attack) gives cp > 0 and lift along +N; our grid survives the AIC call
    although PanelAero's VLM scales the x coordinates of the dict it is given, in place."""
    from panelaero import VLM

    g = rect_wing(10.0, 1.0, np.linspace(0, 1, 11), 4)
    assert np.allclose(g.normal, [0, 0, 1])
    before = g.corners.copy()
    qjj = dlm.aic_matrices(g, 0.5, [0.0, 0.3], 0.5)
    np.testing.assert_array_equal(g.corners, before)
    cp = qjj[0] @ np.ones(g.n)
    assert np.all(cp > 0)
    lift_slope = (cp * g.area).sum() / 10.0
    assert 4.0 < lift_slope < 2 * np.pi / np.sqrt(1 - 0.25)
    # the fact the wrapper protects against:
    raw = g.to_panelaero()
    x0 = raw["offset_j"][:, 0].copy()
    VLM.calc_Ajj(aerogrid=raw, Ma=0.5)
    assert not np.allclose(raw["offset_j"][:, 0], x0)


@pytest.fixture(scope="module")
def theodorsen_wing():
    """AR 40 rectangular wing, b = 1; strips 0.5 b wide over the middle 8 b, growing outboard."""
    b = 1.0
    half = 40.0
    e = [0.0]
    w = 0.5
    while e[-1] < half - 1e-9:
        if e[-1] >= 4.0:
            w = min(w * 1.25, 4.0)
        e.append(min(e[-1] + w, half))
    e = np.array(e)
    y = np.concatenate([-e[::-1], e[1:]])
    g = rect_wing(2 * half, 2 * b, (y - y[0]) / (y[-1] - y[0]), 10)
    ks = [0.0, 0.1, 0.5, 1.0]
    qjj = dlm.aic_matrices(g, 0.0, ks, b)
    return g, ks, qjj, b


def test_dlm_matches_theodorsen_lift_in_plunge_and_pitch(theodorsen_wing):
    """Sectional lift at the middle of an AR-40 rectangular wing (Mach 0) against Theodorsen.

    The comparison is absolute (lift per span per unit dynamic pressure, no normalisation):
    the 3-D loss at mid-span of an AR-40 wing is 2.6 % steady and below 1.2 % at k >= 0.1
    (the unsteady wake is less three-dimensional). Plunge h (up), pitch about the quarter chord.
    Theodorsen with exp(+i omega t):
      pitch: L / (qbar 4 pi b alpha) = C (1 + i k) + i k / 2 - k^2 / 4
      plunge: L / (qbar 4 pi b (h / b)) = -i k C + k^2 / 2
    """
    g, ks, qjj, b = theodorsen_wing
    t, r = rigid_motions(g, [0.5 * b, 0.0, 0.0], 0.75)
    mid = np.abs(g.load_point[:, 1]) < 0.5
    for i, k in enumerate(ks[1:], start=1):
        w = dlm.motion_normalwash(g.normal, t[:, :, :2], r[:, :, :2], k, b)
        F = dlm.panel_forces(g, qjj[i], w)
        lift = F[mid, 2, :].sum(axis=0) / 1.0 / (4 * np.pi * b)  # mid strips span 1.0 = 2 x 0.5
        C = theodorsen_function(k)
        plunge = -1j * k * C + k**2 / 2
        pitch = C * (1 + 1j * k) + 1j * k / 2 - k**2 / 4
        assert abs(lift[0] - plunge) / abs(plunge) < 0.02, (k, lift[0], plunge)
        assert abs(lift[1] - pitch) / abs(pitch) < 0.02, (k, lift[1], pitch)


def test_gaf_identities_and_reduced_frequency_scaling():
    """docs/method.md §5: as k -> 0, Re Q[:,h] -> 0, Re Q[:,theta] + b Im Q[:,h]/k -> 0,
    Re Q[:,psi] - b Im Q[:,g]/k -> 0. And k is Nastran's reduced frequency: a model twice
    as large, with twice the b, has the same dimensionless GAF at the same k."""
    g = small_config()
    b = 0.75
    ks = [0.001, 0.5]
    qjj = dlm.aic_matrices(g, 0.5, ks, b)
    ref = [2.0, 0.0, 0.5]
    tl, rl = rigid_motions(g, ref, 0.25)
    tj, rj = rigid_motions(g, ref, 0.75)
    none = np.zeros((g.n, 3, 0))
    gs = dlm.generalized_aero_forces(g, qjj, ks, b, tl, tj, rj, none, none, np.zeros((0, 3)), 0.0)
    Q = gs.motion[0]
    k = ks[0]
    scale = np.abs(Q).max()
    assert np.abs(Q[:, 0].real).max() < 1e-4 * scale
    assert np.abs(Q[:, 1].real + b * Q[:, 0].imag / k).max() < 1e-4 * scale
    assert np.abs(Q[:, 3].real - b * Q[:, 2].imag / k).max() < 1e-4 * scale
    # signs: nose-up pitch lifts, heave rate opposes lift, the fin gives weathercock stability
    assert Q[0, 1].real > 0
    assert Q[0, 0].imag < 0
    assert Q[3, 3].real < 0  # a nose-left yaw (+psi) gives a restoring moment (-Z)
    # scaling
    g2 = dlm.PanelGrid(2.0 * g.corners, g.surface)
    qjj2 = dlm.aic_matrices(g2, 0.5, ks[1:], 2 * b)
    tl2, rl2 = rigid_motions(g2, 2 * np.asarray(ref), 0.25)
    tj2, rj2 = rigid_motions(g2, 2 * np.asarray(ref), 0.75)
    gs2 = dlm.generalized_aero_forces(
        g2, qjj2, ks[1:], 2 * b, tl2, tj2, rj2, none, none, np.zeros((0, 3)), 0.0
    )
    # theta column, force rows: Q scales with area (x4) for unit rotation
    np.testing.assert_allclose(gs2.motion[0][[0, 2], 1], 4 * gs.motion[1][[0, 2], 1], rtol=1e-8)


def test_full_chord_control_surface_equals_pitch_mode():
    """A control surface spanning the whole chord, hinged at the quarter chord, is a pitch
    mode about that line: its GAF (rotation plus the heave term of the hinge offset) must equal
    the theta column about the same point at every k."""
    b = 1.0
    g = rect_wing(8.0, 2 * b, np.linspace(0, 1, 9), 6)
    ks = [0.001, 0.3, 1.0]
    qjj = dlm.aic_matrices(g, 0.3, ks, b)
    ref = [0.5 * b, 0.0, 0.0]
    tl, rl = rigid_motions(g, ref, 0.25)
    tj, rj = rigid_motions(g, ref, 0.75)
    on = np.ones(g.n, bool)
    ct, cr = dlm.hinge_rotation_field(g.downwash_point, on, [0.5, -4.0, 0.0], [0.5, 4.0, 0.0], np.ones(g.n))
    gs = dlm.generalized_aero_forces(
        g, qjj, ks, b, tl, tj, rj, ct[:, :, None], cr[:, :, None], np.zeros((0, 3)), 0
    )
    np.testing.assert_allclose(gs.control[:, :, 0], gs.motion[:, :, 1], rtol=1e-10, atol=1e-10)
    # without the heave term the unsteady columns would differ
    gs0 = dlm.generalized_aero_forces(
        g, qjj, ks, b, tl, tj, rj, 0 * ct[:, :, None], cr[:, :, None], np.zeros((0, 3)), 0
    )
    assert np.abs(gs0.control[2, :, 0] - gs.motion[2, :, 1]).max() > 0.1 * np.abs(gs.motion[2, :, 1]).max()


def test_gust_gaf_is_angle_of_attack_with_penetration_phase():
    """At k -> 0 a vertical gust angle acts like an angle of attack; the penetration phase
    is exp(-i k (x - x0)/b): moving the gust reference 1 b forward multiplies Qg by exp(-i k)."""
    g = small_config()
    b = 0.75
    ks = [0.001, 0.4]
    qjj = dlm.aic_matrices(g, 0.5, ks, b)
    ref = [2.0, 0.0, 0.5]
    tl, _ = rigid_motions(g, ref, 0.25)
    tj, rj = rigid_motions(g, ref, 0.75)
    none = np.zeros((g.n, 3, 0))
    dirs = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    gs = dlm.generalized_aero_forces(g, qjj, ks, b, tl, tj, rj, none, none, dirs, 0.0)
    gs2 = dlm.generalized_aero_forces(g, qjj, ks, b, tl, tj, rj, none, none, dirs, -b)
    # vertical gust = angle of attack: equals the theta column without its pitch-rate part
    alpha = dlm.motion_normalwash(g.normal, 0 * tj[:, :, 1:2], rj[:, :, 1:2], 0.0, b)
    f_alpha = (np.einsum("jc,jcm->jm", g.normal, tl) * g.area[:, None]).T @ qjj[0] @ alpha
    np.testing.assert_allclose(gs.gust[0][:, 0], f_alpha[:, 0], rtol=2e-3, atol=1e-3 * np.abs(f_alpha).max())
    np.testing.assert_allclose(
        gs2.gust[1], gs.gust[1] * np.exp(-1j * ks[1]), rtol=1e-10, atol=1e-12 * np.abs(gs.gust[1]).max()
    )
    # lateral gust (air moving to starboard) pushes the fin to starboard: +g force
    assert gs.gust[0][2, 1].real > 0


def test_aic_requires_copies_of_its_input():
    """The grid dict PanelAero gets is always a fresh one (to_panelaero builds new arrays)."""
    g = rect_wing(4.0, 1.0, np.linspace(0, 1, 5), 2)
    a = g.to_panelaero()
    b = g.to_panelaero()
    a["offset_j"][:, 0] *= 2
    assert not np.allclose(a["offset_j"], b["offset_j"])
    c = copy.deepcopy(b)
    assert np.allclose(c["offset_j"], b["offset_j"])
