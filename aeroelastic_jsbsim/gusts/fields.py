"""Gust fields: the one gust-field interface, CS-25.341 gusts, MIL-F-8785C turbulence.

Every gust source of the package is a *field frozen in space* along the flight path
(Taylor's hypothesis), w(x) with x in ft, and every consumer (the coupled loop's feed,
:mod:`~aeroelastic_jsbsim.gusts.feed`; the linear ``gust`` command and its exact reference,
:mod:`~aeroelastic_jsbsim.gusts.response`; ``gust-loads``; the report) takes it through one
interface, :class:`GustField`: ``derivatives(x_ft) -> (w, dw/dx, d2w/dx2)``. The fields:
:class:`OneMinusCosineField` (the CS-25 discrete gust; the one place its shape is written),
:class:`SampledField` (a frozen record with spectral derivatives, e.g. von Karman turbulence)
and :class:`SumField`.

Pure functions, US units (ft, ft/s, s, Hz), as CS-25 states them. The formulas are those of
docs/method.md §11: the 1-cosine profile, the design gust velocity U_ds with its reference
velocity U_ref falling with altitude and the flight profile alleviation factor F_g, the von
Karman vertical-gust spectrum with L = 2500 ft, the turbulence intensity U_sigma of
CS-25.341(b), and the RMS intensity of a turbulence severity (MIL-F-8785C Fig. 7,
:func:`severity_sigma_fps`; its von Karman form, L = 2500 ft above 2000 ft, §3.7.2.1).
Continuous turbulence is synthesised by inverse FFT with exact spectral amplitudes and random
phases, so that every gust zone of the aircraft reads the same field at its own position
(delay by distance flown). A rational (state-space) von Karman filter is avoided on purpose:
its fits hold only to omega L / V of about 20-30, below the frequencies of the wing modes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from aeroelastic_jsbsim.errors import InputError


class GustField(Protocol):
    """A gust field frozen along the flight path: what every gust consumer takes.

    ``derivatives(x_ft)`` returns (w, dw/dx, d2w/dx2) at field positions ``x_ft`` (ft): the
    gust velocity (ft/s TAS; + up for a vertical field, + to starboard for a lateral one) and
    its first two derivatives along x (1/s, 1/(ft s)); zero outside the field.
    """

    def derivatives(self, x_ft: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The gust and its first two x-derivatives at field positions ``x_ft``.

        Parameters
        ----------
        x_ft : numpy.ndarray, shape (n,)
            Field positions (ft): distance flown past field position 0, less the distance of
            the point aft of the gust reference point.

        Returns
        -------
        w, dw_dx, d2w_dx2 : numpy.ndarray, shape (n,)
            Gust velocity (ft/s TAS), its slope (1/s) and curvature (1/(ft s)); zero outside
            the field. docs/method.md §11.

        Examples
        --------
        Every field of this module has it, e.g. :class:`OneMinusCosineField`:

        >>> w, dw, ddw = OneMinusCosineField(100.0, 10.0).derivatives(np.array([100.0]))
        >>> float(w[0]), abs(float(dw[0])) < 1e-12
        (10.0, True)
        """
        ...


VON_KARMAN_SCALE_FT = 2500.0
"""CS-25 Appendix G / 25.341(b) scale of turbulence L (ft)."""

_VK_A = 1.339
"""The von Karman constant a of Phi(Omega) ~ (1 + (8/3)(a L Omega)^2)/(1 + (a L Omega)^2)^(11/6)."""

# CS-25.341(a)(5)(i): U_ref (ft/s EAS) at V_C against altitude (ft), linear between.
_UREF_ALT_FT = np.array([0.0, 15000.0, 60000.0])
_UREF_EAS_FPS = np.array([56.0, 44.0, 20.86])

