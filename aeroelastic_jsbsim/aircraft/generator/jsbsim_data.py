"""What the generator reads from a JSBSim aircraft: metrics, mass layout, and its trimmed loading.

The aircraft XML is read from the installed JSBSim package at run time (it is not copied into
the project: it carries JSBSim's licence). The loading the structure is calibrated to is the
aircraft as JSBSim trims it (mass, CG and inertia with its default fuel), docs/method.md §1.
Positions are ft in JSBSim's structural frame (x aft, y right, z up).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.generator.spec import DEFAULT_MASS_CASE, AircraftSpec, SpecError
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import (
    JSBSimInputError,
    Loading,
    PayloadMass,
    apply_loading,
    tank_capacities_lbf,
)
from aeroelastic_jsbsim.jsbsim_io.link import silenced_output, trimmed_mass_properties


@dataclass(frozen=True)
class JsbsimAircraft:
    """The JSBSim aircraft's data used by the generator (ft, lbf, slug).

    Attributes
    ----------
    inertia_slugft2 : ndarray, shape (3, 3)
        Inertia tensor about the CG in the paper's axes (X aft, Y right, Z up).
    """

    name: str
    xml_path: str
    wing_area_ft2: float
    wing_span_ft: float
    chord_ft: float
    htail_area_ft2: float
    htail_arm_ft: float
    vtail_area_ft2: float
    vtail_arm_ft: float
    aero_rp_ft: np.ndarray
    eyepoint_ft: np.ndarray
    empty_weight_lbf: float
    tanks: tuple  # (position_ft, contents_lbf)
    engines_ft: tuple
    gear_ft: tuple  # (name, position_ft)
    mass_slug: float
    cg_ft: np.ndarray
    inertia_slugft2: np.ndarray
    trim_mach: float
    trim_alpha_rad: float
    mass_case: str = DEFAULT_MASS_CASE
    payload: tuple[PayloadMass, ...] = ()
    tank_capacities_lbf: tuple[float, ...] = ()


def _loc_ft(el, where: str) -> np.ndarray:
    unit = el.get("unit", "IN").upper()
    f = {"IN": 1.0 / units.IN_PER_FT, "FT": 1.0, "M": units.FT_PER_M}.get(unit)
    if f is None:
        raise SpecError(f"{where}: unknown location unit {unit!r}")
    return np.array([float(el.find(a).text) for a in ("x", "y", "z")]) * f


def read_jsbsim_aircraft(spec: AircraftSpec, loading: Loading | None = None) -> JsbsimAircraft:
    """Read the spec's JSBSim aircraft and trim it at the spec's calibration condition.

    With a ``loading`` (a mass case), JSBSim's tank contents and payload point masses are those
    of the loading (:func:`~aeroelastic_jsbsim.jsbsim_io.aircraft_xml.apply_loading`, the same
    patch a simulation of that mass case flies) before the trim.

    Tank locations the spec gives (``masses.tank_locations_ft``, one per JSBSim fuel tank, in
    JSBSim's order) replace JSBSim's in the mass layout; the loading calibrated to stays JSBSim's
    (its trimmed mass, CG and inertia, whatever its tank locations).

    Metrics the spec overrides (``wing.area_ft2``, ``wing.span_ft``, ``htail.area_ft2``,
    ``htail.arm_ft``, ``fin.area_ft2``, ``fin.arm_ft``) replace JSBSim's.

    Parameters
    ----------
    spec : AircraftSpec
        The generator's spec file, read (``[jsbsim] aircraft`` and the calibration condition).
    loading : Loading, optional
        A mass case's tank contents and payload; default JSBSim's own loading.

    Returns
    -------
    JsbsimAircraft
        JSBSim's metrics (ft, ft^2), its trimmed mass (slug), CG (ft) and inertia (slug ft^2), and
        the mass layout the structure is calibrated to.

    Raises
    ------
    SpecError
        If JSBSim has no such aircraft or cannot trim it.
    """
    import jsbsim

    root_dir = Path(jsbsim.get_default_root_dir())
    name = spec.jsbsim_aircraft
    xml_path = root_dir / "aircraft" / name / f"{name}.xml"
    if not xml_path.is_file():
        raise SpecError(f"{spec.path}: key 'jsbsim.aircraft': JSBSim has no aircraft {name!r} ({xml_path})")
    tree = ET.parse(xml_path).getroot()
    met = tree.find("metrics")

    def val(tag):
        return float(met.find(tag).text)

    locs = {loc.get("name"): _loc_ft(loc, str(xml_path)) for loc in met.findall("location")}
    where = f"{spec.path}" if loading is None else f"{spec.path}: mass case {loading.name!r}"
    if loading is not None:
        try:
            apply_loading(tree, loading, str(spec.path))
        except JSBSimInputError as exc:
            raise SpecError(str(exc)) from None
    all_tanks = tree.find("propulsion").findall("tank")
    capacities = tank_capacities_lbf(tree)
    tanks = tuple(
        (_loc_ft(t.find("location"), str(xml_path)), float(t.find("contents").text))
        for t in all_tanks
        if (t.get("type") or "FUEL").upper() == "FUEL"
    )
    engines = tuple(
        _loc_ft(e.find("thruster/location"), str(xml_path)) for e in tree.find("propulsion").findall("engine")
    )
    if spec.tank_locations_ft is not None:
        if len(spec.tank_locations_ft) != len(tanks):
            raise SpecError(
                f"{spec.path}: key 'masses.tank_locations_ft' has {len(spec.tank_locations_ft)} locations; "
                f"JSBSim's {name} has {len(tanks)} fuel tanks"
            )
        tanks = tuple(
            (np.array(loc, float), contents)
            for loc, (_, contents) in zip(spec.tank_locations_ft, tanks, strict=True)
        )
    gear = tuple(
        (c.get("name"), _loc_ft(c.find("location"), str(xml_path)))
        for c in tree.find("ground_reactions").findall("contact")
        if (c.get("type") or "BOGEY").upper() == "BOGEY"
    )
    augmented = None
    if loading is not None:
        from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import build_augmented_aircraft

        augmented = build_augmented_aircraft(name, root_dir, loading=loading)
    try:
        with silenced_output(stderr=True):
            fdm = jsbsim.FGFDMExec(str(root_dir))
            fdm.set_debug_level(0)
            if augmented is not None:
                fdm.set_aircraft_path(str(augmented.aircraft_path))
            fdm.load_model(name)
        try:
            mp = trimmed_mass_properties(fdm, altitude_ft=spec.trim_altitude_ft, kcas=spec.trim_kcas)
        except Exception as exc:  # JSBSim raises its own TrimFailureError
            raise SpecError(
                f"{where}: JSBSim's {name} does not trim at {spec.trim_altitude_ft:g} ft, "
                f"{spec.trim_kcas:g} KCAS ({exc})"
            ) from None
    finally:
        if augmented is not None:
            augmented.cleanup()

    def pick(override, default):
        return default if override is None else override

    return JsbsimAircraft(
        name=name,
        xml_path=str(xml_path),
        wing_area_ft2=pick(spec.wing.area_ft2, val("wingarea")),
        wing_span_ft=pick(spec.wing.span_ft, val("wingspan")),
        chord_ft=val("chord"),
        htail_area_ft2=pick(spec.htail.area_ft2, val("htailarea")),
        htail_arm_ft=pick(spec.htail.arm_ft, val("htailarm")),
        vtail_area_ft2=pick(spec.fin.area_ft2, val("vtailarea")),
        vtail_arm_ft=pick(spec.fin.arm_ft, val("vtailarm")),
        aero_rp_ft=locs["AERORP"],
        eyepoint_ft=locs["EYEPOINT"],
        empty_weight_lbf=float(tree.find("mass_balance/emptywt").text),
        tanks=tanks,
        engines_ft=engines,
        gear_ft=gear,
        mass_slug=float(mp.mass),
        cg_ft=np.asarray(mp.cg, float) / units.IN_PER_FT,
        inertia_slugft2=units.inertia_jsbsim_to_paper(mp.inertia),
        trim_mach=float(fdm["velocities/mach"]),
        trim_alpha_rad=float(fdm["aero/alpha-rad"]),
        mass_case=DEFAULT_MASS_CASE if loading is None else loading.name,
        payload=() if loading is None else tuple(loading.payload),
        tank_capacities_lbf=capacities,
    )
