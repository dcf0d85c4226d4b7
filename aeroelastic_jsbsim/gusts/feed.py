"""A gust field fed from Python: to JSBSim's rigid aircraft and, as generalized forces, to the ROM.

``docs/method.md §11``. The gust is a field frozen in space along the flight path, w(x) (ft/s,
x in ft; :class:`~aeroelastic_jsbsim.gusts.fields.GustField`). The gust reference point
(``gust_reference_x_ft`` of the model, the nose of flex737) is at x = U (t - t0). The ROM's gust
inputs are the generalized gust forces per unit qbar of every mode
(:func:`~aeroelastic_jsbsim.gusts.response.zone_force_history`: the gust zones' GAFs with the
exact delay of each zone), precomputed as an :class:`InputHistory` with their two time
derivatives from the same spectrum, not from differences between frames: no per-frame noise
reaches a rate input. JSBSim's rigid aircraft meets the same field at its aerodynamic
reference point through ``atmosphere/gust-{north,east,down}-fps`` (set before each ``run()``;
JSBSim's own cosine gust and turbulence stay off, so nothing is counted twice).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.gusts.fields import GustField

FEED_PREFIX = "feed:"
"""Raw-reading names of the Python-fed gust inputs in ``coupler.Coupler.raw_props``."""

FEED_SLOTS = ("s", "s_dot", "s_ddot", "s_next", "s_dot_next", "s_ddot_next", "s_prev")
"""Per gust input, the seven fed readings: the input and its two time derivatives at the
frame just run (t_k) and at the next frame (t_k + dt), for the coupler's predictor, and the
input at the frame before (t_k - dt), for its first-order hold (so that the coupler keeps no
history of a fed input)."""


class GustFeedError(InputError):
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


@dataclass(frozen=True)
class GustFeed:
    """What a gust field gives each frame: the ROM's fed inputs and JSBSim's gust.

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
    heading_rad : float
        JSBSim's heading at trim (the lateral gust's direction in the local NED frame).
    reference_offset_ft : float
        Where JSBSim's rigid aircraft meets the field, ft aft of the gust reference point
        (JSBSim's aerodynamic reference point, where its quasi-steady gust lift acts, so that
        the rigid response is not early on the forces).
    history : InputHistory, optional
        The inputs' values (the generalized gust forces per unit qbar,
        :func:`~aeroelastic_jsbsim.gusts.response.zone_force_history`); an input it does
        not name, or no history, is fed 0.

    Examples
    --------
    >>> from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
    >>> feed = GustFeed({"w": OneMinusCosineField(100.0, 10.0)}, 500.0, 0.0, ["gust_force_h"])
    >>> float(feed.reference_wind_ned([0.2])[0, 2]) == -10.0  # the peak, x = H = 100 ft at 500 ft/s
    True
    """

    fields: Mapping[str, GustField]
    airspeed_fps: float
    t0_s: float
    inputs: Sequence[str]
    heading_rad: float = 0.0
    reference_offset_ft: float = 0.0
    history: InputHistory | None = None

    def __post_init__(self):
        if not (np.isfinite(self.airspeed_fps) and self.airspeed_fps > 0):
            raise GustFeedError(f"airspeed_fps must be > 0, got {self.airspeed_fps!r}")
        bad = sorted(set(self.fields) - {"w", "v"})
        if bad:
            raise GustFeedError(f"gust field axes must be 'w' or 'v', got {bad}")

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
        """The fed inputs at ``time_s``: per input [s, s_dot, s_ddot] (from ``history``).

        Parameters
        ----------
        time_s : sequence of float, length n
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (n, 3 n_in)
            Columns 3 i .. 3 i + 2 are [s, s_dot, s_ddot] of ``inputs[i]`` (generalized gust
            force per unit qbar and its first two time derivatives); 0 for an input the history
            does not name, or with no history.

        Examples
        --------
        >>> from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
        >>> hist = InputHistory(["gust_force_h"], 0.0, 0.1, np.ones((3, 1, 3)))
        >>> feed = GustFeed({"w": OneMinusCosineField(100.0, 10.0)}, 500.0, 0.0,
        ...                 ["gust_force_h", "gust_force_x"], history=hist)
        >>> feed.input_table([0.05]).tolist()
        [[1.0, 1.0, 1.0, 0.0, 0.0, 0.0]]
        """
        t = np.asarray(time_s, float)
        out = np.zeros((t.size, 3 * len(self.inputs)))
        hist = self.history
        if hist is not None:
            tab = hist.table(t)
            for i, name in enumerate(self.inputs):
                if name in hist.names:
                    out[:, 3 * i : 3 * i + 3] = tab[:, list(hist.names).index(name)]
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
        """What the frames ending at ``time_s`` need: JSBSim's wind and the fed readings.

        Parameters
        ----------
        time_s : sequence of float, length n
            Times at the end of each frame, t_k (s).
        dt_s : float
            Frame time step (s): the readings include the inputs at t_k + dt and t_k - dt.

        Returns
        -------
        wind_ned : numpy.ndarray, shape (n, 3)
            The wind to set before each ``run()`` (:meth:`reference_wind_ned`, ft/s).
        readings : numpy.ndarray, shape (n, 7 n_in)
            The fed readings after it, in the order of :func:`feed_names` (the slots of
            :data:`FEED_SLOTS` per input).

        Examples
        --------
        >>> from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField
        >>> feed = GustFeed({"w": OneMinusCosineField(100.0, 10.0)}, 500.0, 0.0, ["gust_force_h"])
        >>> wind, rows = feed.frame_rows([0.1, 0.2], 0.01)
        >>> wind.shape, rows.shape
        ((2, 3), (2, 7))
        """
        t = np.asarray(time_s, float)
        now, nxt, prev = self.input_table(t), self.input_table(t + dt_s), self.input_table(t - dt_s)
        n_in = len(self.inputs)
        rows = np.zeros((t.size, 7 * n_in))
        for i in range(n_in):
            rows[:, 7 * i : 7 * i + 3] = now[:, 3 * i : 3 * i + 3]
            rows[:, 7 * i + 3 : 7 * i + 6] = nxt[:, 3 * i : 3 * i + 3]
            rows[:, 7 * i + 6] = prev[:, 3 * i]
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
        Seven names per input (:data:`FEED_SLOTS`).

    Examples
    --------
    >>> feed_names(["gust_vertical"])[:2]
    ['feed:gust_vertical:s', 'feed:gust_vertical:s_dot']
    """
    return [f"{FEED_PREFIX}{name}:{slot}" for name in inputs for slot in FEED_SLOTS]
