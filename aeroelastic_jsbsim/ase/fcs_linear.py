"""The linear model of a JSBSim flight control system, read from its own XML (docs/ase.md).

Each FCS component of the (patched) aircraft becomes a continuous-time transfer function of
JSBSim's own definition (FGFilter, FGGain, FGSummer, FGActuator: JSBSim discretises them with
Tustin at the channel dt, no pre-warp), with coefficients that are numbers or JSBSim properties
read at the trim point:

================================  ===============================================
``pure_gain``                     ``gain``
``summer``                        sum of the inputs (a leading '-' negates), bias dropped
``lag_filter``                    C1 / (s + C1)
``lead_lag_filter``               (C1 s + C2) / (C3 s + C4)
``washout_filter``                s / (s + C1)
``second_order_filter``           (C1 s^2 + C2 s + C3) / (C4 s^2 + C5 s + C6)
``integrator``                    C1 / s
``actuator``                      lag C / (s + C) (or 1); rate limit, deadband, hysteresis,
                                  clip dropped (small signals)
``aerosurface_scale``             slope of the range over the domain at the trim input
``scheduled_gain``                the table's gain at the trim value of its independent variable
================================  ===============================================

Other components (switch, kinematic, deadband, fcs_function, pid, sensor noise, delays) are
refused with their name. Components are connected by property name; a property no component
writes is an outside input (held at trim: zero perturbation) unless it is asked for as an input.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.jsbsim_io.fcs_patch import COMPONENT_TAGS, FCS_BLOCKS, component_property

_LINEAR = {
    "pure_gain",
    "summer",
    "lag_filter",
    "lead_lag_filter",
    "washout_filter",
    "second_order_filter",
    "integrator",
    "actuator",
    "aerosurface_scale",
    "scheduled_gain",
}


class FCSLinearError(InputError):
    """A component the linear model cannot take, or a path that does not exist (one line)."""


@dataclass(frozen=True)
class Component:
    """One FCS component and its transfer function.

    Its tag, name, input properties with signs, output properties and
    transfer function ``num/den`` (numpy polynomial coefficients, highest power first).
    """

    tag: str
    name: str
    inputs: tuple[tuple[float, str], ...]
    outputs: tuple[str, ...]
    num: np.ndarray
    den: np.ndarray


def _value(el: ET.Element | None, get: Callable[[str], float], default: float | None = None) -> float:
    if el is None or not (el.text or "").strip():
        if default is None:
            raise FCSLinearError("missing coefficient")
        return default
    t = el.text.strip()
    try:
        return float(t)
    except ValueError:
        sign = -1.0 if t.startswith("-") else 1.0
        return sign * float(get(t.lstrip("-")))


def _table_gain(el: ET.Element, get) -> float:
    tab = el.find("table")
    if tab is None:
        return _value(el.find("gain"), get, 1.0)
    var = (tab.findtext("independentVar") or "").strip()
    rows = np.array(
        [[float(v) for v in ln.split()] for ln in (tab.findtext("tableData") or "").strip().splitlines()]
    )
    if rows.ndim != 2 or rows.shape[1] != 2:
        raise FCSLinearError(f"scheduled_gain {el.get('name')!r}: only 1-D tables are supported")
    return float(np.interp(get(var), rows[:, 0], rows[:, 1])) * _value(el.find("gain"), get, 1.0)


def _scale_slope(el: ET.Element, get) -> float:
    dmin = float(el.findtext("domain/min", "-1"))
    dmax = float(el.findtext("domain/max", "1"))
    rmin = float(el.findtext("range/min", "0"))
    rmax = float(el.findtext("range/max", "0"))
    centered = el.findtext("zero_centered", "true").strip().lower() not in ("false", "0")
    x = sum(sgn * get(p) for sgn, p in _inputs(el))
    if centered:
        if x >= 0:
            return rmax / dmax if dmax else 0.0
        return rmin / dmin if dmin else 0.0
    return (rmax - rmin) / (dmax - dmin)


def _inputs(el: ET.Element) -> tuple[tuple[float, str], ...]:
    out = []
    for inp in el.findall("input"):
        t = (inp.text or "").strip()
        out.append((-1.0, t[1:]) if t.startswith("-") else (1.0, t))
    return tuple(out)


def component(el: ET.Element, get: Callable[[str], float]) -> Component:
    """The linear model of one component element (the module note's table).

    Parameters
    ----------
    el : xml.etree.ElementTree.Element
        The component element.
    get : callable
        ``get(prop) -> float``: a JSBSim property at the trim point (coefficients, schedules).

    Returns
    -------
    Component

    Raises
    ------
    FCSLinearError
        Naming the component, for a type or feature without a linear model here.
    """
    tag, name = el.tag, el.get("name", "")
    if tag not in _LINEAR:
        raise FCSLinearError(f"FCS component <{tag} name={name!r}> has no linear model here")
    if el.find("delay") is not None:
        raise FCSLinearError(f"FCS component {name!r}: <delay> is not modelled")
    c = {k: el.find(f"c{k}") for k in range(1, 7)}
    try:
        if tag == "pure_gain":
            num, den = [_value(el.find("gain"), get, 1.0)], [1.0]
        elif tag == "summer":
            num, den = [1.0], [1.0]
        elif tag == "lag_filter":
            c1 = _value(c[1], get)
            num, den = [c1], [1.0, c1]
        elif tag == "lead_lag_filter":
            num = [_value(c[1], get, 0.0), _value(c[2], get, 0.0)]
            den = [_value(c[3], get, 0.0), _value(c[4], get, 0.0)]
        elif tag == "washout_filter":
            num, den = [1.0, 0.0], [1.0, _value(c[1], get)]
        elif tag == "second_order_filter":
            num = [_value(c[k], get, 0.0) for k in (1, 2, 3)]
            den = [_value(c[k], get, 0.0) for k in (4, 5, 6)]
        elif tag == "integrator":
            num, den = [_value(c[1], get, 1.0)], [1.0, 0.0]
        elif tag == "actuator":
            lag = el.find("lag")
            num, den = ([1.0], [1.0]) if lag is None else ([_value(lag, get)], [1.0, _value(lag, get)])
        elif tag == "aerosurface_scale":
            num, den = [_scale_slope(el, get)], [1.0]
        else:  # scheduled_gain
            num, den = [_table_gain(el, get)], [1.0]
    except FCSLinearError as exc:
        raise FCSLinearError(f"FCS component {name!r}: {exc}") from None
    outs = [component_property(el)] + [(o.text or "").strip() for o in el.findall("output")]
    return Component(
        tag,
        name,
        _inputs(el),
        tuple(outs),
        np.trim_zeros(np.array(num, float), "f"),
        np.trim_zeros(np.array(den, float), "f"),
    )


def components(
    root: ET.Element, get: Callable[[str], float], skip_systems: Sequence[str] = ()
) -> list[Component]:
    """The linear models of the components of every FCS block of an aircraft.

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The (patched) ``<fdm_config>``.
    get : callable
        ``get(prop) -> float`` at the trim point.
    skip_systems : sequence of str
        Names of ``<system>`` blocks left out (the sensor system: sensors are inputs).

    Returns
    -------
    list of Component
        In JSBSim's load order (systems, autopilot, flight_control). A component that cannot be
        linearised is kept with an empty ``num`` whose ``name`` is the reason (an error only if
        a path asked for goes through it).
    """
    out = []
    blocks = [b for tag in FCS_BLOCKS for b in root.findall(tag) if b.get("name") not in skip_systems]
    for block in blocks:
        for ch in block.iter("channel"):
            for el in ch:
                if el.tag not in COMPONENT_TAGS:
                    continue
                try:
                    out.append(component(el, get))
                except FCSLinearError as exc:
                    outs = (component_property(el),)
                    out.append(Component(el.tag, str(exc), _inputs(el), outs, np.array([]), np.array([1.0])))
    return out


def path_system(comps: Sequence[Component], inputs: Sequence[str], outputs: Sequence[str]):
    """The FCS between two sets of properties, as one python-control system.

    Parameters
    ----------
    comps : sequence of Component
        From :func:`components`.
    inputs : sequence of str
        Properties taken as inputs (a component writing one is cut there).
    outputs : sequence of str
        Properties taken as outputs.

    Returns
    -------
    control.StateSpace
        Continuous-time, inputs and outputs named by the properties (``control.interconnect``
        of the components between them; the others are left out).

    Raises
    ------
    FCSLinearError
        When no component writes an output, or a component on the path has no linear model.
    """
    import control

    writer = {}
    for k, c in enumerate(comps):
        for o in c.outputs:
            writer.setdefault(o, k)
    # components on a path from an input to an output (backwards from the outputs)
    need, stack = set(), [writer[o] for o in outputs if o in writer]
    missing = [o for o in outputs if o not in writer and o not in inputs]
    if missing:
        raise FCSLinearError(f"no FCS component writes {missing[0]!r}")
    while stack:
        k = stack.pop()
        if k in need:
            continue
        need.add(k)
        for _, p in comps[k].inputs:
            if p in writer and p not in inputs:
                stack.append(writer[p])
    sig = {}

    def name(p):
        return sig.setdefault(p, f"s{len(sig)}")

    systems = []
    for k in sorted(need):
        c = comps[k]
        if c.num.size == 0:
            raise FCSLinearError(c.name)
        ins = [p for _, p in c.inputs if p in writer or p in inputs]
        used = [(sg, p) for sg, p in c.inputs if p in writer or p in inputs]
        if not used:
            continue  # reads only outside properties: held at trim
        tf = control.tf(c.num, c.den)
        ss = control.ss(tf)
        d = np.array([[sg for sg, _ in used]]) if used else np.zeros((1, 0))
        # y = G(s) (sum_i sign_i u_i): the summing row in front of the component's filter
        sys_k = control.ss(
            ss.A, ss.B @ d, ss.C, ss.D @ d, inputs=[name(p) for p in ins], outputs=[f"c{k}"], name=f"k{k}"
        )
        systems.append(sys_k)
        for o in c.outputs:
            if writer[o] == k:
                systems.append(
                    control.ss(
                        [], [], [], [[1.0]], inputs=[f"c{k}"], outputs=[name(o)], name=f"o{k}_{name(o)}"
                    )
                )
    for p in inputs:
        name(p)
    # an input property written by a component is cut there: the component's output is not used
    systems = [
        s for s in systems if not (s.output_labels[0] in [sig[p] for p in inputs] and s.name.startswith("o"))
    ]
    sys = control.interconnect(
        systems,
        inplist=[sig[p] for p in inputs],
        outlist=[sig[o] for o in outputs],
        inputs=list(inputs),
        outputs=list(outputs),
        check_unused=False,
    )
    return sys
