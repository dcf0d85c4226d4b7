"""The augmented JSBSim aircraft: the stock XML patched at run time, script names, command gains.

The JSBSim aircraft is read from JSBSim's installed data and written, patched, into a scratch
folder (:func:`build_augmented_aircraft`): one BODY-frame external force at the CG and one
BODY-frame external moment are added (JSBSim reads only the first ``<external_reactions>``),
network inputs and outputs are removed (a second instance would fail to bind its sockets), and
the ``aeroelastic/`` properties this package publishes are declared so that JSBSim outputs and
script conditions can use them. No copy of JSBSim's aircraft data is kept in the repository.
Pure XML: nothing here runs JSBSim.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.errors import InputError

FORCE_NAME = "aeroelastic_force"
MOMENT_NAME = "aeroelastic_moment"
PUBLISH_ROOT = "aeroelastic"

_NETWORK_OUTPUT_TYPES = {"SOCKET", "FLIGHTGEAR", "QTJSBSIM", "UDP", "TCP"}


class JSBSimLinkError(RuntimeError):
    """A JSBSim model, property or run problem, with a one-line message.

    The cases that come from the user's input (an aircraft, script or property that is not
    there or does not load, a condition JSBSim cannot trim) are :class:`JSBSimInputError`;
    the others (the link used in the wrong order) are bugs.
    """


class JSBSimInputError(JSBSimLinkError, InputError):
    """A JSBSim problem caused by the input: the file, property or condition named."""


# ---------------------------------------------------------------------------------------
# 1. The augmented aircraft
# ---------------------------------------------------------------------------------------


@dataclass
class AugmentedAircraft:
    """A patched copy of one JSBSim aircraft definition in a scratch folder.

    ``aircraft_path`` is what ``FGFDMExec.set_aircraft_path`` takes (a folder holding
    ``<model_name>/<model_name>.xml``); every other entry of the original aircraft folder
    (init files, Systems/, Engines/ ...) is linked there (symlink; copied only where the
    platform refuses symlinks). Engines and systems still come from the JSBSim root.

    Attributes
    ----------
    model_name : str
        The aircraft's name (unchanged, so scripts load the augmented one).
    aircraft_path : Path
        The folder for ``FGFDMExec.set_aircraft_path``.
    xml_path : Path
        The patched aircraft XML.
    source_xml : Path
        The original aircraft XML.
    root_dir : Path
        The JSBSim root (engines, systems).
    force_name, moment_name : str
        Names of the added external force and moment.
    removed : tuple of str
        Descriptions of the network inputs and outputs removed.
    notes : tuple of str
        Other changes made.
    """

    model_name: str
    aircraft_path: Path
    xml_path: Path
    source_xml: Path
    root_dir: Path
    force_name: str = FORCE_NAME
    moment_name: str = MOMENT_NAME
    removed: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    _tmp: tempfile.TemporaryDirectory | None = field(default=None, repr=False)

    def cleanup(self) -> None:
        """Delete the scratch folder (if this object created it)."""
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrib: str) -> ET.Element:
    el = ET.SubElement(parent, tag, attrib)
    if text is not None:
        el.text = text
    return el


def _triplet(parent: ET.Element, tag: str, xyz: Sequence[float], **attrib: str) -> ET.Element:
    el = _sub(parent, tag, **attrib)
    for k, v in zip("xyz", xyz, strict=True):
        _sub(el, k, f" {float(v)!r} ")
    return el


# ---------------------------------------------------------------------------------------
# 1b. A loading (mass case): tank contents and payload point masses
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PayloadMass:
    """One payload item of a mass case: a JSBSim ``<pointmass>`` shaped as a thin tube.

    The weight is spread evenly from ``x_range_ft[0]`` to ``x_range_ft[1]`` along the
    fuselage at height ``z_ft`` (JSBSim structural frame: x aft, z up, ft), on a ring of
    ``radius_ft``: JSBSim's ``<form shape="tube">`` of that radius and length, whose own
    inertia is m r^2 about x and m (6 r^2 + L^2) / 12 about y and z.

    Attributes
    ----------
    name : str
    weight_lbf : float
    x_range_ft : tuple of float
        (start, end), ft, start < end.
    z_ft : float
    radius_ft : float
    """

    name: str
    weight_lbf: float
    x_range_ft: tuple[float, float]
    z_ft: float = 0.0
    radius_ft: float = 0.0

    @property
    def centre_ft(self) -> tuple[float, float, float]:
        """The point mass's location (ft, structural frame)."""
        return (0.5 * (self.x_range_ft[0] + self.x_range_ft[1]), 0.0, float(self.z_ft))


