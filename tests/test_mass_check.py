"""The rigid-body check against sums over point masses (CG and inertia computed directly)."""

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft import mass_check
from aeroelastic_jsbsim.model import rigid
from aeroelastic_jsbsim.model.modal import ModalModel

RNG = np.random.default_rng(5)
XYZ = RNG.uniform(-20.0, 20.0, (12, 3))  # ft, structural frame (x aft, y right, z up)
M = RNG.uniform(1.0, 30.0, 12)  # slug


def _point_mass_model(ref_point_ft, labels=("f", "g", "h", "phi", "theta", "psi")) -> ModalModel:
    phi = rigid.rigid_body_modes(XYZ, ref_point_ft)
    mm = np.zeros((6 * len(M), 6 * len(M)))
    for i, m in enumerate(M):
        mm[6 * i : 6 * i + 3, 6 * i : 6 * i + 3] = m * np.eye(3)
    cols = [rigid.RIGID_ORDER.index(c) for c in labels]
    mu = phi[:, cols].T @ mm @ phi[:, cols]
    n = len(labels)
    k = np.array([0.0, 0.5])
    return ModalModel(
        mass=mu,
        stiffness=np.zeros((n, n)),
        k=k,
        gaf=np.zeros((2, n, n), complex),
        ref_length=5.0,
        mach=0.5,
        mode_labels=tuple(labels),
        units="US",
        source="point masses",
    )


def _direct():
    mass = M.sum()
    cg = (M[:, None] * XYZ).sum(0) / mass
    r = XYZ - cg
    inertia = np.array(
        [
            (M * (r[:, 1] ** 2 + r[:, 2] ** 2)).sum(),
            (M * (r[:, 0] ** 2 + r[:, 2] ** 2)).sum(),
            (M * (r[:, 0] ** 2 + r[:, 1] ** 2)).sum(),
        ]
    )
    return mass, cg, inertia


@pytest.mark.parametrize("ref", [None, np.array([3.0, -1.0, 2.0])])
def test_model_rigid_block_gives_mass_cg_and_inertia_of_the_point_masses(ref):
    mass, cg, inertia = _direct()
    ref = cg if ref is None else ref
    p = mass_check.model_rigid_properties(_point_mass_model(ref), ref)
    assert p.mass_slug == pytest.approx(mass, rel=1e-12)
    assert np.allclose(p.cg_ft, cg, rtol=0, atol=1e-10)
    assert np.allclose(p.inertia_slugft2, inertia, rtol=1e-12)


def test_si_model_is_converted_to_slug_and_ft():
    mass, cg, inertia = _direct()
    m = _point_mass_model(cg)
    from dataclasses import replace

    from aeroelastic_jsbsim import units

    # translations carry kg; rotations kg m^2 = slug ft^2 * KG_PER_SLUG * 0.3048^2
    mu = m.mass.copy() * units.KG_PER_SLUG
    mu[3:, 3:] *= 0.3048**2
    mu[:3, 3:] *= 0.3048
    mu[3:, :3] *= 0.3048
    si = replace(m, mass=mu, units="SI")
    p = mass_check.model_rigid_properties(si, cg)
    assert p.mass_slug == pytest.approx(mass, rel=1e-12)
    assert np.allclose(p.inertia_slugft2, inertia, rtol=1e-12)


def test_mismatch_is_refused_with_both_values_and_within_tolerance_passes():
    mass, cg, inertia = _direct()
    good = mass_check.RigidBodyProperties(mass, cg, inertia)
    near = mass_check.RigidBodyProperties(mass * 1.015, cg + [0.1, 0.0, 0.0], inertia * 0.985)
    mass_check.require_match(near, good, ref_chord_ft=12.31, what="x")
    far = mass_check.RigidBodyProperties(mass * 5.2, cg, inertia * 3.0)
    with pytest.raises(mass_check.MassMismatchError) as err:
        mass_check.require_match(far, good, ref_chord_ft=12.31, what="flex737 on B747")
    msg = str(err.value)
    assert "flex737 on B747" in msg and "mass" in msg and "Ixx" in msg and "\n" not in msg
    assert f"{mass * 5.2:.6g}" in msg and f"{mass:.6g}" in msg


def test_clamped_model_has_no_rigid_mass():
    m = _point_mass_model(np.zeros(3), labels=("phi", "theta"))
    with pytest.raises(mass_check.MassMismatchError, match="clamped"):
        mass_check.model_rigid_properties(m, np.zeros(3))
