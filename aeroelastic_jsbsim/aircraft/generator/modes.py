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
    """Modes and generalized matrices (ft, slug, s) of the generated stick model (docs/method.md §1).

    Attributes
    ----------
    labels : tuple of str
        N generalized coordinates: the six rigid-body labels, then ``eNN_<description>``.
    descriptions : tuple of str
        One :func:`describe_modes` name per elastic mode.
    frequency_hz : numpy.ndarray, shape (n_elastic,)
        Elastic natural frequencies (Hz).
    phi : numpy.ndarray, shape (n_dof, N)
        Mode shapes, rigid then elastic (ft and rad per unit generalized coordinate).
    mass, stiffness, damping : numpy.ndarray, shape (N, N)
        Generalized mass mu, stiffness kappa and damping gamma.
    """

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

    Examples
    --------
    The names :func:`build_modes` gives flex737's modes (``st`` and ``ms`` as in its example):

    >>> describe_modes(st, beam.mass_matrix(st.model), ms.phi[:, 6:])[:2]  # doctest: +SKIP
    ['sym-wing-bending-1', 'anti-wing-bending-1']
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
    """Rigid modes about ``cg`` and at least ``min_elastic`` elastic modes up to ``max_frequency_hz``.

    The generalized matrices of docs/method.md §1. The joints between the surfaces and the
    fuselage are rigid links (constraints), the elastic modes are free-free eigenvectors of
    the linked structure, made mass-orthogonal to the six rigid-body modes (mean axes) and
    scaled to a largest translation of +1 ft; the generalized mass is diagonal in the elastic
    block and has no rigid/elastic coupling, the stiffness is omega^2 mu and the damping
    2 zeta omega mu, both zero in the rigid block. Each elastic mode is named by
    :func:`describe_modes` (label ``e01_sym_wing_bending_1``).

    Parameters
    ----------
    st : Structure
        The calibrated stick model
        (:func:`~aeroelastic_jsbsim.aircraft.generator.structure.build_structure`), 6 DOF a node.
    cg : numpy.ndarray, shape (3,)
        Centre of gravity (ft) in the structural frame (paper axes: X aft, Y starboard, Z up),
        the reference point of the rigid-body modes.
    max_frequency_hz : float
        Every elastic mode up to this frequency (Hz) is kept.
    min_elastic : int
        Least number of elastic modes, when fewer lie below ``max_frequency_hz``.
    damping_ratio : float
        Modal damping ratio zeta of every elastic mode (dimensionless).

    Returns
    -------
    ModeSet
        ``labels`` (the six :data:`~aeroelastic_jsbsim.model.modal.RIGID_LABELS`, then
        ``eNN_...``), ``descriptions`` (n_elastic,), ``frequency_hz`` (n_elastic,), ``phi``
        (n_dof, N) with N = 6 + n_elastic (ft and rad per unit of each generalized
        coordinate), ``mass`` (N, N; slug, slug ft, slug ft^2 by coordinate), ``stiffness``
        and ``damping`` (N, N; the mass times 1/s^2 and 1/s).

    Raises
    ------
    ValueError
        The linked structure has a mechanism, or its rigid-body modes are not at zero
        frequency (:func:`~aeroelastic_jsbsim.sources.beam.free_free_modes`).

    Examples
    --------
    The flex737 stick model (needs JSBSim to read the aircraft; about a second of work):

    >>> from aeroelastic_jsbsim.aircraft.generator.geometry import build_geometry
    >>> from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import read_jsbsim_aircraft
    >>> from aeroelastic_jsbsim.aircraft.generator.spec import load_spec
    >>> from aeroelastic_jsbsim.aircraft.generator.structure import build_structure
    >>> spec = load_spec("aircraft/flex737/spec.toml")  # doctest: +SKIP
    >>> jsb = read_jsbsim_aircraft(spec)  # doctest: +SKIP
    >>> st, _ = build_structure(spec, jsb, build_geometry(spec, jsb))  # doctest: +SKIP
    >>> ms = build_modes(st, jsb.cg_ft, spec.max_frequency_hz, spec.min_elastic_modes, 0.02)  # doctest: +SKIP
    >>> ms.labels[:7]  # doctest: +SKIP
    ('f', 'g', 'h', 'phi', 'theta', 'psi', 'e01_sym_wing_bending_1')
    >>> ms.phi.shape == (st.model.n_dof, len(ms.labels))  # doctest: +SKIP
    True
    """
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