@dataclass(frozen=True)
class Loading:
    """A mass case's loading of the JSBSim aircraft (docs/campaigns.md, mass cases).

    Attributes
    ----------
    name : str
        The mass case's name.
    tank_contents_lbf : tuple of float
        Contents of every ``<tank>`` of the JSBSim aircraft, in its order
        (``propulsion/tank[i]/contents-lbs``).
    payload : tuple of PayloadMass
        Point masses added to ``<mass_balance>`` (``inertia/pointmass-weight-lbs[i]``, after
        the aircraft's own point masses).
    tank_locations_ft : tuple of (x, y, z), optional
        Where the fuel of each tank is in the structure (ft, structural frame), replacing
        JSBSim's tank locations with the aircraft's own loading kept (:func:`relocate_tanks`).
    """

    name: str
    tank_contents_lbf: tuple[float, ...]
    payload: tuple[PayloadMass, ...] = ()
    tank_locations_ft: tuple[tuple[float, float, float], ...] | None = None


_WEIGHT_TO_LBF = {"LBS": 1.0, "LB": 1.0, "KG": 2.2046226218}


def _weight_lbf(el: ET.Element | None, where: str) -> float:
    if el is None or el.text is None:
        raise JSBSimInputError(f"{where}: missing")
    unit = (el.get("unit") or "LBS").upper()
    if unit not in _WEIGHT_TO_LBF:
        raise JSBSimInputError(f"{where}: unknown weight unit {unit!r}")
    return float(el.text) * _WEIGHT_TO_LBF[unit]


def tank_capacities_lbf(root: ET.Element) -> tuple[float, ...]:
    """Capacity (lbf) of every ``<tank>`` of a parsed ``<fdm_config>``, in JSBSim's order.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>`` element.

    Returns
    -------
    tuple of float
        A tank without ``<capacity>`` has JSBSim's default, 0.
    """
    out = []
    for i, tank in enumerate(root.findall("propulsion/tank")):
        cap = tank.find("capacity")
        out.append(0.0 if cap is None else _weight_lbf(cap, f"propulsion/tank[{i}] <capacity>"))
    return tuple(out)


def _point_tensor(m: float, r) -> list[list[float]]:
    """Inertia tensor m (|r|^2 I - r r^T) of a point mass (slug ft^2), as nested lists."""
    r = [float(v) for v in r]
    rr = sum(v * v for v in r)
    return [[m * ((rr if i == j else 0.0) - r[i] * r[j]) for j in range(3)] for i in range(3)]


def _location_ft(el: ET.Element, where: str) -> list[float]:
    unit = (el.get("unit") or "IN").upper()
    scale = {"IN": 1.0 / units.IN_PER_FT, "FT": 1.0, "M": units.FT_PER_M}.get(unit)
    if scale is None:
        raise JSBSimInputError(f"{where}: unknown location unit {unit!r}")
    return [float(el.findtext(k, "0")) * scale for k in "xyz"]


