"""Theodorsen C(k), flap functions, section GAF and Sears function against independent truths.

Truths: published tables of C(k); closed-form thin-airfoil results; and a frequency-domain
discrete-vortex solution of the same 2-D problem (written here, sharing no code with the
module), Richardson-extrapolated in the panel count.
"""

import numpy as np
import pytest
from scipy.special import exp1

from aeroelastic_jsbsim.sources.theodorsen import (
    flap_functions,
    sears_function,
    section_gaf,
    section_gust_gaf,
    theodorsen_function,
)

# C(k) = F + iG, four-figure values of the standard tables (e.g. Bisplinghoff, Ashley &
# Halfman, Table 5-1; Fung, Table 6.1).
TABLE = [
    (0.05, 0.9090, -0.1305),
    (0.1, 0.8319, -0.1723),
    (0.2, 0.7276, -0.1886),
    (0.3, 0.6650, -0.1793),
    (0.5, 0.5979, -0.1507),
    (0.6, 0.5788, -0.1378),
    (0.8, 0.5541, -0.1165),
    (1.0, 0.5394, -0.1003),
    (2.0, 0.5130, -0.0577),
    (10.0, 0.5006, -0.0124),
]


@pytest.mark.parametrize(("k", "f", "g"), TABLE)
def test_theodorsen_table(k, f, g):
    c = theodorsen_function(k)
    assert abs(c.real - f) < 1.5e-4
    assert abs(c.imag - g) < 1.5e-4


def test_theodorsen_limits_and_vectorisation():
    assert theodorsen_function(0.0) == 1.0
    assert abs(theodorsen_function(1e-7) - 1.0) < 1e-5
    assert abs(theodorsen_function(1e5) - 0.5) < 1e-5
    ks = np.array([0.0, 0.1, 1.0])
    out = theodorsen_function(ks)
    assert out.shape == (3,)
    np.testing.assert_allclose(out[1:], [theodorsen_function(0.1), theodorsen_function(1.0)])
    # small-k expansion: G ~ k (ln(k/2) + Euler gamma)  (exp(+i omega t): G < 0)
    k = 1e-4
    assert abs(theodorsen_function(k).imag - k * (np.log(k / 2) + np.euler_gamma)) < 1e-2 * k


def test_sears_limits():
    assert abs(sears_function(0.0) - 1.0) < 1e-12
    for k in (20.0, 50.0):
        assert abs(abs(sears_function(k)) - 1 / np.sqrt(2 * np.pi * k)) < 0.02 / np.sqrt(2 * np.pi * k)


# ----------------------------------------------------------------------------- independent 2-D solver
def _vortex_lattice(k, b, a, c=None, n=200, gust=False):
    """Frequency-domain lumped-vortex solution (exp(+i omega t)), U = rho = 1, per unit qbar.

    Bound vortices at panel 1/4 points, collocation at 3/4 points; the wake (vorticity
    -(i omega/U) Gamma exp(-i omega (x - b)/U), Kelvin) is lumped panel by panel for four
    chords, then integrated exactly (E1). Loads from the linearized unsteady Bernoulli
    equation. Returns rows (-L, M about a (nose up), hinge moment (TE down)) per column
    h (down), alpha (nose up), beta (TE down); or the upward-gust column.
    """
    kap = k / b
    w = kap
    edges = np.linspace(-b, b, n + 1)
    dx = edges[1] - edges[0]
    xv, xc = edges[:-1] + dx / 4, edges[:-1] + 3 * dx / 4
    infl = -1.0 / (2 * np.pi * (xc[:, None] - xv[None, :]))
    we = b + dx * np.arange(int(np.ceil(8 * b / dx)) + 1)
    gw = np.exp(-1j * kap * (we[1:] - b)) - np.exp(-1j * kap * (we[:-1] - b))
    wake = (-1.0 / (2 * np.pi * (xc[:, None] - (we[:-1] + dx / 4)[None, :])) * gw).sum(1)
    if kap > 0:
        d = we[-1] - xc
        far = np.exp(-1j * kap * (we[-1] - b)) * np.exp(1j * kap * d) * exp1(1j * kap * d)
        wake = wake - 1j * kap / (2 * np.pi) * far
    infl = infl + wake[:, None]
    if gust:
        rhs = [-np.exp(-1j * kap * xc)]
    else:
        shapes = [(-np.ones_like(xc), 0 * xc), (-(xc - a * b), -np.ones_like(xc))]
        if c is not None:
            on = xc > c * b
            shapes.append((np.where(on, -(xc - c * b), 0.0), np.where(on, -1.0, 0.0)))
        rhs = [1j * w * z + s for z, s in shapes]
    gam = np.linalg.solve(infl, np.array(rhs).T)
    lift = gam.sum(0) + 1j * w * ((b - xv) @ gam)
    xr = a * b
    mom = -((xv - xr) @ gam) - 0.5j * w * (((b - xr) ** 2 - (xv - xr) ** 2) @ gam)
    rows = [-lift, mom]
    if c is not None:
        xh = c * b
        on = xv > xh
        arm = np.where(on, ((b - xh) ** 2 - (xv - xh) ** 2) / 2, (b - xh) ** 2 / 2)
        rows.append(-(np.where(on, xv - xh, 0.0) @ gam) - 1j * w * (arm @ gam))
    return np.array(rows) / 0.5


