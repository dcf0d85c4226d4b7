"""The 0 Hz (static) correction of the p-transform ROM (docs/method.md §10).

Each root's aerodynamics is held at that root's own frequency, so the p-transform is exact at
the roots and nowhere else, and its static (omega -> 0) elastic deflection is off. The exact
static aeroelastic solution with Q(k -> 0) is, per unit static input u (a control deflection or
a gust angle),

    [mu[:, R]  (kappa - qbar Re Q(0))[:, E]] [a_R; e_E] = f_u(0),

with f_u(0) = qbar Re Qc(0) (or qbar Re Qg(0)): the elastic coordinates e_E in equilibrium,
the rigid-body displacements and rates held at zero and the rigid-body accelerations a_R free
(inertia relief). On a clamped model (no rigid modes) this is e = (kappa - qbar Re Q(0))^-1 f_u.
The ROM's counterpart is its quasi-static elastic deflection z_E = -A_EE^-1 B_Eu with the
rigid-body states at zero (on a clamped model the ROM's own 0 Hz response -A^-1 B).

The correction has two parts; neither changes A of the aeroelastic states, so its eigenvalues
stay the p-k roots.

1. Input filter: one state per static input, x_dot = w_f (u - x), and y_E += Delta x on the
   elastic-coordinate outputs, Delta = e_exact - y_ROM(0), corner w_f = ``corner_ratio`` times
   the lowest elastic root's |lambda|. At 0 Hz x = u and the elastic outputs equal the exact
   static solution; far above w_f the term falls off as w_f / omega. The filter poles -w_f are
   marked in ``filter_states`` and are not roots.
2. Force refit: per static input, its column of B in the elastic-rate rows (a force on the
   elastic modes) is refitted by least squares to the direct solution near the lightly damped
   roots, jointly with Delta, so that 0 Hz stays exact. The kinematic and rigid-body rows of B
   are not changed; the station-acceleration feedthrough follows the new force.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.aero import Aerodynamics
from aeroelastic_jsbsim.method.flutter import input_forces_batch
from aeroelastic_jsbsim.method.statespace import input_layout
from aeroelastic_jsbsim.model.modal import ModalModel

CORNER_RATIO = 0.2
"""Default filter corner as a fraction of the lowest elastic root's |lambda| (a design choice,
docs/method.md §10)."""

ZETA_MAX = 0.3
"""Damping-ratio limit of the roots near which the input force is refitted."""

FILTER_SUFFIX = "_static_filter"

RESOLVENT_CHUNK_BYTES = 64e6
"""Memory (bytes) of the resolvents (i omega - A) and right-hand sides the force refit solves at
once; all its frequencies at once took 4.3 GB at 200 modes (docs/performance.md)."""


def static_input_names(rom) -> list[str]:
    """Names of the ROM's static inputs (control deflections, gust angles), from its input groups.

    Parameters
    ----------
    rom : ReducedOrderModel
        The model (its explicit input groups, docs/method.md §16).

    Returns
    -------
    list of str
        The static input names, in column order.
    """
    return [rom.input_names[i] for i in rom.static_inputs]


def static_solution(model: ModalModel, aero: Aerodynamics, density: float, velocity: float) -> np.ndarray:
    """Exact static aeroelastic elastic deflection per unit static input (docs/method.md §10).

    Parameters
    ----------
    model : ModalModel
        The modal model (units its own).
    aero : Aerodynamics
        The aerodynamics of ``model`` (its k -> 0 expansion gives Re Q(0)).
    density, velocity : float
        Flight condition (kg/m^3 and m/s, or slug/ft^3 and ft/s).

    Returns
    -------
    numpy.ndarray, shape (n_elastic, n_static)
        Elastic coordinates (model order of ``model.elastic_indices``) per unit control
        deflection (rad) or gust angle (wg/U), inputs in the order of
        :func:`static_input_names`. On a free-free model the inertia-relieved solution
        (rigid-body displacements zero, rigid-body accelerations free).

    Raises
    ------
    ValueError
        Naming the model, at static divergence (kappa - qbar Re Q(0) singular).

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> m = typical_section(flap=True)
    >>> static_solution(m, Aerodynamics(m), 1.225, 15.7).shape
    (2, 2)
    """
    qbar = 0.5 * density * velocity**2
    rig, el = model.rigid_indices, model.elastic_indices
    forces = input_forces_batch(model, aero, np.zeros(1), velocity, qbar)[0]
    static_cols = np.flatnonzero(input_layout(model).order == 0).tolist()  # explicit groups, §16
    f0 = forces[:, static_cols]
    Z = np.hstack([model.mass[:, rig], (model.stiffness - qbar * aero.motion.lowk.R0)[:, el]])
    cond = np.linalg.cond(Z)
    if not np.isfinite(cond) or cond > 1e12:
        raise InputError(
            f"{model.source}: no static aeroelastic solution at velocity {velocity:g} "
            f"(kappa - qbar Re Q(0) is singular, condition {cond:.2e}: static divergence)"
        )
    return np.linalg.solve(Z, f0)[rig.size :]


def rom_static_response(rom) -> np.ndarray:
    """The ROM's quasi-static elastic outputs per unit static input (docs/method.md §10).

    Elastic states in equilibrium with the rigid-body states at zero, z_E = -A_EE^-1 B_Eu,
    mapped by the elastic-coordinate output rows (the first outputs of ``build_rom``).

    Parameters
    ----------
    rom : ReducedOrderModel
        The model.

    Returns
    -------
    numpy.ndarray, shape (n_elastic_outputs, n_static)
        Elastic coordinates per unit static input (rad or wg/U).
    """
    e = np.asarray(rom.elastic_states, int)
    s = [rom.input_names.index(n) for n in static_input_names(rom)]
    rows = _elastic_output_rows(rom)
    zE = -np.linalg.solve(rom.A[np.ix_(e, e)], rom.B[np.ix_(e, s)])
    return rom.C[np.ix_(rows, e)] @ zE + rom.D[np.ix_(rows, s)]


def _elastic_output_rows(rom) -> list[int]:
    return [i for i, n in enumerate(rom.output_names) if "_acc_" not in n]


def lowest_elastic_root(model: ModalModel, rom) -> float:
    """|lambda| of the lowest root of the elastic modes (rad/s).

    The roots above half the lowest elastic in-vacuo frequency; on a clamped model all roots.

    Parameters
    ----------
    model : ModalModel
        The model the ROM was built from (its in-vacuo frequencies).
    rom : ReducedOrderModel
        The ROM (its ``roots``, 1/s).

    Returns
    -------
    float
        The smallest |lambda| among those roots (rad/s).

    Raises
    ------
    ValueError
        Naming the model, when there is no such root.
    """
    mags = np.abs(np.asarray(rom.roots))
    if model.rigid_indices.size:
        w = model.in_vacuo_frequencies()[model.elastic_indices]
        mags = mags[mags >= 0.5 * float(np.min(w))]
    if mags.size == 0 or not np.min(mags) > 0:
        raise InputError(f"{model.source}: the ROM has no elastic root to place the static filter below")
    return float(np.min(mags))


def correct_static(
    model: ModalModel,
    aero: Aerodynamics,
    density: float,
    velocity: float,
    rom,
    corner_ratio: float = CORNER_RATIO,
    refit_force: bool = True,
    zeta_max: float = ZETA_MAX,
):
    """The ROM with its 0 Hz elastic response made exact (docs/method.md §10).

    Parameters
    ----------
    model : ModalModel
        The modal model the ROM was built from.
    aero : Aerodynamics
        Its aerodynamics (the direct solution of the force refit uses ``aero.method`` as
        interpolation).
    density, velocity : float
        The ROM's flight condition (kg/m^3 and m/s, or slug/ft^3 and ft/s).
    rom : ReducedOrderModel
        From :func:`~.ptransform.build_rom` (not already corrected).
    corner_ratio : float
        Filter corner w_f over the lowest elastic root's |lambda| (> 0, < 1).
    refit_force : bool
        Also refit, per static input, its force on the elastic modes (the input's column of
        B in the elastic-rate rows) by least squares against the direct solution at the
        frequency and the half-power points of every oscillatory root with damping ratio
        below ``zeta_max``, jointly with the filter's amount (0 Hz stays exact). A, the
        kinematic rows and the rigid-body rows of B are not changed.
    zeta_max : float
        Damping-ratio limit of the roots whose neighbourhood is fitted.

    Returns
    -------
    ReducedOrderModel
        With one filter state ``<input>_static_filter`` per static input appended (pole
        -w_f, listed in ``filter_states``); A of the aeroelastic states, the roots, T_hat,
        A_hat and the rigid and elastic state indices unchanged; with ``refit_force`` B,
        B_hat and the station-acceleration rows of D change in the static-input columns.

    Raises
    ------
    ValueError
        If ``corner_ratio`` is outside (0, 1) or the ROM already has filter states.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> m = typical_section(flap=True)
    >>> pure = build_rom(m, 1.225, 15.7, static_correction=False)
    >>> rom = correct_static(m, Aerodynamics(m, "smooth"), 1.225, 15.7, pure)
    >>> rom.state_names[-2:]
    ('flap_static_filter', 'gust_vertical_static_filter')
    """
    if not (0.0 < corner_ratio < 1.0):
        raise ValueError(f"corner_ratio must be between 0 and 1, got {corner_ratio}")
    if np.asarray(rom.filter_states).size:
        raise ValueError("the ROM already has static-filter states")
    static = static_input_names(rom)
    if not static:
        return rom
    wf = corner_ratio * lowest_elastic_root(model, rom)
    delta0 = static_solution(model, aero, density, velocity) - rom_static_response(rom)
    cols = [rom.input_names.index(s) for s in static]
    B, B_hat, D = rom.B.copy(), rom.B_hat.copy(), rom.D.copy()
    delta = delta0.copy()
    if refit_force:
        fit = _refit(model, aero, density, velocity, rom, static, delta0, wf, zeta_max)
        if fit is not None:
            dB, delta = fit  # (n_states, n_static), (n_elastic_outputs, n_static)
            acc_rows, phi = _acceleration_rows(model, rom)
            B[:, cols] += dB
            B_hat[:, cols] += np.linalg.solve(rom.T_hat, dB)
            # station accelerations read e_ddot (the rate rows of z_dot): their feedthrough
            D[np.ix_(acc_rows, cols)] += phi[:, model.elastic_indices] @ dB[_elastic_rate_rows(model, rom)]
    n, m = rom.A.shape[0], len(static)
    A = np.zeros((n + m, n + m))
    A[:n, :n] = rom.A
    A[n:, n:] = -wf * np.eye(m)
    B = np.vstack([B, np.zeros((m, B.shape[1]))])
    B[n + np.arange(m), cols] = wf
    C = np.hstack([rom.C, np.zeros((rom.C.shape[0], m))])
    C[np.ix_(_elastic_output_rows(rom), n + np.arange(m))] = delta
    return dataclasses.replace(
        rom,
        A=A,
        B=B,
        C=C,
        D=D,
        B_hat=B_hat,
        state_names=tuple(rom.state_names) + tuple(s + FILTER_SUFFIX for s in static),
        filter_states=np.arange(n, n + m),
    )


def _elastic_rate_rows(model: ModalModel, rom) -> list[int]:
    return [rom.state_names.index(f"{model.mode_labels[i]}_rate") for i in model.elastic_indices]


def _acceleration_rows(model: ModalModel, rom) -> tuple[list[int], np.ndarray]:
    """Rows of the station-acceleration outputs and their mode shapes (n_rows, N)."""
    rows, phi = [], []
    for s, st in enumerate(model.station_names):
        for a, ax in enumerate("XYZ"):
            name = f"{st}_acc_{ax}"
            if name in rom.output_names:
                rows.append(rom.output_names.index(name))
                phi.append(model.station_modes[s, a])
    return rows, np.array(phi).reshape(len(rows), model.n_modes)


def _refit(model, aero, density, velocity, rom, static, delta0, wf, zeta_max):
    """Least-squares refit of the elastic input force of each static input.

    Unknowns x (per input): a change of the input's column of B in the elastic-rate rows (a
    generalized force on the elastic modes per unit input, divided by the mass; the kinematic
    rows and the rigid-body rows are left alone). Model of the corrected response of the
    elastic outputs at frequency omega: H_rom + sum_i x_i G_i + F (delta0 - sum_i x_i G0_i),
    with G_i the response to a unit entry, G0_i its quasi-static value and
    F = w_f / (i omega + w_f); fitted to the direct solution at omega_n and omega_n +- |sigma_n|
    of every oscillatory root with damping ratio below ``zeta_max``, each output weighted by its
    largest |direct| there and at every oscillatory root's frequency. Returns (dB, delta) or
    None when there is nothing to fit.
    """
    from aeroelastic_jsbsim.method.freqresp import direct_outputs, input_columns

    roots = np.asarray(rom.roots)
    sel = [r for r in roots if r.imag > 0 and -r.real / abs(r) < zeta_max]
    if not sel:
        return None
    rows = _elastic_output_rows(rom)
    outs = [rom.output_names[i] for i in rows]
    w = np.unique([max(r.imag + k * abs(r.real), 0.5 * r.imag) for r in sel for k in (-1, 0, 1)])
    # each output's scale: its largest |direct| at the fit points and at every oscillatory root
    w_all = np.unique(np.concatenate([w, [r.imag for r in roots if r.imag > 0]]))
    n = rom.A.shape[0]
    e = np.asarray(rom.elastic_states, int)
    nx = len(model.elastic_indices)
    E = np.zeros((n, nx))
    E[_elastic_rate_rows(model, rom), np.arange(nx)] = 1.0
    Ce = rom.C[rows]
    s = 1j * w[:, None, None]
    # one resolvent per frequency for the unit forces and for every input's own columns
    Beff = []
    for name in static:
        cols, orders = input_columns(rom, name)
        Beff.append(np.einsum("nc,wc->wn", rom.B[:, cols], (1j * w[:, None]) ** np.array(orders)))
    Beff = np.stack(Beff, axis=-1)  # (nw, n, n_static)
    X = np.empty((w.size, Ce.shape[0], nx + len(static)), complex)  # (nw, n_out, nx + n_static)
    step = max(1, int(RESOLVENT_CHUNK_BYTES // (16 * n * (n + nx + len(static)))))
    for a in range(0, w.size, step):  # a few frequencies at a time: the memory of (nw, n, n) resolvents
        rhs = np.concatenate([np.broadcast_to(E, (len(w[a : a + step]), n, nx)), Beff[a : a + step]], axis=-1)
        X[a : a + step] = Ce @ np.linalg.solve(s[a : a + step] * np.eye(n) - rom.A, rhs)
    G = X[:, :, :nx]
    H_rom = X[:, :, nx:]  # elastic outputs have no feedthrough (D = 0 there)
    G0 = -Ce[:, e] @ np.linalg.solve(rom.A[np.ix_(e, e)], E[e])  # (n_out, nx)
    H_all = direct_outputs(model, density, velocity, static, w_all, outs, aero.method)
    H_dir = H_all[np.searchsorted(w_all, w)]
    F = (wf / (1j * w + wf))[:, None, None]
    M = G - F * G0[None]
    # An input's weights scale whole outputs, so each output's rows (every frequency, real and
    # imaginary parts) can be replaced by their thin-QR factor R_o once for all inputs: the
    # weighted rows are blockdiag(Q_o) [weight_o R_o], Q_o with orthonormal columns, so the
    # least squares below has the same singular values and minimum-norm solution as the one
    # on every row (min(2 nw, nx) rows per output instead of 2 nw: 6x fewer for flex737).
    Q_o, R_o = np.linalg.qr(np.concatenate([M.real, M.imag]).transpose(1, 0, 2))  # per output
    dB = np.zeros((n, len(static)))
    delta = delta0.copy()
    for q in range(len(static)):
        peak = np.max(np.abs(H_all[:, :, q]), axis=0)
        live = peak > 1e-9 * max(float(np.max(peak)), np.finfo(float).tiny)
        if not np.any(live):
            continue
        weight = np.where(live, 1.0 / np.where(live, peak, 1.0), 0.0)
        r = H_dir[:, :, q] - H_rom[:, :, q] - F[:, :, 0] * delta0[None, :, q]  # (nw, n_out)
        r_o = np.einsum("owk,wo->ok", Q_o, np.concatenate([r.real, r.imag]))
        Mq = (R_o * weight[:, None, None]).reshape(-1, nx)
        x = np.linalg.lstsq(Mq, (r_o * weight[:, None]).ravel(), rcond=1e-10)[0]
        dB[:, q] = E @ x
        delta[:, q] = delta0[:, q] - G0 @ x
    return dB, delta