def relocate_tanks(root: ET.Element, locations_ft, where: str = "the aircraft") -> list[str]:
    """Move the tanks of a parsed ``<fdm_config>`` with its own loading's mass properties kept.

    JSBSim's tanks are point masses; a stock file may put them where no fuel is (JSBSim's 737:
    its wing tanks at 80 in from the centre line, 10 ft ahead of the swept wing box). Each tank
    moves to ``locations_ft`` and the empty aircraft's CG (``<mass_balance> <location
    name="CG">``) and inertia (``ixx, iyy, izz, ixz``) change so that the aircraft at the
    file's own tank contents has the same mass, CG and inertia as before: the file's default
    loading flies as before, and a change of fuel moves the CG and inertia as fuel at those
    locations does. JSBSim's inertia is the empty one about the empty CG plus point-mass terms
    about the current CG (FGMassBalance), so the change is exact.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>`` element, changed in place.
    locations_ft : sequence of (x, y, z)
        One per ``<tank>``, ft, structural frame (x aft, y right, z up).
    where : str
        What to name in an error.

    Returns
    -------
    list of str
        A note of the change.
    """
    tanks = root.findall("propulsion/tank")
    mb = root.find("mass_balance")
    if len(locations_ft) != len(tanks) or mb is None or mb.find("emptywt") is None:
        raise JSBSimInputError(
            f"{where}: {len(locations_ft)} tank locations for {len(tanks)} tanks (or no <mass_balance>)"
        )
    empty_lbf = _weight_lbf(mb.find("emptywt"), f"{where}: <emptywt>")
    cg_el = mb.find("location[@name='CG']")
    cg_e = _location_ft(cg_el, f"{where}: <mass_balance> CG")
    contents = [_weight_lbf(t.find("contents"), f"{where}: tank <contents>") for t in tanks]
    old = [_location_ft(t.find("location"), f"{where}: tank <location>") for t in tanks]
    new = [[float(v) for v in p] for p in locations_ft]
    g = units.G0_FTPS2
    w = empty_lbf + sum(contents)
    cg = [
        (empty_lbf * cg_e[k] + sum(c * p[k] for c, p in zip(contents, old, strict=True))) / w
        for k in range(3)
    ]
    cg_new_e = [
        (w * cg[k] - sum(c * p[k] for c, p in zip(contents, new, strict=True))) / empty_lbf for k in range(3)
    ]

    def about_cg(points):  # sum of point-mass tensors about the loaded CG
        out = [[0.0] * 3 for _ in range(3)]
        for lbf, p in points:
            t = _point_tensor(lbf / g, [p[k] - cg[k] for k in range(3)])
            out = [[out[i][j] + t[i][j] for j in range(3)] for i in range(3)]
        return out

    before = about_cg([(empty_lbf, cg_e), *zip(contents, old, strict=True)])
    after = about_cg([(empty_lbf, cg_new_e), *zip(contents, new, strict=True)])
    negated = (mb.get("negated_crossproduct_inertia") or "true").lower() == "true"
    for tag, (i, j) in {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2), "ixz": (0, 2)}.items():
        el = mb.find(tag)
        if el is None:
            el = _sub(mb, tag, " 0 ", unit="SLUG*FT2")
        if (el.get("unit") or "SLUG*FT2").upper() != "SLUG*FT2":
            raise JSBSimInputError(f"{where}: <{tag}> must be in SLUG*FT2 to relocate the tanks")
        d = before[i][j] - after[i][j]  # the tensor's change the empty aircraft takes up
        if i != j:  # the file's product: J_xz of the structural tensor when negated (the default)
            d = d if negated else -d
        el.text = f" {float(el.text) + d!r} "
    cg_el.set("unit", "FT")
    for k, axis in enumerate("xyz"):
        cg_el.find(axis).text = f" {cg_new_e[k]!r} "
    for t, p in zip(tanks, new, strict=True):
        loc = t.find("location")
        loc.attrib = {"unit": "FT"}
        for k, axis in enumerate("xyz"):
            loc.find(axis).text = f" {p[k]!r} "
    return [f"tanks moved to {[[round(v, 2) for v in p] for p in new]} ft, the default loading kept"]


