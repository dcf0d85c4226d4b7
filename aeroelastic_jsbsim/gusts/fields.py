"""Certification gust inputs: CS-25.341(a) tuned discrete gusts and von Karman turbulence.

Pure functions, US units (ft, ft/s, s, Hz), as CS-25 states them. The formulas are those of
docs/method.md §11: the 1-cosine profile, the design gust velocity U_ds with its reference
velocity U_ref falling with altitude and the flight profile alleviation factor F_g, the von
Karman vertical-gust spectrum with L = 2500 ft, and the turbulence intensity U_sigma of
CS-25.341(b). Continuous turbulence is synthesised as a *frozen field* (Taylor's hypothesis):
one record of gust velocity against distance along the flight path, by inverse FFT with exact
spectral amplitudes and random phases, so that every gust zone of the aircraft can read the same
field at its own position (delay by distance flown). A rational (state-space) von Karman
filter is avoided on purpose: its fits hold only to omega L / V of about 20-30, below the
frequencies of the wing modes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


class GustInputError(ValueError):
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
    h_g = _check("gradient_ft", gradient_ft, 1e-9)
    s = np.asarray(distance_ft, float)
    inside = (s >= 0.0) & (s <= 2.0 * h_g)
    return np.where(inside, 0.5 * amplitude * (1.0 - np.cos(np.pi * s / h_g)), 0.0)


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
