"""GAF interpolation in k and the first-order approximation (docs/method.md §2)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.method.aero import Aerodynamics, GafTable
from aeroelastic_jsbsim.sources.examples import typical_section
from aeroelastic_jsbsim.sources.theodorsen import theodorsen_function


@pytest.fixture(scope="module")
def model():
    return typical_section(n_k=40)


def test_linear_interpolation_is_exact_at_nodes_and_linear_between(model):
    tab = GafTable(model.k, model.gaf, "linear")
    assert np.allclose(tab(model.k), model.gaf, rtol=0, atol=0)
    k0, k1 = model.k[10], model.k[11]
    mid = tab(0.25 * k0 + 0.75 * k1)
    assert np.allclose(mid, 0.25 * model.gaf[10] + 0.75 * model.gaf[11])


def test_extrapolation_above_the_table_is_linear_like_nastran(model):
    tab = GafTable(model.k, model.gaf, "linear")
    k = model.k
    kx = k[-1] + 2.0 * (k[-1] - k[-2])
    assert np.allclose(tab(kx), model.gaf[-1] + 2.0 * (model.gaf[-1] - model.gaf[-2]))


def test_smooth_interpolation_tracks_theodorsen_between_nodes(model):
    """Between table points the cubic spline follows the exact C(k) far better than linear."""
    tab_s = GafTable(model.k, model.gaf, "smooth")
    tab_l = GafTable(model.k, model.gaf, "linear")
    kq = np.sqrt(model.k[5:-5] * model.k[6:-4])  # geometric midpoints
    # reference: the same exact-Theodorsen builder tabulated ten times more densely
    dense = typical_section(n_k=400)
    ref = GafTable(dense.k, dense.gaf, "smooth")(kq)
    err_s = np.max(np.abs(tab_s(kq) - ref)) / np.max(np.abs(ref))
    err_l = np.max(np.abs(tab_l(kq) - ref)) / np.max(np.abs(ref))
    assert err_s < 1e-3 and err_s < err_l / 5


def test_first_order_fit_and_its_zero_frequency_limit(model):
    """alpha = Re Q, beta = Im Q / omega (Eq. 5); beta -> (b/U) dIm Q/dk at k = 0, continuously."""
    aero = Aerodynamics(model, "linear")
    U = 50.0
    w = 7.0
    fo = aero.first_order(w, U)
    q = GafTable(model.k, model.gaf, "linear")(w * model.ref_length / U)
    assert np.allclose(fo.alpha, q.real) and np.allclose(fo.beta, q.imag / w)
    lim = aero.first_order(0.0, U)
    small = aero.first_order(1e-7, U)
    assert np.allclose(small.beta, lim.beta, rtol=1e-6, atol=1e-12)
    assert np.allclose(small.alpha, lim.alpha, rtol=1e-6, atol=1e-12)
    # The limit from the data agrees with Theodorsen's: Im Q_hh / k -> -4 pi F(0) = -4 pi for plunge
    # positive down (force -L per unit h, per unit qbar, b = 1).
    ih = model.mode_labels.index("plunge")
    assert lim.beta[ih, ih] * U / model.ref_length == pytest.approx(
        -4 * np.pi * theodorsen_function(0.0).real, rel=0.02
    )


def test_interpolation_method_is_checked(model):
    with pytest.raises(ValueError, match="interpolation method"):
        GafTable(model.k, model.gaf, "cubic")