def apply_loading(root: ET.Element, loading: Loading, where: str = "the aircraft") -> list[str]:
    """Set a parsed ``<fdm_config>``'s tank contents and add the payload point masses, in place.

    Written into the XML (not set as properties after loading) so that JSBSim's
    ``reset_to_initial_conditions`` (which refills every tank to its ``<contents>``) keeps the
    loading. Pure XML, no JSBSim.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>`` element, changed in place.
    loading : Loading
        One content per ``<tank>``, each within 0 .. its ``<capacity>``.
    where : str
        What to name in an error (the aircraft TOML or spec, and the mass case).

    Returns
    -------
    list of str
        Notes of the changes.

    Raises
    ------
    JSBSimInputError
        The number of contents is not the number of tanks, or a content is outside 0 .. capacity.

    Examples
    --------
    >>> import xml.etree.ElementTree as ET
    >>> root = ET.fromstring('<fdm_config><mass_balance/><propulsion><tank type="FUEL">'
    ...                      '<capacity unit="LBS">100</capacity><contents unit="LBS">10</contents>'
    ...                      '</tank></propulsion></fdm_config>')
    >>> apply_loading(root, Loading("full", (100.0,)))
    ['mass case full: tank contents [100] lbf, payload 0 lbf']
    >>> root.find("propulsion/tank/contents").text
    ' 100.0 '
    """
    tanks = root.findall("propulsion/tank")
    caps = tank_capacities_lbf(root)
    contents = tuple(float(c) for c in loading.tank_contents_lbf)
    notes = []
    if loading.tank_locations_ft is not None:
        notes += relocate_tanks(root, loading.tank_locations_ft, where)
    if len(contents) != len(tanks):
        raise JSBSimInputError(
            f"{where}: mass case {loading.name!r} gives {len(contents)} tank contents; JSBSim's aircraft has "
            f"{len(tanks)} tanks (capacities {[round(c) for c in caps]} lbf)"
        )
    for i, (tank, c, cap) in enumerate(zip(tanks, contents, caps, strict=True)):
        if not (0.0 <= c <= cap + 1e-6):
            raise JSBSimInputError(
                f"{where}: mass case {loading.name!r}: tank {i} contents {c:g} lbf outside 0 .. its capacity "
                f"{cap:g} lbf"
            )
        el = tank.find("contents")
        if el is None:
            el = _sub(tank, "contents")
        el.attrib = {"unit": "LBS"}
        el.text = f" {c!r} "
    mb = root.find("mass_balance")
    if mb is None and loading.payload:
        raise JSBSimInputError(f"{where}: the JSBSim aircraft has no <mass_balance> to add the payload to")
    for p in loading.payload:
        pm = _sub(mb, "pointmass", name=p.name)
        length = float(p.x_range_ft[1] - p.x_range_ft[0])
        if p.radius_ft > 0 or length > 0:
            form = _sub(pm, "form", shape="tube")
            _sub(form, "radius", f" {float(p.radius_ft)!r} ", unit="FT")
            _sub(form, "length", f" {length!r} ", unit="FT")
        _sub(pm, "weight", f" {float(p.weight_lbf)!r} ", unit="LBS")
        _triplet(pm, "location", [v * units.IN_PER_FT for v in p.centre_ft], unit="IN")
    payload = sum(p.weight_lbf for p in loading.payload)
    return notes + [
        f"mass case {loading.name}: tank contents [{', '.join(f'{c:.0f}' for c in contents)}] lbf, "
        f"payload {payload:.0f} lbf"
    ]