# CS-25.341(b)(3): U_sigma,ref (ft/s TAS) against altitude (ft), constant above 24,000 ft.
_USIGMA_ALT_FT = np.array([0.0, 24000.0, 60000.0])
_USIGMA_TAS_FPS = np.array([90.0, 79.0, 79.0])


# MIL-F-8785C Fig. 7 (p. 49): RMS turbulence intensity sigma_u = sigma_v = sigma_w (ft/s TAS)
# of the medium/high-altitude model against altitude (ft), one row per probability of
# exceedance, severity 1..7 = 2e-1, 1e-1, 1e-2 (light), 1e-3 (moderate), 1e-4, 1e-5 (severe),
# 1e-6; the table JSBSim's Milspec turbulence reads (atmosphere/turbulence/milspec/severity).
_MILSPEC_ALT_FT = np.array(
    [500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0]
)
_MILSPEC_SIGMA_FPS = np.array(
    [
        [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
        [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
        [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
        [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
        [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
    ]
)

MILSPEC_MIN_ALTITUDE_FT = 2000.0
"""Lowest altitude (ft) of MIL-F-8785C's medium/high-altitude turbulence model (§3.7.2.1):
below it the intensity depends on the wind at 20 ft and the scales on the height."""

MILSPEC_VON_KARMAN_SCALE_FT = 2500.0
"""MIL-F-8785C §3.7.2.1, medium/high altitude, von Karman form: L_u = L_v = L_w = 2500 ft."""


def severity_sigma_fps(severity: int, altitude_ft: float) -> float:
    """RMS turbulence intensity (ft/s TAS) of a severity 1-7 at an altitude, MIL-F-8785C Fig. 7.

    The severity is the curve index of MIL-F-8785C Fig. 7 (probability of exceedance 2e-1,
    1e-1, 1e-2 light, 1e-3 moderate, 1e-4, 1e-5 severe, 1e-6), the meaning JSBSim gives
    ``atmosphere/turbulence/milspec/severity``; linear in altitude between the figure's
    points (as JSBSim's table). docs/method.md §11.

    Parameters
    ----------
    severity : int
        1 to 7.
    altitude_ft : float
        Altitude (ft), at least :data:`MILSPEC_MIN_ALTITUDE_FT` (the medium/high-altitude model).

    Returns
    -------
    float
        sigma_w (= sigma_u = sigma_v), ft/s TAS; 0 where the curve is 0 (light curves high up).

    Raises
    ------
    GustInputError
        A severity that is not an integer 1 to 7, or an altitude outside 2,000-80,000 ft.

    Examples
    --------
    >>> round(severity_sigma_fps(4, 20000.0), 6)
    7.3
    """
    if isinstance(severity, bool) or int(severity) != severity or not 1 <= int(severity) <= 7:
        raise GustInputError(f"turbulence severity must be an integer 1 to 7, got {severity!r}")
    h = _check("altitude_ft", altitude_ft, MILSPEC_MIN_ALTITUDE_FT, float(_MILSPEC_ALT_FT[-1]))
    return float(np.interp(h, _MILSPEC_ALT_FT, _MILSPEC_SIGMA_FPS[int(severity) - 1]))


class GustInputError(InputError):
    """A gust or turbulence parameter out of its range (the message names it)."""


def _check(name: str, value: float, low: float | None = None, high: float | None = None) -> float:
    v = float(value)
    if not np.isfinite(v):
        raise GustInputError(f"{name} must be finite, got {value!r}")
    if low is not None and v < low:
        raise GustInputError(f"{name} must be >= {low:g}, got {v:g}")
    if high is not None and v > high:
        raise GustInputError(f"{name} must be <= {high:g}, got {v:g}")
    return v


def reference_gust_velocity_eas_fps(altitude_ft: float) -> float:
    """U_ref of CS-25.341(a)(5)(i) at V_C, ft/s EAS (docs/method.md §11).

    Parameters
    ----------
    altitude_ft : float
        Pressure altitude, 0 to 60,000 ft.

    Returns
    -------
    float
        56 ft/s at sea level, 44 ft/s at 15,000 ft, 20.86 ft/s at 60,000 ft, linear between.

    Raises
    ------
    GustInputError
        An altitude outside 0-60,000 ft or not finite.

    Examples
    --------
    >>> round(reference_gust_velocity_eas_fps(7500.0), 6)
    50.0
    """
    h = _check("altitude_ft", altitude_ft, 0.0, 60000.0)
    return float(np.interp(h, _UREF_ALT_FT, _UREF_EAS_FPS))


def flight_profile_alleviation(
    mtow_lb: float, mlw_lb: float, mzfw_lb: float, zmo_ft: float, altitude_ft: float
) -> float:
    """Flight profile alleviation factor F_g of CS-25.341(a)(6) (docs/method.md §11).

    F_g = (F_gz + F_gm) / 2 at sea level, with F_gz = 1 - Z_mo / 250,000 ft and
    F_gm = sqrt(R2 tan(pi R1 / 4)), R1 = MLW / MTOW, R2 = MZFW / MTOW; it rises linearly to 1
    at Z_mo (the maximum operating altitude) and stays 1 above.

    Parameters
    ----------
    mtow_lb, mlw_lb, mzfw_lb : float
        Maximum take-off, landing and zero-fuel weights (lb); MLW and MZFW not above MTOW.
    zmo_ft : float
        Maximum operating altitude (ft).
    altitude_ft : float
        Altitude of the case (ft).

    Returns
    -------
    float
        F_g, between the sea-level value and 1.

    Raises
    ------
    GustInputError
        A weight or altitude out of range (MLW or MZFW above MTOW, a non-positive MTOW or Z_mo,
        a negative altitude, a value that is not finite).

    Examples
    --------
    >>> f = flight_profile_alleviation(174200, 146300, 138300, 41000, 0.0)
    >>> 0.5 < f < 1.0
    True
    """
    mtow = _check("mtow_lb", mtow_lb, 1e-9)
    r1 = _check("mlw_lb", mlw_lb, 0.0, mtow) / mtow
    r2 = _check("mzfw_lb", mzfw_lb, 0.0, mtow) / mtow
    zmo = _check("zmo_ft", zmo_ft, 1e-9)
    h = _check("altitude_ft", altitude_ft, 0.0)
    f_gz = 1.0 - zmo / 250000.0
    f_gm = np.sqrt(r2 * np.tan(np.pi * r1 / 4.0))
    f_sl = 0.5 * (f_gz + f_gm)
    return float(f_sl + (1.0 - f_sl) * min(h / zmo, 1.0))


def design_gust_velocity_eas_fps(
    gradient_ft: float, altitude_ft: float, alleviation: float, at_vd: bool = False
) -> float:
    """Design gust velocity U_ds = U_ref F_g (H / 350)^(1/6), ft/s EAS (CS-25.341(a)(5)).

    Parameters
    ----------
    gradient_ft : float
        Gust gradient H, 30 to 350 ft (the distance to peak velocity).
    altitude_ft : float
        Altitude (ft), for U_ref.
    alleviation : float
        F_g (:func:`flight_profile_alleviation`), in (0, 1].
    at_vd : bool
        True at V_D, where U_ref is halved.

    Returns
    -------
    float
        U_ds in ft/s EAS. Multiply by sqrt(rho0 / rho) for the true gust velocity.

    Raises
    ------
    GustInputError
        H outside 30-350 ft, F_g outside (0, 1], or an altitude outside 0-60,000 ft.

    Examples
    --------
    >>> round(design_gust_velocity_eas_fps(350.0, 0.0, 1.0), 6)
    56.0
    """
    h_g = _check("gradient_ft", gradient_ft, 30.0, 350.0)
    fg = _check("alleviation", alleviation, 1e-9, 1.0)
    u_ref = reference_gust_velocity_eas_fps(altitude_ft) * (0.5 if at_vd else 1.0)
    return float(u_ref * fg * (h_g / 350.0) ** (1.0 / 6.0))


def one_minus_cosine(distance_ft: np.ndarray, gradient_ft: float, amplitude: float) -> np.ndarray:
    """The discrete gust U(s) = (U_ds / 2)(1 - cos(pi s / H)) for 0 <= s <= 2H, else 0.

    The values of :class:`OneMinusCosineField` (the one place the shape is written) with its
    front at s = 0.

    Parameters
    ----------
    distance_ft : array_like, shape (n,)
        Distance s into the gust (ft); negative before the gust front.
    gradient_ft : float
        H (ft), > 0.
    amplitude : float
        U_ds, in whatever velocity unit the caller uses.

    Returns
    -------
    ndarray, shape (n,)
        Gust velocity, the unit of ``amplitude``.

    Examples
    --------
    >>> one_minus_cosine([-1.0, 0.0, 100.0, 200.0], 100.0, 10.0).round(12).tolist()
    [0.0, 0.0, 10.0, 0.0]
    """
    return OneMinusCosineField(gradient_ft, amplitude).derivatives(distance_ft)[0]


def von_karman_psd(
    frequency_hz: np.ndarray, sigma: float, airspeed_fps: float, scale_ft: float = VON_KARMAN_SCALE_FT
) -> np.ndarray:
    """One-sided von Karman PSD of the vertical (or lateral) gust, per Hz (docs/method.md §11).

    G(f) = 2 tau sigma^2 (1 + (8/3)(1.339 2 pi f tau)^2) / (1 + (1.339 2 pi f tau)^2)^(11/6),
    tau = L / V; its integral over f from 0 to infinity is sigma^2.

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies (Hz), >= 0.
    sigma : float
        RMS gust velocity (any velocity unit; G has that unit squared per Hz).
    airspeed_fps : float
        True airspeed V (ft/s), > 0.
    scale_ft : float
        Scale of turbulence L (ft), 2500 ft by default.

    Returns
    -------
    ndarray
        G(f), (velocity unit)^2 / Hz.

    Raises
    ------
    GustInputError
        A non-positive airspeed or scale.

    Examples
    --------
    >>> g0 = von_karman_psd(0.0, 1.0, 500.0)
    >>> float(g0) == 2 * 2500.0 / 500.0
    True
    """
    v = _check("airspeed_fps", airspeed_fps, 1e-9)
    length = _check("scale_ft", scale_ft, 1e-9)
    tau = length / v
    x = (_VK_A * 2.0 * np.pi * np.asarray(frequency_hz, float) * tau) ** 2
    return 2.0 * tau * sigma**2 * (1.0 + (8.0 / 3.0) * x) / (1.0 + x) ** (11.0 / 6.0)


def turbulence_intensity_tas_fps(altitude_ft: float, alleviation: float, at_vd: bool = False) -> float:
    """U_sigma = U_sigma,ref F_g of CS-25.341(b)(3), ft/s TAS (a design multiplier, not an RMS).

    Parameters
    ----------
    altitude_ft : float
        Altitude, 0 to 60,000 ft: 90 ft/s at sea level, 79 ft/s at 24,000 ft, constant above.
    alleviation : float
        F_g.
    at_vd : bool
        Halved at V_D.

    Returns
    -------
    float
        U_sigma (ft/s TAS).

    Raises
    ------
    GustInputError
        An altitude outside 0-60,000 ft, or F_g outside (0, 1].

    Examples
    --------
    >>> turbulence_intensity_tas_fps(30000.0, 1.0)
    79.0
    """
    h = _check("altitude_ft", altitude_ft, 0.0, 60000.0)
    fg = _check("alleviation", alleviation, 1e-9, 1.0)
    return float(np.interp(h, _USIGMA_ALT_FT, _USIGMA_TAS_FPS) * fg * (0.5 if at_vd else 1.0))


@dataclass(frozen=True)
class FrozenField:
    """A gust velocity field frozen in space, w(x), sampled uniformly along the flight path.

    Attributes
    ----------
    x_ft : ndarray, shape (n,)
        Distance along the flight path from the start of the record (ft), uniform steps.
    velocity : ndarray, shape (n,)
        Gust velocity at each x (the unit of the sigma it was made with).
    """

    x_ft: np.ndarray
    velocity: np.ndarray

    def at(self, x_ft: np.ndarray) -> np.ndarray:
        """Gust velocity at distances ``x_ft`` (linear interpolation; zero outside the record).

        Parameters
        ----------
        x_ft : numpy.ndarray
            Distances along the flight path from the start of the record (ft).

        Returns
        -------
        numpy.ndarray
            Gust velocity at each distance (the unit of the record).

        Examples
        --------
        >>> rec = FrozenField(np.array([0.0, 10.0, 20.0]), np.array([0.0, 1.0, 0.0]))
        >>> rec.at(np.array([5.0, 10.0, 30.0])).tolist()
        [0.5, 1.0, 0.0]
        """
        return np.interp(np.asarray(x_ft, float), self.x_ft, self.velocity, left=0.0, right=0.0)

    def time_history(self, time_s: np.ndarray, airspeed_fps: float, delay_ft: float = 0.0) -> np.ndarray:
        """What a point ``delay_ft`` behind the reference meets at ``time_s``, flying at V.

        The reference point is at x = V t; a point delay_ft aft of it is at V t - delay_ft.

        Parameters
        ----------
        time_s : numpy.ndarray
            Times (s) from the start of the record.
        airspeed_fps : float
            True airspeed V (ft/s).
        delay_ft : float
            Distance of the point aft of the reference point (ft).

        Returns
        -------
        numpy.ndarray
            Gust velocity at each time (the unit of the record).

        Examples
        --------
        A point 10 ft aft of the reference meets the peak at x = 10 ft 0.1 s later, at 200 ft/s:

        >>> rec = FrozenField(np.array([0.0, 10.0, 20.0]), np.array([0.0, 1.0, 0.0]))
        >>> rec.time_history(np.array([0.05, 0.1]), 200.0).tolist()
        [1.0, 0.0]
        >>> rec.time_history(np.array([0.05, 0.1]), 200.0, delay_ft=10.0).tolist()
        [0.0, 1.0]
        """
        return self.at(airspeed_fps * np.asarray(time_s, float) - delay_ft)


def synthesize_von_karman(
    length_ft: float,
    dx_ft: float,
    sigma: float,
    seed: int,
    scale_ft: float = VON_KARMAN_SCALE_FT,
) -> FrozenField:
    """A frozen von Karman gust field by inverse FFT with exact amplitudes, random phases.

    The spatial spectrum is the temporal one of :func:`von_karman_psd` at any airspeed (it
    depends on f / V only): line j at spatial frequency nu_j = j / length (cycles per ft)
    gets amplitude sqrt(2 G_x(nu_j) d_nu), G_x(nu) = V G(nu V), and a phase uniform in
    [0, 2 pi) from ``numpy.random.default_rng(seed)``; the mean (j = 0) is zero. The record is
    periodic over its length; its variance is sigma^2 less the part of the spectrum below
    1 / length and above the Nyquist line 1 / (2 dx).

    Parameters
    ----------
    length_ft : float
        Record length (ft), > 10 dx. Make it several times the scale L for a faithful
        low-frequency end.
    dx_ft : float
        Sample spacing (ft), > 0: V / dx is the highest sampled frequency times two.
    sigma : float
        RMS of the von Karman process (velocity unit of the result), >= 0.
    seed : int
        Random seed; the same seed gives the same field.
    scale_ft : float
        L (ft), 2500 ft by default.

    Returns
    -------
    FrozenField

    Raises
    ------
    GustInputError
        A non-positive spacing, a record shorter than 10 spacings, or a negative sigma.

    Examples
    --------
    >>> f = synthesize_von_karman(50000.0, 5.0, 1.0, seed=7)
    >>> f.x_ft.shape == f.velocity.shape
    True
    """
    dx = _check("dx_ft", dx_ft, 1e-9)
    total = _check("length_ft", length_ft, 10.0 * dx)
    s = _check("sigma", sigma, 0.0)
    n = int(round(total / dx))
    nu = np.fft.rfftfreq(n, d=dx)  # cycles per ft
    dnu = 1.0 / (n * dx)
    # G_x(nu) per (cycle/ft) = V G(f = nu V): evaluate at V = 1 ft/s, f = nu.
    g_x = von_karman_psd(nu, s, 1.0, scale_ft)
    amp = np.sqrt(2.0 * g_x * dnu)
    amp[0] = 0.0
    if n % 2 == 0:
        amp[-1] = 0.0  # the Nyquist line has no phase freedom
    phase = np.random.default_rng(int(seed)).uniform(0.0, 2.0 * np.pi, nu.size)
    # x(t) = sum_j amp_j cos(2 pi nu_j x + phase_j)  <=>  irfft of (n/2) amp e^{i phase}
    spec = 0.5 * n * amp * np.exp(1j * phase)
    w = np.fft.irfft(spec, n)
    return FrozenField(x_ft=np.arange(n) * dx, velocity=w)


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
        """The 1-cosine gust and its first two x-derivatives (docs/method.md §11).

        Parameters
        ----------
        x_ft : array_like of float, shape (n,)
            Field positions (ft).

        Returns
        -------
        w, dw_dx, d2w_dx2 : numpy.ndarray, shape (n,)
            Gust velocity (ft/s TAS), its slope (1/s) and curvature (1/(ft s)); zero outside
            [``front_ft``, ``front_ft`` + 2 H].

        Raises
        ------
        GustInputError
            A gradient H that is not finite and positive.

        Examples
        --------
        >>> w, dw, ddw = OneMinusCosineField(100.0, 20.0).derivatives(np.array([50.0, 100.0, 250.0]))
        >>> w.round(12).tolist(), dw.round(12).tolist()
        ([10.0, 20.0, 0.0], [0.314159265359, 0.0, 0.0])
        """
        s = np.asarray(x_ft, float) - self.front_ft
        h = _check("gradient_ft", self.gradient_ft, 1e-9)
        a = float(self.amplitude_fps)
        inside = (s >= 0.0) & (s <= 2.0 * h)
        k = np.pi / h
        w = np.where(inside, 0.5 * a * (1.0 - np.cos(k * s)), 0.0)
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
        """Derivatives of a periodic record (:func:`synthesize_von_karman`) by FFT.

        Exact at the samples for the trigonometric series the synthesis sums.

        Parameters
        ----------
        field : FrozenField
            A periodic record on a uniform grid.
        max_cycles_per_ft : float, optional
            Spatial frequency (cycles/ft) above which the record's lines are removed (values
            and derivatives alike): f_max / U for a band limit f_max (Hz) at airspeed U,
            e.g. the frame's Nyquist frequency, so that the frames do not alias the field.

        Returns
        -------
        SampledField
            The record (band-limited when ``max_cycles_per_ft`` is given) with its slope
            (1/s) and curvature (1/(ft s)) on the record's grid.

        Raises
        ------
        GustInputError
            Fewer than 4 samples, or ``x_ft`` and ``velocity`` of different shapes.

        Examples
        --------
        >>> x = np.arange(64) * 10.0
        >>> rec = FrozenField(x, np.sin(2 * np.pi * x / 640.0))
        >>> f = SampledField.from_frozen(rec)
        >>> bool(np.allclose(f.slope, 2 * np.pi / 640.0 * np.cos(2 * np.pi * x / 640.0)))
        True
        """
        x = np.asarray(field.x_ft, float)
        w = np.asarray(field.velocity, float)
        n = w.size
        if n < 4 or x.shape != w.shape:
            raise GustInputError(f"a frozen field needs at least 4 samples with x_ft matching, got {n}")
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
        """The record and its x-derivatives at ``x_ft``, interpolated linearly between samples.

        Parameters
        ----------
        x_ft : array_like of float, shape (n,)
            Field positions (ft).

        Returns
        -------
        w, dw_dx, d2w_dx2 : numpy.ndarray, shape (n,)
            Gust velocity (ft/s TAS), slope (1/s), curvature (1/(ft s)); zero outside the record.

        Examples
        --------
        >>> f = SampledField(np.array([0.0, 10.0]), np.array([0.0, 2.0]), np.zeros(2), np.zeros(2))
        >>> f.derivatives(np.array([5.0, 20.0]))[0].tolist()
        [1.0, 0.0]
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
        """The sum of the parts' gusts and x-derivatives at ``x_ft``.

        Parameters
        ----------
        x_ft : array_like of float, shape (n,)
            Field positions (ft).

        Returns
        -------
        w, dw_dx, d2w_dx2 : numpy.ndarray, shape (n,)
            Gust velocity (ft/s TAS), slope (1/s), curvature (1/(ft s)), summed over the parts.

        Examples
        --------
        >>> f = SumField((OneMinusCosineField(100.0, 10.0), OneMinusCosineField(50.0, 4.0)))
        >>> f.derivatives(np.array([50.0]))[0].round(12).tolist()
        [9.0]
        """
        out = [np.zeros(np.shape(x_ft)) for _ in range(3)]
        for p in self.parts:
            for acc, v in zip(out, p.derivatives(x_ft), strict=True):
                acc += v
        return out[0], out[1], out[2]


def field_extent_ft(field) -> float:
    """The field position (ft) beyond which a field is zero.

    The 1-cosine gust's end, a record's last sample, the largest of a sum's parts: how long a
    run must last to fly through the field when no duration is given.

    Parameters
    ----------
    field : OneMinusCosineField or SampledField or SumField
        A gust field.

    Returns
    -------
    float
        The largest field position (ft) with a non-zero gust.

    Raises
    ------
    GustInputError
        A field of another type, whose extent is not known.

    Examples
    --------
    >>> field_extent_ft(SumField((OneMinusCosineField(100.0, 10.0, front_ft=50.0),)))
    250.0
    """
    if isinstance(field, OneMinusCosineField):
        return float(field.front_ft + 2.0 * field.gradient_ft)
    if isinstance(field, SampledField):
        return float(np.asarray(field.x_ft)[-1])
    if isinstance(field, SumField):
        return max((field_extent_ft(p) for p in field.parts), default=0.0)
    raise GustInputError(f"the extent of a {type(field).__name__} is not known: give duration_s")


@dataclass(frozen=True)
class GustSpec:
    """The gusts of a run as the user gives them: one object, turned into fields by :meth:`fields`.

    Attributes
    ----------
    amplitude_fps : float
        1-cosine gust amplitude U_ds (ft/s TAS, + up or + to starboard; 0: none).
    gradient_ft : float
        Its gradient H (ft).
    start_s : float
        Time (s) its front reaches the gust reference point.
    lateral : bool
        The 1-cosine gust is lateral (else vertical).
    turbulence_severity : int
        Von Karman turbulence of the MIL-F-8785C Fig. 7 intensity of this severity 1-7 at the
        run's altitude (:func:`severity_sigma_fps`; 0: none).
    von_karman_sigma_fps : float
        Von Karman turbulence of this RMS (ft/s TAS; 0: none; not with a severity).
    seed : int
        The turbulence record's random seed.
    max_hz : float, optional
        Band limit of the turbulence (Hz; default: the caller's).

    Examples
    --------
    >>> spec = GustSpec(amplitude_fps=10.0, gradient_ft=100.0, start_s=1.0)
    >>> f, notes = spec.fields(600.0, 0.0, 5.0, 1.0, 20000.0, 30.0)
    >>> float(f["w"].derivatives(np.array([700.0]))[0][0])
    10.0
    """

    amplitude_fps: float = 0.0
    gradient_ft: float = 350.0
    start_s: float = 1.0
    lateral: bool = False
    turbulence_severity: int = 0
    von_karman_sigma_fps: float = 0.0
    seed: int = 1
    max_hz: float | None = None

    def __post_init__(self):
        if self.turbulence_severity and self.von_karman_sigma_fps > 0.0:
            raise GustInputError(
                "turbulence (a MIL-F-8785C severity) and von_karman_sigma_fps are both turbulence: give one"
            )

    def fields(
        self,
        airspeed_fps: float,
        now_s: float,
        duration_s: float,
        dx_ft: float,
        altitude_ft: float,
        band_limit_hz: float,
    ) -> tuple[dict, list[str]]:
        """The fields (:class:`GustField` by axis 'w' / 'v', ft and ft/s TAS) and notes.

        Field x = 0 at the gust reference point at ``now_s``; the notes say what was
        synthesised.

        Parameters
        ----------
        airspeed_fps : float
            True airspeed U (ft/s) the field is flown through.
        now_s : float
            Time (s) of field position 0 at the reference point.
        duration_s : float
            The run's end (s): the turbulence record covers U (duration_s + 2 s) and 4 scales
            more (the rearmost gust zone of a transport is well within them).
        dx_ft : float
            The turbulence record's sample spacing (ft).
        altitude_ft : float
            Altitude (ft), for the severity's intensity.
        band_limit_hz : float
            Default band limit of the turbulence (Hz), when ``max_hz`` is None.

        Returns
        -------
        (dict, list of str)

        Raises
        ------
        GustInputError
            A non-positive airspeed, or a turbulence severity out of range at ``altitude_ft``.

        Examples
        --------
        Moderate turbulence (severity 4) at 20,000 ft with a 1-cosine gust on the same axis:

        >>> spec = GustSpec(amplitude_fps=20.0, gradient_ft=200.0, start_s=1.0, turbulence_severity=4)
        >>> f, notes = spec.fields(700.0, 0.0, 5.0, 2.0, 20000.0, 30.0)
        >>> sorted(f), type(f["w"]).__name__, len(notes)
        (['w'], 'SumField', 1)
        """
        u = _check("airspeed_fps", airspeed_fps, 1e-9)
        out: dict[str, list] = {}
        notes: list[str] = []
        if self.amplitude_fps != 0.0:
            front = u * max(self.start_s - now_s, 0.0)
            axis = "v" if self.lateral else "w"
            out.setdefault(axis, []).append(OneMinusCosineField(self.gradient_ft, self.amplitude_fps, front))
        sigma = self.von_karman_sigma_fps
        if self.turbulence_severity:
            sigma = severity_sigma_fps(self.turbulence_severity, altitude_ft)
            notes.append(
                f"turbulence severity {self.turbulence_severity}: von Karman (L = 2500 ft), sigma_w "
                f"{sigma:.3g} ft/s at {altitude_ft:g} ft (MIL-F-8785C Fig. 7), vertical, seed {self.seed}"
            )
        if sigma > 0.0:
            scale = MILSPEC_VON_KARMAN_SCALE_FT
            length = u * (duration_s + 2.0) + 4.0 * scale
            rec = synthesize_von_karman(length, dx_ft, sigma, self.seed, scale)
            f_max = self.max_hz or band_limit_hz
            out.setdefault("w", []).append(SampledField.from_frozen(rec, f_max / u))
        return {k: v[0] if len(v) == 1 else SumField(tuple(v)) for k, v in out.items()}, notes
