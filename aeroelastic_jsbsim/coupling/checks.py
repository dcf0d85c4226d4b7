"""Checks of the coupled simulation at a trim point.

The coupled linearization against the ROM (the paper's Fig. 5), the eigensystem realization
algorithm, and the integration fidelity of the frame loop (the elastic roots the coupled loop
itself produces at its frame rate).

Results are dataclasses with ``to_json()`` (the ``linearize --json`` output); the measured
figures on flex737 are in ``docs/validation.md`` ("Coupled simulation").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.jsbsim_io.link import BODY_ACCEL_PROPERTIES, BODY_STATE_PROPERTIES, JSBSimLinkError
from aeroelastic_jsbsim.method.flutter import damping_ratio

_LIN_STATES = ("Vt", "Alpha", "Beta", "P", "Q", "R", "Phi", "Theta")


def jsbsim_linear_rigid(sim: FlexibleSimulation) -> tuple[np.ndarray, np.ndarray]:
    """JSBSim's own linearization (``FGLinearization``) of the rigid aircraft as (A12, A8).

    Finite differences of JSBSim's derivatives at the current state: A12 on JSBSim's 12 states
    (Vt, alpha, theta, q, beta, phi, p, psi, r, lat, lon, alt), A8 on (u, v, w, p, q, r, phi,
    theta) in JSBSim body axes and units. A8 = T A_sub T^-1 with (u, v, w) = Vt (cos a cos b,
    sin b, sin a cos b); psi, lat, lon, alt are dropped (no force depends on psi, lat, lon; the
    altitude column, the density gradient, is below 1e-5 per ft here). dt restored.

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed (its JSBSim instance is linearized as it stands).

    Returns
    -------
    A12 : numpy.ndarray, shape (12, 12)
        On JSBSim's 12 states.
    A8 : numpy.ndarray, shape (8, 8)
        On (u, v, w, p, q, r, phi, theta), JSBSim body axes, ft, s, rad.
    """
    import jsbsim

    f = sim.link.fdm
    dt = f.get_delta_t()
    try:
        lin = jsbsim.FGLinearization(f)
        a12 = np.array(lin.system_matrix, float)
        x0 = np.array(lin.x0, float)
        names = list(lin.x_names)
    finally:
        f.set_dt(dt)
    ix = [names.index(n) for n in _LIN_STATES]
    a_sub = a12[np.ix_(ix, ix)]
    vt, al, be = x0[names.index("Vt")], x0[names.index("Alpha")], x0[names.index("Beta")]
    ca, sa, cb, sb = np.cos(al), np.sin(al), np.cos(be), np.sin(be)
    t = np.eye(8)
    t[0:3, 0:3] = [
        [ca * cb, -vt * sa * cb, -vt * ca * sb],
        [sb, 0.0, vt * cb],
        [sa * cb, vt * ca * cb, -vt * sa * sb],
    ]
    return a12, t @ a_sub @ np.linalg.inv(t)


_FD_STEPS = (0.1, 0.1, 0.1, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3)  # ft/s, rad/s, rad
_DERIV_PROPS = BODY_ACCEL_PROPERTIES  # u v w p q r phi theta derivatives, body axes


def jsbsim_fd_rigid(sim: FlexibleSimulation) -> np.ndarray:
    """A8 of the rigid aircraft by central differences of JSBSim's own derivatives.

    JSBSim body axes and units, states u v w p q r phi theta: each perturbed state is set through
    the ``ic/`` properties and evaluated by ``run_ic()`` (all models run with dt = 0, nothing
    integrated). Works in turns, where ``FGLinearization`` does not return (JSBSim 1.3.3).

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed; left re-initialised at the trim state (same state, integrator histories reset).

    Returns
    -------
    numpy.ndarray, shape (8, 8)
        A8 on (u, v, w, p, q, r, phi, theta), JSBSim body axes, ft, s, rad.
    """
    f = sim.link.fdm
    x0 = np.array([f[p] for p in BODY_STATE_PROPERTIES[:8]])
    keep = {
        k: f[v]
        for k, v in (
            ("ic/h-sl-ft", "position/h-sl-ft"),
            ("ic/lat-geod-rad", "position/lat-geod-rad"),
            ("ic/long-gc-rad", "position/long-gc-rad"),
            ("ic/psi-true-rad", "attitude/psi-rad"),
        )
    }

    def derivs(x):
        for k, v in keep.items():
            f[k] = v
        f["ic/phi-rad"], f["ic/theta-rad"] = x[6], x[7]
        f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = x[0], x[1], x[2]
        f["ic/p-rad_sec"], f["ic/q-rad_sec"], f["ic/r-rad_sec"] = x[3], x[4], x[5]
        f.run_ic()
        return np.array([f[p] for p in _DERIV_PROPS])

    a8 = np.zeros((8, 8))
    for j, h in enumerate(_FD_STEPS):
        e = np.zeros(8)
        e[j] = h
        a8[:, j] = (derivs(x0 + e) - derivs(x0 - e)) / (2 * h)
    derivs(x0)
    sim.link.set_external_wrench(np.zeros(6))
    return a8


def _pair(z: complex) -> list[float]:
    return [float(z.real), float(z.imag)]


def _pairs(zs) -> list[list[float]]:
    return [_pair(z) for z in sorted(zs, key=lambda z: (abs(z), z.imag))]


def _frequency_error(reference: complex, other: complex) -> float:
    """| |other| - |reference| | / |reference| (undamped natural frequency)."""
    return float(abs(abs(other) - abs(reference)) / abs(reference))


def _damping_error(reference: complex, other: complex) -> float:
    return float(abs(damping_ratio(other) - damping_ratio(reference)))


@dataclass(frozen=True)
class ElasticRootMatch:
    """A ROM elastic root (1/s) and the nearest root of the coupled linearization."""

    rom: complex
    coupled: complex

    @property
    def frequency_hz(self) -> float:
        """Undamped natural frequency of the ROM root (Hz)."""
        return float(abs(self.rom) / 2 / np.pi)

    @property
    def frequency_error(self) -> float:
        """| |coupled| - |rom| | / |rom| (undamped natural frequency)."""
        return _frequency_error(self.rom, self.coupled)

    @property
    def damping_ratio_error(self) -> float:
        """|zeta_coupled - zeta_rom|."""
        return _damping_error(self.rom, self.coupled)

    def to_json(self) -> dict:
        """JSON-ready dict of the match.

        Returns
        -------
        dict
            ``rom``, ``coupled`` ([re, im] pairs, 1/s), ``frequency_hz``, ``frequency_error``,
            ``damping_ratio_error``.
        """
        return {
            "rom": _pair(self.rom),
            "coupled": _pair(self.coupled),
            "frequency_hz": self.frequency_hz,
            "frequency_error": self.frequency_error,
            "damping_ratio_error": self.damping_ratio_error,
        }


@dataclass(frozen=True)
class LinearizationResult:
    """What :func:`linearize_coupled` found at one trim point.

    ``trim``: altitude_ft, mach, kcas, bank_deg, alpha_deg, mode. Roots in 1/s (complex
    arrays). ``rigid_roots``: name -> roots (or None where JSBSim's FGLinearization was not
    run: turns): the ROM's quasi-static rigid part A_QS, the ROM's and the coupled system's
    low roots, JSBSim's finite-difference 8-state and FGLinearization 12- and 8-state roots.
    """

    trim: dict
    rom_note: str
    rom_roots: np.ndarray
    coupled_roots: np.ndarray
    elastic_matches: list[ElasticRootMatch]
    rigid_roots: dict

    @property
    def max_frequency_error(self) -> float:
        """Largest frequency error over the elastic matches (0 when none)."""
        return max((m.frequency_error for m in self.elastic_matches), default=0.0)

    @property
    def max_damping_ratio_error(self) -> float:
        """Largest damping-ratio error over the elastic matches (0 when none)."""
        return max((m.damping_ratio_error for m in self.elastic_matches), default=0.0)

    def to_json(self) -> dict:
        """JSON-ready dict (roots as [re, im] pairs sorted by |lambda|, then Im).

        Returns
        -------
        dict
            The ``linearize --json`` output: the trim, the ROM's note, the ROM and coupled roots,
            the elastic matches, the rigid roots and the largest errors.
        """
        return {
            "trim": dict(self.trim),
            "rom_note": self.rom_note,
            "rom_roots": _pairs(self.rom_roots),
            "coupled_roots": _pairs(self.coupled_roots),
            "elastic_matches": [m.to_json() for m in self.elastic_matches],
            "max_frequency_error": self.max_frequency_error,
            "max_damping_ratio_error": self.max_damping_ratio_error,
            "rigid_roots": {k: (None if v is None else _pairs(v)) for k, v in self.rigid_roots.items()},
        }


def linearize_coupled(sim: FlexibleSimulation, min_elastic_hz: float = 1.0) -> LinearizationResult:
    """Coupled linearization at the trim point against the ROM's A (``docs/method.md §7-8``).

    JSBSim's part (A8 of :func:`jsbsim_fd_rigid`, taken to the paper's trim-flight-path axes
    with the coupler's measurement matrix S) on the R rows plus Delta_G_A.

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed and coupled.
    min_elastic_hz : float
        Roots above this frequency (Hz, upper half plane) are elastic.

    Returns
    -------
    LinearizationResult
        Each elastic ROM root matched to the nearest coupled root: frequency_error =
        | |l_c| - |l_r| | / |l_r| (undamped natural frequency), damping_ratio_error =
        |zeta_c - zeta_r|.

    Examples
    --------
    >>> out = linearize_coupled(sim)  # doctest: +SKIP
    >>> out.max_frequency_error < 0.01  # doctest: +SKIP
    True
    """
    level = abs(sim.trim_result.phi_rad) < 1e-6
    a12, a8_lin = jsbsim_linear_rigid(sim) if level else (None, None)
    a8 = jsbsim_fd_rigid(sim)
    s_map = sim.coupler.measurement_matrix  # (nR, 8): JSBSim perturbations -> paper, model units
    a_r = s_map @ a8 @ np.linalg.pinv(s_map)
    inc = sim.increments
    r = np.asarray(inc.r_idx)
    a_c = np.array(inc.dGA, float)
    a_c[np.ix_(r, r)] += a_r
    # the increments' own matrix (an RFA's, docs/method.md §13), not the ROM's A
    rom_roots = np.linalg.eigvals(inc.A if inc.A is not None else sim.rom.A)
    cpl_roots = np.linalg.eigvals(a_c)
    w_min = 2 * np.pi * min_elastic_hz
    el = sorted((z for z in rom_roots if z.imag > w_min), key=lambda z: z.imag)
    matches = [ElasticRootMatch(z, cpl_roots[int(np.argmin(np.abs(cpl_roots - z)))]) for z in el]
    rigid_cpl = [z for z in cpl_roots if abs(z.imag) <= w_min and abs(z) < w_min]
    rigid_rom = [z for z in rom_roots if abs(z.imag) <= w_min and abs(z) < w_min]
    tr = sim.trim_result
    return LinearizationResult(
        trim={
            "altitude_ft": tr.altitude_ft,
            "mach": tr.mach,
            "kcas": tr.kcas,
            "bank_deg": float(np.degrees(tr.phi_rad)),
            "alpha_deg": float(np.degrees(tr.alpha_rad)),
            "mode": tr.mode,
        },
        rom_note="; ".join(sim.notes),
        rom_roots=rom_roots,
        coupled_roots=cpl_roots,
        elastic_matches=matches,
        rigid_roots={
            "rom_quasi_static_A_QS": np.linalg.eigvals(inc.A_QS),
            "rom_full": np.array(rigid_rom),
            "coupled": np.array(rigid_cpl),
            "jsbsim_fd_8_states": np.linalg.eigvals(a8),
            "jsbsim_fglinearization_12_states": np.linalg.eigvals(a12) if level else None,
            "jsbsim_fglinearization_8_states": np.linalg.eigvals(a8_lin) if level else None,
        },
    )


def era_roots(y: np.ndarray, dt_s: float, block_rows: int = 4, rel_tol: float = 1e-9) -> np.ndarray:
    """Continuous-time roots ``log(mu) / dt`` (1/s) of a discrete free response (ERA).

    The eigensystem realization algorithm: ``y`` (outputs x frames) = C Phi^k x0; each output row
    scaled to unit RMS; block Hankel matrices H0, H1 (``block_rows`` block rows); order = singular
    values of H0 above ``rel_tol`` times the largest; ``Phi_r = S^-1/2 U^T H1 V S^-1/2`` is a
    realization of the one-frame map restricted to what the response excites.

    Parameters
    ----------
    y : numpy.ndarray, shape (n_outputs, n_frames)
        The free response, one row per output.
    dt_s : float
        Frame interval (s).
    block_rows : int
        Block rows of the Hankel matrices.
    rel_tol : float
        Singular values kept, relative to the largest.

    Returns
    -------
    numpy.ndarray of complex
        The identified continuous-time roots (1/s).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(400) * 0.01
    >>> y = np.exp(-0.5 * t) * np.cos(2 * np.pi * 3.0 * t)
    >>> roots = era_roots(y[None, :], 0.01)
    >>> bool(np.allclose(sorted(roots.imag)[-1], 2 * np.pi * 3.0))
    True
    """
    y = np.asarray(y, float)
    sc = y.std(axis=1)
    sc[sc == 0.0] = 1.0
    y = y / sc[:, None]
    c = y.shape[1] - block_rows
    h0 = np.vstack([y[:, i : i + c - 1] for i in range(block_rows)])
    h1 = np.vstack([y[:, i + 1 : i + c] for i in range(block_rows)])
    u, s, vt = np.linalg.svd(h0, full_matrices=False)
    k = int((s > rel_tol * s[0]).sum())
    si = 1.0 / np.sqrt(s[:k])
    phi_r = (si[:, None] * (u[:, :k].T @ h1 @ vt[:k].T)) * si[None, :]
    return np.log(np.linalg.eigvals(phi_r).astype(complex)) / dt_s


@dataclass(frozen=True)
class FidelityMatch:
    """A ROM elastic root (1/s) and the nearest root identified in the coupled loop's response."""

    rom: complex
    simulated: complex

    @property
    def rom_frequency_hz(self) -> float:
        """Undamped natural frequency of the ROM root (Hz)."""
        return float(abs(self.rom) / 2 / np.pi)

    @property
    def simulated_frequency_hz(self) -> float:
        """Undamped natural frequency of the identified root (Hz)."""
        return float(abs(self.simulated) / 2 / np.pi)

    @property
    def rom_damping_ratio(self) -> float:
        """Damping ratio of the ROM root."""
        return damping_ratio(self.rom)

    @property
    def simulated_damping_ratio(self) -> float:
        """Damping ratio of the identified root."""
        return damping_ratio(self.simulated)

    @property
    def frequency_error(self) -> float:
        """| |simulated| - |rom| | / |rom| (undamped natural frequency)."""
        return _frequency_error(self.rom, self.simulated)

    @property
    def damping_ratio_error(self) -> float:
        """|zeta_simulated - zeta_rom|."""
        return _damping_error(self.rom, self.simulated)

    def to_json(self) -> dict:
        """JSON-ready dict of the match.

        Returns
        -------
        dict
            ``rom``, ``simulated`` ([re, im] pairs, 1/s), their frequencies (Hz) and damping ratios,
            and the two errors.
        """
        return {
            "rom": _pair(self.rom),
            "simulated": _pair(self.simulated),
            "rom_frequency_hz": self.rom_frequency_hz,
            "rom_damping_ratio": self.rom_damping_ratio,
            "simulated_frequency_hz": self.simulated_frequency_hz,
            "simulated_damping_ratio": self.simulated_damping_ratio,
            "frequency_error": self.frequency_error,
            "damping_ratio_error": self.damping_ratio_error,
        }


