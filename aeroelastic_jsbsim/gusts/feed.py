"""A known gust field fed from Python: to JSBSim's rigid aircraft and to each ROM gust input.

``docs/method.md §11``. The gust is a field frozen in space along the flight path, w(x) (ft/s,
x in ft). The gust reference point (``gust_reference_x_ft`` of the model, the nose of flex737)
is at x = U (t - t0); a gust input whose reference lies ``d`` ft aft of it (its own leading
edge x_i - x0, :func:`gust_input_offsets`) meets the field at x = U (t - t0) - d. The ROM's
input is the gust angle s_i(t) = w(U (t - t0) - d_i) / U, and its derivatives come from the
field itself, not from differences between frames:

    s_i' = w'(x) (dx/dt) / U = w'(x),        s_i'' = U w''(x)

(``w'`` = dw/dx: for a field moving past a fixed point, d/dt = -U d/dx). No per-frame noise
reaches a rate input. JSBSim's rigid aircraft sees the same field at the reference point
through ``atmosphere/gust-{north,east,down}-fps`` (set before each ``run()``; JSBSim's own
cosine gust and turbulence stay off, so nothing is counted twice).

Fields: :class:`OneMinusCosineField` (the CS-25 discrete gust, exact derivatives) and
:class:`SampledField` (a frozen record, e.g. :func:`~.synthesize_von_karman`, with
its derivatives by spectral differentiation of the periodic record, linearly interpolated
between samples like the values).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.gusts.fields import FrozenField, one_minus_cosine

FEED_PREFIX = "feed:"
"""Raw-reading names of the Python-fed gust inputs in ``coupler.Coupler.raw_props``."""

FEED_SLOTS = ("s", "s_dot", "s_ddot", "s_next", "s_dot_next", "s_ddot_next")
"""Per gust input, the six fed readings: gust angle and its two time derivatives at the
frame just run (t_k) and at the next frame (t_k + dt), for the coupler's predictor."""


class GustFeedError(ValueError):
    """A gust feed that cannot be built (the message names what is wrong)."""


