"""The coupling of the ROM's dynamic increments to JSBSim: one pure-numpy frame map.

JSBSim is G_NL of the paper's Eq. 1 (``docs/method.md §8``). The ROM supplies the dynamic
increment ``dz/dt += dGA z + dGB delta`` in the paper's trim-flight-path axes (X aft, Y right,
Z up), in the model's units (``docs/method.md §7``). Each JSBSim frame (dt = 1/120 s by
default) :class:`~.Coupler` maps the raw JSBSim readings taken after ``run()`` to the force and
moment to write before the next ``run()``, in one matrix product:

1. **Perturbations from trim** (``docs/method.md §9``): body velocities u, v, w (ft/s,
   relative to the ground: ``velocities/u-fps``), rates p, q, r, Euler angles phi, theta minus
   their values at trim (:class:`TrimPoint`). Vectors are rotated from body axes to the trim
   flight path by alpha0 (beta0) and given the paper's signs in one 3x3 matrix,
   :func:`~.body_to_paper_stability_matrix` (``P T_bs^T``). Angles: theta keeps its sign,
   phi changes sign; they are *not* rotated (their columns in dGA carry no aerodynamics,
   ``docs/method.md §5``; :class:`IncrementDiscretisation` reports the size of those columns
   so that this stays checked). Inputs: surface deflections (rad, JSBSim property times a
   sign, minus trim); gust inputs are fed from Python: six readings per gust channel,
   :func:`~aeroelastic_jsbsim.gusts.feed.feed_names` (the input and its two time derivatives
   at t_k and at t_{k+1}, known from the gust field: no differences, no prediction).
2. **R rows -> force and moment**: the rows u, v, w, p, q, r of the increment are
   acceleration increments. ``Delta F_b = m T_bs P (du, dv, dw)dot`` (lbf) and
   ``Delta M_b = J_b T_bs P (dp, dq, dr)dot`` (lbf ft), m and J_b from JSBSim at trim,
   applied through one BODY-frame external force at the CG and one BODY-frame external moment
   (:func:`~.build_augmented_aircraft`). The rows phi, theta (kinematics) are not
   applied (they are zero).
3. **D rows -> elastic states**, advanced once per frame by the exact discretisation of
   ``x_D' = A_DD x_D + A_DR z_R + B_D delta`` with first-order-hold inputs
   (:func:`foh_discretisation`: one matrix exponential at the frame dt, computed once).
   Input derivatives (the rate and acceleration columns of dGB, :func:`input_channels`) are
   removed from the D-row dynamics exactly by the change of variable
   ``x_D = eta + (b1 + A b2) delta + b2 delta_dot`` (then
   ``eta' = A eta + A_DR z_R + (b0 + A b1 + A^2 b2) delta``), so no numerically differentiated
   signal drives the elastic states; derivatives (backward differences) enter only the
   reconstruction of x_D and the R rows.
4. **Timing**: JSBSim's ``run()`` first integrates the state with the derivatives of the
   previous frame, then evaluates all forces at the new state, so a force written after
   reading the state at t_k acts on the derivatives at t_{k+1}. A naive coupling thus lags one
   frame (60 deg of phase at 20 Hz, 120 Hz frames). The coupler removes the lag with a
   predictor-corrector: after ``run()`` it corrects eta(t_k) with the true z_R(t_k) and inputs
   (the FOH step is then exact for the true piecewise-linear inputs), predicts
   ``z_hat = 2 z_k - z_{k-1}`` and the inputs likewise, advances the elastic states to t_{k+1}
   with them and returns the increment for t_{k+1}.
5. **The alpha-dot lag**: JSBSim's aerodynamics use ``aero/alphadot-rad_sec`` from the
   previous frame's wdot, so a force increment reaches the 737's Cm_alphadot term one frame
   later. That term is part of G_NL.

Everything here is linear algebra on arrays (numpy, scipy); JSBSim appears only as the names
of the properties read (:mod:`~.link`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.linalg

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import ControlSpec
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.gusts.feed import feed_names
from aeroelastic_jsbsim.jsbsim_io.link import BODY_STATE_PROPERTIES
from aeroelastic_jsbsim.model.rigid import skew

RIGID_NAMES = ("u", "v", "w", "p", "q", "r", "phi", "theta")
"""Rigid states the coupler knows, in the order of the first 8 raw readings."""
_VECTOR_SLOTS = {"u": 0, "v": 1, "w": 2, "p": 3, "q": 4, "r": 5}


class IncrementSystemLike(Protocol):
    """What ``increments.dynamic_increments(rom)`` returns."""

    dGA: np.ndarray
    dGB: np.ndarray
    r_idx: np.ndarray
    d_idx: np.ndarray
    state_names: Sequence[str]
    input_names: Sequence[str]


@dataclass(frozen=True)
class InputChannel:
    """One physical input signal and the columns of dGB that take it and its derivatives."""

    name: str  # control name, or 'gust_<name>'
    kind: str  # 'control' or 'gust'
    col: int | None  # column of the signal itself
    col_rate: int | None
    col_accel: int | None


def input_channels(system: IncrementSystemLike) -> list[InputChannel]:
    """The physical input signals of an increment system and the dGB columns of each.

    The one place the coupler learns which input columns are a signal, its rate and its
    acceleration. A system from :func:`~.increments.dynamic_increments` carries the ROM's
    explicit input groups (``input_groups``, docs/method.md §16), and those are used as they
    are. A system without groups is grouped by the names ``<c>``, ``<c>_rate``, ``<c>_accel``,
    ``gust_<g>``, ``gust_<g>_rate``.

    Parameters
    ----------
    system : IncrementSystemLike
        ``input_groups`` if it has them, else ``input_names`` (one per column of ``dGB``).

    Returns
    -------
    list of InputChannel
        In the order of first appearance; ``kind`` 'gust' for names starting ``gust_``.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> s = SimpleNamespace(input_names=["elevator", "elevator_rate", "gust_w"])
    >>> [(c.name, c.kind, c.col, c.col_rate) for c in input_channels(s)]
    [('elevator', 'control', 0, 1), ('gust_w', 'gust', 2, None)]
    """
    groups = getattr(system, "input_groups", ())
    if groups:
        return [InputChannel(g.name, g.kind, g.col, g.col_rate, g.col_accel) for g in groups]
    cols: dict[str, dict[str, int]] = {}
    order: list[str] = []
    for j, name in enumerate(system.input_names):
        m = re.fullmatch(r"(.+?)(_rate|_accel)?", name)
        base, suffix = m.group(1), (m.group(2) or "")[1:] or "value"
        if base not in cols:
            cols[base] = {}
            order.append(base)
        if suffix in cols[base]:
            raise ValueError(f"input {name!r} appears twice")
        cols[base][suffix] = j
    return [
        InputChannel(
            name=b,
            kind="gust" if b.startswith("gust_") else "control",
            col=cols[b].get("value"),
            col_rate=cols[b].get("rate"),
            col_accel=cols[b].get("accel"),
        )
        for b in order
    ]


def input_columns(
    b: np.ndarray, channels: Sequence[InputChannel]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(b0, b1, b2): the columns of ``b`` that take each channel's signal, rate and acceleration.

    One column per channel, zero where the channel has no such column.

    Parameters
    ----------
    b : numpy.ndarray, shape (n, n_inputs)
        An input matrix (dGB's rows).
    channels : sequence of InputChannel
        From :func:`input_channels`.

    Returns
    -------
    b0, b1, b2 : numpy.ndarray, shape (n, n_channels)
        The signal, rate and acceleration columns of each channel.
    """
    n, ns = b.shape[0], len(channels)
    out = []
    for attr in ("col", "col_rate", "col_accel"):
        blk = np.zeros((n, ns))
        for k, ch in enumerate(channels):
            j = getattr(ch, attr)
            if j is not None:
                blk[:, k] = b[:, j]
        out.append(blk)
    return out[0], out[1], out[2]


