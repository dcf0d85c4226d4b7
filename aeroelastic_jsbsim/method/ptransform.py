"""The minimum-state p-transform reduced-order model (docs/method.md §4-6, Eq. 8-11, 20, 24).

Each tracked mode (every mode of nonzero in-vacuo frequency) is followed in speed from its
in-vacuo root (speed 0), or from the caller's roots at a neighbouring speed, and its fit
frequency omega_n is iterated until it equals the root's own frequency (p-k style; the root
machinery is :mod:`aeroelastic_jsbsim.method.roots`). The rigid-body modes, and tracked modes whose
root has collapsed onto the real axis, take their states from the real-root system, chosen by
association with those modes (docs/method.md §4). From the converged eigen-solution at
omega_n the model keeps

- the columns of root n, (Phi_R, Phi_I) for a pair, Phi_R for a real root  -> T_hat,
- its block [[sigma, omega], [-omega, sigma]] (or [sigma])                -> A_hat,
- the rows of root n of T_bar(omega_n)^-1 B_bar(omega_n)                    -> B_hat,

and returns to physical coordinates with A = T_hat A_hat T_hat^-1, B = T_hat B_hat
(Eq. 24). The eigenvalues of A are the converged roots exactly (a similarity transform), and
A, B are in physical coordinates, so they can be interpolated between flight conditions.
There are no aerodynamic lag states: the state dimension is that of the structural model.

Rows of T_bar^-1 for a pair: with V the complex eigenvectors at omega_n and W = V^-1, a real
state eta = sum_j c_j v_j has c_j = w_j eta and c_j v_j + conj(c_j v_j) =
2 Re(c_j) Phi_R - 2 Im(c_j) Phi_I, so the rows are 2 Re w_j and -2 Im w_j.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.aero import Aerodynamics, real_root_omega
from aeroelastic_jsbsim.method.body_axes import BodyAxisSystem
from aeroelastic_jsbsim.method.flutter import (
    above_table,
    input_names,
    mfp_input_matrix,
    mfp_qep,
    mfp_state_matrices,
    mfp_system_at,
    rigid_body_modes,
    warn_above_table,
)
from aeroelastic_jsbsim.method.roots import (
    Root,
    _rayleigh,
    converge_roots,
    fill_real_roots,
    follow_roots,
    in_vacuo_guesses,
    roots_from_vacuum,
)
from aeroelastic_jsbsim.method.statespace import ReducedOrderModel, input_layout, output_rows
from aeroelastic_jsbsim.model.modal import ModalModel

AXES = ("mfp", "body")


@dataclass
class _System:
    """A frequency-dependent first-order system: A(omega), B(omega), layout, outputs."""

    n_states: int
    state_names: tuple[str, ...]
    A: callable
    B: callable
    qep: object
    guesses: list
    accel_S: np.ndarray  # e_ddot = S z_dot + K z
    accel_K: np.ndarray
    disp_rows: np.ndarray  # state index of each elastic displacement
    rigid_states: np.ndarray
    elastic_states: np.ndarray
    state_mode: np.ndarray  # model index of the mode each state belongs to


def _mfp_system(model, aero, density, velocity) -> _System:
    n = model.n_modes
    labels = model.mode_labels
    names = tuple([f"{lab}_rate" for lab in labels] + list(labels))
    S = np.zeros((n, 2 * n))
    S[:, :n] = np.eye(n)
    el = model.elastic_indices
    rig = model.rigid_indices
    return _System(
        2 * n,
        names,
        lambda om: mfp_state_matrices(model, aero, density, velocity, om),
        lambda om: mfp_input_matrix(model, aero, density, velocity, om),
        mfp_qep(model, aero, density, velocity),
        in_vacuo_guesses(model),
        S,
        np.zeros((n, 2 * n)),
        n + el,
        np.concatenate([rig, n + rig]).astype(int),
        np.concatenate([el, n + el]).astype(int),
        np.concatenate([np.arange(n), np.arange(n)]),
    )


def _body_system(model, aero, density, velocity) -> _System:
    bs = BodyAxisSystem(model, aero, density, velocity)
    lay = bs.layout
    ns = bs.n_states
    guesses = []
    base = in_vacuo_guesses(model)
    for i in range(model.n_modes):
        vec = np.zeros(ns, complex)
        if i in lay.rigid_modes:
            vec[lay.rate_pos[i]] = 1.0
            guesses.append((0.0, 0j, vec))
        else:
            w, lam, v = base[i]
            n = model.n_modes
            vec[lay.rate_pos] = v[:n]
            vec[lay.disp_pos] = v[n:][lay.disp_modes]
            guesses.append((w, lam, vec))
    S, K = bs.acceleration_map()
    nr = lay.n_rigid_states
    state_mode = np.empty(ns, int)
    state_mode[lay.rate_pos] = np.arange(model.n_modes)
    state_mode[lay.disp_pos] = lay.disp_modes
    return _System(
        ns,
        lay.state_names,
        bs.state_matrices,
        bs.input_matrix,
        bs.quadratic_form(),
        guesses,
        S,
        K,
        lay.disp_pos[len(lay.angle_modes) :],
        np.arange(nr),
        np.arange(nr, ns),
        state_mode,
    )


def _system_at(model, aero, density, axes):
    """Velocity -> (sysfun, qep, omega_real) of the MFP or body-axis system."""
    if axes == "mfp":
        return mfp_system_at(model, aero, density)

    def at(vel):
        bs = BodyAxisSystem(model, aero, density, vel)
        return bs.state_matrices, bs.quadratic_form(), real_root_omega(model, vel)

    return at


def converged_roots(
    model: ModalModel,
    density: float,
    velocity: float,
    axes: str = "mfp",
    interpolation: str = "linear",
    guesses=None,
    tol: float = 1e-11,
    *,
    from_velocity: float | None = None,
    path=None,
):
    """Converge the complete root set at one condition, one root per tracked mode.

    docs/method.md §4, §15.

    Every mode of nonzero in-vacuo frequency is tracked: followed in speed from its in-vacuo
    root at speed 0 (default), or from ``guesses`` (its root at ``from_velocity``, e.g. a
    sweep's), or through the speeds of ``path`` (increasing, ending below ``velocity``). The
    states left (rigid-body modes, tracked modes whose root collapsed onto the real axis) are
    filled from the real-root system by association with those modes
    (:func:`~.roots.fill_real_roots`).

    Parameters
    ----------
    model : ModalModel
        The modal model (its own units).
    density : float
        Air density (kg/m^3 or slug/ft^3), > 0.
    velocity : float
        True airspeed U (m/s or ft/s), > 0.
    axes : {"mfp", "body"}
        Mean-flight-path axes (docs/method.md §3) or body axes (§5; needs rigid-body modes).
    interpolation : {"linear", "smooth"}
        Interpolation of the GAF tables in k.
    guesses : sequence of (float, complex, numpy.ndarray), optional
        Per tracked mode (omega rad/s, eigenvalue 1/s, state vector shape (n_states,)), in
        the order of the modes of nonzero in-vacuo frequency. Without ``from_velocity`` they
        are converged at ``velocity`` directly.
    tol : float
        Relative convergence tolerance of each root.
    from_velocity : float, optional
        The speed (m/s or ft/s) at which ``guesses`` are roots: followed from there.
    path : sequence of float, optional
        Speeds (m/s or ft/s) to pass through from the in-vacuo roots (an independent path).

    Returns
    -------
    roots : list of roots.Root
        The roots filling the n_states states.
    system : object
        The MFP or body-axis system at the condition (its ``A(omegas)``, ``B(omega)``).
    aero : Aerodynamics
        The aerodynamics it was built with.

    Raises
    ------
    ConvergenceError, ValueError
        Naming the mode and the condition, when a mode cannot be followed or the states
        cannot be filled one to one.
    """
    if axes not in AXES:
        raise InputError(f"axes must be one of {AXES}, got {axes!r}")
    if not (density > 0 and np.isfinite(density)):
        raise InputError(f"density must be positive and finite, got {density}")
    if not (velocity > 0 and np.isfinite(velocity)):
        raise InputError(f"velocity must be positive and finite, got {velocity}")
    aero = Aerodynamics(model, interpolation)
    system = (_mfp_system if axes == "mfp" else _body_system)(model, aero, density, velocity)
    system_at = _system_at(model, aero, density, axes)
    om_r = real_root_omega(model, velocity)
    rigid = rigid_body_modes(model)
    tracked = np.flatnonzero(~rigid)
    base = [system.guesses[i] for i in tracked]
    where = f"{model.source}: {axes}-axis roots at velocity {velocity:g}"

    def describe(j):
        i = tracked[j]
        return f"{model.source}: mode {i + 1} ({model.mode_labels[i]}), {axes} axes"

    if guesses is not None and from_velocity is None:
        roots = converge_roots(system.A, guesses, om_r, tol, describe=describe, qep=system.qep)
    elif guesses is not None:
        sysfun0, qep0, om_r0 = system_at(from_velocity)
        start = converge_roots(sysfun0, guesses, om_r0, tol, describe=describe, qep=qep0)
        roots = follow_roots(system_at, float(from_velocity), float(velocity), start, tol, describe)
    elif path is not None:
        pts = [float(x) for x in path if 0 < x < velocity] + [float(velocity)]
        roots = roots_from_vacuum(system_at, pts[0], base, tol, describe)
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            roots = follow_roots(system_at, a, b, roots, tol, describe)
    else:
        roots = roots_from_vacuum(system_at, float(velocity), base, tol, describe)
    named = [(f"mode {tracked[j] + 1} ({model.mode_labels[tracked[j]]})", r) for j, r in enumerate(roots)]
    warn_above_table(
        model, aero, above_table(aero, named, velocity), f"p-transform at velocity {velocity:g}, {axes} axes"
    )
    # states of the real-branch modes: rigid ones and tracked ones that collapsed
    real_modes = set(np.flatnonzero(rigid)) | {int(tracked[j]) for j, r in enumerate(roots) if r.is_real}
    branch = np.isin(system.state_mode, sorted(real_modes))
    full = fill_real_roots(
        system.A, list(roots), system.n_states, om_r, where, tol, system.qep, branch_states=branch
    )
    return full, system, aero


def build_rom(
    model: ModalModel,
    density: float,
    velocity: float,
    axes: str = "mfp",
    interpolation: str = "linear",
    guesses=None,
    tol: float = 1e-11,
    *,
    from_velocity: float | None = None,
    static_correction: bool = True,
) -> ReducedOrderModel:
    """Build the p-transform reduced-order model at one flight condition (docs/method.md §4-6).

    Parameters
    ----------
    model : ModalModel
        The modal model (units are its own).
    density : float
        Air density (kg/m^3 or slug/ft^3).
    velocity : float
        True airspeed U (m/s or ft/s).
    axes : {"mfp", "body"}
        Mean-flight-path axes (docs/method.md §3) or body axes (§5; needs rigid-body modes).
    interpolation : {"linear", "smooth"}
        Interpolation of the GAF tables in k.
    guesses : sequence of (float, complex, numpy.ndarray), optional
        Per tracked mode (omega rad/s, eigenvalue 1/s, state vector) to start from, e.g. the
        roots at a neighbouring flight condition (see :func:`converged_roots`).
    tol : float
        Relative convergence tolerance of each root.
    from_velocity : float, optional
        The speed (m/s or ft/s) at which ``guesses`` are roots; they are followed from there.
    static_correction : bool
        Add the 0 Hz correction of docs/method.md §10
        (:func:`~.static_correction.correct_static`: one input-filter state per static input;
        the eigenvalues of the aeroelastic part stay the p-k roots). On by default; False
        gives the paper's pure form (Eq. 8-11).

    Returns
    -------
    ReducedOrderModel
        The model, with one root (a pair, or real roots) per mode.

    Raises
    ------
    ConvergenceError, ValueError
        Naming the mode and the condition, when it cannot be built.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> rom = build_rom(typical_section(), 1.225, 50.0)
    >>> rom.n_states, rom.block_sizes.tolist(), [rom.state_names[i] for i in rom.filter_states]
    (5, [2, 2], ['gust_vertical_static_filter'])
    >>> build_rom(typical_section(), 1.225, 50.0, static_correction=False).n_states  # the paper's form
    4
    """
    roots, system, _ = converged_roots(
        model, density, velocity, axes, interpolation, guesses, tol, from_velocity=from_velocity
    )
    ns = system.n_states
    # Order: the real group first (rigid-body-like, low frequency), then pairs by frequency.
    reals = [r for r in roots if r.is_real]
    pairs = sorted((r for r in roots if not r.is_real), key=lambda r: (r.eigenvalue.imag, r.eigenvalue.real))
    n_real = len(reals)
    om_r = reals[0].omega if reals else real_root_omega(model, velocity)
    T = np.zeros((ns, ns))
    Ahat = np.zeros((ns, ns))
    Bhat = np.zeros((ns, len(input_names(model))))
    real_eigs = np.zeros(0, complex)
    if n_real:
        A_r = system.A(np.array([om_r]))[0]
        Q1, T11, rows = _real_group(A_r, [r.eigenvalue for r in reals], model.source)
        T[:, :n_real] = Q1
        Ahat[:n_real, :n_real] = T11
        Bhat[:n_real] = rows @ system.B(om_r)
        real_eigs = np.sort_complex(np.linalg.eigvals(T11))
    roots = [Root(complex(e.real, 0.0), None, om_r, 0, True) for e in real_eigs] + pairs
    omegas = np.array([r.omega for r in roots])
    uniq, inv = np.unique(omegas, return_inverse=True)
    mats = system.A(uniq)
    blocks = [1] * n_real + [2] * len(pairs)
    starts = np.concatenate([[0], np.cumsum(blocks)[:-1]]).astype(int)
    if pairs:
        idx = np.arange(n_real, len(roots))
        mp = mats[inv[idx]]
        lam = np.array([r.eigenvalue for r in pairs])
        v = np.stack([r.vector for r in pairs])
        # refine the right pair at exactly this matrix, then the left one (rows of V^-1)
        lam, v = _rayleigh(mp, lam, v, steps=1)
        _, y = _rayleigh(np.conj(np.swapaxes(mp, 1, 2)), lam.conj(), v.conj(), steps=3)
        rows = y.conj() / np.einsum("ij,ij->i", y.conj(), v)[:, None]
        us = np.unique(inv[idx])
        Bs = dict(zip(us, system.B(uniq[us]), strict=True))
        for q, n in enumerate(idx):
            c = starts[n]
            T[:, c], T[:, c + 1] = v[q].real, v[q].imag
            sg, om = lam[q].real, lam[q].imag
            Ahat[c : c + 2, c : c + 2] = [[sg, om], [-om, sg]]
            Bhat[c : c + 2] = np.vstack([2 * rows[q].real, -2 * rows[q].imag]) @ Bs[inv[n]]
            roots[n] = Root(complex(lam[q]), v[q], roots[n].omega, roots[n].iterations, False)
    col = int(sum(blocks))
    if col != ns:
        raise InputError(f"{model.source}: roots fill {col} of {ns} states")
    cond = np.linalg.cond(T)
    if not np.isfinite(cond) or cond > 1e13:
        raise InputError(
            f"{model.source}: the p-transform matrix T_hat is singular (condition {cond:.2e}) at "
            f"velocity {velocity:g}, {axes} axes: two roots share an eigenvector"
        )
    Tinv = np.linalg.inv(T)
    A = T @ Ahat @ Tinv
    B = T @ Bhat
    coupling = _coupling(T, Tinv, mats, inv, blocks, [r.eigenvalue for r in roots])

    # Outputs: elastic displacements, then station accelerations, e_ddot = S (A z + B d) + K z.
    acc = (None, None)
    if model.station_names:
        phi = model.station_modes.reshape(-1, model.n_modes)
        acc = (phi @ (system.accel_S @ A + system.accel_K), phi @ system.accel_S @ B)
    C, D, out_names = output_rows(model, ns, B.shape[1], system.disp_rows, *acc)
    uniq_roots = np.array([r.eigenvalue for r in roots])
    layout = input_layout(model)
    rom = ReducedOrderModel(
        A=A,
        B=B,
        C=C,
        D=D,
        state_names=system.state_names,
        input_names=layout.names,
        output_names=out_names,
        axes=axes,
        density=float(density),
        velocity=float(velocity),
        mach=float(model.mach),
        units=model.units,
        roots=uniq_roots,
        block_sizes=np.array(blocks),
        fit_omegas=omegas,
        T_hat=T,
        A_hat=Ahat,
        B_hat=Bhat,
        offdiagonal_coupling=coupling,
        rigid_states=system.rigid_states,
        elastic_states=system.elastic_states,
        input_order=layout.order,
        input_base=layout.base,
        input_kinds=layout.kinds,
    )
    if static_correction:
        from aeroelastic_jsbsim.method.static_correction import correct_static

        rom = correct_static(model, Aerodynamics(model, interpolation), density, velocity, rom)
    return rom


def _real_group(A: np.ndarray, chosen, source: str):
    """Invariant subspace of the chosen real eigenvalues of A: (Q1, T11, rows).

    ``chosen`` are the real roots taken for the real-branch modes (by association, not by
    count): each is matched to the nearest eigenvalue of A. Ordered real Schur form
    A = Q [[T11, T12], [0, T22]] Q^T with that group leading; X solving T11 X - X T22 = -T12
    block-diagonalises it, so the group's columns of T_bar are Q1 = Q[:, :m], its rows of
    T_bar^-1 are [I, -X] Q^T and its block is T11. Repeated and defective real roots need no
    special case.
    """
    n = A.shape[0]
    m = len(chosen)
    w = np.linalg.eigvals(A)
    free = np.ones(n, bool)
    sel = []
    for lam in chosen:
        d = np.where(free, np.abs(w - lam), np.inf)
        j = int(np.argmin(d))
        free[j] = False
        sel.append(j)
    picked = w[sel]
    others = w[free]
    tol = 1e-9 * max(1.0, float(np.max(np.abs(w))))

    def select(re, im):
        z = complex(re, im)
        dp = np.min(np.abs(picked - z)) if picked.size else np.inf
        do = np.min(np.abs(others - z)) if others.size else np.inf
        return dp <= do and dp <= max(tol, 1e-3 * do)

    Tm, Q, sdim = scipy.linalg.schur(A, output="real", sort=select)
    if sdim != m:
        raise InputError(f"{source}: the real-root group has {sdim} eigenvalues, {m} expected")
    T11, T12, T22 = Tm[:m, :m], Tm[:m, m:], Tm[m:, m:]
    X = scipy.linalg.solve_sylvester(T11, -T22, -T12) if m < n else np.zeros((m, 0))
    rows = np.hstack([np.eye(m), -X]) @ Q.T
    return Q[:, :m], T11, rows


def _coupling(T, Tinv, mats, inv, blocks, roots) -> np.ndarray:
    """Neglected coupling of each block (docs/method.md §4).

    The rows of block n of T_hat^-1 A_bar(omega_n) T_hat hold the block itself and the
    coupling C_nm to every other block m, which the p-transform neglects. The size of the
    coupling is measured scale-free (independent of how the eigenvectors are normalised) by
    max over m of sqrt(|C_nm| |C_mn|) / |lambda_n - lambda_m| (Frobenius norms): first-order
    perturbation theory moves root n by about that ratio squared times |lambda_n - lambda_m|.
    Blocks converged at the same fit frequency are uncoupled exactly and are skipped.
    """
    blocks = np.asarray(blocks)
    starts = np.concatenate([[0], np.cumsum(blocks)[:-1]]).astype(int)
    full = np.vstack([Tinv[c : c + s] @ mats[u] @ T for c, s, u in zip(starts, blocks, inv, strict=True)])
    sq = np.add.reduceat(np.add.reduceat(full**2, starts, axis=0), starts, axis=1)
    norms = np.sqrt(sq)
    prod = np.sqrt(norms * norms.T)
    lam = np.asarray(roots)
    gap = np.abs(lam[:, None] - lam[None, :])
    inv = np.asarray(inv)
    skip = (inv[:, None] == inv[None, :]) | (gap == 0)
    ratio = np.where(skip, 0.0, prod / np.where(gap > 0, gap, 1.0))
    return ratio.max(axis=1) if ratio.size else np.zeros(0)


INDEPENDENT_PATH = np.geomspace(1.0 / 20.0, 1.0, 13)[:-1]
"""Speeds (fractions of the target) of the independent p-k continuation of :func:`independent_roots`."""


def independent_roots(
    model: ModalModel,
    density: float,
    velocity: float,
    axes: str = "mfp",
    interpolation: str = "linear",
    tol: float = 1e-11,
) -> np.ndarray:
    """The p-k roots at one condition by an independent continuation (docs/method.md §15).

    The roots are followed from the in-vacuo roots through the fixed speeds
    ``velocity * INDEPENDENT_PATH`` (a sweep's path, not the build's adaptive one), with fresh
    aerodynamics, and completed as the ROM's are. Comparing them with the ROM's eigenvalues
    (:func:`root_distance`) checks that the ROM's roots do not depend on how they were reached.

    Parameters
    ----------
    model : ModalModel
        The modal model (its own units).
    density : float
        Air density (kg/m^3 or slug/ft^3).
    velocity : float
        True airspeed U (m/s or ft/s).
    axes : {"mfp", "body"}
        The axes of the system.
    interpolation : {"linear", "smooth"}
        Interpolation of the GAF tables in k.
    tol : float
        Relative convergence tolerance of each root.

    Returns
    -------
    numpy.ndarray of complex, shape (n_roots,)
        Im >= 0, sorted by (Im, Re): one per block of the ROM (1/s).
    """
    roots, _, _ = converged_roots(
        model, density, velocity, axes, interpolation, tol=tol, path=velocity * INDEPENDENT_PATH
    )
    return np.array(sorted((r.eigenvalue for r in roots), key=lambda z: (z.imag, z.real)), complex)


def root_distance(eigenvalues, roots) -> float:
    """Largest relative distance between two root sets, both ways (conjugates included).

    Each root of either set is compared with the nearest of the other, relative to
    max(|root|, 1e-3 max |root|) (zero roots are compared absolutely at that scale).

    Parameters
    ----------
    eigenvalues, roots : array_like of complex, shape (n,), (n_roots,)
        The two root sets (1/s); each is completed with its conjugates.

    Returns
    -------
    float
        The largest relative distance (0 for two empty sets, inf for one empty set).

    Examples
    --------
    >>> root_distance([-1 + 10j], [-1 - 10j])
    0.0
    """
    a = np.asarray(eigenvalues, complex)
    b = np.asarray(roots, complex)
    a = np.concatenate([a, a.conj()])
    b = np.concatenate([b, b.conj()])
    if a.size == 0 or b.size == 0:
        return 0.0 if a.size == b.size else float("inf")
    scale = max(1.0, float(np.max(np.abs(np.concatenate([a, b])))))
    d = np.abs(a[:, None] - b[None, :])
    ea = d.min(axis=1) / np.maximum(np.abs(a), 1e-3 * scale)
    eb = d.min(axis=0) / np.maximum(np.abs(b), 1e-3 * scale)
    return float(max(ea.max(), eb.max()))