@dataclass(frozen=True)
class OneMinusCosineField:
    """The 1-cosine gust w(x) = (A/2)(1 - cos(pi (x - x_front)/H)) for x_front <= x <= x_front + 2H.

    Attributes
    ----------
    gradient_ft : float
        H (ft), > 0.
    amplitude_fps : float
        U_ds (ft/s TAS; + up for a vertical gust, + to starboard for a lateral one).
    front_ft : float
        Field position x of the gust front (ft): the reference point meets it at
        t0 + front_ft / U.
    """

    gradient_ft: float
    amplitude_fps: float
    front_ft: float = 0.0

    def derivatives(self, x_ft: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The gust and its first two x-derivatives at field positions ``x_ft``.

        Parameters
        ----------
        x_ft : numpy.ndarray, shape (n,)
            Field positions (ft).

        Returns
        -------
        w : numpy.ndarray, shape (n,)
            Gust velocity (ft/s).
        dw : numpy.ndarray, shape (n,)
            dw/dx (1/s).
        ddw : numpy.ndarray, shape (n,)
            d2w/dx2 (1/(ft s)).

        Examples
        --------
        >>> import numpy as np
        >>> f = OneMinusCosineField(gradient_ft=100.0, amplitude_fps=20.0, front_ft=0.0)
        >>> w, dw, ddw = f.derivatives(np.array([100.0]))
        >>> float(w[0]), abs(float(dw[0])) < 1e-12
        (20.0, True)
        """
        s = np.asarray(x_ft, float) - self.front_ft
        h, a = float(self.gradient_ft), float(self.amplitude_fps)
        inside = (s >= 0.0) & (s <= 2.0 * h)
        k = np.pi / h
        w = one_minus_cosine(s, h, a)
        dw = np.where(inside, 0.5 * a * k * np.sin(k * s), 0.0)
        ddw = np.where(inside, 0.5 * a * k * k * np.cos(k * s), 0.0)
        return w, dw, ddw


@dataclass(frozen=True)
class SampledField:
    """A frozen gust record with its first two x-derivatives on the same uniform grid.

    Attributes
    ----------
    x_ft : ndarray, shape (n,)
        Uniform positions (ft), from 0.
    velocity, slope, curvature : ndarray, shape (n,)
        w (ft/s), dw/dx (1/s), d2w/dx2 (1/(ft s)); zero outside the record.
    """

    x_ft: np.ndarray
    velocity: np.ndarray
    slope: np.ndarray
    curvature: np.ndarray

    @classmethod
    def from_frozen(cls, field: FrozenField, max_cycles_per_ft: float | None = None) -> SampledField:
        """Derivatives of a periodic record by FFT.

        The record of :func:`~aeroelastic_jsbsim.gusts.fields.synthesize_von_karman`; exact at the
        samples for the trigonometric series the synthesis sums.

        Parameters
        ----------
        field : FrozenField
            A periodic record on a uniform grid.
        max_cycles_per_ft : float, optional
            Spatial frequency (cycles/ft) above which the record's lines are removed (values and
            derivatives alike): f_max / U for a band limit f_max (Hz) at airspeed U, e.g. the frame's
            Nyquist frequency, so that the frames do not alias the field.

        Returns
        -------
        SampledField
            The record (band-limited) with its first and second x-derivatives.
        """
        x = np.asarray(field.x_ft, float)
        w = np.asarray(field.velocity, float)
        n = w.size
        if n < 4 or x.shape != w.shape:
            raise GustFeedError(f"a frozen field needs at least 4 samples with x_ft matching, got {n}")
        dx = float(x[1] - x[0])
        ik = 2j * np.pi * np.fft.rfftfreq(n, d=dx)
        if n % 2 == 0:
            ik[-1] = 0.0  # the Nyquist line's derivative is not real: drop it
        spec = np.fft.rfft(w)
        if max_cycles_per_ft is not None:
            spec[np.fft.rfftfreq(n, d=dx) > float(max_cycles_per_ft)] = 0.0
            w = np.fft.irfft(spec, n)
        return cls(x, w, np.fft.irfft(ik * spec, n), np.fft.irfft(ik * ik * spec, n))

    def derivatives(self, x_ft: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """w, dw/dx, d2w/dx2 at ``x_ft`` (linear interpolation between samples, 0 outside).

        Parameters
        ----------
        x_ft : numpy.ndarray, shape (n,)
            Field positions (ft).

        Returns
        -------
        tuple of numpy.ndarray, each shape (n,)
            w (ft/s), dw/dx (1/s), d2w/dx2 (1/(ft s)).
        """
        x = np.asarray(x_ft, float)
        return tuple(  # type: ignore[return-value]
            np.interp(x, self.x_ft, v, left=0.0, right=0.0)
            for v in (self.velocity, self.slope, self.curvature)
        )


@dataclass(frozen=True)
class SumField:
    """The sum of several fields on one axis (a discrete gust in turbulence)."""

    parts: tuple

    def derivatives(self, x_ft: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sum of the parts' w, dw/dx, d2w/dx2 at ``x_ft``.

        Parameters
        ----------
        x_ft : numpy.ndarray, shape (n,)
            Field positions (ft).

        Returns
        -------
        tuple of numpy.ndarray, each shape (n,)
            w (ft/s), dw/dx (1/s), d2w/dx2 (1/(ft s)).
        """
        out = [np.zeros(np.shape(x_ft)) for _ in range(3)]
        for p in self.parts:
            for acc, v in zip(out, p.derivatives(x_ft), strict=True):
                acc += v
        return out[0], out[1], out[2]


