"""p-k flutter solver against Nastran's own tables and against Theodorsen theory."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import BAH_VELOCITIES

from aeroelastic_jsbsim.method.flutter import ConvergenceError, converge_roots, pk_sweep
from aeroelastic_jsbsim.sources.examples import HODGES_PIERCE, typical_section

RHO = 1.225


@pytest.fixture(scope="module")
def bah_sweep(bah_model):
    return pk_sweep(bah_model, RHO, BAH_VELOCITIES)


def test_bah_plane_elastic_modes_match_nastran(bah_sweep, bah_nastran_table):
    """Every elastic mode (points 3-10) at every velocity: frequency within 1 %, g within 0.006."""
    worst_f = worst_g = 0.0
    count = 0
    for (point, vel), (f_nas, g_nas) in bah_nastran_table.items():
        if point < 3:
            continue  # points 1-2 are the rigid-body modes (0 Hz Lanczos modes)
        iv = int(np.argmin(np.abs(BAH_VELOCITIES - vel)))
        assert abs(BAH_VELOCITIES[iv] - vel) < 1e-3
        f = bah_sweep.frequency_hz[iv, point - 1]
        g = bah_sweep.damping_g[iv, point - 1]
        worst_f = max(worst_f, abs(f - f_nas) / f_nas)
        worst_g = max(worst_g, abs(g - g_nas))
        count += 1
    assert count == 8 * 30
    print(f"bah_plane vs Nastran: worst frequency error {worst_f:.4%}, worst |g - g_nastran| {worst_g:.5f}")
    assert worst_f < 0.01
    assert worst_g < 0.006


def test_bah_plane_flutter_crossing(bah_sweep):
    flutter = [c for c in bah_sweep.crossings if c.mode == 4]
    assert len(flutter) == 1
    c = flutter[0]
    assert c.kind == "flutter"
    print(f"mode 4 flutter at {c.velocity:.2f} m/s, {c.frequency_hz:.4f} Hz (Nastran 394.0 m/s, 3.178 Hz)")
    assert abs(c.velocity - 394.0) / 394.0 < 0.01
    assert abs(c.frequency_hz - 3.178) / 3.178 < 0.01


def test_noise_damping_is_no_crossing(bah_sweep):
    """The in-plane modes 5 and 10 have g ~ 1e-15 of either sign: no false alarm."""
    assert np.max(np.abs(bah_sweep.damping_g[:, [4, 9]])) < 1e-10
    assert not [c for c in bah_sweep.crossings if c.mode in (5, 10)]


def test_tracking_by_eigenvector_not_sort_order(bah_sweep):
    """Modes 3 and 4 approach in frequency (coalescence at flutter): each mode's eigenvector
    stays correlated with itself from velocity to velocity."""
    from aeroelastic_jsbsim.method.flutter import mac

    for i in (2, 3):
        for a in range(1, BAH_VELOCITIES.size):
            prev, cur = bah_sweep.vectors[a - 1][:, i], bah_sweep.vectors[a][:, i]
            assert mac(prev[:, None], cur)[0] > 0.5


def test_theodorsen_typical_section_flutter():
    """Hodges & Pierce typical section: U/(b w_theta) = 2.184, w/w_theta = 0.649 (0.3 %)."""
    s = HODGES_PIERCE
    model = typical_section()
    scale = s.b * s.omega_theta
    v = np.linspace(1.5, 2.6, 23) * scale
    res = pk_sweep(model, s.rho, v, interpolation="smooth")
    flut = [c for c in res.crossings if c.kind == "flutter"]
    assert len(flut) == 1
    uf = flut[0].velocity / scale
    wf = flut[0].frequency_hz * 2 * np.pi / s.omega_theta
    print(f"typical section flutter U/(b w_theta) = {uf:.4f}, w/w_theta = {wf:.4f}")
    assert abs(uf - 2.184) / 2.184 < 0.003
    assert abs(wf - 0.649) / 0.649 < 0.003


def test_theodorsen_typical_section_divergence():
    """Static divergence: k_theta = 2 pi rho U^2 b^2 (1/2 + a) -> U/(b w) = sqrt(mu r^2 / (2 (1/2 + a)))."""
    s = HODGES_PIERCE
    model = typical_section()
    scale = s.b * s.omega_theta
    expected = np.sqrt(s.mu * s.r2 / (2 * (0.5 + s.a)))
    v = np.linspace(2.0, expected + 0.06, 47) * scale
    res = pk_sweep(model, s.rho, v, interpolation="smooth")
    div = [c for c in res.crossings if c.kind == "divergence"]
    assert len(div) == 1
    assert abs(div[0].velocity / scale - expected) / expected < 0.003


def test_convergence_failure_names_mode_and_velocity():
    def sysfun(om):  # eigenvalue i (2 + omega): the fixed point omega = 2 + omega has no solution
        out = np.zeros((om.size, 2, 2))
        out[:, 0, 1] = 2 + om
        out[:, 1, 0] = -(2 + om)
        return out

    with pytest.raises(ConvergenceError, match="mode 7 at velocity 12"):
        converge_roots(
            sysfun, [(1.0, 1j, np.array([1, 1j]))], max_iter=20, describe=lambda i: "mode 7 at velocity 12"
        )


def test_bad_sweep_arguments(bah_model):
    with pytest.raises(ValueError, match="increasing"):
        pk_sweep(bah_model, RHO, [100.0, 50.0])
    with pytest.raises(ValueError, match="density"):
        pk_sweep(bah_model, -1.0, [100.0])


def test_rigid_modes_follow_their_own_low_frequency_roots():
    """On a free-free model the theta mode carries the short period, not a zero root, and
    every p-k root is a root of the complete set (the ROM's eigenvalues)."""
    from aeroelastic_jsbsim.method.ptransform import build_rom
    from aeroelastic_jsbsim.sources.examples import strip_aircraft

    model = strip_aircraft("symmetric")
    res = pk_sweep(model, 1.225, [50.0, 60.0])
    it = model.index_of("theta")
    sp = res.roots[:, it]
    assert np.all(sp.imag > 0.5) and np.all(-sp.real / np.abs(sp) > 0.2)  # oscillatory, well damped
    rom = build_rom(model, 1.225, 60.0, axes="mfp")
    eig = rom.eigenvalues()
    for lam in res.roots[1]:
        assert np.min(np.abs(eig - lam)) <= 1e-8 * max(1.0, abs(lam))
