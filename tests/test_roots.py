"""Roots by identity: one root per mode at every speed, checked against independent truth.

The speeds here are the ones where counting roots used to fail (near and above flutter on
clamped strip models); scripts/sweep_rom_builds.py runs the full sweep (every speed of every
model), these are a subset that runs in seconds.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.method.aero import ExtrapolationWarning, GafTable
from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.method.ptransform import build_rom, converged_roots, independent_roots, root_distance
from aeroelastic_jsbsim.sources.examples import (
    HODGES_PIERCE,
    HP_FLUTTER_SPEED_INDEX,
    strip_aircraft,
    typical_section,
)
from aeroelastic_jsbsim.sources.goland import GOLAND_FLUTTER_OMEGA, GOLAND_FLUTTER_SPEED, goland_wing

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
import sweep_rom_builds as sweep  # noqa: E402

S = HODGES_PIERCE
U_REF = S.b * S.omega_theta


@pytest.fixture(autouse=True)
def _quiet_extrapolation():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        yield


@pytest.fixture(scope="module")
def goland():
    return goland_wing()


def _one_root_per_mode(rom, n_modes):
    """A clamped model: each mode fills its two states with a pair or with two real roots.

    Of the pure form (``static_correction=False``): the bookkeeping of the roots, without the
    static correction's filter states (not roots, docs/method.md §10)."""
    pairs = int(np.sum(rom.block_sizes == 2))
    reals = int(np.sum(rom.block_sizes == 1))
    assert 2 * pairs + reals == rom.n_states == 2 * n_modes
    assert reals % 2 == 0


@pytest.mark.parametrize("flap", [False, True])
@pytest.mark.parametrize("speed_index", [1.3, 1.7, 2.1, 2.2, 2.3])
def test_typical_section_builds_near_and_above_flutter(flap, speed_index):
    """These speeds failed ('16 states come from oscillatory roots ...') or dropped a mode."""
    model = typical_section(flap=flap)
    ((m, rho, v, axes, _),) = sweep.section_points(flap, [speed_index])
    ok, msg, d, _ = sweep.check_point(m, rho, v, axes)
    assert ok, msg
    assert d <= 1e-8
    rom = build_rom(model, rho, v, static_correction=False)  # the roots' bookkeeping (see above)
    _one_root_per_mode(rom, 2)
    # above the flutter point the unstable root is among them
    unstable = [z for z in rom.roots if z.real > 0 and z.imag > 0]
    assert bool(unstable) == (speed_index > HP_FLUTTER_SPEED_INDEX)


def test_section_rom_roots_are_the_sweep_roots():
    """The ROM at each speed (built on its own) has the roots of a p-k sweep through them.

    The pure form (``static_correction=False``): its eigenvalues are the roots and nothing else
    (the correction adds its filter poles, which are not roots, docs/method.md §10)."""
    model = typical_section()
    idx = np.array([0.5, 1.0, 1.5, 2.0, 2.2])
    res = pk_sweep(model, S.rho, np.concatenate([np.linspace(0.1, 0.45, 8), idx]) * U_REF)
    for a, si in enumerate(idx):
        rom = build_rom(model, S.rho, si * U_REF, static_correction=False)
        row = res.roots[8 + a]
        assert root_distance(rom.eigenvalues(), row) < 1e-8


@pytest.mark.parametrize("ratio, density", [(0.6, 1.225), (1.0, 1.225), (1.2, 1.225), (0.9, 0.4135)])
def test_goland_builds_where_counting_failed(goland, ratio, density):
    ok, msg, d, _ = sweep.check_point(goland, density, ratio * GOLAND_FLUTTER_SPEED, "mfp")
    assert ok, msg
    _one_root_per_mode(build_rom(goland, density, ratio * GOLAND_FLUTTER_SPEED, static_correction=False), 8)