def augment_aircraft_tree(
    root: ET.Element,
    force_name: str = FORCE_NAME,
    moment_name: str = MOMENT_NAME,
    location_in: Sequence[float] | None = None,
    published_properties: Iterable[str] = (),
    keep_network_outputs: bool = False,
) -> tuple[list[str], list[str]]:
    """Patch a parsed ``<fdm_config>`` in place; pure XML, no JSBSim.

    - strips every top-level ``<input>`` (JSBSim's telnet/socket inputs: they bind every
      interface, :mod:`~.coupling.pilot_input` serves loopback instead) and, unless
      ``keep_network_outputs``, every ``<output>`` of a network type or with a ``port`` (a
      second instance would fail to bind);
    - adds to the *first* ``<external_reactions>`` (created if absent: JSBSim reads only the
      first) a BODY-frame ``<force name=force_name>`` at ``location_in`` (structural frame,
      inches; default: the ``<mass_balance>`` CG, moved to the actual CG at run time) with
      direction (1, 0, 0), and a BODY-frame ``<moment name=moment_name>`` with direction
      (1, 0, 0). Their magnitudes default to 0: the stock aircraft's behaviour is unchanged;
    - declares ``aeroelastic/<name>`` for each of ``published_properties`` (``<property
      value="0">`` in that block): JSBSim resolves ``<output>`` properties and script
      conditions when it loads them, so a property created later is not logged.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>`` element, changed in place.
    force_name, moment_name : str
        Names of the external force and moment added.
    location_in : sequence of float, shape (3,), optional
        Where the force acts (in, JSBSim structural frame: x aft, y right, z up); default
        the ``<mass_balance>`` CG.
    published_properties : iterable of str
        Names to declare under ``aeroelastic/``.
    keep_network_outputs : bool
        Keep the aircraft's own network ``<output>`` elements (they send to the hosts they
        name).

    Returns
    -------
    removed : list of str
        Descriptions of the elements removed.
    notes : list of str
        Other changes made.

    Raises
    ------
    JSBSimLinkError
        When the root is not ``<fdm_config>``, or an external reaction of that name exists.

    Examples
    --------
    >>> import xml.etree.ElementTree as ET
    >>> root = ET.fromstring('<fdm_config><input port="1137"/></fdm_config>')
    >>> augment_aircraft_tree(root, location_in=(0.0, 0.0, 0.0))
    (['<input port=1137 type=SOCKET>'], [])
    >>> [el.get("name") for el in root.iter("force")], [el.get("name") for el in root.iter("moment")]
    (['aeroelastic_force'], ['aeroelastic_moment'])
    """
    if root.tag != "fdm_config":
        raise JSBSimInputError(f"not a JSBSim aircraft definition (root element <{root.tag}>)")
    removed: list[str] = []
    notes: list[str] = []
    for el in list(root):
        if el.tag == "input":
            removed.append(f"<input port={el.get('port', '?')} type={el.get('type', 'SOCKET')}>")
            root.remove(el)
        elif el.tag == "output":
            kind = (el.get("type") or "").upper()
            if (kind in _NETWORK_OUTPUT_TYPES or el.get("port") is not None) and not keep_network_outputs:
                removed.append(f"<output name={el.get('name', '?')} type={kind or '?'}>")
                root.remove(el)
    blocks = root.findall("external_reactions")
    if blocks:
        er = blocks[0]
        if len(blocks) > 1:
            notes.append(f"{len(blocks) - 1} further <external_reactions> block(s) left: JSBSim ignores them")
        for el in er:
            if el.get("name") in (force_name, moment_name):
                raise JSBSimInputError(f"aircraft already has an external reaction named {el.get('name')!r}")
        notes.append("merged into the existing <external_reactions>")
    else:
        er = _sub(root, "external_reactions")
    if location_in is None:
        cg = root.find("mass_balance/location[@name='CG']")
        if cg is None:
            location_in = (0.0, 0.0, 0.0)
            notes.append("no <mass_balance> CG: force location (0, 0, 0) in until moved at run time")
        else:
            unit = (cg.get("unit") or "IN").upper()
            scale = {"IN": 1.0, "FT": units.IN_PER_FT, "M": units.IN_PER_FT * units.FT_PER_M}[unit]
            location_in = tuple(float(cg.findtext(k, "0")) * scale for k in "xyz")
    for name in published_properties:
        _sub(er, "property", f"{PUBLISH_ROOT}/{name}", value="0")
    force = _sub(er, "force", name=force_name, frame="BODY")
    _triplet(force, "location", location_in, unit="IN")
    _triplet(force, "direction", (1.0, 0.0, 0.0))
    moment = _sub(er, "moment", name=moment_name, frame="BODY")
    _triplet(moment, "direction", (1.0, 0.0, 0.0))
    return removed, notes


