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

Fields: any :class:`~aeroelastic_jsbsim.gusts.fields.GustField` (the 1-cosine gust with exact
derivatives, a sampled record with spectral ones, their sum).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.gusts.fields import GustField

FEED_PREFIX = "feed:"
"""Raw-reading names of the Python-fed gust inputs in :attr:`coupler.Coupler.raw_props`."""

FEED_SLOTS = ("s", "s_dot", "s_ddot", "s_next", "s_dot_next", "s_ddot_next")
"""Per gust input, the six fed readings: gust angle and its two time derivatives at the
frame just run (t_k) and at the next frame (t_k + dt), for the coupler's predictor."""


class GustFeedError(ValueError):
    """A gust feed that cannot be built (the message names what is wrong)."""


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
        """(n_t, n, 3): the histories at ``time_s``, linear between samples, 0 outside."""
        v = np.asarray(self.values)
        f = (np.asarray(time_s, float) - self.t0_s) / self.dt_s
        i = np.floor(f).astype(int)
        a = (f - i)[:, None, None]
        ok = (i >= 0) & (i < v.shape[0])
        ok1 = (i + 1 >= 0) & (i + 1 < v.shape[0])
        lo = np.where(ok[:, None, None], v[np.clip(i, 0, v.shape[0] - 1)], 0.0)
        hi = np.where(ok1[:, None, None], v[np.clip(i + 1, 0, v.shape[0] - 1)], 0.0)
        return (1.0 - a) * lo + a * hi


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

    Example
    -------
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
        Axis 'w' (vertical, + up) and/or 'v' (lateral, + to starboard) -> a
        :class:`~aeroelastic_jsbsim.gusts.fields.GustField`.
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
        forces per unit qbar, :func:`gust_response.zone_force_history`); they need no axis
        or offset.

    Example
    -------
    >>> from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
    >>> feed = GustFeed({"w": OneMinusCosineField(100.0, 10.0)}, 500.0, 0.0, ["gust_vertical"],
    ...                 {"gust_vertical": "w"}, {"gust_vertical": 0.0})
    >>> float(feed.input_table([0.2])[0, 0]) == 10.0 / 500.0
    True
    """

    fields: Mapping[str, GustField]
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
        """Field position met at ``time_s`` by a point ``offset_ft`` aft of the reference."""
        return self.airspeed_fps * (np.asarray(time_s, float) - self.t0_s) - offset_ft

    def input_table(self, time_s: Sequence[float]) -> np.ndarray:
        """(n, 3 n_in): per input [s, s_dot, s_ddot] (rad, rad/s, rad/s^2) at each time."""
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
        """The wind JSBSim's aircraft meets (``reference_offset_ft``), local NED frame, (n, 3) ft/s.

        As ``atmosphere/gust-{north,east,down}-fps``: an upward gust is a negative down wind,
        a starboard gust points along (-sin psi, cos psi, 0).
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

        Returns (the NED wind to set before each ``run()`` (n, 3), the fed readings after it
        (n, 6 n_in) in the order of :func:`feed_names`).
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
    """Raw-reading names of the fed gust inputs: ``feed:<input>:<slot>`` for :data:`FEED_SLOTS`."""
    return [f"{FEED_PREFIX}{name}:{slot}" for name in inputs for slot in FEED_SLOTS]