def test_goland_flutter_point_against_goland_1945(goland):
    """Published: 137 m/s, 70.7 rad/s at sea level (Theodorsen strips, like this model)."""
    res = pk_sweep(goland, 1.225, np.linspace(40.0, 200.0, 33))
    first = res.first_flutter()
    assert first is not None and goland.mode_labels[first.mode - 1] == "torsion1"
    omega = 2 * np.pi * first.frequency_hz
    print(f"Goland flutter {first.velocity:.2f} m/s, {omega:.2f} rad/s (published 137 m/s, 70.7 rad/s)")
    assert abs(first.velocity - GOLAND_FLUTTER_SPEED) / GOLAND_FLUTTER_SPEED < 0.01
    assert abs(omega - GOLAND_FLUTTER_OMEGA) / GOLAND_FLUTTER_OMEGA < 0.02


@pytest.mark.parametrize("which", ["section", "goland"])
def test_one_velocity_far_above_flutter_finds_the_unstable_root(which, goland):
    """A single speed at twice the flutter speed gives the roots of a sweep from low speed."""
    if which == "section":
        model, rho, vf = typical_section(), S.rho, HP_FLUTTER_SPEED_INDEX * U_REF
    else:
        model, rho, vf = goland, 1.225, GOLAND_FLUTTER_SPEED
    v = 2.0 * vf
    single = pk_sweep(model, rho, [v])
    swept = pk_sweep(model, rho, np.linspace(0.2 * vf, v, 25))
    scale = np.abs(swept.roots).max()
    np.testing.assert_allclose(single.roots[0], swept.roots[-1], rtol=1e-8, atol=1e-8 * scale)
    assert np.max(single.damping_g[0]) > 0.1  # the flutter root is there, unstable


def test_real_root_k_changes_the_real_roots_only():
    base = typical_section()
    k0 = base.k[0]
    out = {}
    for rrk in (None, k0, 0.05):
        m = base.replace(real_root_k=rrk)
        out[rrk] = (build_rom(m, S.rho, 1.5 * U_REF).roots, build_rom(m, S.rho, 2.3 * U_REF).roots)
    for rrk in (k0, 0.05):
        # 1.5: every root oscillatory -> identical
        np.testing.assert_allclose(out[rrk][0], out[None][0], rtol=1e-10)
        # 2.3: the plunge branch is real; the oscillatory (pitch) root is unchanged
        osc = [z for z in out[rrk][1] if z.imag > 0]
        ref = [z for z in out[None][1] if z.imag > 0]
        np.testing.assert_allclose(osc, ref, rtol=1e-10)
    real_none = sorted(z.real for z in out[None][1] if z.imag == 0)
    real_05 = sorted(z.real for z in out[0.05][1] if z.imag == 0)
    assert len(real_none) == len(real_05) == 2 and not np.allclose(real_none, real_05)


@pytest.mark.parametrize("rrk", [None, 1e-3, 0.01, 0.05, 0.1])
def test_free_translations_have_real_roots_at_every_real_root_k(rrk):
    """MFP axes, free-free strip aircraft: fore-aft f and plunge h have no spurious slow
    oscillation (it was 4e-4 Hz with real_root_k set); the neglected coupling stays small."""
    model = strip_aircraft("symmetric").replace(real_root_k=rrk)
    rom = build_rom(model, 1.225, 60.0, axes="mfp")
    slow = [z for z in rom.roots if 0 < z.imag < 2 * np.pi * 0.05]
    assert not slow
    assert sum(1 for z in rom.roots if z == 0) >= 3  # f (defective pair) and h: zero roots
    assert rom.max_offdiagonal_coupling < 1.0


def test_bah_plane_crossing_kinds(bah_model):
    from conftest import BAH_VELOCITIES

    res = pk_sweep(bah_model, 1.225, BAH_VELOCITIES)
    assert not [c for c in res.crossings if c.kind == "flutter" and c.velocity < 390.0]
    first = res.first_flutter()
    assert first.mode == 4
    assert abs(first.velocity - 394.0) / 394.0 < 0.01
    assert abs(first.frequency_hz - 3.178) / 3.178 < 0.01
    low = [c for c in res.crossings if 340.0 < c.velocity < 380.0]
    assert low and all(c.kind == "rigid-body" for c in low)
    assert bah_model.mode_labels[low[0].mode - 1].startswith("rigid")


@pytest.mark.parametrize("v", [30.0, 306.0, 450.0])
def test_bah_plane_rom_builds(bah_model, v):
    ok, msg, _, _ = sweep.check_point(bah_model, 1.225, v, "mfp")
    assert ok, msg


