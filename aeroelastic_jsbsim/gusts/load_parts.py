"""The exact solution's section loads term by term, free or with a prescribed rigid-body motion.

docs/method.md §12, §14; docs/gusts.md ("The loop's short-gust loads against the exact
solution"). The exact frequency-domain solution of
:func:`~aeroelastic_jsbsim.gusts.response.exact_gust_response`,

    [-omega^2 mu + i omega gamma + kappa - qbar Q(k)] e = F_g(omega),

with each monitor load split into the terms of the coupled loop's load map
(:data:`~aeroelastic_jsbsim.coupling.loop_loads.LOAD_PARTS`, by force summation):

- ``rigid_inertia``: omega^2 M_L[R] e_R (the inertia of the rigid-body motion),
- ``rigid_aero``: qbar Q_L[R](k) e_R (the aerodynamics of the rigid-body motion, unsteady),
- ``elastic_inertia`` and ``elastic_aero``: the same on the elastic coordinates,
- ``gust``: the direct aerodynamic load of the gust (the zones' monitor GAF with their delays).

With ``rigid_motion`` the rigid coordinates are not solved for but prescribed (for example the
coupled loop's, whose rigid aircraft is JSBSim's): the elastic rows are solved with the
prescribed motion's forcing,

    Z_EE(omega) e_E = F_g,E(omega) - Z_ER(omega) e_R(omega),

and every load term then follows from e = (e_R, e_E) as above. The translations are given by
their rates (their k = 0 force is zero, ``ZERO_STEADY_FORCE``, so only the rate matters and
e_R = FFT(rate) / (i omega)), the pitch by its angle. Beyond the case's window a prescribed
history continues with its last value and slope and is brought back to its first value by a
1 s cosine taper (continuous in value and slope, also across the record's wrap-around); the
loads are those of the prescribed motion over the case's window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.gusts.loads import load_output_names
from aeroelastic_jsbsim.gusts.response import GustCase, spectral_record, unsteady_gaf, zone_transfer
from aeroelastic_jsbsim.method.aero import GafTable
from aeroelastic_jsbsim.method.flutter import ZERO_STEADY_FORCE
from aeroelastic_jsbsim.model.modal import ModalModel

EXACT_PARTS = ("rigid_inertia", "rigid_aero", "elastic_inertia", "elastic_aero", "gust")
"""The load terms of :func:`exact_load_parts` (the loop's
:data:`~aeroelastic_jsbsim.coupling.loop_loads.LOAD_PARTS` without its trim and control terms,
with the direct gust load)."""

PRESCRIBED = {"f_dot": "f", "h_dot": "h", "theta": "theta"}
"""The rigid coordinates :func:`exact_load_parts` takes prescribed: key -> mode label (paper
axes: f aft, h up, theta nose up; f_dot and h_dot in model length units per s, theta in rad)."""

TAPER_S = 1.0
"""Length of the cosine taper of a prescribed motion beyond the case's window (s)."""


@dataclass(frozen=True)
class ExactLoadParts:
    """The exact loads term by term on the case's time grid.

    Attributes
    ----------
    t : numpy.ndarray, shape (nt,)
        Time (s).
    load_names : tuple of str
        :func:`~aeroelastic_jsbsim.gusts.loads.load_output_names` (shear, bending, torque of
        every monitor).
    parts : dict of str to numpy.ndarray, each shape (nt, n_loads)
        The terms of :data:`EXACT_PARTS` (model units: N or lbf, N m or lbf ft).
    rigid : dict of str to numpy.ndarray, each shape (nt,)
        The rigid coordinates' histories ``h_dot``, ``h_ddot``, ``theta``, ``theta_dot``,
        ``theta_ddot`` (solved, or the prescribed ones).
    """

    t: np.ndarray
    load_names: tuple[str, ...]
    parts: dict
    rigid: dict

    def load(self, name: str, part: str | None = None) -> np.ndarray:
        """One load's history, total or one term.

        Parameters
        ----------
        name : str
            A load name, e.g. ``"wing_root_right_bending_lbft"``.
        part : str, optional
            One of :data:`EXACT_PARTS` (default: their sum).

        Returns
        -------
        numpy.ndarray, shape (nt,)
            Model units.

        Raises
        ------
        InputError
            Naming the load or term when there is none of that name.
        """
        if name not in self.load_names:
            raise InputError(f"no load named {name!r}; loads are {', '.join(self.load_names)}")
        j = self.load_names.index(name)
        if part is None:
            return sum(p[:, j] for p in self.parts.values())
        if part not in self.parts:
            raise InputError(f"no load term {part!r}; terms are {', '.join(self.parts)}")
        return self.parts[part][:, j]


