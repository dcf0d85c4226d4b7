"""Theodorsen's unsteady thin-airfoil theory: the independent truth for 2-D checks.

Conventions: time factor exp(+i omega t) (Nastran's), reduced frequency k = omega b / U
with b the semi-chord. Chordwise positions are in semi-chords from mid-chord (x = -1 at the
leading edge, +1 at the trailing edge): ``a`` is the reference (elastic) axis, ``c`` the
flap hinge.

Section degrees of freedom (Theodorsen 1935; Hodges & Pierce Ch. 5):

* ``h``: plunge of the reference axis, positive DOWN (m);
* ``alpha``: pitch about the reference axis, positive NOSE UP (rad);
* ``beta``: flap rotation about the hinge, positive TRAILING EDGE DOWN (rad).

Their generalized forces are ``-L`` (L = lift, positive up), ``M_alpha`` (moment about the
reference axis, nose up) and ``M_beta`` (hinge moment, trailing edge down), per unit span.

References: T. Theodorsen, NACA Report 496 (1935); D. H. Hodges and G. A. Pierce,
*Introduction to Structural Dynamics and Aeroelasticity*, 2nd ed., Ch. 5 (L and M);
R. L. Bisplinghoff, H. Ashley and R. L. Halfman, *Aeroelasticity* (1955), Ch. 5 (the flap
terms and T1..T14); W. R. Sears (1941) for the gust response. How these functions are
checked: docs/validation.md, "Theodorsen".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import hankel2, j0, j1


def theodorsen_function(k):
    """Theodorsen's lift-deficiency function C(k) = F + iG for exp(+i omega t) motion.

    C(k) = H1(2)(k) / (H1(2)(k) + i H0(2)(k)); C(0) = 1 (the limit), C -> 1/2 as k -> inf.

    Parameters
    ----------
    k : float or array_like
        Reduced frequency omega b / U (b the semi-chord), >= 0.

    Returns
    -------
    complex or numpy.ndarray of complex
        C(k), with the shape of ``k``.

    Examples
    --------
    The tabulated value at k = 0.1 (F = 0.832, G = -0.172), and the two limits:

    >>> c = theodorsen_function(0.1)
    >>> round(c.real, 3), round(c.imag, 3)
    (0.832, -0.172)
    >>> theodorsen_function(0.0)
    (1+0j)
    >>> round(abs(theodorsen_function(1e4) - 0.5), 4)
    0.0
    """
    k = np.asarray(k, float)
    out = np.ones(k.shape, complex)
    pos = k > 0
    h1 = hankel2(1, k[pos])
    h0 = hankel2(0, k[pos])
    out[pos] = h1 / (h1 + 1j * h0)
    return out if out.ndim else complex(out)


def sears_function(k):
    """Sears' gust-response function S(k) for exp(+i omega t), gust phase referred to mid-chord.

    S(k) = C(k) [J0(k) - i J1(k)] + i J1(k); S(0) = 1, |S| -> 1/sqrt(2 pi k) as k -> inf.
    The lift per unit span of a sinusoidal vertical gust w_g exp(i omega (t - x/U)) (x from
    mid-chord) is L = 2 pi rho U b w_g S(k), acting at the quarter chord.

    Parameters
    ----------
    k : float or array_like
        Reduced frequency omega b / U (b the semi-chord), >= 0.

    Returns
    -------
    complex or numpy.ndarray of complex
        S(k), with the shape of ``k``.

    Examples
    --------
    >>> sears_function(0.0)
    (1+0j)
    """
    k = np.asarray(k, float)
    out = theodorsen_function(k) * (j0(k) - 1j * j1(k)) + 1j * j1(k)
    return out if np.ndim(out) else complex(out)


@dataclass(frozen=True)
class FlapFunctions:
    """Theodorsen's flap functions T1..T14 for hinge ``c`` and reference axis ``a``.

    Theodorsen (1935), NACA Report 496; Bisplinghoff, Ashley & Halfman Ch. 5.
    T6 = T2; T9, T13 and T14 depend on ``a``.

    Attributes
    ----------
    c : float
        Flap hinge (semi-chords from mid-chord).
    a : float
        Reference (elastic) axis (semi-chords from mid-chord).
    T1, T2, T3, T4, T5, T7, T8, T9, T10, T11, T12, T13, T14 : float
        The flap functions (dimensionless).
    """

    c: float
    a: float
    T1: float
    T2: float
    T3: float
    T4: float
    T5: float
    T7: float
    T8: float
    T9: float
    T10: float
    T11: float
    T12: float
    T13: float
    T14: float

    @property
    def T6(self) -> float:
        """T6, equal to T2."""
        return self.T2


def flap_functions(c: float, a: float = 0.0) -> FlapFunctions:
    """T1..T14 of Theodorsen (1935) for a flap hinged at ``c``.

    Parameters
    ----------
    c : float
        Flap hinge (semi-chords from mid-chord, -1 <= c <= 1; +1 is the trailing edge).
    a : float
        Reference (elastic) axis (semi-chords from mid-chord).

    Returns
    -------
    FlapFunctions
        The constants T1..T14 (dimensionless).

    Raises
    ------
    ValueError
        If ``c`` is outside [-1, 1].

    Examples
    --------
    A flap hinged at the trailing edge has no chord, so its functions vanish:

    >>> f = flap_functions(1.0)
    >>> float(f.T1), float(f.T4), float(f.T10)
    (0.0, 0.0, 0.0)
    """
    if not -1.0 <= c <= 1.0:
        raise ValueError(f"flap hinge c must be in [-1, 1], is {c}")
    s = np.sqrt(1.0 - c * c)
    ac = np.arccos(c)
    t1 = -s * (2.0 + c * c) / 3.0 + c * ac
    t2 = c * (1.0 - c * c) - s * (1.0 + c * c) * ac + c * ac * ac
    t3 = (
        -(0.125 + c * c) * ac * ac
        + 0.25 * c * s * ac * (7.0 + 2.0 * c * c)
        - 0.125 * (1.0 - c * c) * (5.0 * c * c + 4.0)
    )
    t4 = -ac + c * s
    t5 = -(1.0 - c * c) - ac * ac + 2.0 * c * s * ac
    t7 = -(0.125 + c * c) * ac + 0.125 * c * s * (7.0 + 2.0 * c * c)
    t8 = -s * (2.0 * c * c + 1.0) / 3.0 + c * ac
    t9 = 0.5 * (s**3 / 3.0 + a * t4)
    t10 = s + ac
    t11 = ac * (1.0 - 2.0 * c) + s * (2.0 - c)
    t12 = s * (2.0 + c) - ac * (2.0 * c + 1.0)
    t13 = 0.5 * (-t7 - (c - a) * t1)
    t14 = 1.0 / 16.0 + 0.5 * a * c
    return FlapFunctions(c, a, t1, t2, t3, t4, t5, t7, t8, t9, t10, t11, t12, t13, t14)


def section_gaf(k, b: float = 1.0, a: float = 0.0, c: float | None = None) -> np.ndarray:
    """Theodorsen GAF matrix of a 2-D section, per unit span and per unit dynamic pressure.

    Parameters
    ----------
    k : (nk,) array_like
        Reduced frequencies omega b / U of THIS section's semi-chord ``b``.
    b : float
        Semi-chord (m).
    a : float
        Reference (elastic) axis, semi-chords aft of mid-chord.
    c : float or None
        Flap hinge, semi-chords aft of mid-chord; ``None`` for no flap.

    Returns
    -------
    (nk, n, n) complex, n = 2 (h, alpha) or 3 (h, alpha, beta)
        Q such that the generalized forces (-L, M_alpha[, M_beta]) per unit span equal
        qbar Q (h, alpha[, beta]) for harmonic motion (h down in m, angles in rad;
        exp(+i omega t)). Units: Q_hh 1, Q_h,angle and Q_angle,h m, Q_angle,angle m^2.

    Notes
    -----
    Implements Theodorsen's L, M_alpha, M_beta (NACA Rep. 496; Hodges & Pierce Ch. 5 for L
    and M_alpha), evaluated with U = 1, rho = 1 (qbar = 1/2), so omega = k / b.
    """
    k = np.atleast_1d(np.asarray(k, float))
    ck = theodorsen_function(k)
    u, rho = 1.0, 1.0
    w = k * u / b
    d1 = 1j * w  # d/dt
    d2 = -(w**2)  # d2/dt2
    pr = np.pi * rho * b * b
    n = 2 if c is None else 3
    # Theodorsen's circulatory "downwash at 3/4 chord" term, per unit of each DOF.
    r = [d1, u + b * (0.5 - a) * d1]
    lift = [pr * d2, pr * (u * d1 - b * a * d2)]
    mom = [pr * b * a * d2, pr * (-u * b * (0.5 - a) * d1 - b * b * (0.125 + a * a) * d2)]
    if c is not None:
        t = flap_functions(c, a)
        r.append(u * t.T10 / np.pi + b * t.T11 / (2 * np.pi) * d1)
        lift.append(pr * (-u * t.T4 / np.pi * d1 - b * t.T1 / np.pi * d2))
        mom.append(
            pr
            * (
                -(u**2) * (t.T4 + t.T10) / np.pi
                + u * b / np.pi * (-t.T1 + t.T8 + (c - a) * t.T4 - 0.5 * t.T11) * d1
                + b * b / np.pi * (t.T7 + (c - a) * t.T1) * d2
            )
        )
        hinge = [
            pr * b * t.T1 / np.pi * d2,
            pr * (u * b / np.pi * (2 * t.T9 + t.T1 - (a - 0.5) * t.T4) * d1 - 2 * b * b / np.pi * t.T13 * d2),
            pr
            * (
                -((u / np.pi) ** 2) * (t.T5 - t.T4 * t.T10)
                + u * b / (2 * np.pi**2) * t.T4 * t.T11 * d1
                + (b / np.pi) ** 2 * t.T3 * d2
            ),
        ]
    q = np.zeros((k.size, n, n), complex)
    for j in range(n):
        circ = ck * r[j]
        q[:, 0, j] = -(lift[j] + 2 * np.pi * rho * u * b * circ)
        q[:, 1, j] = mom[j] + 2 * np.pi * rho * u * b * b * (a + 0.5) * circ
        if c is not None:
            q[:, 2, j] = hinge[j] - rho * u * b * b * t.T12 * circ
    return q / (0.5 * rho * u * u)


def section_gust_gaf(k, b: float = 1.0, a: float = 0.0) -> np.ndarray:
    """Sears gust GAF of a 2-D section per unit span, per unit qbar and per unit w_g/U.

    Parameters
    ----------
    k : (nk,) array_like
        Reduced frequencies of this section's semi-chord ``b``.
    b, a : float
        Semi-chord (m) and reference axis (semi-chords aft of mid-chord).

    Returns
    -------
    (nk, 2) complex
        Generalized forces (-L, M_alpha) of an UPWARD gust w_g (gust phase referred to the
        mid-chord): L = 2 pi rho U^2 b S(k) (w_g/U), at the quarter chord, so
        M_alpha = b (a + 1/2) L.
    """
    k = np.atleast_1d(np.asarray(k, float))
    lift = 4 * np.pi * b * sears_function(k)  # L / (qbar w_g/U)
    return np.stack([-lift, b * (a + 0.5) * lift], axis=1)
