"""Surface input signals and their parser (gusts are fields: :mod:`aeroelastic_jsbsim.gusts.fields`)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError

INPUT_KINDS = ("step", "pulse", "doublet", "sweep")


@dataclass(frozen=True)
class InputSignal:
    """A surface input (deg of the JSBSim surface position, its sign convention).

    kind: 'step' (amplitude from ``start_s``), 'pulse' (for ``duration_s``), 'doublet'
    (+amplitude for period/2, then -amplitude for period/2), 'sweep' (linear chirp from
    ``f0_hz`` to ``f1_hz`` over ``duration_s``). Edges are C2 ramps over ``ramp_s``
    (:func:`smooth_edge`: position, rate and acceleration continuous, as an actuator, so the
    ROM's surface rate and acceleration inputs stay finite; 0 for ideal steps). The one shape of
    every input: the coupled runs and the report's linear and exact references take it from
    here (:meth:`values_deg`).

    Examples
    --------
    >>> d = InputSignal("elevator", "doublet", amplitude_deg=2.0, start_s=2.5, period_s=5.0, ramp_s=0.1)
    >>> round(d.value_deg(2.525), 4), d.value_deg(3.0), d.value_deg(6.0)
    (0.1817, 2.0, -2.0)
    """

    channel: str = "elevator"
    kind: str = "doublet"
    amplitude_deg: float = 2.0
    start_s: float = 2.5
    period_s: float = 5.0
    duration_s: float = 1.0
    f0_hz: float = 0.1
    f1_hz: float = 5.0
    ramp_s: float = 0.05

    def _edge(self, t: float) -> float:  # 0 before 0, 1 after the ramp
        if t <= 0.0:
            return 0.0
        return 1.0 if self.ramp_s <= 0 or t >= self.ramp_s else float(smooth_edge(t / self.ramp_s))

    def values_deg(self, t) -> np.ndarray:
        """The surface command at every time of ``t``: :meth:`value_deg` over an array.

        Parameters
        ----------
        t : float or array_like of float, shape (n,)
            Simulation times (s); any shape, read flattened.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Deflection (deg) added to the trim value, JSBSim's sign of the channel, one per time.

        Raises
        ------
        InputError
            An unknown ``kind`` (as :meth:`value_deg`).

        Examples
        --------
        >>> s = InputSignal("elevator", "step", amplitude_deg=1.5, start_s=1.0, ramp_s=0.0)
        >>> s.values_deg([0.0, 0.5, 1.5, 3.0]).tolist()
        [0.0, 0.0, 1.5, 1.5]
        """
        return np.array([self.value_deg(float(x)) for x in np.asarray(t, float).reshape(-1)])

    def value_deg(self, t: float) -> float:
        """The surface command added to the trim value at time ``t``.

        Parameters
        ----------
        t : float
            Simulation time (s).

        Returns
        -------
        float
            Deflection (deg), JSBSim's sign of the channel.

        Raises
        ------
        InputError
            An unknown ``kind`` (not one of ``INPUT_KINDS``: step, pulse, doublet, sweep).

        Examples
        --------
        >>> s = InputSignal("elevator", "doublet", amplitude_deg=2.0, start_s=1.0, period_s=2.0)
        >>> s.value_deg(0.5), s.value_deg(1.5), s.value_deg(2.5), s.value_deg(4.0)
        (0.0, 2.0, -2.0, 0.0)
        """
        a, t0 = self.amplitude_deg, self.start_s
        e = self._edge
        if self.kind == "step":
            return a * e(t - t0)
        if self.kind == "pulse":
            return a * (e(t - t0) - e(t - t0 - self.duration_s))
        if self.kind == "doublet":
            h = 0.5 * self.period_s
            return a * (e(t - t0) - 2.0 * e(t - t0 - h) + e(t - t0 - 2 * h))
        if self.kind == "sweep":
            tau = t - t0
            if tau < 0 or tau > self.duration_s:
                return 0.0
            k = (self.f1_hz - self.f0_hz) / self.duration_s
            return a * math.sin(2 * math.pi * (self.f0_hz * tau + 0.5 * k * tau * tau))
        raise InputError(f"unknown input kind {self.kind!r}")


def smooth_edge(x):
    """The C2 ramp from 0 to 1 over x in [0, 1]: x - sin(2 pi x) / (2 pi), clipped outside.

    Its first and second derivatives vanish at both ends (rate 2 at mid-ramp): the edge of
    every :class:`InputSignal` with ``ramp_s > 0``, ``x`` being the time since the edge over
    ``ramp_s``.

    Parameters
    ----------
    x : float or array_like of float
        Fraction of the ramp (dimensionless), any shape; values outside [0, 1] are clipped.

    Returns
    -------
    numpy.ndarray
        The ramp's value in [0, 1], the shape of ``x`` (a 0-d array for a scalar).

    Examples
    --------
    >>> float(smooth_edge(0.25)), float(smooth_edge(0.5)), float(smooth_edge(2.0))
    (0.09084505690810465, 0.5, 1.0)
    """
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    return x - np.sin(2.0 * np.pi * x) / (2.0 * np.pi)


INPUT_LIMITS = {  # option: (lowest, strictly above it?) - every value must be finite
    "amplitude_deg": (None, False),
    "start_s": (0.0, False),
    "period_s": (0.0, True),
    "duration_s": (0.0, True),
    "f0_hz": (0.0, False),
    "f1_hz": (0.0, True),
    "ramp_s": (0.0, False),
}
"""Ranges of the input options (deg, s, Hz), checked by :func:`parse_input`."""


def parse_input(text: str, channels: Iterable[str] | None = None) -> InputSignal:
    """An input signal from ``CHANNEL-KIND[:key=value,...]``.

    Parameters
    ----------
    text : str
        E.g. ``elevator-doublet:amplitude_deg=2,period_s=5``; keys are the fields of
        :class:`InputSignal` (deg, s, Hz).
    channels : iterable of str, optional
        The aircraft's control names (its ``[controls]``); when given, CHANNEL must be one.
        Otherwise the simulation checks the channel when the inputs are set.

    Returns
    -------
    InputSignal

    Raises
    ------
    InputError
        Naming the spec and the option: an unknown channel, kind or option, a value that
        is not a number, or one out of :data:`INPUT_LIMITS`.

    Examples
    --------
    >>> parse_input("aileron-step:amplitude_deg=-1,start_s=0.5").amplitude_deg
    -1.0
    """
    if not isinstance(text, str):
        raise InputError(f"bad input {text!r}: expected a string CHANNEL-KIND[:key=value,...]")
    head, _, opts = text.partition(":")
    chan, _, kind = head.partition("-")
    known = None if channels is None else sorted(channels)
    if not chan or kind not in INPUT_KINDS or (known is not None and chan not in known):
        expect = f"CHANNEL in {known}" if known is not None else "CHANNEL a control of the aircraft"
        raise InputError(
            f"bad input {text!r}: expected CHANNEL-KIND with {expect} and KIND step, pulse, doublet or sweep"
        )
    kw: dict[str, float] = {}
    names = {f.name for f in dataclasses.fields(InputSignal)} - {"channel", "kind"}
    for item in filter(None, opts.split(",")):
        k, eq, v = item.partition("=")
        if k not in names:
            raise InputError(f"bad input option {k!r} in {text!r}; expected one of {sorted(names)}")
        try:
            x = float(v)
        except ValueError:
            got = "no value" if not v.strip() else repr(v)
            raise InputError(f"bad input {text!r}: {k} needs a number, got {got}") from None
        lo, strict = INPUT_LIMITS[k]
        if not math.isfinite(x) or (lo is not None and (x <= lo if strict else x < lo)):
            rule = "finite" if lo is None else f"{'>' if strict else '>='} {lo:g}"
            raise InputError(f"bad input {text!r}: {k} = {v} must be {rule}")
        if k in kw:
            raise InputError(f"bad input {text!r}: {k} given twice")
        kw[k] = x
    return InputSignal(channel=chan, kind=kind, **kw)
