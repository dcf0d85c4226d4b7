"""Planforms of the generated aircraft: trapezoidal wing, horizontal tail and fin, and the fuselage.

Structural frame, ft (x aft, y right, z up). Each surface is placed so that its mean
aerodynamic chord's quarter-chord point sits at JSBSim's AERORP (the wing) or at the tail arm
behind it, so that the panel model's planform matches JSBSim's metrics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import JsbsimAircraft
from aeroelastic_jsbsim.aircraft.generator.spec import AircraftSpec, FuselageSpec, SpecError, SurfaceSpec


@dataclass(frozen=True)
class Surface:
    """Trapezoidal lifting surface (one side, or the fin), structural frame, ft.

    The leading edge runs from ``root_le`` to ``tip_le``; chords are streamwise.
    ``ea_fraction``: elastic-axis chord fraction; ``hinge_fraction``: control hinge line.
    """

    name: str
    root_le: np.ndarray
    tip_le: np.ndarray
    root_chord: float
    tip_chord: float
    ea_fraction: float
    hinge_fraction: float
    control_span: tuple[float, float]  # fractions of the surface span (root 0 -> tip 1)

    def at(self, eta):
        """Leading-edge point and chord at span fraction eta (0 root, 1 tip).

        Parameters
        ----------
        eta : float or numpy.ndarray
            Span fraction(s).

        Returns
        -------
        le : numpy.ndarray, shape (..., 3)
            Leading-edge point(s) (ft, structural frame).
        chord : float or numpy.ndarray
            Local chord(s) (ft).
        """
        eta = np.asarray(eta, float)
        le = self.root_le + eta[..., None] * (self.tip_le - self.root_le)
        c = self.root_chord + eta * (self.tip_chord - self.root_chord)
        return le, c

    def point(self, eta, chord_fraction):
        """Point at span fraction ``eta`` and chord fraction ``chord_fraction``.

        Parameters
        ----------
        eta : float or numpy.ndarray
            Span fraction(s) (0 root, 1 tip).
        chord_fraction : float or numpy.ndarray
            Fraction of the local chord aft of the leading edge (0 leading edge, 1 trailing edge).

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            The point(s) (ft, structural frame).
        """
        le, c = self.at(eta)
        return le + (np.asarray(chord_fraction) * c)[..., None] * np.array([1.0, 0.0, 0.0])


def trapezoid(
    name: str,
    s: SurfaceSpec,
    area_ft2: float,
    span_ft: float,
    ac_x_ft: float,
    side: int,
    vertical: bool = False,
) -> tuple[Surface, float]:
    """One side of a trapezoidal surface with its MAC quarter chord at x = ``ac_x_ft``.

    Parameters
    ----------
    name : str
        The surface's name (``wing_right``, ``fin``, ...).
    s : SurfaceSpec
        Its shape from the spec: taper, sweep, dihedral, root position.
    area_ft2 : float
        Tip-to-tip area (ft^2; the fin: its own).
    span_ft : float
        Tip-to-tip span (ft; the fin: its height).
    ac_x_ft : float
        x of the mean aerodynamic chord's quarter-chord point (ft, structural frame).
    side : int
        +1 (right), -1 (left), 0 for the fin.
    vertical : bool
        A vertical surface (the fin): the span runs along +z.

    Returns
    -------
    surface : Surface
        The side's planform.
    mac_ft : float
        Its mean aerodynamic chord (ft).
    """
    taper = s.taper
    if vertical:
        h = span_ft
        cr = 2 * area_ft2 / (h * (1 + taper))
        semi = h
        ar_full = 2 * h**2 / area_ft2
    else:
        cr = 2 * area_ft2 / (span_ft * (1 + taper))
        semi = span_ft / 2
        ar_full = span_ft**2 / area_ft2
    ct = taper * cr
    tan_le = math.tan(math.radians(s.sweep_c4_deg)) + (1 - taper) / (ar_full * (1 + taper))
    mac = 2 / 3 * cr * (1 + taper + taper**2) / (1 + taper)
    s_mac = semi / 3 * (1 + 2 * taper) / (1 + taper)
    x_root_le = ac_x_ft - (s_mac * tan_le + 0.25 * mac)
    if vertical:
        root = np.array([x_root_le, 0.0, s.root_z_ft])
        tip = root + np.array([semi * tan_le, 0.0, semi])
    else:
        root = np.array([x_root_le, 0.0, s.root_z_ft])
        tip = root + np.array([semi * tan_le, side * semi, semi * math.tan(math.radians(s.dihedral_deg))])
    surf = Surface(name, root, tip, cr, ct, s.elastic_axis, s.hinge, s.control_span)
    return surf, mac


@dataclass(frozen=True)
class Geometry:
    """The five surfaces (both wing and tail sides, the fin), the wing MAC (ft) and the fuselage."""

    wing_r: Surface
    wing_l: Surface
    htail_r: Surface
    htail_l: Surface
    fin: Surface
    wing_mac_ft: float
    fuselage: FuselageSpec

    @property
    def surfaces(self) -> tuple[Surface, ...]:
        """All five surfaces."""
        return (self.wing_r, self.wing_l, self.htail_r, self.htail_l, self.fin)


def fuselage_radius(x, fus: FuselageSpec) -> np.ndarray:
    """Fuselage radius (ft) along x: elliptic nose, constant, tail cone taper (>= 0.6 ft).

    Parameters
    ----------
    x : float or numpy.ndarray
        Stations along the fuselage (ft, structural frame).
    fus : FuselageSpec
        The spec's fuselage: length, radius, nose and tail lengths.

    Returns
    -------
    numpy.ndarray
        Radius at each x (ft), at least 0.6 ft.
    """
    x = np.asarray(x, float)
    radius, nose, cone = fus.radius_ft, fus.nose_length_ft, fus.tail_cone_start_ft
    r = np.full(x.shape, radius)
    front = x < nose
    r[front] = radius * np.sqrt(np.clip(1 - (1 - x[front] / nose) ** 2, 0, 1))
    tail = x > cone
    r[tail] = radius + (fus.tail_radius_ft - radius) * (x[tail] - cone) / (fus.length_ft - cone)
    return np.clip(r, 0.6, None)


def build_geometry(spec: AircraftSpec, jsb: JsbsimAircraft) -> Geometry:
    """Planforms from JSBSim's metrics (areas, span, arms from AERORP) and the spec's shapes.

    Parameters
    ----------
    spec : AircraftSpec
        The spec file's surface shapes and fuselage.
    jsb : JsbsimAircraft
        JSBSim's wing, tail and fin areas, span and arms (ft, ft^2).

    Returns
    -------
    Geometry
        Both wing and tail halves, the fin, the wing's mean aerodynamic chord (ft) and the
        fuselage.
    """
    x_ac = jsb.aero_rp_ft[0]
    if spec.htail.span_ft is None or spec.fin.span_ft is None:
        raise SpecError(f"{spec.path}: keys 'htail.span_ft' and 'fin.span_ft' are required")
    wr, mac = trapezoid("wing_right", spec.wing, jsb.wing_area_ft2, jsb.wing_span_ft, x_ac, +1)
    wl, _ = trapezoid("wing_left", spec.wing, jsb.wing_area_ft2, jsb.wing_span_ft, x_ac, -1)
    x_ht = x_ac + jsb.htail_arm_ft
    hr, _ = trapezoid("htail_right", spec.htail, jsb.htail_area_ft2, spec.htail.span_ft, x_ht, +1)
    hl, _ = trapezoid("htail_left", spec.htail, jsb.htail_area_ft2, spec.htail.span_ft, x_ht, -1)
    x_vt = x_ac + jsb.vtail_arm_ft
    fin, _ = trapezoid("fin", spec.fin, jsb.vtail_area_ft2, spec.fin.span_ft, x_vt, 0, vertical=True)
    for surf in (wr, hr, fin):
        tip_x = max(surf.root_le[0] + surf.root_chord, surf.tip_le[0] + surf.tip_chord)
        if surf.root_le[0] < 0 or tip_x > spec.fuselage.length_ft + 40.0:
            raise SpecError(
                f"{spec.path}: surface {surf.name} spans x = {surf.root_le[0]:.1f}..{tip_x:.1f} ft, "
                f"off a fuselage of {spec.fuselage.length_ft:g} ft (check the arms and fuselage.length_ft)"
            )
    return Geometry(wr, wl, hr, hl, fin, mac, spec.fuselage)
