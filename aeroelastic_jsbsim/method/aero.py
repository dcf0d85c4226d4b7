"""Aerodynamic approximation: GAF interpolation in k and the first-order fit (docs/method.md §2).

At a frequency omega the tabulated GAF Q(k) are replaced by the first-order approximation
of the paper's Eq. 5,

    F = alpha e + beta e_dot,   alpha = Re Q(k),   beta = Im Q(k) / omega,   k = omega b / U,

exact for harmonic motion at omega. As omega -> 0, beta -> (b/U) dIm Q/dk at k = 0; the
limit is taken from the data through the low-k expansion

    Re Q(k) ~ R0 + R2 k^2,     Im Q(k) ~ I1 k + I3 k^3,

fitted exactly through the two smallest tabulated k (docs/method.md §2: never divide by a
zero frequency). The same expansion is used below the smallest tabulated k, so that the
approximation is continuous down to omega = 0.

Above the largest tabulated k the table is extrapolated linearly from its last two points, as
Nastran does (the policy of docs/method.md §2); the solvers warn with
:class:`ExtrapolationWarning`, naming the mode, when a converged root lies there.

:meth:`GafTable.first_order` is the one place where alpha, beta are formed, the omega -> 0
switch included; the MFP, body-axis and input matrices all take theirs from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.model.modal import ModalModel

INTERPOLATION_METHODS = ("linear", "smooth")


class ExtrapolationWarning(UserWarning):
    """A converged root lies above the largest tabulated reduced frequency (linear extrapolation)."""


def real_root_omega(model: ModalModel, velocity: float) -> float:
    """Fit frequency of real roots (rad/s).

    0 (the k -> 0 limit) or ``model.real_root_k * U / b`` (docs/method.md §2, §5). It changes
    the real roots only: oscillatory roots are fitted at their own frequency.

    Parameters
    ----------
    model : ModalModel
        The model (its ``real_root_k`` and reference semi-chord ``ref_length``, m or ft).
    velocity : float
        True airspeed U (the model's units, m/s or ft/s).

    Returns
    -------
    float
        The fit frequency of real roots (rad/s).

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> real_root_omega(typical_section(), 60.0)
    0.0
    """
    return 0.0 if model.real_root_k is None else model.real_root_k * velocity / model.ref_length


@dataclass(frozen=True)
class LowK:
    """Low-k expansion coefficients of a GAF table (arrays shaped like one Q(k)).

    Re Q = R0 + R2 k^2 and Im Q = I1 k + I3 k^3 below the smallest tabulated k
    (docs/method.md §2).

    Attributes
    ----------
    R0, R2, I1, I3 : numpy.ndarray, shape of one table entry
        The coefficients, per unit dynamic pressure.
    """

    R0: np.ndarray
    R2: np.ndarray
    I1: np.ndarray
    I3: np.ndarray


class GafTable:
    """Interpolation of a tabulated complex array over reduced frequency.

    Below the smallest tabulated k the low-k expansion is used, above the largest the table is
    extrapolated linearly (docs/method.md §2).

    Parameters
    ----------
    k : array_like, shape (nk,)
        Increasing reduced frequencies.
    table : array_like, shape (nk, ...)
        Complex values (motion, control or gust GAF).
    method : {"linear", "smooth"}
        "linear" (Nastran's default, FLUTTER IMETH=L) or "smooth" (cubic spline in k,
        not-a-knot, on the real and imaginary parts).
    name : str
        Used in error messages.

    Examples
    --------
    >>> import numpy as np
    >>> tab = GafTable([0.25, 0.5, 1.0], np.array([1 + 1j, 2 + 0j, 4 - 2j]))
    >>> complex(tab(0.75))
    (3-1j)
    """

    def __init__(self, k: np.ndarray, table: np.ndarray, method: str = "linear", name: str = "gaf"):
        if method not in INTERPOLATION_METHODS:
            raise ValueError(f"interpolation method must be one of {INTERPOLATION_METHODS}, got {method!r}")
        self.k = np.asarray(k, float)
        self.table = np.asarray(table, complex)
        self.method = method
        self.name = name
        self.shape = self.table.shape[1:]
        self._spline = (
            CubicSpline(self.k, self.table, axis=0) if method == "smooth" and self.k.size > 2 else None
        )
        self.lowk = _low_k_fit(self.k, self.table)

    def __call__(self, kr) -> np.ndarray:
        """Q at reduced frequency ``kr``.

        Parameters
        ----------
        kr : float or array_like, shape (m,)
            Reduced frequencies omega b / U.

        Returns
        -------
        numpy.ndarray of complex, shape ``kr.shape + table shape``
            The interpolated (or low-k / extrapolated) values.
        """
        kr = np.asarray(kr, float)
        scalar = kr.ndim == 0
        kv = np.atleast_1d(kr)
        out = np.empty(kv.shape + self.shape, complex)
        k, t = self.k, self.table
        low = kv < k[0]
        high = kv > k[-1]
        mid = ~(low | high)
        if np.any(mid):
            if self._spline is not None:
                out[mid] = self._spline(kv[mid])
            else:
                j = np.clip(np.searchsorted(k, kv[mid], side="right"), 1, k.size - 1)
                w = ((kv[mid] - k[j - 1]) / (k[j] - k[j - 1])).reshape((-1,) + (1,) * len(self.shape))
                out[mid] = (1 - w) * t[j - 1] + w * t[j]
        if np.any(high):
            w = ((kv[high] - k[-2]) / (k[-1] - k[-2])).reshape((-1,) + (1,) * len(self.shape))
            out[high] = (1 - w) * t[-2] + w * t[-1]
        if np.any(low):
            c = self.lowk
            kl = kv[low].reshape((-1,) + (1,) * len(self.shape))
            out[low] = (c.R0 + c.R2 * kl**2) + 1j * (c.I1 * kl + c.I3 * kl**3)
        return out[0] if scalar else out

    def first_order(self, omegas, velocity: float, b: float):
        """Alpha = Re Q(k), beta = Im Q(k) / omega at each omega (rad/s, >= 0).

        k = omega b / U (docs/method.md §2, Eq. 5). omega = 0 takes the k -> 0 limit: alpha = R0,
        beta = (b/U) I1.

        Parameters
        ----------
        omegas : float or array_like, shape (m,)
            Circular frequencies (rad/s, >= 0).
        velocity : float
            True airspeed U (m/s or ft/s, the unit of ``b`` per second).
        b : float
            Reference semi-chord (m or ft).

        Returns
        -------
        alpha : numpy.ndarray, shape ``(m,) + table shape``
            Re Q (per unit dynamic pressure).
        beta : numpy.ndarray, shape ``(m,) + table shape``
            Im Q / omega (s, per unit dynamic pressure).
        """
        om = np.atleast_1d(np.asarray(omegas, float))
        alpha = np.empty(om.shape + self.shape)
        beta = np.empty(om.shape + self.shape)
        pos = om > 0
        if np.any(pos):
            q = self(om[pos] * b / velocity)
            alpha[pos] = q.real
            beta[pos] = q.imag / om[pos].reshape((-1,) + (1,) * len(self.shape))
        if not np.all(pos):
            alpha[~pos] = self.lowk.R0
            beta[~pos] = self.lowk.I1 * (b / velocity)
        return alpha, beta


def _low_k_fit(k: np.ndarray, table: np.ndarray) -> LowK:
    """Exact fit of Re Q = R0 + R2 k^2 and Im Q = I1 k + I3 k^3 through the two smallest k.

    A table that starts at k = 0 uses k[0] for R0 and the next point for the rest.
    """
    if k[0] == 0.0:
        k1, k2 = k[1], k[2] if k.size > 2 else k[1]
        q0, q1 = table[0], table[1]
        R0 = q0.real
        R2 = (q1.real - R0) / k1**2
        I1 = q1.imag / k1
        I3 = np.zeros_like(I1)
        if k.size > 2:
            q2 = table[2]
            I1, I3 = _solve_odd(k1, k2, q1.imag, q2.imag)
        return LowK(R0, R2, I1, I3)
    k1, k2 = k[0], k[1]
    q1, q2 = table[0], table[1]
    R2 = (q2.real - q1.real) / (k2**2 - k1**2)
    R0 = q1.real - R2 * k1**2
    I1, I3 = _solve_odd(k1, k2, q1.imag, q2.imag)
    return LowK(R0, R2, I1, I3)


def _solve_odd(k1, k2, y1, y2):
    """Solve y = I1 k + I3 k^3 through (k1, y1) and (k2, y2)."""
    det = k1 * k2**3 - k2 * k1**3
    I1 = (y1 * k2**3 - y2 * k1**3) / det
    I3 = (k1 * y2 - k2 * y1) / det
    return I1, I3


@dataclass(frozen=True)
class FirstOrder:
    """First-order aerodynamic approximation at one frequency (docs/method.md §2, Eq. 5).

    ``alpha`` multiplies displacements, ``beta`` rates (units: per unit dynamic pressure;
    beta in seconds). ``alpha_c``, ``beta_c`` are the control columns, ``alpha_g``, ``beta_g``
    the gust columns (gust input wg/U). ``q_lowk`` is the motion GAF's low-k expansion, which
    body axes use for their omega -> 0 limits. ``omega`` in rad/s, ``k`` reduced frequency.

    Attributes
    ----------
    omega : float
        Fit frequency (rad/s).
    k : float
        Reduced frequency omega b / U.
    alpha, beta : numpy.ndarray, shape (N, N)
        Motion columns (beta in s), per unit dynamic pressure.
    alpha_c, beta_c : numpy.ndarray, shape (N, nc)
        Control columns (per rad of surface deflection).
    alpha_g, beta_g : numpy.ndarray, shape (N, ng)
        Gust columns (per unit gust angle wg/U).
    q : numpy.ndarray of complex, shape (N, N)
        alpha + i omega beta, the motion GAF at ``k``.
    lowk : LowK
        The motion GAF's low-k expansion.
    """

    omega: float
    k: float
    alpha: np.ndarray
    beta: np.ndarray
    alpha_c: np.ndarray
    beta_c: np.ndarray
    alpha_g: np.ndarray
    beta_g: np.ndarray
    q: np.ndarray
    lowk: LowK


class Aerodynamics:
    """The model's GAF tables with one interpolation method, evaluated at (omega, U).

    Parameters
    ----------
    model : ModalModel
        The model whose motion, control and gust GAF tables are used.
    method : {"linear", "smooth"}
        Interpolation in k (see :class:`GafTable`).
    """

    def __init__(self, model: ModalModel, method: str = "linear"):
        self.model = model
        self.method = method
        self.b = float(model.ref_length)
        self.motion = GafTable(model.k, model.gaf, method, "gaf")
        self.control = GafTable(model.k, model.control_gaf, method, "control_gaf")
        self.gust = GafTable(model.k, model.gust_gaf, method, "gust_gaf")

    def first_order(self, omega: float, velocity: float) -> FirstOrder:
        """First-order fit alpha, beta of the paper's Eq. 5 at one frequency (docs/method.md §2).

        For omega = 0 the k -> 0 limit is used: alpha = R0, beta = (b/U) I1.

        Parameters
        ----------
        omega : float
            Circular frequency (rad/s, >= 0; its absolute value is used).
        velocity : float
            True airspeed U (the model's units, m/s or ft/s), > 0.

        Returns
        -------
        FirstOrder
            alpha (N, N), beta (N, N, in s), and the control (N, nc) and gust (N, ng) columns,
            per unit dynamic pressure.

        Examples
        --------
        At the fit frequency the approximation is exact: alpha + i omega beta = Q(k).

        >>> import numpy as np
        >>> from aeroelastic_jsbsim.sources.examples import typical_section
        >>> aero = Aerodynamics(typical_section())
        >>> fo = aero.first_order(20.0, 60.0)
        >>> bool(np.allclose(fo.alpha + 1j * 20.0 * fo.beta, aero.motion(fo.k)))
        True
        """
        if velocity <= 0:
            raise InputError(f"velocity must be positive, got {velocity}")
        omega = abs(float(omega))
        kr = omega * self.b / velocity
        out = [tab.first_order(omega, velocity, self.b) for tab in (self.motion, self.control, self.gust)]
        (a, bt), (ac, bc), (ag, bg) = ((x[0], y[0]) for x, y in out)
        q = a + 1j * bt * omega if omega > 0 else a + 0j
        return FirstOrder(omega, kr, a, bt, ac, bc, ag, bg, q, self.motion.lowk)

    def first_order_batch(self, omegas: np.ndarray, velocity: float):
        """Motion alpha, beta for many frequencies at once (docs/method.md §2).

        Parameters
        ----------
        omegas : array_like, shape (m,)
            Circular frequencies (rad/s, >= 0).
        velocity : float
            True airspeed U (the model's units, m/s or ft/s).

        Returns
        -------
        alpha, beta : numpy.ndarray, shape (m, N, N)
            As :meth:`GafTable.first_order` (beta in s).
        """
        return self.motion.first_order(omegas, velocity, self.b)

    def k_above_table(self, omega: float, velocity: float) -> bool:
        """Whether a frequency lies above the largest tabulated reduced frequency.

        Parameters
        ----------
        omega : float
            Circular frequency (rad/s).
        velocity : float
            True airspeed U (the model's units, m/s or ft/s).

        Returns
        -------
        bool
            True when |omega| b / U exceeds the table's largest k (linear extrapolation).
        """
        return abs(omega) * self.b / velocity > self.motion.k[-1] * (1 + 1e-12)