def foh_discretisation(
    a: np.ndarray, b: np.ndarray, dt_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact discretisation of ``x' = A x + B u`` for u linear between samples (first-order hold).

    From one matrix exponential of ``[[A dt, B dt, 0], [0, 0, I], [0, 0, 0]]``.

    Parameters
    ----------
    a : numpy.ndarray, shape (n, n)
        State matrix A (1/s).
    b : numpy.ndarray, shape (n, m)
        Input matrix B.
    dt_s : float
        Sample interval (s).

    Returns
    -------
    Phi, G0, G1 : numpy.ndarray
        ``x[k+1] = Phi x[k] + G0 u[k] + G1 u[k+1]``; shapes (n, n), (n, m), (n, m).

    Examples
    --------
    >>> import numpy as np
    >>> phi, g0, g1 = foh_discretisation(np.array([[-1.0]]), np.array([[1.0]]), 0.1)
    >>> bool(np.isclose(phi[0, 0], np.exp(-0.1))), bool(np.isclose(g0[0, 0] + g1[0, 0], 1 - np.exp(-0.1)))
    (True, True)
    """
    n, m = b.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = a * dt_s
    big[:n, n : n + m] = b * dt_s
    big[n : n + m, n + m :] = np.eye(m)
    e = scipy.linalg.expm(big)
    phi, gam1, gam2 = e[:n, :n], e[:n, n : n + m], e[:n, n + m :]
    return phi, gam1 - gam2, gam2


@dataclass(frozen=True)
class TrimPoint:
    """The trim values the perturbations are taken from (JSBSim axes and units)."""

    body_state: np.ndarray  # (u, v, w, p, q, r, phi, theta, psi, alpha, beta)
    wind_body_fps: np.ndarray
    surfaces_rad: dict[str, float]
    vtrue_fps: float
    mass_slug: float
    inertia_slug_ft2: np.ndarray

    @property
    def alpha0_rad(self) -> float:
        """Angle of attack at the trim (rad)."""
        return float(self.body_state[9])

    @property
    def beta0_rad(self) -> float:
        """Sideslip at the trim (rad)."""
        return float(self.body_state[10])


@dataclass(frozen=True)
class IncrementDiscretisation:
    """The increment system at one frame time, in the coupler's variables.

    ``S`` (nR, 8): JSBSim perturbations (u v w p q r phi theta, JSBSim axes and units) ->
    z_R (paper axes, model units). Elastic rows: ``eta_{k+1} = Phi eta_k + G0 v_k + G1
    v_{k+1}`` with ``v = [z_R, s]``, ``x_D = eta + E1 s + E2 s_dot``. Wrench (JSBSim body
    axes, lbf and lbf ft) = ``W_R z_R + W_D x_D + W_s [s, s_dot, s_ddot]``; ``K`` (6, 6) takes
    the R-row accelerations (paper axes, model units) to it. ``kinematic_row_norm`` and
    ``angle_column_norm``: the largest |entry| of the phi/theta rows and columns of dGA.
    """

    dt_s: float
    model_units: str
    trim: TrimPoint
    channels: list[InputChannel]
    gust_axes: dict[str, str]
    rigid_names: list[str]
    elastic_names: list[str]
    S: np.ndarray
    A_DD: np.ndarray
    B_eff: np.ndarray
    Phi: np.ndarray
    G0: np.ndarray
    G1: np.ndarray
    E1: np.ndarray
    E2: np.ndarray
    K: np.ndarray
    W_R: np.ndarray
    W_D: np.ndarray
    W_s: np.ndarray
    kinematic_row_norm: float
    angle_column_norm: float

    @property
    def n_d(self) -> int:
        """Number of elastic (dynamic) states."""
        return len(self.elastic_names)

    @property
    def n_s(self) -> int:
        """Number of input channels."""
        return len(self.channels)

    def discrete_elastic_roots(self) -> np.ndarray:
        """Continuous-time roots the elastic-state map reproduces at this dt: log(eig Phi)/dt (1/s).

        Returns
        -------
        numpy.ndarray of complex
            One per elastic state.
        """
        return np.log(np.linalg.eigvals(self.Phi).astype(complex)) / self.dt_s


def discretise_increments(
    system: IncrementSystemLike,
    dt_s: float,
    trim: TrimPoint,
    model_units: str = "US",
    gust_axes: Mapping[str, str] | None = None,
) -> IncrementDiscretisation:
    """The FOH discretisation of the elastic rows and the output maps (module note, items 1-3).

    Parameters
    ----------
    system : IncrementSystemLike
        dGA (n, n), dGB (n, m), r_idx, d_idx, state and input names (paper axes, model units).
    dt_s : float
        Frame time, s.
    trim : TrimPoint
        The trim values and JSBSim's mass (slug) and inertia matrix (slug ft^2).
    model_units : str
        'US' or 'SI' (velocities in the model's unit; the acceleration rows are converted back
        to ft/s^2).
    gust_axes : mapping, optional
        Gust channel name -> 'w' (vertical) or 'v' (lateral); default 'w'.

    Returns
    -------
    IncrementDiscretisation
    """
    dt_s = float(dt_s)
    names = list(system.state_names)
    r_idx = np.asarray(system.r_idx, dtype=int)
    d_idx = np.asarray(system.d_idx, dtype=int)
    ga = np.asarray(system.dGA, dtype=float)
    gb = np.asarray(system.dGB, dtype=float)
    n, m = gb.shape
    if ga.shape != (n, n):
        raise ValueError(f"dGA is {ga.shape}, dGB {gb.shape}")
    rigid_names = [names[i] for i in r_idx]
    unknown = [s for s in rigid_names if s not in RIGID_NAMES]
    if unknown:
        raise ValueError(f"rigid states {unknown} not among {RIGID_NAMES}")
    elastic_names = [names[i] for i in d_idx]
    channels = input_channels(system)
    lv = units.velocity_scale_to_model(model_units)

    # Measurement (8: du dv dw dp dq dr dphi dtheta in JSBSim axes) -> z_R (model).
    c = units.body_to_paper_stability_matrix(trim.alpha0_rad, trim.beta0_rad)
    meas_to_paper = np.zeros((8, 8))
    meas_to_paper[0:3, 0:3] = c * lv
    meas_to_paper[3:6, 3:6] = c
    meas_to_paper[6, 6] = units.sign_paper_to_jsbsim("phi")
    meas_to_paper[7, 7] = units.sign_paper_to_jsbsim("theta")
    sel = np.array([RIGID_NAMES.index(s) for s in rigid_names], dtype=int)
    s_map = meas_to_paper[sel]  # (nR, 8)

    axes = dict(gust_axes or {})
    gust_axes_ = {ch.name: axes.get(ch.name, "w") for ch in channels if ch.kind == "gust"}
    ns = len(channels)
    b0, b1, b2 = input_columns(gb, channels)

    # D rows: eta' = A eta + A_DR z_R + (b0 + A b1 + A^2 b2) s ; x_D = eta + E1 s + E2 s_dot.
    a_dd = ga[np.ix_(d_idx, d_idx)]
    a_dr = ga[np.ix_(d_idx, r_idx)]
    b0d, b1d, b2d = b0[d_idx], b1[d_idx], b2[d_idx]
    e2 = b2d
    e1 = b1d + a_dd @ b2d
    b_eff = np.hstack([a_dr, b0d + a_dd @ e1])
    phi, g0, g1 = foh_discretisation(a_dd, b_eff, dt_s)

    # R rows: accelerations (paper axes, model units) -> JSBSim body force/moment.
    rows = {s: i for s, i in zip(rigid_names, r_idx, strict=True)}
    out_rows = np.zeros((6, n))
    out_b = np.zeros((6, ns, 3))
    for s, slot in _VECTOR_SLOTS.items():
        if s in rows:
            out_rows[slot] = ga[rows[s]]
            out_b[slot, :, 0] = b0[rows[s]]
            out_b[slot, :, 1] = b1[rows[s]]
            out_b[slot, :, 2] = b2[rows[s]]
    t_bp = units.stability_to_body(trim.alpha0_rad, trim.beta0_rad) @ units.PAPER_TO_JSBSIM
    k = np.zeros((6, 6))
    k[0:3, 0:3] = trim.mass_slug * t_bp / lv
    k[3:6, 3:6] = np.asarray(trim.inertia_slug_ft2) @ t_bp
    w_s = np.concatenate([k @ out_b[:, :, i] for i in range(3)], axis=1)

    kin = [rows[s] for s in ("phi", "theta") if s in rows]
    ang_cols = [r_idx[i] for i, s in enumerate(rigid_names) if s in ("phi", "theta")]
    return IncrementDiscretisation(
        dt_s=dt_s,
        model_units=model_units,
        trim=trim,
        channels=channels,
        gust_axes=gust_axes_,
        rigid_names=rigid_names,
        elastic_names=elastic_names,
        S=s_map,
        A_DD=a_dd,
        B_eff=b_eff,
        Phi=phi,
        G0=g0,
        G1=g1,
        E1=e1,
        E2=e2,
        K=k,
        W_R=k @ out_rows[:, r_idx],
        W_D=k @ out_rows[:, d_idx],
        W_s=w_s,
        kinematic_row_norm=float(np.abs(ga[kin]).max()) if kin else 0.0,
        angle_column_norm=float(np.abs(ga[:, ang_cols]).max()) if ang_cols else 0.0,
    )


class Coupler:
    """The coupler: everything it does in a frame, as one affine map (module note, items 1-4).

    The frame is linear in the raw JSBSim readings and its own history, so it is folded into a
    single matrix ``F`` acting on ``vec = [eta_{k-1}, z_{k-1}, s_{k-1}, s_{k-2} | raw_k | 1]``
    where ``raw_k`` are the readings after JSBSim's ``run()`` (``raw_props``: u v w p q r
    phi theta, the control surface positions, the six fed readings of each gust channel, then,
    with stations, the total body forces and angular accelerations) and the trim offsets sit
    in the column of the constant 1. ``F @ vec`` gives ``[eta_k, z_k, s_k, s_{k-1} |
    wrench_{k+1}]`` (the next history and the force/moment to write): the increment at
    t_{k+1} from ``z_hat = 2 z_k - z_{k-1}``, ``s_hat = 2 s_k - s_{k-1}`` for the controls and
    the fed values at t_{k+1} for the gusts (no acceleration reads). The published quantities
    (elastic displacements x_D(t_k), station specific forces) are a second matrix ``P`` on the
    same vector, evaluated only when asked (:meth:`frame` with ``publish``).
    ``docs/method.md §7-9``.

    Parameters
    ----------
    system : IncrementSystemLike
        The dynamic increments (paper axes, model units).
    dt_s : float
        Frame time, s.
    trim : TrimPoint
        Trim values, mass and inertia (JSBSim axes and units).
    controls : mapping
        ROM control name -> :class:`~.config.ControlSpec` (every control channel of ``system``).
    model_units : str
        'US' or 'SI'.
    gust_axes : mapping, optional
        Gust channel -> 'w' or 'v'.
    accel_rows : (ndarray, ndarray), optional
        Rows of A for the elastic accelerations eps_ddot: columns of the rigid and of the
        elastic states (n_q, nR), (n_q, nD).
    accel_cols_b : ndarray, optional
        (n_q, 3 n_s): the B columns of those rows for [s, s_dot, s_ddot] (:func:`input_columns`).
    station_modes_el : ndarray, optional
        (n_st, 3, n_q) station translations per elastic coordinate (paper axes, model units).
    disp_rows : ndarray, optional
        (n_q, nD): the published elastic displacements on the dynamic states x_D, the ROM's
        elastic-coordinate output rows (:func:`~.increments.displacement_rows`: the elastic
        states plus, with the static correction, its filter states' Delta x); default the
        identity (every dynamic state).
    station_arms_ft : ndarray, optional
        (n_st, 3) station positions relative to the CG, JSBSim body axes, ft.

    Units: raw readings in JSBSim units (ft/s, rad/s, rad); wrench (Fx, Fy, Fz [lbf], L, M, N
    [lbf ft]) in JSBSim body axes; station accelerations ft/s^2 in JSBSim body axes (x fwd,
    y right, z down), then nz = -a_z / g0.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> sys_ = SimpleNamespace(dGA=np.zeros((3, 3)), dGB=np.zeros((3, 1)), r_idx=[0, 1], d_idx=[2],
    ...                        state_names=["w", "q", "eta"], input_names=["elevator"])
    >>> trim = TrimPoint(np.zeros(11), np.zeros(3), {"fcs/elevator-pos-rad": 0.0}, 700.0, 1.0, np.eye(3))
    >>> ctl = {"elevator": ControlSpec("fcs/elevator-pos-rad")}
    >>> c = Coupler(sys_, 1 / 120, trim, ctl)
    >>> c.start()
    >>> wrench, _ = c.frame(np.zeros(c.n_raw))
    >>> wrench.shape
    (6,)
    """

    def __init__(
        self,
        system: IncrementSystemLike,
        dt_s: float,
        trim: TrimPoint,
        controls: Mapping[str, ControlSpec],
        model_units: str = "US",
        gust_axes: Mapping[str, str] | None = None,
        accel_rows: tuple[np.ndarray, np.ndarray] | None = None,
        accel_cols_b: np.ndarray | None = None,
        station_modes_el: np.ndarray | None = None,
        disp_rows: np.ndarray | None = None,
        station_arms_ft: np.ndarray | None = None,
        sensor_rows: Sequence[tuple[str, np.ndarray]] | None = None,
    ):
        c = self.discretisation = discretise_increments(system, dt_s, trim, model_units, gust_axes)
        missing = [ch.name for ch in c.channels if ch.kind == "control" and ch.name not in controls]
        if missing:
            raise InputError(f"no ControlSpec (JSBSim property) for ROM control input(s) {missing}")
        self.channels = c.channels
        self.rigid_names = c.rigid_names
        self.elastic_names = c.elastic_names
        self.trim = trim
        dt = c.dt_s
        nd, nr, ns = c.n_d, len(c.rigid_names), c.n_s
        surf_props = sorted({controls[ch.name].prop for ch in c.channels if ch.kind == "control"})
        raw = list(BODY_STATE_PROPERTIES[:8]) + surf_props
        gust_rows = [k for k, ch in enumerate(c.channels) if ch.kind == "gust"]
        o_feed = len(raw)
        self.fed_inputs = [c.channels[k].name for k in gust_rows]
        raw += feed_names(self.fed_inputs)
        stations = station_arms_ft is not None and station_modes_el is not None
        if stations:
            raw += [f"forces/fb{k}-total-lbs" for k in "xyz"] + [
                f"accelerations/{k}dot-rad_sec2" for k in "pqr"
            ]
        self.raw_props = raw
        nraw = len(raw)
        na = nd + nr + 2 * ns
        nv = na + nraw + 1
        self.n_aug, self.n_raw, self.n_vec = na, nraw, nv
        o_eta, o_z, o_s1, o_s2, o_raw, o_one = 0, nd, nd + nr, nd + nr + ns, na, na + nraw

        def sel(offset, size):
            m = np.zeros((size, nv))
            m[np.arange(size), offset + np.arange(size)] = 1.0
            return m

        eta_prev, z_prev = sel(o_eta, nd), sel(o_z, nr)
        s_prev, s_prev2 = sel(o_s1, ns), sel(o_s2, ns)
        # z_k = S (raw[:8] - trim[:8])
        z = np.zeros((nr, nv))
        z[:, o_raw : o_raw + 8] = c.S
        z[:, o_one] = -c.S @ trim.body_state[:8]
        # s_k: controls sign * (pos - trim); gusts: their fed reading
        s = np.zeros((ns, nv))
        for k, ch in enumerate(c.channels):
            if ch.kind == "control":
                spec = controls[ch.name]
                j = o_raw + raw.index(spec.prop)
                s[k, j] = spec.sign
                s[k, o_one] = -spec.sign * trim.surfaces_rad[spec.prop]
            else:
                s[k, o_raw + o_feed + 7 * gust_rows.index(k)] = 1.0
        v = np.vstack([z, s])
        sd = (s - s_prev) / dt
        sdd = (s - 2.0 * s_prev + s_prev2) / dt**2

        def fed(m, slot):  # the fed gust rows of m replaced by their readings
            for i, k in enumerate(gust_rows):
                m[k] = 0.0
                m[k, o_raw + o_feed + 7 * i + slot] = 1.0
            return m

        v_prev = np.vstack([z_prev, fed(s_prev.copy(), 6)])  # a fed input's s_{k-1}: its reading

        eta = c.Phi @ eta_prev + c.G0 @ v_prev + c.G1 @ v
        sd, sdd = fed(sd, 1), fed(sdd, 2)
        x_d = eta + c.E1 @ s + c.E2 @ sd
        z_hat = 2.0 * z - z_prev
        s_hat = fed(2.0 * s - s_prev, 3)
        v_hat = np.vstack([z_hat, s_hat])
        eta_hat = c.Phi @ eta + c.G0 @ v + c.G1 @ v_hat
        sd_hat = fed((s_hat - s) / dt, 4)
        sdd_hat = fed((s_hat - 2.0 * s + s_prev) / dt**2, 5)
        x_hat = eta_hat + c.E1 @ s_hat + c.E2 @ sd_hat
        wrench = c.W_R @ z_hat + c.W_D @ x_hat + c.W_s @ np.vstack([s_hat, sd_hat, sdd_hat])
        sens = []
        for kind, row in sensor_rows or ():
            row = np.atleast_2d(np.asarray(row, float))
            if kind == "x_d":
                sens.append(row @ x_hat)
            elif kind == "eps_dd":
                if accel_rows is None or accel_cols_b is None:
                    raise ValueError("an accelerometer sensor row needs accel_rows and accel_cols_b")
                # at t_k, not predicted: JSBSim's <accelerometer> (the rigid part) reads the
                # accelerations of the previous frame (FGAccelerations runs after the FCS)
                s3 = np.vstack([s, sd, sdd])
                sens.append(row @ (accel_rows[0] @ z + accel_rows[1] @ x_d + accel_cols_b @ s3))
            else:
                raise ValueError(f"sensor row kind must be 'x_d' or 'eps_dd', not {kind!r}")
        self.n_sensors = len(sens)
        self.F = np.ascontiguousarray(np.vstack([eta, z, s, s_prev, wrench, *sens]))
        self.n_out = na + 6 + self.n_sensors
        # Published: elastic displacements q(t_k) = disp_rows x_D, then per station the
        # specific force (ax, ay, az: JSBSim body axes, ft/s^2) and nz = -az / g0. Rigid
        # part: F_total / m + w_dot x r + w x (w x r), the last linearised about the trim
        # rates w0 (exact in level flight; in a 30 deg turn |w0| = 0.03 rad/s and the
        # neglected term is below 1e-6 g). Elastic part: Phi_s eps_ddot rotated to body axes.
        q_rows = x_d if disp_rows is None else np.asarray(disp_rows, float) @ x_d
        self.n_stations = 0
        p_el = [q_rows]
        p_rig = [np.zeros_like(q_rows)]
        if stations:
            a_r, a_d = accel_rows
            eps_dd = a_r @ z + a_d @ x_d + accel_cols_b @ np.vstack([s, sd, sdd])
            lv = units.velocity_scale_to_model(c.model_units)
            t_bp = units.stability_to_body(trim.alpha0_rad, trim.beta0_rad) @ units.PAPER_TO_JSBSIM
            o_f = o_raw + nraw - 6
            w0 = np.asarray(trim.body_state[3:6], float)
            for phi_s, arm in zip(station_modes_el, np.asarray(station_arms_ft, float), strict=True):
                el = t_bp @ (phi_s @ eps_dd) / lv  # (3, nv)
                rig = np.zeros((3, nv))
                rig[:, o_f : o_f + 3] = np.eye(3) / trim.mass_slug
                rig[:, o_f + 3 : o_f + 6] = -skew(arm)  # w_dot x r = -r x w_dot
                jac = (w0 @ arm) * np.eye(3) + np.outer(w0, arm) - 2.0 * np.outer(arm, w0)
                rig[:, o_raw + 3 : o_raw + 6] += jac
                rig[:, o_one] += np.cross(w0, np.cross(w0, arm)) - jac @ w0
                p_el += [el, -el[2:3] / units.G0_FTPS2]
                p_rig += [rig, -rig[2:3] / units.G0_FTPS2]
            self.n_stations = len(station_modes_el)
        # the frame vector's linear maps, for further published rows (section loads,
        # :mod:`loop_loads`): z_R, inputs and their rates, x_D and (with stations) eps_ddot
        self.maps = {"z": z, "s": s, "sd": sd, "sdd": sdd, "x_d": x_d, "one": o_one}
        if stations:
            self.maps.update(eps_dd=eps_dd, force=o_f, ang_acc=o_f + 3)
        self.P_rigid = np.ascontiguousarray(np.vstack(p_rig))
        self.P = np.ascontiguousarray(np.vstack(p_el) + self.P_rigid)
        self.n_elastic = nd
        self.vec = np.zeros(nv)
        self.vec[o_one] = 1.0
        self.raw_offset = o_raw
        self.live_raw = self._live_raw()

    @property
    def measurement_matrix(self) -> np.ndarray:
        """S (nR, 8): JSBSim perturbations (u v w p q r phi theta) -> z_R (paper, model units)."""
        return self.discretisation.S

    def _live_raw(self) -> np.ndarray:
        """Which raw readings can change the wrench or the published vector (bool, per raw property).

        The columns reached from the wrench rows of F and the rows of P, closed over the history rows
        that feed them. A reading whose column is exactly zero there (flex737: phi, theta, whose dGA
        columns are zero, ``docs/method.md §5``) only reaches its own history row, never an output,
        and need not be read each frame.
        """
        na = self.n_aug
        f_nz = self.F != 0.0
        cols = (self.P != 0.0).any(axis=0) | f_nz[na:].any(axis=0)
        while True:
            rows = np.flatnonzero(cols[:na])
            new = cols | f_nz[rows].any(axis=0)
            if (new == cols).all():
                break
            cols = new
        return cols[self.raw_offset : self.raw_offset + self.n_raw].copy()

    def frame_layout(
        self, live: Sequence[int], known: Sequence[int] = ()
    ) -> tuple[np.ndarray, int, int, np.ndarray, np.ndarray, int]:
        """A reordering of ``vec`` for a cheaper per-frame product (same map, columns and rows permuted).

        Columns and history rows are permuted alike: ``x = vec[order]`` is ``[history whose F
        column is zero | the rest of the history | 1 | the raw readings ``live`` (read every
        frame) | the other readings with a non-zero F column | the readings ``known`` | the
        readings F does not use]``. ``known`` (raw indices: the fed gust readings, known in
        advance) are left out of the per-frame product: their part of it, ``Fk @ x[known]``
        (``Fk`` their F columns, rows as ``Fx``), can be computed for many frames at once. The
        history keeps the head ``x[:n_aug]`` and ``Fx @ x[lo:hi]`` gives ``[x_k[:n_aug] |
        wrench]``: ``F`` without its zero columns (flex737: 64 x 65 instead of 64 x 79, the
        s_{k-2} history, the u, phi, theta history and the six readings only published).
        History that neither the wrench nor ``P`` nor ``maps`` reaches (the fed inputs' s_k,
        s_{k-1}: the fed readings replace them) is dead: first in ``x`` and left out of
        ``Fx``'s rows, whose history rows then give ``x[n_dead:n_aug]``.

        Parameters
        ----------
        live : sequence of int
            Raw indices (into ``raw_props``) of the readings read every frame.
        known : sequence of int
            Raw indices of the readings known in advance (the fed gust readings).

        Returns
        -------
        order : numpy.ndarray of int, shape (n_vec,)
            The permutation: ``x = vec[order]``.
        lo, hi : int
            ``x[lo:hi]`` is what ``Fx`` multiplies.
        Fx : numpy.ndarray, shape (n_out - n_dead, hi - lo)
            F's live rows and non-zero columns, in the permuted order.
        Fk : numpy.ndarray, shape (n_out - n_dead, len(known))
            F's columns of the ``known`` readings, rows as ``Fx``.
        n_dead : int
            History entries no output reaches (first in ``x``).
        """
        na, o_raw = self.n_aug, self.raw_offset
        used = (self.P != 0.0).any(axis=0)
        for key in ("z", "s", "sd", "sdd", "x_d", "eps_dd"):
            if key in self.maps:
                used |= (np.asarray(self.maps[key]) != 0.0).any(axis=0)
        rows_needed = np.zeros(self.n_out, bool)
        rows_needed[na:] = True
        while True:  # history read by a needed row (or published) is needed, and so its row
            need = used[:na] | (self.F[rows_needed] != 0.0).any(axis=0)[:na]
            new = rows_needed.copy()
            new[:na] |= need
            if (new == rows_needed).all():
                break
            rows_needed = new
        nz = (self.F[rows_needed] != 0.0).any(axis=0)
        hist = np.arange(na)
        dead = ~rows_needed[:na]
        hist_order = np.concatenate([hist[dead], hist[~dead & ~nz[:na]], hist[~dead & nz[:na]]])
        n_dead = int(dead.sum())
        live_cols = [o_raw + j for j in live]
        known_cols = [o_raw + j for j in known]
        other = [o_raw + j for j in range(self.n_raw) if j not in set(live) | set(known)]
        other_nz = [c for c in other if nz[c]]
        other_z = [c for c in other if not nz[c]]
        order = np.concatenate(
            [hist_order, [self.n_vec - 1], live_cols, other_nz, known_cols, other_z]
        ).astype(int)
        lo = int((dead | ~nz[:na]).sum())
        hi = na + 1 + len(live_cols) + len(other_nz)
        rows = np.concatenate([hist_order[n_dead:], np.arange(na, self.n_out)])
        f_rows = self.F[rows]
        return order, lo, hi, f_rows[:, order[lo:hi]], f_rows[:, np.asarray(known_cols, int)], n_dead

    def start(self, elastic_state: Sequence[float] | None = None) -> None:
        """History at trim: z = 0, s = 0 and the elastic states x_D = ``elastic_state``.

        The readings at trim give z = s = 0.

        Parameters
        ----------
        elastic_state : sequence of float, optional
            Initial elastic states (model units, order ``elastic_names``); default 0.
        """
        self.vec[:] = 0.0
        self.vec[-1] = 1.0
        if elastic_state is not None:
            self.vec[: self.n_elastic] = np.asarray(elastic_state, float)  # eta = x_D at s = 0

    def frame(self, raw: Sequence[float], publish: bool = False):
        """One frame: the readings after ``run()`` -> the wrench for the next ``run()``.

        Parameters
        ----------
        raw : sequence of float
            The readings, order ``raw_props`` (JSBSim units).
        publish : bool
            Also return the published vector at t_k (see ``P``).

        Returns
        -------
        wrench : numpy.ndarray, shape (6,)
            Fx, Fy, Fz (lbf), L, M, N (lbf ft), JSBSim body axes.
        published : numpy.ndarray or None
            The published vector, or None without ``publish``.
        """
        vec = self.vec
        vec[self.raw_offset : self.raw_offset + self.n_raw] = raw
        pub = self.P @ vec if publish else None
        out = self.F @ vec
        vec[: self.n_aug] = out[: self.n_aug]
        return out[self.n_aug : self.n_aug + 6], pub
