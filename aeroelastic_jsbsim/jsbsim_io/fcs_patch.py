"""Sensors on the structure and loops through them, patched into JSBSim's flight control system.

Pure XML on a parsed ``<fdm_config>`` (docs/ase.md), applied by
:func:`~.jsbsim_io.aircraft_xml.build_augmented_aircraft` before JSBSim loads the aircraft:

1. **Sensor system** (:func:`sensor_system`): a ``<system name="aeroelastic sensors">`` put
   before every other system and the ``<flight_control>`` (JSBSim loads the ``<system>``
   elements first, then ``<autopilot>``, then ``<flight_control>``, and runs the channels in
   that order in one FGFCS, after FGPropagate: ``FGFDMExec.cpp``), so every component of the
   aircraft reads the sensor of the same frame. Each sensor ``aeroelastic/sensors/<name>`` is
   a ``<summer>`` of its rigid-body value from JSBSim and its elastic part
   ``aeroelastic/sensors/<name>-elastic`` (written from Python before each ``run()``, zero in
   a rigid run): a rate gyro's rigid part is ``velocities/{p,q,r}-rad_sec`` (the body rate
   JSBSim's own flight control reads), an accelerometer's JSBSim's own ``<accelerometer>``
   at the station (specific force ``F/m + w_dot x r + w x (w x r)``, ft/s^2, from the previous
   frame's accelerations: FGAccelerations runs after the FCS). An optional sensor lag follows
   as a ``<lag_filter>``.
2. **Re-routing** (:func:`reroute_inputs`): every FCS ``<input>`` that reads a property a
   sensor ``replaces`` reads the sensor instead (a leading ``-`` is kept).
3. **Loops** (:func:`add_loop`): a loop's ``<system>`` file is inserted after the sensor system,
   its output added as one more ``<input>`` of the aircraft component ``sum_into``; at the
   loop's break (one ``<input>`` of one component) a ``<pure_gain
   name="aeroelastic/loops/<loop>/break">`` with gain ``aeroelastic/loops/<loop>/gain-factor``
   (1 by default: ``maneuver --loop-gain``) is put in front of the component. Opened
   (``open_loop``) the gain reads ``aeroelastic/loops/<loop>/inject`` instead: what the
   controller returns is then the original input, measured with the loop broken.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from pathlib import Path

from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import JSBSimLinkError

SENSOR_SYSTEM = "aeroelastic sensors"
LOOP_ROOT = "aeroelastic/loops"
FCS_BLOCKS = ("system", "autopilot", "flight_control")
COMPONENT_TAGS = (
    "lag_filter",
    "lead_lag_filter",
    "washout_filter",
    "second_order_filter",
    "integrator",
    "summer",
    "pure_gain",
    "scheduled_gain",
    "aerosurface_scale",
    "switch",
    "kinematic",
    "deadband",
    "fcs_function",
    "pid",
    "sensor",
    "accelerometer",
    "magnetometer",
    "gyro",
    "actuator",
    "angle",
    "distributor",
)
"""JSBSim's FCS component elements (FGFCSComponent)."""
_RATE_PROPS = ("velocities/p-rad_sec", "velocities/q-rad_sec", "velocities/r-rad_sec")


def component_property(el: ET.Element) -> str:
    """The property a component writes (FGFCSComponent::bind).

    Parameters
    ----------
    el : xml.etree.ElementTree.Element
        The component element.

    Returns
    -------
    str
        ``fcs/<name>`` lower case with spaces as '-', or the name itself when it holds a '/'.

    Examples
    --------
    >>> import xml.etree.ElementTree as ET
    >>> component_property(ET.fromstring('<summer name="Rudder Sum"/>'))
    'fcs/rudder-sum'
    """
    name = el.get("name", "")
    if "/" in name:
        return name
    return "fcs/" + name.lower().replace(" ", "-")


def _text(parent: ET.Element, tag: str, text: str, **attrib) -> ET.Element:
    el = ET.SubElement(parent, tag, attrib)
    el.text = text
    return el