def _prescribed_spectra(rigid_motion: dict, nt: int, n: int, dt: float, omega: np.ndarray, labels) -> dict:
    bad = sorted(set(rigid_motion) - set(PRESCRIBED))
    if bad:
        raise InputError(f"rigid_motion: unknown keys {bad}; prescribed coordinates are {sorted(PRESCRIBED)}")
    t = np.arange(n) * dt
    t_end = (nt - 1) * dt
    taper = np.where(t <= t_end, 1.0, 0.5 * (1.0 + np.cos(np.pi * np.clip((t - t_end) / TAPER_S, 0.0, 1.0))))
    out = {}
    for key, y in rigid_motion.items():
        y = np.asarray(y, float)
        if y.shape != (nt,) or not np.all(np.isfinite(y)):
            raise InputError(
                f"rigid_motion[{key!r}]: expected {nt} finite samples on the case's grid, got {y.shape}"
            )
        lab = PRESCRIBED[key]
        if lab not in labels:
            raise InputError(f"rigid_motion[{key!r}]: the model has no rigid mode {lab!r}")
        # beyond the window: the last value and slope, brought back to the first value by the
        # taper (value and slope continuous at the window's end and across the record's wrap)
        slope = (y[-1] - y[-2]) / dt
        tail = y[0] + (y[-1] - y[0] + slope * (t[nt:] - t_end)) * taper[nt:]
        full = np.concatenate([y, tail])
        spec = np.fft.rfft(full)
        out[labels.index(lab)] = spec / (1j * omega) if key.endswith("_dot") else spec
    return out


def rigid_motion_from_states(
    t_s: np.ndarray, w: np.ndarray, q: np.ndarray, velocity: float, t_grid: np.ndarray
) -> dict:
    """The rigid coordinates of a body-axis history, for :func:`exact_load_parts`.

    theta = integral of q (trapezoids, from 0 at the first sample) and h_dot = w + U theta
    (docs/method.md §6: h_ddot = w_dot + U q), interpolated linearly onto ``t_grid``.

    Parameters
    ----------
    t_s : numpy.ndarray, shape (nt,)
        Times of the history (s), increasing.
    w, q : numpy.ndarray, shape (nt,)
        Heave velocity (model length units per s, paper axes, + up) and pitch rate (rad/s, +
        nose up), increments from trim (e.g. :class:`~.loop_loads.LoopLoadTerms`'
        ``rigid_states``).
    velocity : float
        Trim true airspeed U (model units).
    t_grid : numpy.ndarray
        The exact solution's time grid (``GustCase.time``).

    Returns
    -------
    dict
        ``theta`` (rad) and ``h_dot`` on ``t_grid``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> m = rigid_motion_from_states(t, np.zeros(11), np.ones(11), 100.0, t)
    >>> float(m["theta"][-1]), float(m["h_dot"][-1])
    (1.0, 100.0)
    """
    t = np.asarray(t_s, float)
    q = np.asarray(q, float)
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(t))])
    h_dot = np.asarray(w, float) + velocity * theta
    return {"theta": np.interp(t_grid, t, theta), "h_dot": np.interp(t_grid, t, h_dot)}