@dataclass(frozen=True)
class InputHistory:
    """Fed inputs known in advance as sampled histories (the force path's generalized forces).

    Attributes
    ----------
    names : sequence of str
        ROM input names (``gust_force_<label>``).
    t0_s, dt_s : float
        Time of the first sample and the sample time (s).
    values : numpy.ndarray, shape (nt, n, 3)
        [s, s_dot, s_ddot] per input at t0_s + i dt_s (linear between samples, 0 outside).
    """

    names: Sequence[str]
    t0_s: float
    dt_s: float
    values: np.ndarray

    def __post_init__(self):
        v = np.asarray(self.values)
        if v.ndim != 3 or v.shape[1:] != (len(self.names), 3):
            raise GustFeedError(f"InputHistory values are {v.shape}, need (nt, {len(self.names)}, 3)")
        if not (np.isfinite(self.dt_s) and self.dt_s > 0):
            raise GustFeedError(f"InputHistory dt_s must be > 0, got {self.dt_s!r}")

    def table(self, time_s: np.ndarray) -> np.ndarray:
        """The histories at ``time_s``, linear between samples, 0 outside.

        Parameters
        ----------
        time_s : numpy.ndarray, shape (n_t,)
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (n_t, n, 3)
            [s, s_dot, s_ddot] of each input at each time.
        """
        v = np.asarray(self.values)
        f = (np.asarray(time_s, float) - self.t0_s) / self.dt_s
        i = np.floor(f).astype(int)
        a = (f - i)[:, None, None]
        ok = (i >= 0) & (i < v.shape[0])
        ok1 = (i + 1 >= 0) & (i + 1 < v.shape[0])
        lo = np.where(ok[:, None, None], v[np.clip(i, 0, v.shape[0] - 1)], 0.0)
        hi = np.where(ok1[:, None, None], v[np.clip(i + 1, 0, v.shape[0] - 1)], 0.0)
        return (1.0 - a) * lo + a * hi


def field_extent_ft(field) -> float:
    """The field position (ft) beyond which a field is zero.

    The 1-cosine gust's end, a record's last sample, the largest of a sum's parts.

    Parameters
    ----------
    field : OneMinusCosineField, SampledField or SumField
        The field.

    Returns
    -------
    float
        The position (ft).
    """
    if isinstance(field, OneMinusCosineField):
        return float(field.front_ft + 2.0 * field.gradient_ft)
    if isinstance(field, SampledField):
        return float(np.asarray(field.x_ft)[-1])
    if isinstance(field, SumField):
        return max((field_extent_ft(p) for p in field.parts), default=0.0)
    raise GustFeedError(f"the extent of a {type(field).__name__} is not known: give duration_s")


def gust_input_offsets(
    model, gust_inputs: Sequence[str], length_scale_to_ft: float = 1.0
) -> dict[str, float]:
    """Distance (ft) of each ROM gust input's reference aft of the gust reference point.

    A gust zone (``model.gust_zone_names`` with ``gust_zone_x``, model units) is referenced at
    its own leading edge x_z: its offset is x_z - ``model.gust_reference_x``. Any other gust
    input (flex737 today: one vertical and one lateral column referenced at the nose) is
    referenced at the gust reference point itself: offset 0.

    Parameters
    ----------
    model : ModalModel
        The modal model (its optional zone arrays).
    gust_inputs : sequence of str
        The ROM's gust input names (``gust_<name>`` or the zone name itself).
    length_scale_to_ft : float
        Feet per model length unit (1 for US models, 1/0.3048 for SI).

    Returns
    -------
    dict
        Input name -> offset (ft), >= 0 for a zone behind the reference point.

    Examples
    --------
    >>> class M: gust_zone_names = ("wing_1",); gust_zone_x = [40.0]; gust_reference_x = 0.0
    >>> gust_input_offsets(M(), ["gust_wing_1", "gust_vertical"])
    {'gust_wing_1': 40.0, 'gust_vertical': 0.0}
    """
    names = tuple(getattr(model, "gust_zone_names", ()) or ())
    zx = np.asarray(getattr(model, "gust_zone_x", None) if names else [], float).reshape(-1)
    if zx.size != len(names):
        raise GustFeedError(f"gust_zone_x has {zx.size} values for {len(names)} gust_zone_names")
    x0 = float(getattr(model, "gust_reference_x", 0.0) or 0.0)
    zone_x = dict(zip(names, zx.tolist(), strict=True))
    out = {}
    for name in gust_inputs:
        base = name[len("gust_") :] if name.startswith("gust_") else name
        x = zone_x.get(name, zone_x.get(base))
        out[name] = 0.0 if x is None else (float(x) - x0) * float(length_scale_to_ft)
    return out


