"""Goland's clamped wing: Rayleigh-Ritz modes and Theodorsen strips (a clamped test model).

The uniform cantilever wing of Goland (1945), the usual flutter benchmark: semi-span 6.096 m
(20 ft), chord 1.8288 m (6 ft), elastic axis at 33 % chord, mass centre at 43 % chord, mass
35.71 kg/m, pitch inertia 8.64 kg m^2/m about the elastic axis, bending stiffness EI = 9.77e6
N m^2, torsional stiffness GJ = 0.987e6 N m^2. The published flutter point at sea level
(1.225 kg/m^3) is 137 m/s and 70.7 rad/s (:data:`GOLAND_FLUTTER_SPEED`,
:data:`GOLAND_FLUTTER_OMEGA`).

Structure (Rayleigh-Ritz): bending h(y) (positive down, as Theodorsen's plunge) on the first
``n_bending`` clamped-free beam functions, torsion theta(y) (nose up) on the first
``n_torsion`` clamped-free shaft functions sin((2j - 1) pi y / 2L); the Ritz mass and
stiffness are integrated by Gauss-Legendre quadrature, and the model's coordinates are the
normal modes of that Ritz system (unit generalized mass). Aerodynamics: Theodorsen's section
(:func:`~.theodorsen.section_gaf`) on every strip, Q(k) = int P(y)^T Q_section(k) P(y) dy with
P(y) the map from the modal coordinates to (h, theta) at span station y; no tip loss (strip
theory). Conventions as in docs/method.md §1 (Nastran QHH: per unit qbar, exp(+i omega t),
k = omega b / U with b the semi-chord).

Reference: S. Goland, "The flutter of a uniform cantilever wing", J. Appl. Mech. 12 (1945)
A197-A208.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from aeroelastic_jsbsim.model.modal import ModalModel
from aeroelastic_jsbsim.sources.theodorsen import section_gaf

GOLAND_FLUTTER_SPEED = 137.0
"""Published flutter speed of the Goland wing at sea level (m/s)."""
GOLAND_FLUTTER_OMEGA = 70.7
"""Published flutter frequency of the Goland wing (rad/s)."""

_BETA_L = (1.875104068711961, 4.694091132974175, 7.854757438237613, 10.995540734875467, 14.137168391046471)


@dataclass(frozen=True)
class GolandWing:
    """Parameters of the Goland wing (SI).

    Attributes
    ----------
    semi_span, chord : float
        Semi-span and chord (m).
    ea, cg : float
        Elastic axis and mass centre, fractions of chord from the leading edge.
    mass : float
        Mass per unit span (kg/m).
    inertia : float
        Pitch inertia about the elastic axis per unit span (kg m^2/m).
    EI, GJ : float
        Bending and torsional stiffness (N m^2).
    """

    semi_span: float = 6.096
    chord: float = 1.8288
    ea: float = 0.33
    cg: float = 0.43
    mass: float = 35.71
    inertia: float = 8.64
    EI: float = 9.77e6
    GJ: float = 0.987e6

    @property
    def b(self) -> float:
        """Semi-chord (m)."""
        return 0.5 * self.chord

    @property
    def a(self) -> float:
        """Elastic axis, semi-chords aft of mid-chord."""
        return (self.ea * self.chord - self.b) / self.b

    @property
    def x_theta(self) -> float:
        """Mass centre aft of the elastic axis, semi-chords."""
        return (self.cg - self.ea) * self.chord / self.b


GOLAND = GolandWing()


def _bending(y: np.ndarray, L: float, n: int):
    """Clamped-free beam functions and their second derivatives at y: (len(y), n) each."""
    if n > len(_BETA_L):
        raise ValueError(f"n_bending must be at most {len(_BETA_L)}, got {n}")
    xi = y / L
    phi = np.empty((y.size, n))
    d2 = np.empty((y.size, n))
    for i in range(n):
        bl = _BETA_L[i]
        s = (np.cosh(bl) + np.cos(bl)) / (np.sinh(bl) + np.sin(bl))
        x = bl * xi
        phi[:, i] = np.cosh(x) - np.cos(x) - s * (np.sinh(x) - np.sin(x))
        d2[:, i] = (bl / L) ** 2 * (np.cosh(x) + np.cos(x) - s * (np.sinh(x) + np.sin(x)))
    return phi, d2


def _torsion(y: np.ndarray, L: float, n: int):
    """Clamped-free shaft functions sin((2j-1) pi y / 2L) and their first derivatives."""
    c = (2 * np.arange(1, n + 1) - 1) * np.pi / (2 * L)
    return np.sin(np.outer(y, c)), np.cos(np.outer(y, c)) * c


def goland_wing(
    n_bending: int = 4,
    n_torsion: int = 4,
    n_k: int = 80,
    k_min: float = 1e-3,
    k_max: float = 20.0,
    wing: GolandWing = GOLAND,
    n_gauss: int = 48,
) -> ModalModel:
    """The Goland wing as a clamped :class:`~.modal.ModalModel` (no rigid-body modes).

    Parameters
    ----------
    n_bending, n_torsion : int
        Ritz functions of each kind (bending at most 5).
    n_k : int
        Size of the reduced-frequency table.
    k_min, k_max : float
        Its range, log-spaced (k = omega b / U, b the semi-chord).
    wing : GolandWing
        The wing's parameters (SI).
    n_gauss : int
        Gauss-Legendre points along the span.

    Returns
    -------
    ModalModel
        SI, Mach 0, ``ref_length`` = b; modes labelled ``bending<i>`` / ``torsion<j>`` by the
        part of their kinetic energy that dominates, unit generalized mass; stations
        ``tip_leading_edge``, ``tip_elastic_axis``, ``tip_trailing_edge`` (Z up);
        ``real_root_k = k[0]`` (strips have no k -> 0 limit in body axes, docs/method.md §5).

    Examples
    --------
    >>> m = goland_wing()
    >>> m.n_modes, m.mode_labels[:2]
    (8, ('bending1', 'torsion1'))
    """
    w = wing
    L, b = w.semi_span, w.b
    g, wt = np.polynomial.legendre.leggauss(n_gauss)
    y = 0.5 * L * (g + 1.0)
    wt = 0.5 * L * wt
    ph, ph2 = _bending(y, L, n_bending)
    pt, pt1 = _torsion(y, L, n_torsion)
    nb, nt = n_bending, n_torsion
    n = nb + nt
    # P(y): (ny, 2, n) from Ritz coordinates to (h, theta)
    P = np.zeros((y.size, 2, n))
    P[:, 0, :nb] = ph
    P[:, 1, nb:] = pt
    S = w.mass * w.x_theta * b
    Ms = np.array([[w.mass, S], [S, w.inertia]])
    M = np.einsum("y,yai,ab,ybj->ij", wt, P, Ms, P)
    K = np.zeros((n, n))
    K[:nb, :nb] = w.EI * np.einsum("y,yi,yj->ij", wt, ph2, ph2)
    K[nb:, nb:] = w.GJ * np.einsum("y,yi,yj->ij", wt, pt1, pt1)
    w2, psi = scipy.linalg.eigh(K, M)  # unit generalized mass
    k = np.geomspace(k_min, k_max, n_k)
    qs = section_gaf(k, b, w.a)  # (nk, 2, 2) per unit span
    Qr = np.einsum("y,yai,kab,ybj->kij", wt, P, qs, P)
    gaf = np.einsum("ip,kij,jq->kpq", psi, Qr, psi)
    energy_b = np.einsum("ip,ij,jp->p", psi[:nb], M[:nb, :nb], psi[:nb])
    labels, counts = [], {"bending": 0, "torsion": 0}
    for p in range(n):
        kind = "bending" if energy_b[p] >= 0.5 else "torsion"
        counts[kind] += 1
        labels.append(f"{kind}{counts[kind]}")
    tip = np.array([L])
    tb, _ = _bending(tip, L, nb)
    tt, _ = _torsion(tip, L, nt)
    h_tip = np.concatenate([tb[0], np.zeros(nt)]) @ psi
    th_tip = np.concatenate([np.zeros(nb), tt[0]]) @ psi
    xs = np.array([-1.0, w.a, 1.0])
    modes = np.zeros((3, 3, n))
    modes[:, 2, :] = -(h_tip[None, :] + ((xs - w.a) * b)[:, None] * th_tip[None, :])
    return ModalModel(
        mass=np.eye(n),
        stiffness=np.diag(np.clip(w2, 0.0, None)),
        k=k,
        gaf=gaf,
        ref_length=b,
        mach=0.0,
        mode_labels=tuple(labels),
        station_names=("tip_leading_edge", "tip_elastic_axis", "tip_trailing_edge"),
        station_modes=modes,
        units="SI",
        real_root_k=float(k[0]),
        source="goland.goland_wing",
    )
