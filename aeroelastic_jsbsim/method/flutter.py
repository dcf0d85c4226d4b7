"""p-k flutter solution in mean-flight-path axes (docs/method.md §3, §4, §15; the paper's Eq. 6-8).

The MFP first-order system at a fit frequency omega (docs/method.md §3),

    eta = (e_dot, e),
    A_bar(omega) = [[-mu^-1 (gamma - qbar beta), -mu^-1 (kappa - qbar alpha)], [I, 0]],

has p-k roots where the eigenvalue's imaginary part equals omega. Each root is found by
fixed-point iteration on omega (accelerated by secant steps), picking at every step the
eigenvalue whose eigenvector correlates best (MAC) with the root being followed. Roots are
followed in speed by continuation from the in-vacuo roots at speed 0 (a call at one speed
far above flutter finds the unstable root too), from velocity to velocity by MAC, never by sort
order; the root machinery is :mod:`aeroelastic_jsbsim.method.roots`.

Crossings of zero damping have a kind (docs/method.md §15): ``flutter`` (an oscillatory
elastic root), ``divergence`` (a real elastic root) and ``rigid-body`` (a mode labelled rigid,
a mode of zero in-vacuo frequency, or an oscillatory root below ``RIGID_BODY_FLOOR`` times the
lowest elastic in-vacuo frequency).

This is the same equation as Nastran's PK method,
[M (V/b)^2 p^2 + (B - rho b V Q_I/(2k)) (V/b) p + (K - q Q_R)] u = 0 with p = s b / V:
dividing by (V/b)^2 gives M s^2 + (B - qbar Q_I/omega) s + (K - qbar Q_R) = 0.

Damping is reported two ways: Nastran's g = 2 Re(lambda) / Im(lambda) (positive unstable)
and the damping ratio zeta = -Re(lambda) / |lambda| (positive stable). For a real root
Nastran prints g = 2 b Re(lambda) / (V ln 2) with frequency 0; so does this module.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.aero import Aerodynamics, ExtrapolationWarning, real_root_omega
from aeroelastic_jsbsim.method.roots import (  # noqa: F401  (re-exported: the public names of the root machinery)
    REAL_ROOT_TOL,
    ZERO_ROOT,
    ConvergenceError,
    QuadraticForm,
    Root,
    converge_roots,
    damping_ratio,
    fill_real_roots,
    follow_roots,
    in_vacuo_guesses,
    mac,
    roots_from_vacuum,
)
from aeroelastic_jsbsim.model.modal import RIGID_LABELS, ModalModel


# --------------------------------------------------------------------------- MFP system
def mfp_state_matrices(
    model: ModalModel, aero: Aerodynamics, density: float, velocity: float, omegas: np.ndarray
) -> np.ndarray:
    """A_bar(omega) of docs/method.md §3 for each omega in ``omegas``.

    Parameters
    ----------
    model : ModalModel
        The modal model (units its own).
    aero : Aerodynamics
        Its GAF tables.
    density : float
        Air density (kg/m^3 or slug/ft^3).
    velocity : float
        True airspeed U (m/s or ft/s).
    omegas : array_like, shape (m,)
        Fit frequencies (rad/s, >= 0; 0 takes the k -> 0 limit).

    Returns
    -------
    numpy.ndarray, shape (m, 2N, 2N)
        The state matrices (1/s), states (e_dot, e).

    Examples
    --------
    >>> from aeroelastic_jsbsim.method.aero import Aerodynamics
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> m = typical_section()
    >>> mfp_state_matrices(m, Aerodynamics(m), 1.225, 30.0, [0.0, 10.0]).shape
    (2, 4, 4)
    """
    omegas = np.atleast_1d(np.asarray(omegas, float))
    n = model.n_modes
    qbar = 0.5 * density * velocity**2
    alpha, beta = _alpha_beta(aero, omegas, velocity)
    minv = np.linalg.inv(model.mass)
    A = np.zeros((omegas.size, 2 * n, 2 * n))
    A[:, :n, :n] = -minv @ (model.damping - qbar * beta)
    A[:, :n, n:] = -minv @ (model.stiffness - qbar * alpha)
    A[:, n:, :n] = np.eye(n)
    return A


def mfp_qep(model: ModalModel, aero: Aerodynamics, density: float, velocity: float) -> QuadraticForm:
    """The quadratic eigenproblem equivalent to A_bar(omega) (docs/method.md §3).

    M = mu, C = gamma - qbar beta, K = kappa - qbar alpha, x = e (z = (lambda e, e)). Half the
    size of A_bar, so its eigenpairs are cheaper to refine.

    Parameters
    ----------
    model : ModalModel
        The modal model (units its own).
    aero : Aerodynamics
        Its GAF tables.
    density : float
        Air density (kg/m^3 or slug/ft^3).
    velocity : float
        True airspeed U (m/s or ft/s).

    Returns
    -------
    roots.QuadraticForm
        The frequency-dependent (M, C, K), each (m, N, N), and the maps between z and x.
    """
    qbar = 0.5 * density * velocity**2
    n = model.n_modes

    def matrices(omegas):
        alpha, beta = _alpha_beta(aero, np.atleast_1d(np.asarray(omegas, float)), velocity)
        return (
            np.broadcast_to(model.mass, alpha.shape),
            model.damping - qbar * beta,
            model.stiffness - qbar * alpha,
        )

    return QuadraticForm(
        matrices,
        lambda z: z[:, n:],
        lambda x, lam: np.concatenate([lam[:, None] * x, x], axis=1),
    )


def mfp_input_matrix(
    model: ModalModel, aero: Aerodynamics, density: float, velocity: float, omega
) -> np.ndarray:
    """B_bar(omega) of docs/method.md §3.

    Input order: (dc, dc_dot, dc_ddot) for every control, then (wg/U, wg_dot/U) for every
    gust; see :func:`input_names`.

    Parameters
    ----------
    model : ModalModel
        The modal model (units its own).
    aero : Aerodynamics
        Its GAF tables.
    density : float
        Air density (kg/m^3 or slug/ft^3).
    velocity : float
        True airspeed U (m/s or ft/s).
    omega : float or array_like, shape (m,)
        Fit frequencies (rad/s, >= 0).

    Returns
    -------
    numpy.ndarray, shape (2N, 3 nc + 2 ng) or (m, 2N, 3 nc + 2 ng)
        The input matrix, per rad (and rad/s, rad/s^2) of surface, per unit gust angle.
    """
    om = np.atleast_1d(np.asarray(omega, float))
    qbar = 0.5 * density * velocity**2
    force = input_forces_batch(model, aero, om, velocity, qbar)
    n = model.n_modes
    B = np.zeros((om.size, 2 * n, force.shape[2]))
    B[:, :n] = np.linalg.solve(model.mass, force)
    return B if np.ndim(omega) else B[0]


def input_forces_batch(
    model: ModalModel, aero: Aerodynamics, omegas: np.ndarray, velocity: float, qbar: float
):
    """Generalized force columns of the inputs at each omega (docs/method.md §3).

    qbar (alpha_c dc + beta_c dc_dot) - mu_c dc_ddot + qbar (alpha_g wg/U + beta_g wg_dot/U).

    Parameters
    ----------
    model : ModalModel
        The modal model (its control masses mu_c).
    aero : Aerodynamics
        Its GAF tables.
    omegas : numpy.ndarray, shape (m,)
        Fit frequencies (rad/s, >= 0).
    velocity : float
        True airspeed U (m/s or ft/s).
    qbar : float
        Dynamic pressure (Pa or psf).

    Returns
    -------
    numpy.ndarray, shape (m, N, 3 nc + 2 ng)
        Generalized forces per unit input, columns ordered as :func:`input_names`.
    """
    n, nc, ng = model.n_modes, model.n_controls, model.n_gusts
    m = omegas.size
    out = np.zeros((m, n, 3 * nc + 2 * ng))
    for tab, base, width, step in ((aero.control, 0, nc, 3), (aero.gust, 3 * nc, ng, 2)):
        if width == 0:
            continue
        a, bt = tab.first_order(omegas, velocity, aero.b)
        out[:, :, base : base + step * width : step] = qbar * a
        out[:, :, base + 1 : base + step * width : step] = qbar * bt
    if nc:
        out[:, :, 2 : 3 * nc : 3] = -model.control_mass
    return out


def input_names(model: ModalModel) -> list[str]:
    """Names of the input vector delta (docs/method.md §3), in the order of the B columns.

    Parameters
    ----------
    model : ModalModel
        The modal model (its controls and gusts).

    Returns
    -------
    list of str
        ``<c>``, ``<c>_rate``, ``<c>_accel`` per control, then ``gust_<g>``,
        ``gust_<g>_rate`` per gust.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> input_names(typical_section(flap=True))
    ['flap', 'flap_rate', 'flap_accel', 'gust_vertical', 'gust_vertical_rate']
    """
    from aeroelastic_jsbsim.method.statespace import input_layout

    return list(input_layout(model).names)


def _alpha_beta(aero: Aerodynamics, omegas: np.ndarray, velocity: float):
    """Motion alpha, beta of the MFP system for every omega (the fit of aero.GafTable.first_order).

    A steady translation or roll displacement of the whole aircraft makes no aerodynamic force:
    the k = 0 residual of those columns is numerical noise (of the order 1e-8 of the table), but
    multiplied by qbar it would turn their zero roots into spurious slow oscillations. It is
    removed at every frequency, as in body axes (docs/method.md §5). In the real-root system
    (omega equal to the real-root frequency) the whole displacement column of those modes is
    their k -> 0 limit, zero: what is left of Re Q there (the k^2 ln k part of strips) is an
    acceleration force, not a stiffness, and would give a free translation a spurious
    oscillation. Free translations then have exactly real (or zero) roots at every real_root_k.
    """
    alpha, beta = aero.first_order_batch(omegas, velocity)
    cols = [i for i in (aero.model.index_of(lab) for lab in ZERO_STEADY_FORCE) if i is not None]
    if cols:
        alpha[:, :, cols] -= aero.motion.lowk.R0[:, cols]
        at_real = (omegas == 0) | (omegas == real_root_omega(aero.model, velocity))
        if np.any(at_real):
            alpha[np.ix_(np.flatnonzero(at_real), np.arange(alpha.shape[1]), cols)] = 0.0
    return alpha, beta


ZERO_STEADY_FORCE = ("f", "g", "h", "phi")
"""Rigid-body coordinates whose steady displacement makes no aerodynamic force."""

# --------------------------------------------------------------------------- p-k sweep
CROSSING_KINDS = ("flutter", "divergence", "rigid-body")

RIGID_BODY_FLOOR = 0.02
"""An oscillatory root whose frequency (at both speeds bracketing a crossing) is below this
fraction of the lowest elastic in-vacuo frequency is a rigid-body root: its crossing has kind
``rigid-body`` (docs/method.md §15)."""

ZERO_FREQUENCY_RATIO = 1e-4
"""A mode whose in-vacuo frequency is below this fraction of the largest one has zero in-vacuo
frequency (a rigid-body mode, whatever its label)."""


@dataclass(frozen=True)
class Crossing:
    """A zero crossing of damping g from stable to unstable (docs/method.md §15).

    Attributes
    ----------
    mode : int
        The mode, 1-based.
    velocity : float
        Crossing speed, interpolated linearly in g between the bracketing speeds (m/s or
        ft/s).
    frequency_hz : float
        Frequency there, likewise (Hz; 0 for a real root).
    kind : str
        One of ``CROSSING_KINDS``: 'flutter' (oscillatory elastic root), 'divergence' (real
        elastic root), 'rigid-body' (see :func:`rigid_body_modes` and ``RIGID_BODY_FLOOR``).
    """

    mode: int  # 1-based
    velocity: float
    frequency_hz: float
    kind: str


@dataclass
class FlutterResult:
    """p-k results: arrays shaped (n_velocities, n_modes), modes in model order.

    Attributes
    ----------
    velocities : numpy.ndarray, shape (n_velocities,)
        True airspeeds (m/s or ft/s).
    density : float or numpy.ndarray, shape (n_velocities,)
        Air density (kg/m^3 or slug/ft^3); an array along a PKNL path.
    roots : numpy.ndarray of complex, shape (n_velocities, n_modes)
        Eigenvalues (1/s), Im >= 0.
    frequency_hz : numpy.ndarray, shape (n_velocities, n_modes)
        Im / 2 pi (Hz), 0 for a real root.
    damping_g : numpy.ndarray, shape (n_velocities, n_modes)
        Nastran's g (positive unstable), see :func:`damping_g`.
    damping_ratio : numpy.ndarray, shape (n_velocities, n_modes)
        zeta = -Re / |lambda| (positive stable; 0 for a zero root).
    k : numpy.ndarray, shape (n_velocities, n_modes)
        Reduced frequency Im b / U (0 for a real root).
    vectors : list of numpy.ndarray, each shape (2N, n_modes)
        Per velocity, the eigenvectors.
    crossings : list of Crossing
        The zero crossings of g (:func:`find_crossings`).
    labels : tuple of str
        The mode labels.
    is_real : numpy.ndarray of bool, shape (n_velocities, n_modes), optional
        Which roots are real.
    """

    velocities: np.ndarray
    density: float | np.ndarray  # (n_velocities,) along a PKNL path
    roots: np.ndarray  # complex eigenvalues (rad/s), Im >= 0
    frequency_hz: np.ndarray
    damping_g: np.ndarray
    damping_ratio: np.ndarray
    k: np.ndarray
    vectors: list = field(repr=False, default_factory=list)  # per velocity, (2N, N) eigenvectors
    crossings: list[Crossing] = field(default_factory=list)
    labels: tuple[str, ...] = ()
    is_real: np.ndarray | None = field(repr=False, default=None)  # (n_velocities, n_modes)

    def first_flutter(self) -> Crossing | None:
        """The crossing of kind 'flutter' at the lowest speed.

        Returns
        -------
        Crossing or None
            None when no root flutters in the sweep.
        """
        fl = [c for c in self.crossings if c.kind == "flutter"]
        return min(fl, key=lambda c: c.velocity) if fl else None


def damping_g(lam: complex, is_real: bool, b: float, velocity: float) -> float:
    """Nastran's printed damping g: 2 Re/Im, or 2 b Re / (V ln 2) for a real root.

    Parameters
    ----------
    lam : complex
        The root (1/s).
    is_real : bool
        Whether it is a real root.
    b : float
        Reference semi-chord (m or ft).
    velocity : float
        True airspeed (m/s or ft/s).

    Returns
    -------
    float
        g (dimensionless, positive unstable; 0 for a zero root).

    Examples
    --------
    >>> damping_g(-1 + 20j, False, 0.5, 50.0)
    -0.1
    """
    if is_real:
        if abs(lam) <= ZERO_ROOT:
            return 0.0
        return 2.0 * b * lam.real / (velocity * np.log(2.0))
    return 2.0 * lam.real / lam.imag


def rigid_body_modes(model: ModalModel) -> np.ndarray:
    """Which modes are rigid-body modes (docs/method.md §15).

    Labelled rigid (``RIGID_LABELS``, or a label starting with ``rigid`` as import-nastran
    writes), or of zero in-vacuo frequency (``ZERO_FREQUENCY_RATIO``).

    Parameters
    ----------
    model : ModalModel
        The modal model.

    Returns
    -------
    numpy.ndarray of bool, shape (n_modes,)
        True for the rigid-body modes.
    """
    w = model.in_vacuo_frequencies()
    wmax = max(float(np.max(w)), np.finfo(float).tiny)
    lab = np.array([s in RIGID_LABELS or s.lower().startswith("rigid") for s in model.mode_labels], bool)
    return lab | (w <= ZERO_FREQUENCY_RATIO * wmax)


def _path_system_at(model: ModalModel, aero: Aerodynamics, rho: np.ndarray, v: np.ndarray):
    """A (density, velocity) path as a one-parameter system for :mod:`.roots`.

    The parameter is v[0] at the first point and grows by v[0] times the distance in
    (ln density, ln velocity) from point to point, so that the continuation's relative step
    sizes are relative changes along the path; between points density and velocity are
    interpolated linearly in the parameter. Returns (system_at, parameter of each point).
    """
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(np.log(rho)), np.diff(np.log(v))))])
    param = v[0] * (1.0 + arc)

    def at(t):
        r, vel = float(np.interp(t, param, rho)), float(np.interp(t, param, v))
        return (
            lambda om: mfp_state_matrices(model, aero, r, vel, om),
            mfp_qep(model, aero, r, vel),
            real_root_omega(model, vel),
        )

    return at, param


def mfp_system_at(model: ModalModel, aero: Aerodynamics, density: float):
    """The MFP system as a function of speed, for the continuation of :mod:`.roots`.

    Parameters
    ----------
    model : ModalModel
        The modal model.
    aero : Aerodynamics
        Its GAF tables.
    density : float
        Air density (kg/m^3 or slug/ft^3).

    Returns
    -------
    callable
        velocity (m/s or ft/s) -> (sysfun, qep, omega_real): :func:`mfp_state_matrices` at
        that speed, :func:`mfp_qep`, and the real-root fit frequency (rad/s).
    """

    def at(vel):
        return (
            lambda om: mfp_state_matrices(model, aero, density, vel, om),
            mfp_qep(model, aero, density, vel),
            real_root_omega(model, vel),
        )

    return at


def above_table(aero: Aerodynamics, named_roots, velocity: float) -> dict[str, float]:
    """Oscillatory roots whose reduced frequency is above the largest tabulated k.

    docs/method.md §2: the table is extrapolated linearly there, as Nastran does.

    Parameters
    ----------
    aero : Aerodynamics
        The GAF tables.
    named_roots : iterable of (str, roots.Root)
        The roots with their names.
    velocity : float
        True airspeed (m/s or ft/s).

    Returns
    -------
    dict of str to float
        {name: k} of those roots.
    """
    out = {}
    for name, r in named_roots:
        if not r.is_real and aero.k_above_table(r.eigenvalue.imag, velocity):
            out[name] = abs(r.eigenvalue.imag) * aero.b / velocity
    return out


def warn_above_table(model: ModalModel, aero: Aerodynamics, found: dict[str, float], what: str) -> None:
    """Issue one ExtrapolationWarning naming every mode in ``found``.

    Parameters
    ----------
    model : ModalModel
        The model (its file is named in the message).
    aero : Aerodynamics
        The GAF tables (their largest k is named).
    found : dict of str to float
        {mode name: largest k}; nothing is issued when empty.
    what : str
        The solution the roots belong to, for the message.
    """
    if not found:
        return
    modes = ", ".join(f"{name} (k up to {k:.3g})" for name, k in found.items())
    warnings.warn(
        f"{model.source}: {what}: roots above the largest tabulated k {aero.motion.k[-1]:.4g}, where "
        f"the GAF table is extrapolated linearly (docs/method.md §2): {modes}",
        ExtrapolationWarning,
        stacklevel=3,
    )


def pk_sweep(
    model: ModalModel,
    density: float | Sequence[float],
    velocities: Sequence[float],
    interpolation: str = "linear",
    tol: float = 1e-11,
) -> FlutterResult:
    """Solve the p-k flutter problem over ``velocities`` (docs/method.md §3, §4, §15).

    At one ``density``, or along a path of (density, velocity) points (Nastran's PKNL).

    The roots are followed in speed from the in-vacuo roots at speed 0
    (:func:`~.roots.roots_from_vacuum`), then from velocity to velocity
    (:func:`~.roots.follow_roots`, which subdivides a step until every mode continues its own
    branch): one root per mode at every speed, so one velocity far above flutter gives the
    same roots as a sweep through it.

    Parameters
    ----------
    model : ModalModel
        The modal model (units are its own: SI velocities in m/s, density kg/m^3).
    density : float or sequence of float
        Air density, one value; or one per velocity (a PKNL path: the i-th density goes with
        the i-th velocity, and the points are followed in the order given).
    velocities : sequence of float, shape (nv,)
        True airspeeds, strictly increasing at one density; along a path any positive
        speeds (repeated or decreasing ones too).
    interpolation : {"linear", "smooth"}
        Interpolation in k ("linear" is Nastran's default).
    tol : float
        Relative convergence tolerance of each root.

    Returns
    -------
    FlutterResult
        With crossings found and interpolated linearly in damping between consecutive
        points, each with its kind (``Crossing.velocity`` is interpolated along the path as
        Nastran's PKNL tables are read). ``density`` is the float or the (nv,) array given.

    Raises
    ------
    ValueError
        For bad velocities or densities (named).

    Warns
    -----
    ExtrapolationWarning
        Naming the mode, when a root lies above the largest tabulated k.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> res = pk_sweep(typical_section(), 1.225, [20.0, 40.0, 60.0, 70.0])
    >>> [c.kind for c in res.crossings]
    ['flutter']
    """
    v = np.asarray(velocities, float)
    if v.ndim != 1 or v.size == 0 or np.any(v <= 0) or np.any(~np.isfinite(v)):
        raise InputError("velocities must be a non-empty list of positive, finite speeds")
    path = np.ndim(density) > 0
    rho = np.asarray(density, float) if path else np.full(v.size, float(density))
    if rho.shape != v.shape:
        raise InputError(f"density: one value, or one per velocity ({v.size}), got {rho.size} values")
    if np.any(~(rho > 0)) or np.any(~np.isfinite(rho)):
        raise InputError(f"density must be positive and finite, got {density}")
    if not path and np.any(np.diff(v) <= 0):
        raise InputError("velocities must be strictly increasing")
    aero = Aerodynamics(model, interpolation)
    n = model.n_modes
    if path:
        system_at, param = _path_system_at(model, aero, rho, v)
    else:
        system_at, param = mfp_system_at(model, aero, float(rho[0])), v
    nv = v.size
    roots = np.zeros((nv, n), complex)
    real = np.zeros((nv, n), bool)
    vectors = []

    def describe(i):
        return f"{model.source}: mode {i + 1} ({model.mode_labels[i]})"

    first = mfp_system_at(model, aero, float(rho[0]))
    res = roots_from_vacuum(first, float(v[0]), in_vacuo_guesses(model), tol, describe)
    if model.rigid_indices.size:
        res = _rigid_mode_roots(model, aero, float(rho[0]), float(v[0]), res, tol)
    prev = None
    high: dict[str, float] = {}
    for iv, vel in enumerate(v):
        if iv > 0 and param[iv] != param[iv - 1]:
            t0, t1 = float(param[iv - 1]), float(param[iv])
            new = follow_roots(system_at, t0, t1, res, tol, describe, prev)
            prev, res = (t0, res), new
        for i, r in enumerate(res):
            roots[iv, i] = r.eigenvalue
            real[iv, i] = r.is_real
        vectors.append(np.stack([r.vector for r in res], axis=1))
        named = [(f"mode {i + 1} ({model.mode_labels[i]})", r) for i, r in enumerate(res)]
        for name, k in above_table(aero, named, vel).items():
            high[name] = max(k, high.get(name, 0.0))
    warn_above_table(model, aero, dict(sorted(high.items(), key=lambda x: int(x[0].split()[1]))), "p-k")
    b = model.ref_length
    g = np.array([[damping_g(roots[a, i], real[a, i], b, v[a]) for i in range(n)] for a in range(nv)])
    freq = np.where(real, 0.0, roots.imag / (2 * np.pi))
    mag = np.abs(roots)
    zeta = np.where(mag > ZERO_ROOT, -roots.real / np.where(mag > ZERO_ROOT, mag, 1), 0.0)
    kred = np.where(real, 0.0, roots.imag * b / v[:, None])
    rho_out = rho if path else float(rho[0])
    result = FlutterResult(
        v, rho_out, roots, freq, g, zeta, kred, vectors, labels=model.mode_labels, is_real=real
    )
    result.crossings = find_crossings(result, real, rigid_body_modes(model), _lowest_elastic_hz(model))
    return result


def _lowest_elastic_hz(model: ModalModel) -> float:
    w = model.in_vacuo_frequencies()
    el = w[~rigid_body_modes(model)]
    return float(np.min(el)) / (2 * np.pi) if el.size else 0.0


def _rigid_mode_roots(model, aero, density, vel, res, tol):
    """Give each labelled rigid-body mode its own low-frequency root.

    Short period, Dutch roll, roll subsidence, zero roots, instead of the zero root its
    in-vacuo guess falls on.

    The elastic modes' roots are kept; the rest of the root set is completed as for the
    p-transform (:func:`~.roots.fill_real_roots`, by association with the rigid modes' states)
    and assigned to the rigid modes one to one, oscillatory roots first, by the share of each
    root's eigenvector in the mode's rate and displacement (Hungarian assignment).
    """
    from scipy.optimize import linear_sum_assignment

    n = model.n_modes
    rig = model.rigid_indices
    el = model.elastic_indices
    sysfun, qep, omega_real = mfp_system_at(model, aero, density)(vel)
    mask = np.zeros(2 * n, bool)
    mask[rig] = mask[n + rig] = True
    for i in el:
        if res[i].is_real:
            mask[i] = mask[n + i] = True
    try:
        full = fill_real_roots(
            sysfun, [res[i] for i in el], 2 * n, omega_real, "rigid-body roots", tol, qep, branch_states=mask
        )
    except ValueError:
        return res  # keep the tracked roots when the set cannot be completed
    cands = [r for r in full if not any(r is res[i] for i in el) and r.vector is not None]
    if len(cands) < rig.size:
        return res
    score = np.zeros((rig.size, len(cands)))
    for c, r in enumerate(cands):
        share = np.abs(r.vector[:n]) ** 2 + np.abs(r.vector[n:]) ** 2
        share = share / max(share.sum(), np.finfo(float).tiny)
        score[:, c] = share[rig] + (0.0 if r.is_real else 1.0)
    rows, cols = linear_sum_assignment(-score)
    out = list(res)
    for a, c in zip(rows, cols, strict=True):
        out[rig[a]] = cands[c]
    return out


G_NOISE = 1e-7
"""Damping values with |g| below this are numerical noise, not a sign (e.g. the in-plane
modes of a planar doublet-lattice model, whose g is about 1e-15 at every speed)."""


def find_crossings(
    result: FlutterResult,
    real: np.ndarray,
    rigid: np.ndarray | None = None,
    lowest_elastic_hz: float = 0.0,
) -> list[Crossing]:
    """Velocities where a mode's damping g goes from stable (< -G_NOISE) to unstable (> G_NOISE).

    An oscillatory root below ``RIGID_BODY_FLOOR * lowest_elastic_hz`` at both bracketing
    speeds is a rigid-body root too. Crossings of rigid-body roots have kind 'rigid-body',
    never 'flutter' (docs/method.md §15).

    Parameters
    ----------
    result : FlutterResult
        The sweep (its velocities, damping_g and frequency_hz).
    real : numpy.ndarray of bool, shape (n_velocities, n_modes)
        Which roots are real.
    rigid : numpy.ndarray of bool, shape (n_modes,), optional
        The rigid-body modes (:func:`rigid_body_modes`); default none.
    lowest_elastic_hz : float
        Lowest elastic in-vacuo frequency (Hz).

    Returns
    -------
    list of Crossing
        Per mode in model order, each crossing, velocity and frequency interpolated linearly
        in g between the bracketing points.
    """
    out = []
    v, g, f = result.velocities, result.damping_g, result.frequency_hz
    if rigid is None:
        rigid = np.zeros(g.shape[1], bool)
    floor = RIGID_BODY_FLOOR * lowest_elastic_hz
    for i in range(g.shape[1]):
        last_stable = None
        for a in range(v.size):
            if g[a, i] < -G_NOISE:
                last_stable = a
            elif g[a, i] > G_NOISE and last_stable is not None:
                a0 = last_stable
                # interpolate between the last stable point and the first unstable one
                t = -g[a0, i] / (g[a, i] - g[a0, i])
                vel = v[a0] + t * (v[a] - v[a0])
                is_real = bool(real[a, i] or real[a0, i])
                fr = 0.0 if is_real else f[a0, i] + t * (f[a, i] - f[a0, i])
                if rigid[i] or (not is_real and max(f[a0, i], f[a, i]) < floor):
                    kind = "rigid-body"
                else:
                    kind = "divergence" if is_real else "flutter"
                out.append(Crossing(i + 1, float(vel), float(fr), kind))
                last_stable = None
    return out