def exact_load_parts(
    model: ModalModel,
    density: float,
    velocity: float,
    case: GustCase,
    rigid_motion: dict | None = None,
    point_gust_delay_s: float | None = None,
    record_s: float | None = None,
    interpolation: str = "smooth",
    chunk: int = 1024,
) -> ExactLoadParts:
    """The exact section loads of a gust, term by term (module docstring).

    Parameters
    ----------
    model : ModalModel
        A model with gust zones and monitor stations.
    density, velocity : float
        Air density and true airspeed (model units).
    case : GustCase
        The gust (its time grid is the output's).
    rigid_motion : dict, optional
        Prescribed rigid coordinates on the case's time grid (:data:`PRESCRIBED`); the rigid
        modes not given are held at zero. Default: the free aircraft, every mode solved.
    point_gust_delay_s : float, optional
        The rigid modes' gust force taken as the coupled loop's rigid aircraft meets the gust:
        quasi-steady (the zones' k = 0 GAF summed) and at one point, this long after the gust
        reference point (JSBSim's aerodynamic reference point: its offset / U), instead of the
        unsteady, penetrating zone forces; the elastic modes' gust forces are unchanged.
    record_s : float, optional
        Padded record (s), default max(8 duration, 60 s), as
        :func:`~aeroelastic_jsbsim.gusts.response.exact_gust_response`.
    interpolation : {"smooth", "linear"}
        GAF interpolation in k.
    chunk : int
        Frequencies solved per batch.

    Returns
    -------
    ExactLoadParts
        The load terms and the rigid coordinates.

    Raises
    ------
    InputError
        A model without monitors, or a bad ``rigid_motion``.

    Examples
    --------
    >>> parts = exact_load_parts(model, rho, u, GustCase(75.0, 39.6, 2.7, 0.002, 0.5))  # doctest: +SKIP
    >>> parts.load("wing_root_right_bending_lbft").min()  # doctest: +SKIP
    """
    fm = model.fine_model()
    if not fm.n_monitors:
        raise InputError(f"{model.source}: the model has no monitor stations (monitor_names)")
    t = case.time
    nt, dt = t.size, case.dt_s
    n, W, _, om = spectral_record(case, velocity, record_s)
    b, qbar = fm.ref_length, 0.5 * density * velocity**2
    N, nl = fm.n_modes, 3 * fm.n_monitors
    labels = list(fm.mode_labels)
    tab_q = GafTable(fm.k, fm.gaf, interpolation)
    tab_l = GafTable(fm.k, fm.monitor_gaf.reshape(fm.k.size, nl, N), interpolation)
    zc = [i for i in (fm.index_of(lab) for lab in ZERO_STEADY_FORCE) if i is not None]
    gust_f = qbar * zone_transfer(fm, velocity, om, interpolation=interpolation, chunk=chunk) * W[:, None]
    ri, el = np.asarray(fm.rigid_indices, int), np.asarray(fm.elastic_indices, int)
    if point_gust_delay_s is not None:
        g0 = GafTable(fm.k, fm.gust_zone_gaf, interpolation).lowk.R0.real.sum(axis=1)  # (N,)
        point = np.exp(-1j * om * float(point_gust_delay_s)) * W / velocity
        gust_f[:, ri] = qbar * np.outer(point, g0[ri])
    qlz = fm.monitor_gust_zone_gaf.reshape(fm.k.size, nl, fm.n_gust_zones)
    direct = qbar * zone_transfer(fm, velocity, om, qlz, interpolation, chunk) * W[:, None]
    m_l = fm.monitor_inertia.reshape(nl, N)
    given = None if rigid_motion is None else _prescribed_spectra(rigid_motion, nt, n, dt, om, labels)
    E = np.zeros((om.size, N), complex)
    spec = {k: np.zeros((om.size, nl), complex) for k in EXACT_PARTS}
    spec["gust"] = direct
    for s0 in range(0, om.size, chunk):
        sl = slice(s0, s0 + chunk)
        w = om[sl]
        Q, QL = unsteady_gaf(tab_q, w * b / velocity, zc), unsteady_gaf(tab_l, w * b / velocity, zc)
        Z = -(w**2)[:, None, None] * fm.mass + 1j * w[:, None, None] * fm.damping + fm.stiffness - qbar * Q
        if given is None:
            e = np.linalg.solve(Z, gust_f[sl, :, None])[:, :, 0]
        else:
            e = np.zeros((w.size, N), complex)
            for i, v in given.items():
                e[:, i] = v[sl]
            rhs = gust_f[sl][:, el] - np.einsum("wij,wj->wi", Z[:, el][:, :, ri], e[:, ri])
            e[:, el] = np.linalg.solve(Z[:, el][:, :, el], rhs[:, :, None])[:, :, 0]
        E[sl] = e
        for key, idx in (("rigid", ri), ("elastic", el)):
            spec[f"{key}_inertia"][sl] = (w**2)[:, None] * (e[:, idx] @ m_l[:, idx].T)
            spec[f"{key}_aero"][sl] = qbar * np.einsum("wln,wn->wl", QL[:, :, idx], e[:, idx])
    parts = {k: np.fft.irfft(v, n, axis=0)[:nt] for k, v in spec.items()}
    rigid = {}
    for lab, name in (("h", "h"), ("theta", "theta")):
        if lab in labels:
            x = E[:, labels.index(lab)]
            rigid[f"{name}_dot"] = np.fft.irfft(1j * om * x, n)[:nt]
            rigid[f"{name}_ddot"] = np.fft.irfft(-(om**2) * x, n)[:nt]
            if lab == "theta":
                rigid["theta"] = np.fft.irfft(x, n)[:nt]
    return ExactLoadParts(t, load_output_names(fm), parts, rigid)


__all__ = ["EXACT_PARTS", "PRESCRIBED", "ExactLoadParts", "exact_load_parts", "rigid_motion_from_states"]