def sensor_system(sensors, stations_in: Mapping[str, Iterable[float]]) -> ET.Element:
    """The ``<system>`` element of the sensors (module note, item 1).

    Parameters
    ----------
    sensors : sequence of SensorSpec-like
        ``name``, ``kind`` ('rate_gyro' or 'accelerometer'), ``station``, ``axis`` ('x', '-y',
        ...: JSBSim body axes), ``lag_per_s`` (None or the lag C, 1/s), ``prop``.
    stations_in : mapping
        Station name -> position (structural frame, inches) for the accelerometers.

    Returns
    -------
    xml.etree.ElementTree.Element
        The ``<system name="aeroelastic sensors">`` element.
    """
    sys_el = ET.Element("system", name=SENSOR_SYSTEM)
    for s in sensors:
        _text(sys_el, "property", f"{s.prop}-elastic", value="0")
    ch = ET.SubElement(sys_el, "channel", name="aeroelastic sensors")
    for s in sensors:
        i, sign = "xyz".index(s.axis[-1]), "-" if s.axis.startswith("-") else ""
        out = s.prop if s.lag_per_s is None else f"{s.prop}-unfiltered"
        if s.kind == "rate_gyro":
            rigid = f"{sign}{_RATE_PROPS[i]}"
        else:
            acc = ET.SubElement(ch, "accelerometer", name=f"{s.prop}-rigid")
            loc = ET.SubElement(acc, "location", unit="IN")
            for k, v in zip("xyz", stations_in[s.station], strict=True):
                _text(loc, k, f" {float(v)!r} ")
            _text(acc, "axis", "XYZ"[i])
            rigid = f"{sign}{s.prop}-rigid"
        summ = ET.SubElement(ch, "summer", name=out)
        _text(summ, "input", rigid)
        _text(summ, "input", f"{s.prop}-elastic")
        if s.lag_per_s is not None:
            lag = ET.SubElement(ch, "lag_filter", name=s.prop)
            _text(lag, "input", out)
            _text(lag, "c1", repr(float(s.lag_per_s)))
    return sys_el


def _fcs_blocks(root: ET.Element, skip: Iterable[ET.Element] = ()) -> list[ET.Element]:
    skip = set(map(id, skip))
    return [el for el in root if el.tag in FCS_BLOCKS and id(el) not in skip]


def reroute_inputs(root: ET.Element, old: str, new: str, skip: Iterable[ET.Element] = ()) -> int:
    """Every FCS ``<input>`` reading ``old`` (or ``-old``) reads ``new`` instead.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>``, changed in place.
    old, new : str
        Property names.
    skip : iterable of Element
        FCS blocks left alone (the sensor system itself).

    Returns
    -------
    int
        How many inputs were re-routed.
    """
    n = 0
    for block in _fcs_blocks(root, skip):
        for inp in block.iter("input"):
            t = (inp.text or "").strip()
            if t.lstrip("-") == old:
                inp.text = ("-" if t.startswith("-") else "") + new
                n += 1
    return n


def find_component(root: ET.Element, name: str) -> tuple[ET.Element, ET.Element]:
    """The FCS component called ``name`` (its name or its property) and its channel.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>``.
    name : str
        Component name (``Rudder Sum``) or property (``fcs/rudder-sum``).

    Returns
    -------
    (Element, Element)
        The ``<channel>`` and the component element.

    Raises
    ------
    JSBSimLinkError
        When there is none.
    """
    for block in _fcs_blocks(root):
        for ch in block.iter("channel"):
            for el in ch:
                if el.tag in COMPONENT_TAGS and name in (el.get("name"), component_property(el)):
                    return ch, el
    raise JSBSimLinkError(f"no flight control component named {name!r} in the aircraft")


def insert_system(root: ET.Element, system: ET.Element, after: ET.Element | None = None) -> None:
    """Insert a ``<system>`` before every FCS block (or right after ``after``).

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>``, changed in place.
    system : xml.etree.ElementTree.Element
        The ``<system>`` to insert.
    after : xml.etree.ElementTree.Element, optional
        A child of ``root`` to insert it after.
    """
    kids = list(root)
    if after is not None:
        root.insert(kids.index(after) + 1, system)
        return
    first = next((i for i, el in enumerate(kids) if el.tag in FCS_BLOCKS), len(kids))
    root.insert(first, system)


def read_system(path: str | Path) -> ET.Element:
    """The ``<system>`` root of a JSBSim system file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    xml.etree.ElementTree.Element

    Raises
    ------
    JSBSimLinkError
        Naming the file, when it cannot be read or is not a ``<system>``.
    """
    try:
        el = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise JSBSimLinkError(f"cannot read JSBSim system file {path}: {exc}") from exc
    if el.tag != "system":
        raise JSBSimLinkError(f"{path}: root element is <{el.tag}>, not <system>")
    return el


