"""Stick-model structure of the generated aircraft and its mass layout, calibrated to JSBSim.

Fuselage, wing, horizontal tail and fin as Euler-Bernoulli beams with bending and torsion
stiffness (:mod:`aeroelastic_jsbsim.sources.beam`), lumped masses in named groups (fuselage sections,
wing structure and fuel, engines at JSBSim's thruster locations, retracted gear, tail
structure, control surfaces). The scalable groups are then scaled (minimum change) so that the
total mass, CG (x, z) and the three moments of inertia equal JSBSim's trimmed loading
exactly (docs/method.md §1). Structural frame, ft; weights lbf; stiffness lbf ft^2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aeroelastic_jsbsim.aircraft.generator.geometry import Geometry, Surface, fuselage_radius
from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import JsbsimAircraft
from aeroelastic_jsbsim.aircraft.generator.spec import AircraftSpec, SpecError
from aeroelastic_jsbsim.sources import beam
from aeroelastic_jsbsim.units import G0_FTPS2

RIGID_EI = 5e12
"""Stiffness of the joints between surfaces and fuselage (lbf ft^2): rigid in practice."""
ROOT_STIFFENING = 4.0
"""Stiffness factor of the surface elements inside the fuselage (carry-through)."""
WING_STRUCTURE_CHORD_FRACTION, WING_STRUCTURE_GYRATION = 0.45, 0.28
FUEL_CHORD_FRACTION, FUEL_GYRATION = 0.38, 0.15
TAIL_CHORD_FRACTION, TAIL_GYRATION = 0.40, 0.28
FIXED_GROUPS = ("engines", "htail", "fin")
"""Mass groups the calibration leaves as specified."""


@dataclass
class StructureBuilder:
    """Mutable helper that accumulates nodes, elements and mass items."""

    xyz: list = field(default_factory=list)
    comp: list = field(default_factory=list)
    elements: list = field(default_factory=list)
    masses: list = field(default_factory=list)

    def node(self, p, comp) -> int:
        """Add a node at ``p`` (ft) of component ``comp``; return its index.

        Parameters
        ----------
        p : array_like, shape (3,)
            Position (ft, structural frame).
        comp : str
            The component it belongs to (``wing_right``, ``fuselage``, ...).

        Returns
        -------
        int
            The new node's index.
        """
        self.xyz.append(np.asarray(p, float))
        self.comp.append(comp)
        return len(self.xyz) - 1

    def element(self, a, b, ei_y, ei_z, gj, comp, yref=(1.0, 0.0, 0.0), ea=0.0):
        """Add a beam element between nodes ``a`` and ``b`` (stiffness lbf ft^2).

        Parameters
        ----------
        a, b : int
            End nodes.
        ei_y, ei_z : float
            Bending stiffnesses about the section's y and z axes (lbf ft^2).
        gj : float
            Torsional stiffness (lbf ft^2).
        comp : str
            The component it belongs to.
        yref : array_like, shape (3,)
            A vector fixing the section's y axis (not along the element).
        ea : float
            Axial stiffness (lbf); 0 takes a stiff default, 1000 max(EI, GJ) / L^2 (near-rigid axially).
        """
        self.elements.append(beam.BeamElement(a, b, ea, ei_y, ei_z, gj, tuple(yref), comp))

    def mass(self, node, m, pos, inertia_diag, group):
        """Add a lumped mass ``m`` (slug) at ``pos`` (ft) carried by ``node``.

        Parameters
        ----------
        node : int
            The carrying node (rigid offset to ``pos``).
        m : float
            Mass (slug).
        pos : array_like, shape (3,)
            Position (ft, structural frame).
        inertia_diag : array_like, shape (3,)
            Moments of inertia about its own centre (slug ft^2), xx, yy, zz (each at least 0.01 m).
        group : str
            The mass group it is calibrated with (:func:`calibrate_masses`).
        """
        off = np.asarray(pos, float) - self.xyz[node]
        j = np.diag(np.maximum(np.asarray(inertia_diag, float), m * 0.01)) if m > 0 else np.diag(inertia_diag)
        self.masses.append(beam.LumpedMass(node, float(m), tuple(off), tuple(map(tuple, j)), group))


@dataclass(frozen=True)
class Structure:
    """The calibrated stick model, its fuselage nodes and surface node chains."""

    model: beam.StickModel
    fus_nodes: np.ndarray
    chains: dict  # surface name -> node indices root -> tip
    calibration: dict  # group -> scale factor
    mass_items: tuple  # (group, LumpedMass) after calibration
    wing_etas: np.ndarray


def spanwise_nodes(n_elem: int, extra=()) -> np.ndarray:
    """Span fractions of the beam nodes: ``n_elem`` equal elements plus the ``extra`` stations.

    Parameters
    ----------
    n_elem : int
        Number of equal elements from root (0) to tip (1).
    extra : sequence of float
        Further span fractions to hold a node (control-surface ends, monitor cuts).

    Returns
    -------
    numpy.ndarray
        Sorted span fractions, duplicates removed.
    """
    eta = np.unique(np.round(np.r_[np.linspace(0, 1, n_elem + 1), list(extra)], 6))
    keep = [eta[0]]
    for e in eta[1:]:
        if e - keep[-1] > 0.02:
            keep.append(e)
        else:
            keep[-1] = e if e in extra else keep[-1]
    return np.array(keep)


def _semi_span(surf: Surface) -> float:
    if surf.name == "fin":
        return float(surf.tip_le[2] - surf.root_le[2])
    return float(abs(surf.tip_le[1] - surf.root_le[1]))


def build_structure(
    spec: AircraftSpec, jsb: JsbsimAircraft, geo: Geometry, scales: dict | None = None
) -> tuple[Structure, list]:
    """Stick model with mass groups calibrated to JSBSim's loaded mass, CG and inertia.

    The fuel (JSBSim's tank contents of the loading, wing tanks spread along the wing box,
    the centre tank inside the fuselage) and the payload (``jsb.payload``: each item spread
    evenly over the fuselage nodes of its x range) are fixed masses; the structure groups are
    scaled to JSBSim's loading (:func:`calibrate_masses`), or take the given ``scales``: a mass
    case takes the default loading's, so that its structure (the empty aircraft) is the
    default's and only its fuel and payload differ.

    Parameters
    ----------
    spec : AircraftSpec
        The spec's stiffness, mass layout and element counts.
    jsb : JsbsimAircraft
        JSBSim's trimmed loading (mass slug, CG ft, inertia slug ft^2) to calibrate to.
    geo : Geometry
        The planforms the beams follow.
    scales : dict of str to float, optional
        The structure groups' scale factors (default: calibrated to ``jsb``).

    Returns
    -------
    structure : Structure
        The beam FE model, its fuselage nodes, the chains of each surface, the calibrated scale of
        each mass group, the lumped masses and the wing's node span fractions.
    control_items : list of (str, int, str, float)
        The control-surface mass items (name, item index, surface, gain) from which
        :func:`~aeroelastic_jsbsim.aircraft.generator.panels.control_mass_matrix` builds mu_c.
    """
    sb = StructureBuilder()
    fus_spec = spec.fuselage
    length, radius, zf = fus_spec.length_ft, fus_spec.radius_ft, fus_spec.axis_z_ft

    wing_ea_root = geo.wing_r.point(0.0, geo.wing_r.ea_fraction)
    ht_ea_root = geo.htail_r.point(0.0, geo.htail_r.ea_fraction)
    fin_ea_root = geo.fin.point(0.0, geo.fin.ea_fraction)
    xs = list(np.arange(0.0, length + 1e-9, fus_spec.node_spacing_ft))
    for s in (wing_ea_root[0], ht_ea_root[0], fin_ea_root[0]):
        j = int(np.argmin([abs(x - s) for x in xs]))
        if abs(xs[j] - s) < 0.3 * fus_spec.node_spacing_ft:
            xs[j] = s
        else:
            xs.append(s)
    xs = np.array(sorted(xs))
    fus = np.array([sb.node([x, 0.0, zf], "fuselage") for x in xs])

    def fus_node_at(x):
        return int(fus[np.argmin(np.abs(xs - x))])

    r_el = fuselage_radius(0.5 * (xs[1:] + xs[:-1]), fus_spec)
    for i in range(len(xs) - 1):
        ei = fus_spec.ei_lbfft2 * (r_el[i] / radius) ** 3
        sb.element(fus[i], fus[i + 1], ei, ei, fus_spec.gj_ratio * ei, "fuselage", yref=(0.0, 1.0, 0.0))

    chains = {}

    def surface_beam(surf: Surface, etas, ss, comp, root_node=None, stiff_to=0.0):
        pts = surf.point(etas, surf.ea_fraction)
        nodes = [root_node] if root_node is not None else [sb.node(pts[0], comp)]
        for p in pts[1:]:
            nodes.append(sb.node(p, comp))
        _, c = surf.at(0.5 * (etas[1:] + etas[:-1]))
        for i in range(len(nodes) - 1):
            f = (c[i] / surf.root_chord) ** 3.5
            mult = ROOT_STIFFENING if etas[i + 1] <= stiff_to + 1e-9 else 1.0
            sb.element(
                nodes[i],
                nodes[i + 1],
                mult * ss.ei_root_lbfft2 * f,
                mult * ss.chord_ei_ratio * ss.ei_root_lbfft2 * f,
                mult * ss.gj_root_lbfft2 * f,
                comp,
            )
        chains[surf.name] = np.array(nodes)
        return nodes

    def etas_of(surf: Surface, ss, more=()):
        semi = _semi_span(surf)
        stiff = ss.stiff_root_span_ft / semi if ss.stiff_root_span_ft > 0 else 0.0
        extra = ((stiff,) if stiff > 0 else ()) + tuple(more) + tuple(ss.extra_node_etas)
        return spanwise_nodes(ss.elements, extra=extra), stiff

    semi = _semi_span(geo.wing_r)
    engine_etas = tuple(sorted({round(abs(p[1]) / semi, 9) for p in jsb.engines_ft if abs(p[1]) > 1e-6}))
    wing_eta, wing_stiff = etas_of(geo.wing_r, spec.wing, engine_etas)
    root = sb.node(wing_ea_root, "wing")
    surface_beam(geo.wing_r, wing_eta, spec.wing, "wing", root, wing_stiff)
    surface_beam(geo.wing_l, wing_eta, spec.wing, "wing", root, wing_stiff)
    sb.element(fus_node_at(wing_ea_root[0]), root, RIGID_EI, RIGID_EI, RIGID_EI, "joint")

    ht_eta, ht_stiff = etas_of(geo.htail_r, spec.htail)
    ht_root = sb.node(ht_ea_root, "htail")
    surface_beam(geo.htail_r, ht_eta, spec.htail, "htail", ht_root, ht_stiff)
    surface_beam(geo.htail_l, ht_eta, spec.htail, "htail", ht_root, ht_stiff)
    sb.element(fus_node_at(ht_ea_root[0]), ht_root, RIGID_EI, RIGID_EI, RIGID_EI, "joint")

    fin_eta, fin_stiff = etas_of(geo.fin, spec.fin)
    fin_nodes = surface_beam(geo.fin, fin_eta, spec.fin, "fin", None, fin_stiff)
    sb.element(fus_node_at(fin_ea_root[0]), fin_nodes[0], RIGID_EI, RIGID_EI, RIGID_EI, "joint")

    # ---------------------------------------------------------------- mass items (before calibration)
    items = []  # (group, node, mass, pos, inertia_diag)
    xyz = np.array(sb.xyz)
    edges = np.r_[xs[0], 0.5 * (xs[1:] + xs[:-1]), xs[-1]]
    trib = np.diff(edges)
    r_node = fuselage_radius(xs, fus_spec)

    def cabin(x):
        return fuselage_radius(x, fus_spec) / radius

    def flat(x):
        return np.ones_like(np.asarray(x, float))

    nominal = {}
    for grp in fus_spec.mass_groups:
        density = flat if grp.kind == "flat" else cabin
        lo, hi = grp.x_range_ft if grp.x_range_ft is not None else (0.0, length)
        w = np.array([float(density(x)) if lo <= x <= hi else 0.0 for x in xs]) * trib
        if w.sum() <= 0:
            raise SpecError(f"{spec.path}: fuselage mass group {grp.name!r} covers no fuselage node")
        w = w / w.sum()
        start = len(items)
        for node, m, x, r, dx in zip(fus, w, xs, r_node, trib, strict=True):
            if m <= 0:
                continue
            if grp.kind == "ring":
                j = (m * r**2, m * (r**2 / 2 + dx**2 / 12), m * (r**2 / 2 + dx**2 / 12))
                items.append((grp.name, int(node), m, [x, 0.0, zf], j))
                continue
            sy = grp.spread_y_ft
            j = (m * sy**2 / 12, m * dx**2 / 12, m * (sy**2 + dx**2) / 12)
            if grp.pair_dz_ft:
                for dz in (-grp.pair_dz_ft, grp.pair_dz_ft):
                    pos = [x, 0.0, zf + grp.z_offset_ft + dz]
                    items.append((grp.name, int(node), m / 2, pos, tuple(np.asarray(j) / 2)))
            else:
                items.append((grp.name, int(node), m, [x, 0.0, zf + grp.z_offset_ft], j))
        scale = grp.weight_lbf / G0_FTPS2  # unit-mass distribution first, then scaled (as the sums go)
        for i in range(start, len(items)):
            g, n, m, p, j = items[i]
            items[i] = (g, n, m * scale, p, tuple(np.asarray(j) * scale))
        nominal[grp.name] = scale

    # Vertical spread of the fuselage sections (skin, frames, floor, cargo, bins): inertia about
    # X and Y without mass or offset, proportional to the shell distribution. Its calibrated size
    # sets the vertical radius of gyration that JSBSim's Ixx + Iyy - Izz asks for.
    wj = cabin(xs) * trib
    wj = wj / wj.sum() * fus_spec.section_inertia_slug * fus_spec.section_radius_ft**2
    for node, wi in zip(fus, wj, strict=True):
        items.append(("fus_section_inertia", int(node), 0.0, list(xyz[node]), (wi, wi, 0.0)))
    nominal["fus_section_inertia"] = fus_spec.section_inertia_slug

    def wing_strips(surf: Surface, group, total_lbf, density, chord_frac, gyr, eta_range):
        nodes = chains[surf.name]
        e_edges = np.r_[wing_eta[0], 0.5 * (wing_eta[1:] + wing_eta[:-1]), wing_eta[-1]]
        out = []
        for i, node in enumerate(nodes):
            lo, hi = max(e_edges[i], eta_range[0]), min(e_edges[i + 1], eta_range[1])
            if hi <= lo:
                continue
            ee = np.linspace(lo, hi, 9)
            _, c = surf.at(ee)
            dens = np.trapezoid(density(c), ee)
            eta_c = 0.5 * (lo + hi)
            _, cc = surf.at(eta_c)
            pos = surf.point(eta_c, chord_frac)
            ds = (hi - lo) * semi
            j = (dens * ds**2 / 12, dens * (gyr * cc) ** 2, dens * ((gyr * cc) ** 2 + ds**2 / 12))
            out.append((int(node), dens, pos, j))
        tot = sum(o[1] for o in out)
        if total_lbf <= 0 or tot <= 0:
            return
        m_side = total_lbf / G0_FTPS2 / 2
        for node, d, pos, j in out:
            f = m_side / tot
            items.append((group, node, d * f, pos, tuple(np.asarray(j) * f)))

    eta_fus = radius / semi
    fuel_wing_lbf = sum(c for p, c in jsb.tanks if abs(p[1]) > 1e-6)
    fuel_center_lbf = sum(c for p, c in jsb.tanks if abs(p[1]) <= 1e-6)
    for surf in (geo.wing_r, geo.wing_l):
        wing_strips(
            surf,
            "wing_structure",
            spec.wing.structure_lbf,
            lambda c: c,
            WING_STRUCTURE_CHORD_FRACTION,
            WING_STRUCTURE_GYRATION,
            (0.0, 1.0),
        )
        wing_strips(
            surf,
            "fuel_wing",
            fuel_wing_lbf,
            lambda c: c**2,
            FUEL_CHORD_FRACTION,
            FUEL_GYRATION,
            (eta_fus, spec.fuel_outboard_eta),
        )
        wing_strips(
            surf,
            "fuel_center",
            fuel_center_lbf,
            lambda c: c**2,
            FUEL_CHORD_FRACTION,
            FUEL_GYRATION,
            (0.0, eta_fus),
        )
    nominal["wing_structure"] = spec.wing.structure_lbf / G0_FTPS2

    for pos in jsb.engines_ft:  # nacelle + pylon at the thruster, on the wing node at that span
        chain = chains["wing_right" if pos[1] > 0 else "wing_left"]
        node = int(chain[np.argmin(np.abs(xyz[chain, 1] - pos[1]))])
        m = spec.engine_lbf / G0_FTPS2
        items.append(("engines", node, m, pos, (m * 4.5, m * 14.0, m * 14.0)))
    nominal["engines"] = len(jsb.engines_ft) * spec.engine_lbf / G0_FTPS2

    for name, pos in jsb.gear_ft:  # retracted, at the contact's x, y; z in the wheel wells
        lbf = spec.nose_gear_lbf if "nose" in name.lower() else spec.main_gear_lbf
        m = lbf / G0_FTPS2
        p = np.array([pos[0], pos[1], spec.gear_z_ft])
        if abs(pos[1]) > 1e-6:
            chain = chains["wing_right" if pos[1] > 0 else "wing_left"]
            node = int(chain[np.argmin(np.abs(xyz[chain, 1] - pos[1]))])
        else:
            node = fus_node_at(pos[0])
        items.append(("gear", node, m, p, (m * 1.0, m * 1.0, m * 1.0)))

    def tail_strips(surf: Surface, group, total_lbf, eta_n):
        nodes = chains[surf.name]
        e_edges = np.r_[eta_n[0], 0.5 * (eta_n[1:] + eta_n[:-1]), eta_n[-1]]
        span = float(np.linalg.norm(surf.tip_le - surf.root_le))
        out = []
        for i, node in enumerate(nodes):
            lo, hi = e_edges[i], e_edges[i + 1]
            ee = np.linspace(lo, hi, 9)
            _, c = surf.at(ee)
            dens = np.trapezoid(c, ee)
            eta_c = 0.5 * (lo + hi)
            _, cc = surf.at(eta_c)
            ds = (hi - lo) * span
            out.append((int(node), dens, surf.point(eta_c, TAIL_CHORD_FRACTION), cc, ds))
        tot = sum(o[1] for o in out)
        gyr = TAIL_GYRATION
        for node, d, pos, cc, ds in out:
            m = d / tot * total_lbf / G0_FTPS2
            if surf.name == "fin":
                j = (m * ds**2 / 12, m * ((gyr * cc) ** 2 + ds**2 / 12), m * (gyr * cc) ** 2)
            else:
                j = (m * ds**2 / 12, m * (gyr * cc) ** 2, m * ((gyr * cc) ** 2 + ds**2 / 12))
            items.append((group, node, m, pos, j))

    tail_strips(geo.htail_r, "htail", spec.htail.structure_lbf / 2, ht_eta)
    tail_strips(geo.htail_l, "htail", spec.htail.structure_lbf / 2, ht_eta)
    nominal["htail"] = spec.htail.structure_lbf / G0_FTPS2
    tail_strips(geo.fin, "fin", spec.fin.structure_lbf, fin_eta)
    nominal["fin"] = spec.fin.structure_lbf / G0_FTPS2

    for p in jsb.payload:  # a thin tube as JSBSim's <pointmass> form: n equal segments on the axis
        lo, hi = p.x_range_ft
        n = max(1, int(np.sum((xs >= lo) & (xs <= hi))))
        seg = (hi - lo) / n
        m = p.weight_lbf / G0_FTPS2 / n
        r2 = p.radius_ft**2
        own = (m * r2, m * (r2 / 2 + seg**2 / 12), m * (r2 / 2 + seg**2 / 12))
        for x in lo + (np.arange(n) + 0.5) * seg:
            items.append((f"payload_{p.name}", fus_node_at(x), m, [x, 0.0, p.z_ft], own))

    control_items = []

    def control_mass(surf: Surface, name, lbf, gain):
        e0, e1 = surf.control_span
        eta_c = 0.5 * (e0 + e1)
        _, cc = surf.at(eta_c)
        pos = surf.point(eta_c, surf.hinge_fraction + 0.25 * (1 - surf.hinge_fraction))
        chain = chains[surf.name]
        node = int(chain[np.argmin(np.linalg.norm(xyz[chain] - pos, axis=1))])
        m = lbf / G0_FTPS2
        span = float(np.linalg.norm(surf.tip_le - surf.root_le)) * (e1 - e0)
        ch = (1 - surf.hinge_fraction) * cc
        if surf.name == "fin":
            j = (m * span**2 / 12, m * (ch**2 + span**2) / 12, m * ch**2 / 12)
        else:
            j = (m * span**2 / 12, m * ch**2 / 12, m * (ch**2 + span**2) / 12)
        items.append((f"ctrl_{name}", node, m, pos, j))
        control_items.append((name, len(items) - 1, surf, gain))

    control_mass(geo.wing_r, "aileron", spec.wing.control_lbf, -1.0)
    control_mass(geo.wing_l, "aileron", spec.wing.control_lbf, +1.0)
    control_mass(geo.htail_r, "elevator", spec.htail.control_lbf, +1.0)
    control_mass(geo.htail_l, "elevator", spec.htail.control_lbf, +1.0)
    control_mass(geo.fin, "rudder", spec.fin.control_lbf, +1.0)

    scalable = [g for g in nominal if g not in FIXED_GROUPS]
    scales = calibrate_masses(items, scalable, jsb, str(spec.path)) if scales is None else dict(scales)
    lumped = []
    for g, n, m, p, j in items:
        s = scales.get(g, 1.0)
        sb.mass(n, m * s, p, np.asarray(j) * s, g)
        lumped.append((g, sb.masses[-1]))
    model = beam.StickModel(np.array(sb.xyz), tuple(sb.elements), tuple(sb.masses), tuple(sb.comp))
    return Structure(model, fus, chains, scales, tuple(lumped), wing_eta), control_items


def fuel_tank_locations(st: Structure, jsb: JsbsimAircraft) -> tuple[tuple[float, float, float], ...]:
    """Where each JSBSim tank's fuel is in the structure (ft): the point that carries it for JSBSim.

    A wing tank's fuel (group ``fuel_wing`` on that side): its centroid's x and z and, as y, its
    radius of gyration about the centre line (so that JSBSim's point mass has the fuel's
    rolling inertia); the centre tank (``fuel_center``): its centroid. A tank without fuel in
    this structure keeps JSBSim's location. Used by the mass cases
    (:func:`~aeroelastic_jsbsim.jsbsim_io.aircraft_xml.relocate_tanks`).

    Parameters
    ----------
    st : Structure
        A structure built with fuel in the tanks (the default loading).
    jsb : JsbsimAircraft
        Its tanks (JSBSim's order).

    Returns
    -------
    tuple of (x, y, z)
        One location per tank, ft, structural frame.
    """
    xyz = st.model.xyz
    pts = {"fuel_wing": [], "fuel_center": []}
    for g, lm in st.mass_items:
        if g in pts:
            pts[g].append((lm.mass, xyz[lm.node] + np.asarray(lm.offset)))
    out = []
    for loc, _contents in jsb.tanks:
        side = np.sign(loc[1])
        grp = [
            (m, p)
            for m, p in pts["fuel_wing" if side else "fuel_center"]
            if side == 0 or np.sign(p[1]) == side
        ]
        mass = sum(m for m, _ in grp)
        if mass <= 0:
            out.append(tuple(float(v) for v in loc))
            continue
        c = sum(m * p for m, p in grp) / mass
        y = side * np.sqrt(sum(m * p[1] ** 2 for m, p in grp) / mass) if side else 0.0
        out.append((float(c[0]), float(y), float(c[2])))
    return tuple(out)


def _group_moments(items, groups):
    """Per group: [mass, Sx, Sz, Jo_xx, Jo_yy, Jo_zz, Jo_xz] about the origin (tensor form)."""
    rows = {g: np.zeros(7) for g in groups}
    for g, _n, m, p, j in items:
        if g not in rows:
            continue
        p = np.asarray(p, float)
        jo = np.diag(j) + m * ((p @ p) * np.eye(3) - np.outer(p, p))
        rows[g] += np.array([m, m * p[0], m * p[2], jo[0, 0], jo[1, 1], jo[2, 2], jo[0, 2]])
    return rows


def calibrate_masses(items, scalable, jsb: JsbsimAircraft, where: str = "spec") -> dict:
    """Scale factors s_g of the scalable mass groups, to match JSBSim's loading exactly.

    Mass, CG (x, z) and the moments of inertia (xx, yy, zz) equal JSBSim's loaded values: the
    minimum-change solution min sum m_g (s_g - 1)^2 subject to the 6 linear equations.

    The product of inertia I_xz is left to the layout: a JSBSim table's value need not be
    reachable by a physical mass layout (docs/generator.md).

    Parameters
    ----------
    items : list of LumpedMass
        Every lumped mass item, with its group.
    scalable : sequence of str
        The groups whose masses are scaled.
    jsb : JsbsimAircraft
        The loading to match.
    where : str
        What to name in an error (the spec file).

    Returns
    -------
    dict of str to float
        Group -> scale factor s_g.
    """
    groups = sorted({it[0] for it in items})
    rows = _group_moments(items, groups)
    fixed = sum((rows[g] for g in groups if g not in scalable), np.zeros(7))
    a = np.array([rows[g] for g in scalable]).T  # 7 x ng
    mass, c, jc = jsb.mass_slug, jsb.cg_ft, jsb.inertia_slugft2
    jo = jc + mass * ((c @ c) * np.eye(3) - np.outer(c, c))
    target = np.array([mass, mass * c[0], mass * c[2], jo[0, 0], jo[1, 1], jo[2, 2], jo[0, 2]]) - fixed
    a, target = a[:6], target[:6]
    scale_rows = np.abs(target) + np.abs(a).sum(axis=1)
    a_n = a / scale_rows[:, None]
    t_n = target / scale_rows
    # weights of the minimum-change objective: the group's mass (or, for a pure inertia group,
    # its inertia over a 20 ft^2 radius of gyration squared)
    w = np.array([max(rows[g][0], 0.5 * (rows[g][3] + rows[g][4]) / 20.0) for g in scalable])
    w_inv = np.diag(1.0 / w)
    ones = np.ones(len(scalable))
    lam = np.linalg.solve(a_n @ w_inv @ a_n.T, t_n - a_n @ ones)
    s = ones + w_inv @ a_n.T @ lam
    if np.any(s < 0.2) or np.any(s > 4.0):
        raise SpecError(
            f"{where}: mass calibration to JSBSim's {jsb.name} out of range (factors outside 0.2..4: "
            f"{dict(zip(scalable, np.round(s, 3).tolist(), strict=True))}); adjust the nominal weights"
        )
    return dict(zip(scalable, s, strict=True))
