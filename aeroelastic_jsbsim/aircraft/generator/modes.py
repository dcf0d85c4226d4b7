"""Free-free modes of the generated stick model: rigid-body modes about the CG, mean-axis elastic modes.

The generalized matrices follow docs/method.md §1: rigid-body unit motions about the CG first
(f, g, h, phi, theta, psi), then the elastic modes scaled to a largest translation of 1 ft, with
modal damping at a given ratio. Each elastic mode is named by its symmetry and the component
and deformation that hold most of its strain energy (``e03_sym_wing_bending_2``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.aircraft.generator.structure import Structure
from aeroelastic_jsbsim.model import rigid
from aeroelastic_jsbsim.model.modal import RIGID_LABELS
from aeroelastic_jsbsim.sources import beam

_WORDS = {"bend_w": "bending", "bend_v": "fore-aft", "torsion": "torsion", "axial": "axial"}
_COMPONENT = {"wing": "wing", "htail": "htail", "fin": "fin", "fuselage": "fuselage", "joint": "joint"}
_FUSELAGE = {"bend_w": "vertical", "bend_v": "lateral", "torsion": "torsion", "axial": "axial"}


@dataclass(frozen=True)
class ModeSet:
    """Modes and generalized matrices (ft, slug, s)."""

    labels: tuple
    descriptions: tuple
    frequency_hz: np.ndarray  # elastic
    phi: np.ndarray  # (ndof, N) rigid then elastic
    mass: np.ndarray  # (N, N)
    stiffness: np.ndarray
    damping: np.ndarray


def _word(component: str, part: str) -> str:
    if component == "joint":
        return "joint"
    if component == "fuselage":
        return f"fuselage-{_FUSELAGE[part]}"
    return f"{_COMPONENT[component]}-{_WORDS[part]}"


def describe_modes(st: Structure, mass_matrix: np.ndarray, phis: np.ndarray) -> list[str]:
    """Names like ``sym-wing-bending-1`` from symmetry and the largest strain-energy share.

    Parameters
    ----------
    st : Structure
        The stick model the modes belong to.
    mass_matrix : numpy.ndarray, shape (n_dof, n_dof)
        Its mass matrix (slug, slug ft^2).
    phis : numpy.ndarray, shape (n_dof, n_modes)
        Elastic mode shapes.

    Returns
    -------
    list of str
        One name per mode: ``sym``, ``anti`` or ``mixed``, the component and part with the largest
        strain energy, and a count per name.
    """
    mirror = beam.mirror_dofs(st.model)
    out, count = [], {}
    for j in range(phis.shape[1]):
        en = beam.mode_energy(st.model, mass_matrix, phis[:, j])
        best = max(
            ((c, p, v) for c, parts in en.strain.items() for p, v in parts.items()), key=lambda t: t[2]
        )
        sym = beam.symmetry_of(phis[:, j], mirror, mass_matrix)
        tag = "sym" if sym > 0.5 else ("anti" if sym < -0.5 else "mixed")
        base = f"{tag}-{_word(best[0], best[1])}"
        count[base] = count.get(base, 0) + 1
        out.append(f"{base}-{count[base]}")
    return out


def build_modes(
    st: Structure, cg: np.ndarray, max_frequency_hz: float, min_elastic: int, damping_ratio: float
) -> ModeSet:
    """Rigid modes about ``cg`` and at least ``min_elastic`` elastic modes up to ``max_frequency_hz``."""
    # The joints between surfaces and fuselage are rigid: constraints (the surface root moves
    # with its fuselage node), not stiff elements, which made K ill-conditioned next to the
    # small rotary inertias (frequencies moved by ~5e-5 with the BLAS thread count).
    joints = [el for el in st.model.elements if el.component == "joint"]
    elastic = beam.StickModel(
        st.model.xyz,
        tuple(el for el in st.model.elements if el.component != "joint"),
        st.model.masses,
        st.model.node_component,
    )
    T, _ = beam.rigid_link_transformation(st.model.xyz, [(el.n1, el.n2) for el in joints], st.model.n_dof)
    stiff = T.T @ beam.stiffness_matrix(elastic) @ T
    mass = beam.mass_matrix(st.model)
    modes = beam.free_free_modes(
        0.5 * (stiff + stiff.T), T.T @ mass @ T, n_elastic=min_elastic, max_frequency_hz=max_frequency_hz
    )
    phi_r = rigid.rigid_body_modes(st.model.xyz, cg)
    phi_e = beam.scale_to_max_translation(beam.mean_axes(T @ modes.shapes, phi_r, mass))
    phi = np.hstack([phi_r, phi_e])
    mu = phi.T @ mass @ phi
    mu = 0.5 * (mu + mu.T)
    w = 2 * np.pi * modes.frequency_hz
    kappa = np.zeros_like(mu)
    gamma = np.zeros_like(mu)
    me = np.diag(mu)[6:]
    kappa[6:, 6:] = np.diag(w**2 * me)
    gamma[6:, 6:] = np.diag(2 * damping_ratio * w * me)
    # The elastic block of mu is diagonal to round-off (eigenvectors); keep it exactly diagonal
    # and the rigid/elastic coupling exactly zero (mean axes), so that mu, kappa, gamma share axes.
    mu_clean = np.zeros_like(mu)
    mu_clean[:6, :6] = mu[:6, :6]
    mu_clean[6:, 6:] = np.diag(me)
    desc = describe_modes(st, mass, phi_e)
    labels = tuple(RIGID_LABELS) + tuple(f"e{i + 1:02d}_{d.replace('-', '_')}" for i, d in enumerate(desc))
    return ModeSet(labels, tuple(desc), modes.frequency_hz, phi, mu_clean, kappa, gamma)