@pytest.mark.parametrize("axes", ["mfp", "body"])
def test_flex737_rom_builds(axes):
    (point,) = sweep.flex737_points(machs=[0.6], altitudes=[20_000], axes=[axes])
    ok, msg, d, _ = sweep.check_point(*point[:4])
    assert ok, msg
    assert d <= 1e-8


def test_a_rom_that_cannot_be_built_names_the_mode():
    """Both modes started on the pitch root (no continuation): an error, never a dropped mode."""
    model = typical_section()
    v = 1.5 * U_REF
    _, system, _ = converged_roots(model, S.rho, v)
    g = system.guesses[1]
    with pytest.raises(ValueError, match="same root"):
        build_rom(model, S.rho, v, guesses=[g, g])


def test_independent_roots_follow_their_own_path():
    model = typical_section()
    v = 2.0 * U_REF
    a = build_rom(model, S.rho, v).roots
    b = independent_roots(model, S.rho, v)
    assert root_distance(a, b) < 1e-8


def test_above_the_table_is_linear_extrapolation_and_warns():
    """Policy (docs/method.md §2): above the largest tabulated k the table is extrapolated
    linearly from its last two points, as Nastran; a root there gets a warning naming it."""
    k = np.array([0.1, 0.5, 1.0])
    t = np.array([1 + 2j, 2 - 1j, 4 + 0.5j])
    tab = GafTable(k, t)
    kk = 1.7
    expect = t[-1] + (kk - k[-1]) * (t[-1] - t[-2]) / (k[-1] - k[-2])
    assert tab(kk) == pytest.approx(expect, rel=1e-14)
    model = typical_section(k_max=1.0)  # pitch at 5 Hz: k = 31.4 b / U, above 1 below 31 m/s
    with warnings.catch_warnings():
        warnings.simplefilter("error", ExtrapolationWarning)
        with pytest.raises(ExtrapolationWarning, match=r"mode 2 \(pitch\)"):
            build_rom(model, S.rho, 20.0)
        build_rom(model, S.rho, 60.0)  # every root inside the table: no warning


def test_crossing_kinds_from_labels_in_vacuo_frequency_and_floor():
    """Kinds by rule (docs/method.md §15), on a synthetic result with known damping."""
    from aeroelastic_jsbsim.method.flutter import RIGID_BODY_FLOOR, FlutterResult, find_crossings

    v = np.array([10.0, 20.0])
    g = np.array([[-0.1, -0.1, -0.1, -0.1], [0.1, 0.1, 0.1, 0.1]])
    lowest = 2.0  # Hz, lowest elastic in-vacuo frequency
    fl = RIGID_BODY_FLOOR * lowest
    f = np.array([[3.0, 0.0, 0.5 * fl, 3.0], [3.2, 0.0, 0.9 * fl, 3.0]])
    real = np.array([[False, True, False, False], [False, True, False, False]])
    res = FlutterResult(v, 1.0, np.zeros((2, 4), complex), f, g, -g, np.zeros((2, 4)))
    rigid = np.array([False, False, False, True])
    kinds = [c.kind for c in find_crossings(res, real, rigid, lowest)]
    assert kinds == ["flutter", "divergence", "rigid-body", "rigid-body"]
    assert res.first_flutter() is None  # crossings are not attached to the result here
    res.crossings = find_crossings(res, real, rigid, lowest)
    assert res.first_flutter().mode == 1 and res.first_flutter().velocity == pytest.approx(15.0)


def test_rom_followed_from_a_neighbouring_speed():
    """Guesses from a sweep at another speed are followed from there: same ROM roots."""
    model = typical_section()
    v0, v = 1.0 * U_REF, 2.2 * U_REF
    roots0, _, _ = converged_roots(model, S.rho, v0)
    guesses = [(r.omega, r.eigenvalue, r.vector) for r in roots0]
    a = build_rom(model, S.rho, v, guesses=guesses, from_velocity=v0).roots
    b = build_rom(model, S.rho, v).roots
    assert root_distance(a, b) < 1e-9