@dataclass(frozen=True)
class IntegrationFidelity:
    """What :func:`integration_fidelity` identified.

    The matched modes, the frame rate (Hz) and the number of frames of each recorded response.
    """

    frame_rate_hz: float
    frames: int
    modes: list[FidelityMatch]
    method: str = "ERA of the +-eta0 free response of the coupled JSBSim loop (log(mu)/dt)"

    @property
    def max_frequency_error(self) -> float:
        """Largest frequency error over the matched modes."""
        return max(m.frequency_error for m in self.modes)

    @property
    def max_damping_ratio_error(self) -> float:
        """Largest damping-ratio error over the matched modes."""
        return max(m.damping_ratio_error for m in self.modes)

    def to_json(self) -> dict:
        """JSON-ready dict (``linearize --json``'s ``integration_fidelity``).

        Returns
        -------
        dict
            ``method``, ``frame_rate_hz``, ``frames``, ``modes`` (each match's dict) and the largest
            errors.
        """
        return {
            "method": self.method,
            "frame_rate_hz": self.frame_rate_hz,
            "frames": self.frames,
            "modes": [m.to_json() for m in self.modes],
            "max_frequency_error": self.max_frequency_error,
            "max_damping_ratio_error": self.max_damping_ratio_error,
        }


def integration_fidelity(
    sim: FlexibleSimulation,
    n_modes: int = 5,
    duration_s: float = 4.0,
    amplitude: float = 1e-3,
    seed: int = 0,
    min_elastic_hz: float = 1.0,
) -> IntegrationFidelity:
    """Elastic roots as the coupled simulation produces them at its frame rate.

    The free response of the real coupled loop (JSBSim's ``run()`` plus
    :meth:`~.FlexibleSimulation.step`, the coupler's frame map, ``docs/method.md §8``) is
    recorded from the trim point after a random perturbation of the elastic states eta
    (``amplitude`` times a seeded standard normal vector, model units: ft and ft/s of the
    1-ft-scaled modes), once with +eta0 and once with -eta0 from the same re-initialised
    JSBSim state; half their difference removes the trim's residual drift and the
    second-order (nonlinear) part. Outputs: the elastic states and the rigid perturbations
    z_R of the frame vector (48 for flex737). :func:`era_roots` identifies the discrete
    one-frame map from it, its eigenvalues mu give the continuous roots log(mu)/dt.

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed, coupled, not rigid. Left re-initialised at the trim state.
    n_modes : int
        The lowest elastic ROM roots (above ``min_elastic_hz``, Hz) to match.
    duration_s : float
        Length of each recorded response, s.
    amplitude, seed
        Size (model units) and seed of the perturbation.
    min_elastic_hz : float
        Elastic ROM roots below this frequency (Hz) are not matched.

    Returns
    -------
    IntegrationFidelity
        frequency_error = | |l_sim| - |l_rom| | / |l_rom| (undamped natural frequency),
        damping_ratio_error = |zeta_sim - zeta_rom|.
    """
    if not sim.coupled or sim.rigid:
        raise JSBSimLinkError("integration_fidelity needs a trimmed flexible (not rigid) simulation")
    link = sim.link
    ic = link.state_as_ic()
    x0 = sim.frame_state()
    inputs, sim.inputs = sim.inputs, []
    nd = sim.coupler.n_elastic
    nr = len(sim.coupler.rigid_names)
    dt = link.dt_s
    n = int(round(duration_s / dt))
    eta0 = amplitude * np.random.default_rng(seed).standard_normal(nd)

    def reset() -> None:
        link.reinitialise(ic)
        sim.set_frame_state(x0)
        link.set_external_wrench(np.zeros(6))

    def response(sign: float) -> np.ndarray:
        reset()
        x = x0.copy()
        x[:nd] += sign * eta0
        sim.set_frame_state(x)
        y = np.empty((nd + nr, n))
        for k in range(n):
            sim.step()
            y[:, k] = sim.frame_state()[: nd + nr]
        return y

    try:
        yp, ym = response(1.0), response(-1.0)
    finally:
        reset()
        sim.inputs = inputs
    roots = era_roots(0.5 * (yp - ym), dt)
    rom = sorted((z for z in np.linalg.eigvals(sim.rom.A) if z.imag > 2 * np.pi * min_elastic_hz), key=abs)
    modes = [FidelityMatch(z, roots[int(np.argmin(np.abs(roots - z)))]) for z in rom[:n_modes]]
    return IntegrationFidelity(frame_rate_hz=1.0 / dt, frames=n, modes=modes)