def build_augmented_aircraft(
    model_name: str,
    root_dir: str | os.PathLike | None = None,
    scratch_dir: str | os.PathLike | None = None,
    force_name: str = FORCE_NAME,
    moment_name: str = MOMENT_NAME,
    published_properties: Iterable[str] = (),
    fcs_patch=None,
    keep_network_outputs: bool = False,
    loading: Loading | None = None,
) -> AugmentedAircraft:
    """Write the augmented aircraft ``model_name`` into a scratch folder.

    The source is ``<root_dir>/aircraft/<model_name>/<model_name>.xml``. ``scratch_dir``:
    where to write (default a new temporary folder, deleted by
    :meth:`AugmentedAircraft.cleanup`). The model keeps its
    name, so scripts with ``<use aircraft="737">`` load the augmented one.
    ``published_properties``: names to declare under ``aeroelastic/`` (see
    :func:`augment_aircraft_tree`); ``keep_network_outputs``: keep the aircraft's network
    outputs.

    Parameters
    ----------
    model_name : str
        The JSBSim aircraft (e.g. ``"737"``).
    root_dir : str or path-like, optional
        The JSBSim root (default: the installed JSBSim data).
    scratch_dir : str or path-like, optional
        Where to write (default a new temporary folder).
    force_name, moment_name : str
        Names of the external force and moment added.
    published_properties : iterable of str
        Names to declare under ``aeroelastic/``.
    fcs_patch : callable, optional
        ``fcs_patch(root) -> list of notes``, run on the parsed aircraft after the patch above
        (sensors and loops of the flight control system: :func:`~.jsbsim_io.fcs_patch.patch_fcs`).
    keep_network_outputs : bool
        Keep the aircraft's own network outputs.
    loading : Loading, optional
        A mass case's tank contents and payload (:func:`apply_loading`); default the
        aircraft's own.

    Returns
    -------
    AugmentedAircraft
        The patched copy (call :meth:`AugmentedAircraft.cleanup` when done).

    Raises
    ------
    JSBSimLinkError
        Naming the file, when the aircraft does not exist or cannot be parsed.
    """
    import jsbsim

    root = Path(root_dir or jsbsim.get_default_root_dir()).resolve()
    src_dir = root / "aircraft" / model_name
    src_xml = src_dir / f"{model_name}.xml"
    if not src_xml.is_file():
        raise JSBSimInputError(f"no JSBSim aircraft {model_name!r}: {src_xml} does not exist")
    tmp = None
    if scratch_dir is None:
        tmp = tempfile.TemporaryDirectory(prefix="aeroelastic-jsbsim-")
        base = Path(tmp.name)
    else:
        base = Path(scratch_dir).resolve()
    dst_dir = base / "aircraft" / model_name
    dst_dir.mkdir(parents=True, exist_ok=True)
    try:
        tree = ET.parse(src_xml)
    except ET.ParseError as exc:
        raise JSBSimInputError(f"cannot parse {src_xml}: {exc}") from exc
    removed, notes = augment_aircraft_tree(
        tree.getroot(),
        force_name,
        moment_name,
        published_properties=published_properties,
        keep_network_outputs=keep_network_outputs,
    )
    if loading is not None:
        notes = list(notes) + apply_loading(tree.getroot(), loading, f"{src_xml}")
    if fcs_patch is not None:
        notes = list(notes) + list(fcs_patch(tree.getroot()))
    for entry in src_dir.iterdir():
        if entry.name == src_xml.name:
            continue
        target = dst_dir / entry.name
        if target.exists() or target.is_symlink():
            continue
        try:
            target.symlink_to(entry, target_is_directory=entry.is_dir())
        except OSError:
            if entry.is_dir():
                shutil.copytree(entry, target)
            else:
                shutil.copy2(entry, target)
    xml_path = dst_dir / src_xml.name
    tree.write(xml_path, xml_declaration=True, encoding="utf-8")
    return AugmentedAircraft(
        model_name=model_name,
        aircraft_path=base / "aircraft",
        xml_path=xml_path,
        source_xml=src_xml,
        root_dir=root,
        force_name=force_name,
        moment_name=moment_name,
        removed=tuple(removed),
        notes=tuple(notes),
        _tmp=tmp,
    )