@dataclass(frozen=True)
class GustFeed:
    """What a known gust field gives each frame: ROM gust inputs and JSBSim's gust at x0.

    Attributes
    ----------
    fields : mapping
        Axis 'w' (vertical, + up) and/or 'v' (lateral, + to starboard) -> a field
        (:class:`OneMinusCosineField` or :class:`SampledField`).
    airspeed_fps : float
        U, the trim true airspeed the field is flown through (ft/s).
    t0_s : float
        Time at which the reference point is at field position x = 0 (s).
    inputs : sequence of str
        ROM gust input names, in the coupler's channel order.
    input_axes : mapping
        Input name -> 'w' or 'v'.
    offsets_ft : mapping
        Input name -> distance aft of the reference point (ft, :func:`gust_input_offsets`).
    heading_rad : float
        JSBSim's heading at trim (the lateral gust's direction in the local NED frame).
    reference_offset_ft : float
        Where JSBSim's rigid aircraft meets the field, ft aft of the gust reference point
        (0: at it; the force path puts it at JSBSim's aerodynamic reference point, where its
        quasi-steady gust lift acts, so that the rigid response is not early on the forces).
    history : InputHistory, optional
        Inputs whose values are precomputed histories (the force path: the generalized gust
        forces per unit qbar, :func:`~.zone_force_history`); they need no axis
        or offset.

    Examples
    --------
    >>> feed = GustFeed({"w": OneMinusCosineField(100.0, 10.0)}, 500.0, 0.0, ["gust_vertical"],
    ...                 {"gust_vertical": "w"}, {"gust_vertical": 0.0})
    >>> float(feed.input_table([0.2])[0, 0]) == 10.0 / 500.0
    True
    """

    fields: Mapping[str, object]
    airspeed_fps: float
    t0_s: float
    inputs: Sequence[str]
    input_axes: Mapping[str, str]
    offsets_ft: Mapping[str, float]
    heading_rad: float = 0.0
    reference_offset_ft: float = 0.0
    history: InputHistory | None = None

    def __post_init__(self):
        if not (np.isfinite(self.airspeed_fps) and self.airspeed_fps > 0):
            raise GustFeedError(f"airspeed_fps must be > 0, got {self.airspeed_fps!r}")
        bad = sorted(set(self.fields) - {"w", "v"})
        if bad:
            raise GustFeedError(f"gust field axes must be 'w' or 'v', got {bad}")
        known = set(self.history.names) if self.history is not None else set()
        for name in self.inputs:
            if name in known:
                continue
            if self.input_axes.get(name) not in ("w", "v"):
                raise GustFeedError(f"gust input {name!r} has no axis 'w' or 'v'")
            if name not in self.offsets_ft:
                raise GustFeedError(f"gust input {name!r} has no offset")

    def position_ft(self, time_s: np.ndarray, offset_ft: float = 0.0) -> np.ndarray:
        """Field position met at ``time_s`` by a point ``offset_ft`` aft of the reference.

        Parameters
        ----------
        time_s : numpy.ndarray
            Times (s).
        offset_ft : float
            Distance of the point aft of the gust reference point (ft).

        Returns
        -------
        numpy.ndarray
            U (t - t0) - offset (ft).
        """
        return self.airspeed_fps * (np.asarray(time_s, float) - self.t0_s) - offset_ft

    def input_table(self, time_s: Sequence[float]) -> np.ndarray:
        """Per ROM gust input [s, s_dot, s_ddot] (rad, rad/s, rad/s^2) at each time.

        s = w / U at the input's own offset; from ``history`` for the inputs it holds.

        Parameters
        ----------
        time_s : sequence of float
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (n, 3 n_in)
            Three columns per input, in the order of ``inputs``.
        """
        t = np.asarray(time_s, float)
        u = float(self.airspeed_fps)
        out = np.zeros((t.size, 3 * len(self.inputs)))
        hist = self.history
        if hist is not None:
            tab = hist.table(t)
            for i, name in enumerate(self.inputs):
                if name in hist.names:
                    out[:, 3 * i : 3 * i + 3] = tab[:, list(hist.names).index(name)]
        for i, name in enumerate(self.inputs):
            if hist is not None and name in hist.names:
                continue
            fld = self.fields.get(self.input_axes[name])
            if fld is None:
                continue
            w, dw, ddw = fld.derivatives(self.position_ft(t, self.offsets_ft[name]))
            out[:, 3 * i] = w / u
            out[:, 3 * i + 1] = dw
            out[:, 3 * i + 2] = ddw * u
        return out

    def reference_wind_ned(self, time_s: Sequence[float]) -> np.ndarray:
        """The wind JSBSim's aircraft meets (``reference_offset_ft``), local NED frame (ft/s).

        As ``atmosphere/gust-{north,east,down}-fps``: an upward gust is a negative down wind, a
        starboard gust points along (-sin psi, cos psi, 0).

        Parameters
        ----------
        time_s : sequence of float
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (n, 3)
            North, east, down wind (ft/s).
        """
        t = np.asarray(time_s, float)
        x = self.position_ft(t, self.reference_offset_ft)
        ned = np.zeros((t.size, 3))
        if "w" in self.fields:
            ned[:, 2] = -self.fields["w"].derivatives(x)[0]
        if "v" in self.fields:
            v = self.fields["v"].derivatives(x)[0]
            ned[:, 0] = -np.sin(self.heading_rad) * v
            ned[:, 1] = np.cos(self.heading_rad) * v
        return ned

    def frame_rows(self, time_s: Sequence[float], dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """What the frames ending at ``time_s`` need.

        Parameters
        ----------
        time_s : sequence of float
            End times of the frames (s).
        dt_s : float
            Frame interval (s): the readings at t_k + dt are the predictor's.

        Returns
        -------
        wind_ned : numpy.ndarray, shape (n, 3)
            The NED wind to set before each ``run()`` (ft/s).
        readings : numpy.ndarray, shape (n, 6 n_in)
            The fed readings after it, in the order of :func:`feed_names`.
        """
        t = np.asarray(time_s, float)
        now, nxt = self.input_table(t), self.input_table(t + dt_s)
        n_in = len(self.inputs)
        rows = np.zeros((t.size, 6 * n_in))
        for i in range(n_in):
            rows[:, 6 * i : 6 * i + 3] = now[:, 3 * i : 3 * i + 3]
            rows[:, 6 * i + 3 : 6 * i + 6] = nxt[:, 3 * i : 3 * i + 3]
        return self.reference_wind_ned(t), rows


def feed_names(inputs: Sequence[str]) -> list[str]:
    """Raw-reading names of the fed gust inputs: ``feed:<input>:<slot>`` for :data:`FEED_SLOTS`.

    Parameters
    ----------
    inputs : sequence of str
        ROM gust input names.

    Returns
    -------
    list of str
        Six names per input.

    Examples
    --------
    >>> feed_names(["gust_vertical"])[:2]
    ['feed:gust_vertical:s', 'feed:gust_vertical:s_dot']
    """
    return [f"{FEED_PREFIX}{name}:{slot}" for name in inputs for slot in FEED_SLOTS]