def _extrapolated(*args, **kw):
    return 2 * _vortex_lattice(*args, n=240, **kw) - _vortex_lattice(*args, n=120, **kw)


@pytest.mark.parametrize(("a", "c", "b"), [(-0.2, 0.6, 1.0), (0.3, 0.2, 0.7), (-0.5, None, 1.3)])
@pytest.mark.parametrize("k", [0.0, 0.05, 0.4, 1.5, 3.0])
def test_section_gaf_against_vortex_lattice(k, a, c, b):
    q = section_gaf([k], b, a, c)[0]
    ref = _extrapolated(k, b, a, c)
    err = np.abs(q - ref)
    tol = 1e-3 * np.maximum(np.abs(ref), 1e-2 * np.abs(ref).max())
    assert np.all(err <= tol), (err / np.abs(ref)).round(5)


@pytest.mark.parametrize("k", [0.0, 0.1, 0.8, 2.5])
def test_sears_gust_against_vortex_lattice(k):
    b, a = 0.8, -0.3
    q = section_gust_gaf([k], b, a)[0]
    ref = _extrapolated(k, b, a, None, gust=True)[:, 0]
    np.testing.assert_allclose(q, ref, rtol=1e-3)


@pytest.mark.parametrize("c", [-0.5, 0.0, 0.4, 0.6, 0.8])
def test_flap_steady_closed_forms(c):
    b = 0.9
    q = section_gaf([1e-9], b, a=-0.5, c=c)[0].real
    # thin-airfoil theory: dCl/dbeta = 2 (sqrt(1-c^2) + arccos c); dCm_c/4/dbeta = -sqrt(1-c^2)(1+c)/2
    cl = -q[0, 2] / (2 * b)
    cm = q[1, 2] / (2 * b) ** 2
    assert abs(cl - 2 * (np.sqrt(1 - c * c) + np.arccos(c))) < 1e-6
    assert abs(cm + 0.5 * np.sqrt(1 - c * c) * (1 + c)) < 1e-6
    # steady lift slope of the section 2 pi per radian, at the quarter chord
    assert abs(-q[0, 1] / (2 * b) - 2 * np.pi) < 1e-6
    assert abs(q[1, 1]) < 1e-6


def test_flap_hinged_at_leading_edge_is_pitch():
    """Rotation about c = -1 is pitch plus plunge (a + 1) b of the reference axis."""
    k = np.array([0.02, 0.5, 2.0])
    b, a = 1.1, -0.2
    q = section_gaf(k, b, a, c=-1.0)
    t = np.array([[1, 0, (a + 1) * b], [0, 1, 1]], float)  # (h, alpha) per (h, alpha, beta)
    np.testing.assert_allclose(q[:, :2, 2], q[:, :2, :2] @ t[:, 2], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(q[:, 2, :], t[:, 2] @ q[:, :2, :], rtol=1e-9, atol=1e-12)


def test_apparent_mass_symmetric_positive():
    """The k^2 (non-circulatory inertia) part of Q is a symmetric positive-definite mass."""
    big = 1e5
    q = section_gaf([big], 1.0, a=-0.3, c=0.5)[0]
    # force -M_a e_ddot = +omega^2 M_a e, so Q -> k^2 M_a (per unit qbar, U = b = 1) as k -> inf
    ma = q.real / big**2
    np.testing.assert_allclose(ma, ma.T, rtol=1e-4, atol=1e-8)
    assert np.all(np.linalg.eigvalsh(0.5 * (ma + ma.T)) > 0)
    # plunge apparent mass: pi rho b^2 / qbar * U^2 / b^2 = 2 pi
    assert abs(ma[0, 0] - 2 * np.pi) < 1e-6 * 2 * np.pi


def test_flap_functions_known_values():
    t = flap_functions(1.0)
    assert all(abs(getattr(t, f"T{i}")) < 1e-12 for i in (1, 2, 3, 4, 5, 7, 8, 10, 11, 12))
    t = flap_functions(0.0, a=0.0)
    # c = 0 (mid-chord hinge): T1 = -2/3, T4 = -pi/2, T10 = 1 + pi/2, T11 = 2 + pi/2, T12 = 2 - pi/2
    np.testing.assert_allclose(
        [t.T1, t.T4, t.T10, t.T11, t.T12],
        [-2 / 3, -np.pi / 2, 1 + np.pi / 2, 2 + np.pi / 2, 2 - np.pi / 2],
        rtol=1e-12,
    )
    with pytest.raises(ValueError):
        flap_functions(1.5)