def add_loop(
    root: ET.Element,
    loop,
    factor: float = 1.0,
    open_loop: bool = False,
    after: ET.Element | None = None,
) -> tuple[ET.Element | None, str]:
    """Add one loop (module note, item 3).

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>``, changed in place.
    loop : LoopSpec-like
        ``name``, ``system`` (path or None), ``sum_into``, ``output``, ``break_component``,
        ``break_input``.
    factor : float
        The gain factor at the break (``aeroelastic/loops/<loop>/gain-factor``).
    open_loop : bool
        Break the loop: the break gain reads ``aeroelastic/loops/<loop>/inject``.
    after : xml.etree.ElementTree.Element, optional
        Where to insert the loop's system (default before every FCS block).

    Returns
    -------
    system : Element or None
        The inserted system element.
    returned : str
        The property the loop returns at its break (the break gain's input when closed).
    """
    inserted = None
    if loop.system is not None:
        inserted = copy.deepcopy(read_system(loop.system))
        insert_system(root, inserted, after)
        _, target = find_component(root, loop.sum_into)
        _text(target, "input", loop.output)
    ch, comp = find_component(root, loop.break_component)
    inputs = [el for el in comp.findall("input")]
    if loop.break_input is None:
        if len(inputs) != 1:
            raise JSBSimLinkError(
                f"loop {loop.name!r}: component {loop.break_component!r} has {len(inputs)} inputs; "
                "name one (break_input)"
            )
        inp = inputs[0]
    else:
        hits = [el for el in inputs if (el.text or "").strip().lstrip("-") == loop.break_input]
        if len(hits) != 1:
            raise JSBSimLinkError(
                f"loop {loop.name!r}: component {loop.break_component!r} has no single input "
                f"{loop.break_input!r}"
            )
        inp = hits[0]
    t = (inp.text or "").strip()
    sign, orig = ("-", t[1:]) if t.startswith("-") else ("", t)
    base = f"{LOOP_ROOT}/{loop.name}"
    gain = ET.Element("pure_gain", name=f"{base}/break")
    _text(gain, "input", f"{base}/inject" if open_loop else orig)
    _text(gain, "gain", f"{base}/gain-factor")
    ch.insert(list(ch).index(comp), gain)
    inp.text = f"{sign}{base}/break"
    decl = inserted if inserted is not None else root.find(f"system[@name='{SENSOR_SYSTEM}']")
    if decl is None:
        decl = ET.Element("system", name=f"aeroelastic loop {loop.name}")
        insert_system(root, decl)
    _text(decl, "property", f"{base}/gain-factor", value=repr(float(factor)))
    _text(decl, "property", f"{base}/inject", value="0")
    return inserted, orig


def patch_fcs(
    root: ET.Element,
    sensors=(),
    stations_in: Mapping[str, Iterable[float]] | None = None,
    loops=(),
    gain_factors: Mapping[str, float] | None = None,
    open_loops: Iterable[str] = (),
) -> tuple[list[str], dict[str, str]]:
    """Sensors, re-routing and loops on ``root`` (in place): the module note.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The ``<fdm_config>``, changed in place.
    sensors : sequence of SensorSpec-like
        See :func:`sensor_system`; ``replaces`` the properties to re-route.
    stations_in : mapping, optional
        Station positions (inches) for accelerometers.
    loops : sequence of LoopSpec-like
        The loops to add (:func:`add_loop`); each one's ``reroute`` (property -> sensor name)
        re-routes the FCS inputs reading the property to the sensor.
    gain_factors : mapping, optional
        Loop name -> gain factor (default 1).
    open_loops : iterable of str
        Loops to break.

    Returns
    -------
    notes : list of str
        What was changed.
    returns : dict
        Loop name -> the property it returns at its break.

    Raises
    ------
    JSBSimLinkError
        A replaced property no FCS input reads, an unknown component, a bad system file.
    """
    notes: list[str] = []
    gain_factors = dict(gain_factors or {})
    open_loops = set(open_loops)
    sens_el = None
    if sensors:
        sens_el = sensor_system(sensors, stations_in or {})
        insert_system(root, sens_el)
        for s in sensors:
            for old in s.replaces:
                n = reroute_inputs(root, old, s.prop, skip=[sens_el])
                if n == 0:
                    raise JSBSimLinkError(
                        f"sensor {s.name!r} replaces {old!r}, but no flight control <input> reads it"
                    )
                notes.append(f"{n} FCS input(s) {old} -> {s.prop}")
    after = sens_el
    returns = {}
    by_name = {s.name: s for s in sensors}
    for loop in loops:
        for old, sname in getattr(loop, "reroute", {}).items():
            n = reroute_inputs(root, old, by_name[sname].prop, skip=[sens_el])
            if n == 0:
                raise JSBSimLinkError(
                    f"loop {loop.name!r} reroutes {old!r}, but no flight control <input> reads it"
                )
            notes.append(f"loop {loop.name}: {n} FCS input(s) {old} -> {by_name[sname].prop}")
        el, returns[loop.name] = add_loop(
            root, loop, gain_factors.get(loop.name, 1.0), loop.name in open_loops, after
        )
        if el is not None:
            after = el
        notes.append(f"loop {loop.name}: gain factor {gain_factors.get(loop.name, 1.0):g}")
    return notes, returns
