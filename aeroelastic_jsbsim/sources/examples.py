"""Built-in test models with an independent truth: Theodorsen sections and strips.

Two builders, both returning a :class:`~aeroelastic_jsbsim.model.modal.ModalModel` in the
conventions of docs/method.md §1 (Nastran QHH: GAF per unit qbar, exp(+i omega t),
equations ``mu e_ddot + gamma e_dot + kappa e = qbar Q(k) e + qbar Qc dc - mu_c dc_ddot +
qbar Qg wg/U``, k = omega b / U):

* :func:`typical_section` -- the 2-DOF (plunge, pitch) section of Hodges & Pierce Ch. 5,
  optionally with Theodorsen's trailing-edge flap as a control;
* :func:`strip_aircraft` -- a free-free light-transport-like aircraft of Theodorsen strips on
  a lumped-mass beam structure, with rigid-body modes in the paper's mean-flight-path axes.

Both are Mach 0 (incompressible) and SI. Their k tables start at a small positive k and
set ``real_root_k = k[0]``: 2-D aerodynamics has a k ln k term, so the body-axis quotients
of docs/method.md §5 diverge like ln k (no k -> 0 limit exists).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from aeroelastic_jsbsim.model.modal import ModalModel
from aeroelastic_jsbsim.sources.beam import (
    BeamElement,
    LumpedMass,
    StickModel,
    mass_matrix,
    skew,
    stiffness_matrix,
)
from aeroelastic_jsbsim.sources.theodorsen import section_gaf, section_gust_gaf

# ---------------------------------------------------------------------------------------------
# Typical section
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TypicalSection:
    """Parameters of the Hodges & Pierce typical section (Ch. 5, the p-k flutter example).

    Non-dimensional data from Hodges & Pierce: ``a`` (elastic axis, semi-chords aft of
    mid-chord), ``x_theta`` (mass centre aft of the elastic axis, semi-chords), ``mu`` =
    m / (pi rho b^2), ``r2`` = I_P / (m b^2) (about the elastic axis), ``sigma`` =
    omega_h / omega_theta. Dimensional choices: ``b`` (m), ``rho`` (kg/m^3), ``omega_theta``
    (rad/s). The section is 1 m of span; masses in kg, stiffnesses in N/m and N m/rad.

    Flap (only with ``flap=True``): hinge at ``flap_c`` semi-chords, flap mass centre at
    ``flap_xcg`` semi-chords, flap mass ``flap_mass_ratio * m`` with radius of gyration
    ``flap_rg`` semi-chords about its own mass centre. The flap mass is part of m (its
    static moment and inertia are inside x_theta and r2 with the flap at zero); only its
    coupling to the flap rotation is added, as ``control_mass``.

    Expected p-k flutter point of the no-flap section (Hodges & Pierce):
    U/(b omega_theta) = 2.184, omega/omega_theta = 0.649.
    """

    a: float = -0.2
    x_theta: float = 0.1
    mu: float = 20.0
    r2: float = 6.0 / 25.0
    sigma: float = 0.4
    b: float = 1.0
    rho: float = 1.225
    omega_theta: float = 2.0 * np.pi * 5.0
    flap_c: float = 0.6
    flap_xcg: float = 0.8
    flap_mass_ratio: float = 0.02
    flap_rg: float = 0.1

    @property
    def m(self) -> float:
        """Mass per unit span (kg/m)."""
        return self.mu * np.pi * self.rho * self.b**2

    @property
    def omega_h(self) -> float:
        """Plunge frequency sigma omega_theta (rad/s)."""
        return self.sigma * self.omega_theta

    @property
    def i_theta(self) -> float:
        """Pitch inertia about the elastic axis (kg m^2 / m)."""
        return self.m * self.b**2 * self.r2

    @property
    def s_beta(self) -> float:
        """Flap static moment about the hinge (kg m / m), positive for a mass centre aft of it."""
        return self.flap_mass_ratio * self.m * (self.flap_xcg - self.flap_c) * self.b

    @property
    def i_beta(self) -> float:
        """Flap inertia about the hinge (kg m^2 / m)."""
        mf = self.flap_mass_ratio * self.m
        return mf * self.b**2 * (self.flap_rg**2 + (self.flap_xcg - self.flap_c) ** 2)

    def speed_index(self, speed: float) -> float:
        """Speed index of a true airspeed.

        Parameters
        ----------
        speed : float
            True airspeed U (m/s).

        Returns
        -------
        float
            U / (b omega_theta) (dimensionless).
        """
        return speed / (self.b * self.omega_theta)


HODGES_PIERCE = TypicalSection()
"""The default section; the reference flutter point is below."""
HP_FLUTTER_SPEED_INDEX = 2.184
"""U_F / (b omega_theta) of the Hodges & Pierce section (p-k)."""
HP_FLUTTER_FREQUENCY_RATIO = 0.649
"""omega_F / omega_theta of the Hodges & Pierce section."""


def default_k_table(n_k: int = 60, k_min: float = 1e-3, k_max: float = 3.0) -> np.ndarray:
    """Log-spaced reduced frequencies (no k = 0: see the module docstring).

    Parameters
    ----------
    n_k : int
        Number of values.
    k_min, k_max : float
        Smallest and largest reduced frequency k = omega b / U.

    Returns
    -------
    numpy.ndarray, shape (n_k,)
        Increasing reduced frequencies.

    Examples
    --------
    >>> default_k_table(3, 0.01, 1.0).tolist()
    [0.01, 0.1, 1.0]
    """
    return np.geomspace(k_min, k_max, n_k)


def typical_section(
    n_k: int = 60,
    flap: bool = False,
    section: TypicalSection = HODGES_PIERCE,
    k_min: float = 1e-3,
    k_max: float = 3.0,
    gust: bool = True,
) -> ModalModel:
    """The Theodorsen typical section of Hodges & Pierce Ch. 5 as a :class:`~.ModalModel`.

    Modes: ``plunge`` (h of the elastic axis, positive DOWN, m) and ``pitch`` (theta about
    the elastic axis, positive nose up, rad), as in Hodges & Pierce Ch. 5:
    ``m (h_dd + b x_theta theta_dd) + k_h h = -L``, ``m b x_theta h_dd + I_P theta_dd +
    k_theta theta = M``, with Theodorsen's L and M (:func:`~.theodorsen.section_gaf`).

    Parameters
    ----------
    n_k, k_min, k_max : int, float, float
        Table size and range of reduced frequency (k = omega b / U), log-spaced.
    flap : bool
        Add Theodorsen's trailing-edge flap (hinge ``section.flap_c``) as control ``flap``
        (rad, trailing edge down), with ``control_mass`` = (S_beta, I_beta + b (c - a) S_beta).
    section : TypicalSection
        The parameters.
    gust : bool
        Add the Sears gust GAF ``vertical`` (upward gust, per unit wg/U, phase referred
        to the leading edge: exp(-i k (x - x_LE)/b) with x - x_LE = b at mid-chord).

    Returns
    -------
    ModalModel
        Unit span, SI, Mach 0; stations ``leading_edge``, ``elastic_axis``,
        ``trailing_edge`` (Z up translation; the flap's own motion is not a mode and is not
        included); ``real_root_k = k[0]``.

    Examples
    --------
    >>> model = typical_section(flap=True)
    >>> model.mode_labels, model.control_names, model.units
    (('plunge', 'pitch'), ('flap',), 'SI')
    >>> bool(model.real_root_k == model.k[0])
    True
    """
    s = section
    k = default_k_table(n_k, k_min, k_max)
    c = s.flap_c if flap else None
    q = section_gaf(k, s.b, s.a, c)
    mass = np.array([[s.m, s.m * s.b * s.x_theta], [s.m * s.b * s.x_theta, s.i_theta]])
    stiff = np.diag([s.m * s.omega_h**2, s.i_theta * s.omega_theta**2])
    extra = {}
    if flap:
        extra.update(
            control_gaf=q[:, :2, 2:3],
            control_names=("flap",),
            control_mass=np.array([[s.s_beta], [s.i_beta + s.b * (s.flap_c - s.a) * s.s_beta]]),
        )
    if gust:
        phase = np.exp(-1j * k * 1.0)  # mid-chord is one semi-chord behind the leading edge
        extra.update(
            gust_gaf=(section_gust_gaf(k, s.b, s.a) * phase[:, None])[:, :, None], gust_names=("vertical",)
        )
    xs = np.array([-1.0, s.a, 1.0])
    modes = np.zeros((3, 3, 2))
    modes[:, 2, 0] = -1.0  # plunge is positive down; stations report Z up
    modes[:, 2, 1] = -(xs - s.a) * s.b  # nose up moves points aft of the axis down
    return ModalModel(
        mass=mass,
        stiffness=stiff,
        k=k,
        gaf=q[:, :2, :2],
        ref_length=s.b,
        mach=0.0,
        mode_labels=("plunge", "pitch"),
        station_names=("leading_edge", "elastic_axis", "trailing_edge"),
        station_modes=modes,
        units="SI",
        real_root_k=float(k[0]),
        source="examples.typical_section" + ("(flap)" if flap else ""),
        **extra,
    )


# ---------------------------------------------------------------------------------------------
# Strip aircraft
# ---------------------------------------------------------------------------------------------

_EX, _EY, _EZ = np.eye(3)


def _link(offset: np.ndarray) -> np.ndarray:
    """(3, 6) map from node (translation, rotation) to the translation of a point at ``offset``."""
    return np.hstack([np.eye(3), -skew(np.asarray(offset, float))])


@dataclass(frozen=True)
class StripAircraftParams:
    """Geometry, mass and stiffness of the built-in strip aircraft (SI; X aft, Y right, Z up).

    Positions are from the nose (X) and the plane of symmetry; the builder refers them to
    the computed CG. The wing is straight and unswept, its beam on the elastic axis; the
    horizontal tail and fin are rigid, fixed to the last fuselage node; the engines are point
    masses ahead of the wing elastic axis.
    """

    # wing
    wing_le_x: float = 6.0
    wing_chord: float = 1.8
    wing_ea: float = 0.40  # elastic axis, fraction of chord
    wing_cg: float = 0.45  # section mass centre, fraction of chord
    wing_node_y: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0)
    wing_semispan: float = 8.5
    wing_strip_root_y: float = 0.5
    wing_node_mass: float = 50.0
    wing_ei_vertical: float = 5.0e6
    wing_ei_chordwise: float = 5.0e8
    wing_gj: float = 2.5e6
    engine_y: float = 2.0
    engine_mass: float = 350.0
    engine_dx: float = -1.2  # ahead of the elastic axis
    engine_inertia: float = 40.0
    aileron_nodes: tuple[int, ...] = (5, 6, 7)  # indices into wing_node_y
    aileron_c: float = 0.5  # hinge, semi-chords aft of mid-chord (75 % chord)
    aileron_mass: float = 3.0  # per strip, at the aileron's mid-chord
    # fuselage
    fus_x: tuple[float, ...] = (0.0, 2.0, 4.0, 6.72, 9.0, 11.5, 14.6)
    fus_mass: tuple[float, ...] = (100.0, 250.0, 550.0, 1200.0, 1000.0, 650.0, 150.0)
    fus_ei: float = 6.0e7
    fus_gj: float = 5.0e7
    fus_radius: float = 0.9
    # horizontal tail (all-moving, hinge at its quarter chord)
    htail_le_x: float = 14.4
    htail_chord: float = 0.9
    htail_strip_y: tuple[float, ...] = (0.5, 1.5, 2.5)
    htail_strip_width: float = 1.0
    htail_strip_mass: float = 8.0
    # fin (all-moving rudder, hinge at its quarter chord)
    fin_le_x: float = 14.0
    fin_chord: float = 1.4
    fin_strip_z: tuple[float, ...] = (1.1, 2.1)
    fin_strip_width: float = 1.0
    fin_strip_mass: float = 15.0
    # stations
    pilot_x: float = 2.0
    pilot_z: float = 0.4
    tail_x: float = 15.5
    axial_ea: float = 1.0e9


def _mass(node: int, offset, mass: float, inertia, surface: str = "") -> LumpedMass:
    """Lumped mass; its ``group`` names the control surface it moves with ("" for none)."""
    return LumpedMass(node, float(mass), np.asarray(offset, float), np.asarray(inertia, float), surface)


@dataclass(frozen=True)
class Strip:
    """A Theodorsen strip on node ``node``: mid-chord at ``offset``, unit ``normal`` (lift direction).

    Attributes
    ----------
    node : int
        The node it is attached to.
    offset : numpy.ndarray, shape (3,)
        Mid-chord relative to the node (m, paper axes).
    normal : numpy.ndarray, shape (3,)
        Unit lift direction.
    semichord, width : float
        Semi-chord b_s and spanwise width (m).
    surface : str
        ``wing``, ``htail`` or ``fin``.
    flap : bool
        Marks the aileron strips.
    """

    node: int
    offset: np.ndarray
    normal: np.ndarray
    semichord: float
    width: float
    surface: str
    flap: bool = False


@dataclass
class StripAircraftLayout:
    """The discretized aircraft; all positions relative to the CG (paper axes).

    Attributes
    ----------
    nodes : numpy.ndarray, shape (nn, 3)
        Node positions (m, paper axes, relative to the CG).
    mirror : numpy.ndarray of int, shape (nn,)
        The mirror node of each node (XZ plane).
    elements : list of beam.BeamElement
        The beam elements.
    masses : list of beam.LumpedMass
        The lumped masses (kg, kg m^2).
    strips : list of Strip
        The Theodorsen strips.
    cg : numpy.ndarray, shape (3,)
        The CG measured from the nose (m).
    hinges : dict
        Control surface -> (a point on its hinge line, m; its positive rotation axis).
    stations : dict
        Station name -> (node, offset m).
    """

    nodes: np.ndarray
    mirror: np.ndarray
    elements: list = field(default_factory=list)
    masses: list = field(default_factory=list)
    strips: list = field(default_factory=list)
    cg: np.ndarray = field(default_factory=lambda: np.zeros(3))
    hinges: dict = field(default_factory=dict)
    stations: dict = field(default_factory=dict)

    @property
    def total_mass(self) -> float:
        """Sum of the lumped masses (kg)."""
        return float(sum(m.mass for m in self.masses))

    def position(self, node: int, offset) -> np.ndarray:
        """Position of a point attached to a node.

        Parameters
        ----------
        node : int
            The node.
        offset : array_like, shape (3,)
            The point relative to the node (m, paper axes).

        Returns
        -------
        numpy.ndarray, shape (3,)
            Its position (m, paper axes, relative to the CG).
        """
        return self.nodes[node] + np.asarray(offset, float)

    def inertia_about_cg(self) -> np.ndarray:
        """Inertia tensor about the CG from the lumped masses (parallel axes).

        Returns
        -------
        numpy.ndarray, shape (3, 3)
            The inertia tensor (kg m^2, paper axes; off-diagonal = minus the products).
        """
        j = np.zeros((3, 3))
        for m in self.masses:
            r = self.position(m.node, m.offset)
            j += m.inertia + m.mass * (r @ r * np.eye(3) - np.outer(r, r))
        return j

    def strip_area(self, surface: str | None = None) -> float:
        """Planform area of the strips of one surface.

        Parameters
        ----------
        surface : {"wing", "htail", "fin"}, optional
            The surface; all strips for None.

        Returns
        -------
        float
            The area (m^2).
        """
        return float(sum(2 * s.semichord * s.width for s in self.strips if surface in (None, s.surface)))


def strip_aircraft_layout(p: StripAircraftParams = StripAircraftParams()) -> StripAircraftLayout:
    """Nodes, beam elements, lumped masses, strips, hinges and stations of the strip aircraft.

    Parameters
    ----------
    p : StripAircraftParams
        Geometry, masses and stiffnesses (SI).

    Returns
    -------
    StripAircraftLayout
        The discretized aircraft, positions relative to its CG.

    Raises
    ------
    ValueError
        When no fuselage node lies on the wing elastic axis.

    Examples
    --------
    The positions are relative to the CG, so the masses' first moment vanishes:

    >>> import numpy as np
    >>> lay = strip_aircraft_layout()
    >>> moment = sum(m.mass * lay.position(m.node, m.offset) for m in lay.masses)
    >>> lay.total_mass, bool(np.allclose(moment, 0.0, atol=1e-9))
    (5496.0, True)
    """
    x_ea = p.wing_le_x + p.wing_ea * p.wing_chord
    fus_x = np.array(p.fus_x, float)
    wy = np.array(p.wing_node_y, float)
    nf, nw = fus_x.size, wy.size
    i_root = int(np.argmin(np.abs(fus_x - x_ea)))
    if abs(fus_x[i_root] - x_ea) > 1e-9:
        raise ValueError("a fuselage node must lie on the wing elastic axis")
    nodes = np.vstack(
        [
            np.c_[fus_x, np.zeros((nf, 2))],
            np.c_[np.full(nw, x_ea), wy, np.zeros(nw)],
            np.c_[np.full(nw, x_ea), -wy, np.zeros(nw)],
        ]
    )
    mirror = np.r_[np.arange(nf), np.arange(nf + nw, nf + 2 * nw), np.arange(nf, nf + nw)]
    lay = StripAircraftLayout(nodes=nodes, mirror=mirror)
    # beam elements: (i, j, EA, GJ, EI vertical (about local y), EI lateral/chordwise (about local z))
    for i in range(nf - 1):
        lay.elements.append((i, i + 1, p.axial_ea, p.fus_gj, p.fus_ei, p.fus_ei))
    for base in (nf, nf + nw):
        chain = [i_root, *range(base, base + nw)]
        for i, j in zip(chain[:-1], chain[1:], strict=True):
            lay.elements.append((i, j, p.axial_ea, p.wing_gj, p.wing_ei_vertical, p.wing_ei_chordwise))
    zero = np.zeros(3)
    # fuselage masses: a cylinder of radius fus_radius, length = the node spacing
    dxs = np.gradient(fus_x)
    for i, m in enumerate(p.fus_mass):
        jt = m * (p.fus_radius**2 / 4 + dxs[i] ** 2 / 12)
        lay.masses.append(_mass(i, zero, m, np.diag([m * p.fus_radius**2 / 2, jt, jt])))
    # wing: section masses aft of the elastic axis, aileron masses, engines; strips
    tail = nf - 1
    x_mid = p.wing_le_x + 0.5 * p.wing_chord
    x_hinge_a = p.wing_le_x + p.wing_chord * (0.5 + 0.5 * p.aileron_c)
    x_flap = 0.5 * (x_hinge_a + p.wing_le_x + p.wing_chord)
    edges = np.r_[p.wing_strip_root_y, 0.5 * (wy[:-1] + wy[1:]), p.wing_semispan]
    spacing = np.diff(edges)
    je = int(np.argmin(np.abs(wy - p.engine_y)))
    for sgn, base in ((1.0, nf), (-1.0, nf + nw)):
        for j in range(nw):
            jy = p.wing_node_mass * (0.25 * p.wing_chord) ** 2
            jx = p.wing_node_mass * spacing[j] ** 2 / 12
            off = np.array([(p.wing_cg - p.wing_ea) * p.wing_chord, 0, 0])
            lay.masses.append(_mass(base + j, off, p.wing_node_mass, np.diag([jx, jy, jx + jy])))
            is_flap = j in p.aileron_nodes
            if is_flap:
                lay.masses.append(
                    _mass(
                        base + j, np.array([x_flap - x_ea, 0, 0]), p.aileron_mass, np.zeros((3, 3)), "aileron"
                    )
                )
            lay.strips.append(
                Strip(
                    base + j,
                    np.array([x_mid - x_ea, 0, 0]),
                    _EZ,
                    p.wing_chord / 2,
                    spacing[j],
                    "wing",
                    is_flap,
                )
            )
        off = np.array([p.engine_dx, sgn * (p.engine_y - wy[je]), 0.0])
        lay.masses.append(_mass(base + je, off, p.engine_mass, p.engine_inertia * np.eye(3)))
    # horizontal tail and fin: rigid on the tail node, mass centres at 60 % chord
    xt = fus_x[tail]
    ch, cf, wt, wf = p.htail_chord, p.fin_chord, p.htail_strip_width, p.fin_strip_width
    for y in p.htail_strip_y:
        for sgn in (1.0, -1.0):
            off = np.array([p.htail_le_x + 0.5 * ch - xt, sgn * y, 0.0])
            jj = p.htail_strip_mass * np.diag([wt**2, ch**2, wt**2 + ch**2]) / 12
            lay.masses.append(_mass(tail, off + 0.1 * ch * _EX, p.htail_strip_mass, jj, "elevator"))
            lay.strips.append(Strip(tail, off, _EZ, ch / 2, wt, "htail"))
    for z in p.fin_strip_z:
        off = np.array([p.fin_le_x + 0.5 * cf - xt, 0.0, z])
        jj = p.fin_strip_mass * np.diag([wf**2 + cf**2, cf**2, wf**2]) / 12
        lay.masses.append(_mass(tail, off + 0.1 * cf * _EX, p.fin_strip_mass, jj, "rudder"))
        lay.strips.append(Strip(tail, off, _EY, cf / 2, wf, "fin"))
    # refer everything to the CG
    cg = sum(m.mass * lay.position(m.node, m.offset) for m in lay.masses) / lay.total_mass
    lay.cg = cg
    lay.nodes = nodes - cg
    # hinge lines: (point, positive rotation axis); the aileron axis flips sign on the left wing
    lay.hinges = {
        "elevator": (np.array([p.htail_le_x + 0.25 * ch, 0, 0]) - cg, _EY),
        "rudder": (np.array([p.fin_le_x + 0.25 * cf, 0, 0]) - cg, -_EZ),
        "aileron": (np.array([x_hinge_a, 0, 0]) - cg, _EY),
    }
    i_cg = int(np.argmin(np.abs(lay.nodes[:nf, 0])))
    i_pilot = int(np.argmin(np.abs(fus_x - p.pilot_x)))
    tip = p.wing_semispan - wy[-1]
    lay.stations = {
        "cg": (i_cg, -lay.nodes[i_cg]),
        "pilot": (i_pilot, np.array([p.pilot_x - fus_x[i_pilot], 0.0, p.pilot_z])),
        "wing_tip_left": (nf + 2 * nw - 1, np.array([0.0, -tip, 0.0])),
        "wing_tip_right": (nf + nw - 1, np.array([0.0, tip, 0.0])),
        "tail": (tail, np.array([p.tail_x - xt, 0.0, 0.0])),
    }
    return lay


def _assemble(lay: StripAircraftLayout) -> tuple[np.ndarray, np.ndarray]:
    """Nodal stiffness and (lumped, rigid-link) mass matrices, 6 DOFs per node.

    The beam FE of :mod:`.beam`; each element's local z is as near global Z as its axis allows).
    """
    elements = []
    for i, j, ea, gj, eiy, eiz in lay.elements:
        ex = lay.nodes[j] - lay.nodes[i]
        ex = ex / np.linalg.norm(ex)
        yref = np.cross(_EZ if abs(ex @ _EZ) < 0.9 else _EX, ex)
        elements.append(BeamElement(i, j, ea, eiy, eiz, gj, tuple(yref)))
    stick = StickModel(np.asarray(lay.nodes, float), tuple(elements), tuple(lay.masses))
    return stiffness_matrix(stick), mass_matrix(stick)


def _rigid_shapes(lay: StripAircraftLayout, labels) -> np.ndarray:
    """Nodal (translation, rotation) of unit rigid motions about the CG (docs/method.md §1)."""
    basis = {"f": (_EX, 0), "g": (_EY, 0), "h": (_EZ, 0), "phi": (_EX, 1), "theta": (_EY, 1), "psi": (_EZ, 1)}
    out = np.zeros((len(lay.nodes), 6, len(labels)))
    for c, lab in enumerate(labels):
        e, rot = basis[lab]
        if rot:
            out[:, :3, c] = np.cross(e, lay.nodes)
            out[:, 3:, c] = e
        else:
            out[:, :3, c] = e
    return out.reshape(-1, len(labels))


def _symmetry_bases(lay: StripAircraftLayout) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal bases of the symmetric and antisymmetric nodal DOF subspaces.

    Reflection y -> -y maps node i to node mirror[i], translations by (1, -1, 1) and
    rotations (axial vectors) by (-1, 1, -1).
    """
    n = len(lay.nodes)
    refl = np.zeros((6 * n, 6 * n))
    sign = np.diag([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
    for i, j in enumerate(lay.mirror):
        refl[6 * j : 6 * j + 6, 6 * i : 6 * i + 6] = sign
    val, vec = np.linalg.eigh(refl)
    return vec[:, val > 0], vec[:, val < 0]


def _elastic_modes(kk, mm, basis, n_modes, n_rigid=3):
    """Lowest ``n_modes`` elastic modes (w^2, nodal shapes) in the subspace ``basis``."""
    w2, v = scipy.linalg.eigh(basis.T @ kk @ basis, basis.T @ mm @ basis)
    scale = np.max(np.abs(w2))
    if np.any(np.abs(w2[:n_rigid]) > 1e-9 * scale) or w2[n_rigid] < 1e-7 * scale:
        raise RuntimeError("strip aircraft: the beam model's rigid-body modes were not found")
    return w2[n_rigid : n_rigid + n_modes], basis @ v[:, n_rigid : n_rigid + n_modes]


def _strip_motion(s: Strip, nodal: np.ndarray) -> np.ndarray:
    """(2, ncol) plunge (down, along -normal) at mid-chord and incidence of strip ``s``."""
    u = nodal[6 * s.node : 6 * s.node + 3]
    th = nodal[6 * s.node + 3 : 6 * s.node + 6]
    return np.vstack([-(s.normal @ (u - skew(s.offset) @ th)), np.cross(s.normal, _EX) @ th])


_RIGID_SETS = {
    "symmetric": ("f", "h", "theta"),
    "antisymmetric": ("phi", "g", "psi"),
    "full": ("f", "g", "h", "phi", "theta", "psi"),
}
_CONTROLS = {
    "symmetric": ("elevator",),
    "antisymmetric": ("aileron", "rudder"),
    "full": ("elevator", "aileron", "rudder"),
}
_GUSTS = {"symmetric": ("vertical",), "antisymmetric": ("lateral",), "full": ("vertical", "lateral")}
STATIONS = ("cg", "pilot", "wing_tip_left", "wing_tip_right", "tail")


def strip_aircraft(
    rigid_set: str = "symmetric",
    n_elastic: int = 4,
    n_k: int = 60,
    k_min: float = 1e-3,
    k_max: float = 3.0,
    damping_ratio: float = 0.02,
    params: StripAircraftParams = StripAircraftParams(),
) -> ModalModel:
    """Free-free strip-theory test aircraft (docs/method.md §1 and §5).

    Default aircraft (:class:`StripAircraftParams`): 5496 kg, span 17 m, wing chord 1.8 m
    (b = 0.9 m), CG 7.285 m behind the nose, strip-theory neutral point 0.456 m behind the CG
    (static margin 25 % chord), 4 elastic modes per symmetry class. Its modes and flutter
    speeds: docs/validation.md, "Built-in test models".

    Structure: 3-D Euler-Bernoulli beams (fuselage along X; straight wing along Y on its
    elastic axis) with lumped masses (fuselage, wing sections aft of the elastic axis,
    aileron sections, engines ahead of it); the horizontal tail and fin are rigid on the last
    fuselage node. Free-free modes are solved separately in the symmetric and antisymmetric
    subspaces (exact symmetry); they are mass-orthogonal to the rigid-body modes (mean axes).
    Elastic modes are scaled to a largest nodal translation of +1 m.

    Rigid-body modes: unit motions about the CG in the paper's MFP axes (X aft, Y starboard,
    Z up; the aircraft flies toward -X): f, g, h translations, phi, theta, psi rotations
    (theta > 0 nose up, psi > 0 nose to port, phi > 0 right wing up).

    Aerodynamics: strip theory, Theodorsen's C(k) with apparent mass, about each strip's
    mid-chord at its own reduced frequency k b_s / b. A strip with unit normal n (wing and
    tail +Z, fin +Y) on a node with translation u and rotation th has plunge
    h_down = -n . (u + th x d) (d: node to mid-chord) and incidence alpha = th . (n x X).
    No drag (the f row and column are zero), no downwash, no spanwise interference.

    Parameters
    ----------
    rigid_set : {"symmetric", "antisymmetric", "full"}
        Rigid-body modes: f, h, theta; phi, g, psi; or f, g, h, phi, theta, psi.
    n_elastic : int
        Elastic modes per symmetry class (labels ``sym1..`` and ``anti1..``; ``full`` keeps
        both classes, ordered by frequency).
    n_k : int
        Size of the k table.
    k_min, k_max : float
        Range of the k table (k = omega b / U, b = half the wing chord), log-spaced.
    damping_ratio : float
        Modal viscous damping ratio of the elastic modes.
    params : StripAircraftParams
        Geometry, masses and stiffnesses.

    Returns
    -------
    ModalModel
        Controls per radian, as fit the set: ``elevator`` (all-moving tail about its quarter
        chord, trailing edge down > 0), ``aileron`` (Theodorsen flaps at 75 % chord on the
        outboard strips, right trailing edge down and left up > 0), ``rudder`` (all-moving
        fin about its quarter chord, trailing edge to port > 0). Gusts ``vertical`` (upward)
        and/or ``lateral`` (toward +Y): Sears per strip, per unit w_g/U, penetration phase
        exp(-i k (x - x_nose)/b). Stations ``STATIONS``. ``real_root_k = k[0]``.

    Raises
    ------
    ValueError
        For an unknown ``rigid_set``.

    Examples
    --------
    >>> m = strip_aircraft("symmetric", n_elastic=2, n_k=20)
    >>> m.mode_labels, m.control_names, m.gust_names
    (('f', 'h', 'theta', 'sym1', 'sym2'), ('elevator',), ('vertical',))
    """
    if rigid_set not in _RIGID_SETS:
        raise ValueError(f"rigid_set must be one of {', '.join(_RIGID_SETS)}, is {rigid_set!r}")
    rigid = _RIGID_SETS[rigid_set]
    p = params
    lay = strip_aircraft_layout(p)
    kk, mm = _assemble(lay)
    sym, anti = _symmetry_bases(lay)
    freqs, shapes, labels = [], [], []
    for name, basis in (("sym", sym), ("anti", anti)):
        if (name == "sym" and rigid_set == "antisymmetric") or (name == "anti" and rigid_set == "symmetric"):
            continue
        w2, phi = _elastic_modes(kk, mm, basis, n_elastic)
        freqs.append(np.sqrt(w2))
        shapes.append(phi)
        labels += [f"{name}{i + 1}" for i in range(n_elastic)]
    freqs = np.concatenate(freqs)
    order = np.argsort(freqs, kind="stable")
    freqs, shapes, labels = freqs[order], np.hstack(shapes)[:, order], [labels[i] for i in order]
    phi_r = _rigid_shapes(lay, rigid)
    shapes -= phi_r @ np.linalg.solve(phi_r.T @ mm @ phi_r, phi_r.T @ mm @ shapes)  # rounding only
    trans = shapes.reshape(len(lay.nodes), 6, -1)[:, :3].reshape(-1, shapes.shape[1])
    shapes /= trans[np.argmax(np.abs(trans), axis=0), np.arange(shapes.shape[1])]
    phi = np.hstack([phi_r, shapes])
    n, nr = phi.shape[1], len(rigid)

    mass = phi.T @ mm @ phi
    stiff = phi.T @ kk @ phi
    stiff[:nr] = 0.0
    stiff[:, :nr] = 0.0
    damp = np.zeros((n, n))
    damp[nr:, nr:] = np.diag(2 * damping_ratio * freqs * np.diag(mass)[nr:])

    # aerodynamics: sum over strips of width * T_s^T Q_s(k_s) T_s
    bref = p.wing_chord / 2
    k = default_k_table(n_k, k_min, k_max)
    x_nose = -lay.cg[0]
    gaf = np.zeros((k.size, n, n), complex)
    control_gaf = np.zeros((k.size, n, len(_CONTROLS[rigid_set])), complex)
    control_mass = np.zeros((n, len(_CONTROLS[rigid_set])))
    gust_gaf = np.zeros((k.size, n, len(_GUSTS[rigid_set])), complex)
    for s in lay.strips:
        ks = k * s.semichord / bref
        t_s = _strip_motion(s, phi)
        q_s = section_gaf(ks, s.semichord, 0.0, p.aileron_c if s.flap else None)
        gaf += s.width * np.einsum("im,kij,jn->kmn", t_s, q_s[:, :2, :2], t_s)
        r_mid = lay.position(s.node, s.offset)
        for jc, name in enumerate(_CONTROLS[rigid_set]):
            if name == "aileron" and s.flap:
                col = np.sign(r_mid[1]) * q_s[:, :2, 2]
            elif (name, s.surface) in (("elevator", "htail"), ("rudder", "fin")):
                point, axis = lay.hinges[name]
                col = q_s[:, :2, :2] @ np.array(
                    [-(s.normal @ np.cross(axis, r_mid - point)), np.cross(s.normal, _EX) @ axis]
                )
            else:
                continue
            control_gaf[:, :, jc] += s.width * col @ t_s
        for jg, name in enumerate(_GUSTS[rigid_set]):
            proj = s.normal @ (_EZ if name == "vertical" else _EY)
            if proj:
                phase = np.exp(-1j * k * (r_mid[0] - x_nose) / bref)
                gust_gaf[:, :, jg] += (
                    s.width * proj * (section_gust_gaf(ks, s.semichord, 0.0) * phase[:, None]) @ t_s
                )
    # inertial coupling of the moving surfaces: mu_c = sum over their masses of phi^T M d_c
    for jc, name in enumerate(_CONTROLS[rigid_set]):
        point, axis = lay.hinges[name]
        for m in lay.masses:
            if m.group != name:
                continue
            r = lay.position(m.node, m.offset)
            ax = axis * (np.sign(r[1]) if name == "aileron" else 1.0)
            nodal = phi[6 * m.node : 6 * m.node + 6]
            control_mass[:, jc] += (
                m.mass * np.cross(ax, r - point) @ (_link(m.offset) @ nodal) + (m.inertia @ ax) @ nodal[3:]
            )

    smodes = np.array(
        [_link(off) @ phi[6 * nd : 6 * nd + 6] for nd, off in (lay.stations[s] for s in STATIONS)]
    )
    return ModalModel(
        mass=0.5 * (mass + mass.T),
        stiffness=0.5 * (stiff + stiff.T),
        damping=damp,
        k=k,
        gaf=gaf,
        ref_length=bref,
        mach=0.0,
        mode_labels=tuple(rigid) + tuple(labels),
        control_gaf=control_gaf,
        control_names=_CONTROLS[rigid_set],
        control_mass=control_mass,
        gust_gaf=gust_gaf,
        gust_names=_GUSTS[rigid_set],
        station_names=STATIONS,
        station_modes=smodes,
        units="SI",
        real_root_k=float(k[0]),
        source=f"examples.strip_aircraft({rigid_set!r})",
    )