def script_aircraft_name(script_path: str | os.PathLike) -> str:
    """The aircraft name of a JSBSim script's ``<use aircraft="...">``.

    Parameters
    ----------
    script_path : str or path-like
        The JSBSim script (XML).

    Returns
    -------
    str
        The aircraft name.

    Raises
    ------
    JSBSimLinkError
        Naming the script, when it cannot be read or has no ``<use aircraft=...>``.
    """
    try:
        use = ET.parse(script_path).getroot().find("use")
    except (ET.ParseError, OSError) as exc:
        raise JSBSimInputError(f"cannot read JSBSim script {script_path}: {exc}") from exc
    if use is None or not use.get("aircraft"):
        raise JSBSimInputError(f"JSBSim script {script_path} has no <use aircraft=...>")
    return use.get("aircraft")


@dataclass(frozen=True)
class ScriptRun:
    """A JSBSim script's ``<run start end dt>`` (s) and the files its ``<output>`` elements name."""

    start_s: float
    end_s: float
    dt_s: float
    output_files: tuple[str, ...]

    @property
    def frames(self) -> float:
        """Number of frames the script asks for, ``(end - start) / dt``."""
        return (self.end_s - self.start_s) / self.dt_s


def script_run(script_path: str | os.PathLike) -> ScriptRun:
    """Read a JSBSim script's run times and output file names (before running it).

    Parameters
    ----------
    script_path : str or path-like
        The JSBSim script (XML).

    Returns
    -------
    ScriptRun
        ``start``/``end``/``dt`` of ``<run>`` (start default 0) and the ``name`` of each
        ``<output>`` (relative to JSBSim's output folder).

    Raises
    ------
    JSBSimLinkError
        Naming the script, when ``<run>`` is missing or its times are not positive numbers.
    """
    try:
        root = ET.parse(script_path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise JSBSimLinkError(f"cannot read JSBSim script {script_path}: {exc}") from exc
    run = root.find("run")
    if run is None:
        raise JSBSimLinkError(f"JSBSim script {script_path} has no <run>")
    vals = {}
    for key, default in (("start", "0"), ("end", None), ("dt", None)):
        text = run.get(key, default)
        try:
            vals[key] = float(text)
        except (TypeError, ValueError):
            raise JSBSimLinkError(
                f"JSBSim script {script_path}: <run {key}={text!r}> is not a number"
            ) from None
        if not math.isfinite(vals[key]) or vals[key] < 0 or (key == "dt" and vals[key] <= 0):
            raise JSBSimLinkError(
                f"JSBSim script {script_path}: <run {key}={text!r}> must be a positive number"
            )
    outs = tuple(o.get("name") for o in root.iter("output") if o.get("name"))
    return ScriptRun(vals["start"], vals["end"], vals["dt"], outs)


def surface_command_gains(xml_path: str | os.PathLike, position_props: Sequence[str]) -> dict[str, float]:
    """Gain from normalised command to surface position for each position property.

    Half the range, (max - min) / 2, of the ``<aerosurface_scale>`` whose output it is (its
    input runs -1..1).

    Parameters
    ----------
    xml_path : str or path-like
        The JSBSim aircraft XML.
    position_props : sequence of str
        Surface position properties (e.g. ``"fcs/elevator-pos-rad"``).

    Returns
    -------
    dict of str to float
        d(surface position, rad) / d(normalised command) per property found.
    """
    root = ET.parse(xml_path).getroot()
    gains = {}
    for el in root.iter("aerosurface_scale"):
        out = (el.findtext("output") or "").strip()
        if out in position_props:
            rmax = float(el.findtext("range/max", "1"))
            rmin = float(el.findtext("range/min", "-1"))
            gains[out] = 0.5 * (rmax - rmin)
    return gains
