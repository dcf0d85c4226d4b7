"""The minimum-state p-transform reduced-order model (METHOD.md Sections 4 and 6, Eq. 8-11, 20, 24).

For each root n the fit frequency omega_n is iterated until it equals the root's own
frequency (p-k style); from the converged eigen-solution at omega_n the model keeps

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

from dataclasses import dataclass, field

import numpy as np

from .aero import Aerodynamics
from .body_axes import BodyAxisSystem
from .flutter import (
    REAL_ROOT_TOL,
    Root,
    converge_roots,
    fill_real_roots,
    in_vacuo_guesses,
    input_names,
    mac,
    mfp_input_matrix,
    mfp_state_matrices,
)
from .modal import ModalModel

AXES = ("mfp", "body")


@dataclass
class ReducedOrderModel:
    """State-space model z_dot = A z + B delta, y = C z + D delta (METHOD.md Section 6).

    Units are the model's own (SI or US), angles in radians, time in seconds. States and
    inputs are perturbations from the reference flight condition.

    Attributes
    ----------
    A, B, C, D : state, input, output and feedthrough matrices.
    state_names, input_names, output_names : labels of z, delta and y. Inputs: ``<c>``,
        ``<c>_rate``, ``<c>_accel`` per control (rad, rad/s, rad/s^2), ``gust_<g>``,
        ``gust_<g>_rate`` per gust (wg/U, its rate). Outputs: elastic displacements
        ``<mode>``, then station accelerations ``<station>_acc_X|Y|Z`` in the paper's axes
        (X aft, Y starboard, Z up; what an accelerometer reads, less gravity).
    axes : "mfp" or "body".
    roots : converged p-transform roots (Im >= 0), one per block, in block order.
    block_sizes : 2 for a complex pair, 1 for a real root.
    T_hat, A_hat, B_hat : the transform (Eq. 10-11) and the block-diagonal system.
    offdiagonal_coupling : per block, the scale-free size of the neglected coupling to the
        other blocks (see ``_coupling``).
    rigid_states, elastic_states : indices into the state vector (body axes; in MFP axes
        the rigid-body modes' rates and displacements).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    axes: str
    density: float
    velocity: float
    mach: float
    units: str
    roots: np.ndarray
    block_sizes: np.ndarray
    fit_omegas: np.ndarray
    T_hat: np.ndarray = field(repr=False)
    A_hat: np.ndarray = field(repr=False)
    B_hat: np.ndarray = field(repr=False)
    offdiagonal_coupling: np.ndarray = field(repr=False)
    rigid_states: np.ndarray = field(repr=False)
    elastic_states: np.ndarray = field(repr=False)

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def qbar(self) -> float:
        return 0.5 * self.density * self.velocity**2

    @property
    def max_offdiagonal_coupling(self) -> float:
        return float(np.max(self.offdiagonal_coupling)) if self.offdiagonal_coupling.size else 0.0

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A (all of them, conjugates included)."""
        return np.linalg.eigvals(self.A)

    def root_error(self) -> float:
        """Largest relative distance from each converged root to the nearest eigenvalue of A."""
        eig = self.eigenvalues()
        scale = max(1.0, float(np.max(np.abs(self.roots)))) if self.roots.size else 1.0
        errs = [np.min(np.abs(eig - r)) / max(abs(r), 1e-3 * scale) for r in self.roots]
        return float(max(errs)) if errs else 0.0

    def index(self, name: str, kind: str = "state") -> int:
        names = {"state": self.state_names, "input": self.input_names, "output": self.output_names}[kind]
        try:
            return names.index(name)
        except ValueError:
            raise KeyError(f"no {kind} named {name!r}; {kind}s are {', '.join(names)}") from None

    def save(self, path) -> None:
        """Write the model's matrices and names to an ``.npz`` file (atomically)."""
        from pathlib import Path

        path = Path(path)
        tmp = path.with_name(path.name + ".partial")
        with open(tmp, "wb") as fh:
            np.savez(
                fh,
                A=self.A,
                B=self.B,
                C=self.C,
                D=self.D,
                state_names=np.array(self.state_names, str),
                input_names=np.array(self.input_names, str),
                output_names=np.array(self.output_names, str),
                axes=np.array(self.axes),
                density=self.density,
                velocity=self.velocity,
                mach=self.mach,
                units=np.array(self.units),
                roots=self.roots,
                block_sizes=self.block_sizes,
                T_hat=self.T_hat,
                A_hat=self.A_hat,
                B_hat=self.B_hat,
            )
        tmp.replace(path)


def real_root_omega(model: ModalModel, velocity: float) -> float:
    """Fit frequency of real roots: 0 (the k -> 0 limit) or model.real_root_k (METHOD.md Sec. 5)."""
    return 0.0 if model.real_root_k is None else model.real_root_k * velocity / model.ref_length


@dataclass
class _System:
    """A frequency-dependent first-order system: A(omega), B(omega), layout, outputs."""

    n_states: int
    state_names: tuple[str, ...]
    A: callable
    B: callable
    guesses: list
    accel_S: np.ndarray  # e_ddot = S z_dot + K z
    accel_K: np.ndarray
    disp_rows: np.ndarray  # state index of each elastic displacement
    rigid_states: np.ndarray
    elastic_states: np.ndarray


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
        in_vacuo_guesses(model),
        S,
        np.zeros((n, 2 * n)),
        n + el,
        np.concatenate([rig, n + rig]).astype(int),
        np.concatenate([el, n + el]).astype(int),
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
    return _System(
        ns,
        lay.state_names,
        bs.state_matrices,
        bs.input_matrix,
        guesses,
        S,
        K,
        lay.disp_pos[len(lay.angle_modes) :],
        np.arange(nr),
        np.arange(nr, ns),
    )


def converged_roots(
    model: ModalModel,
    density: float,
    velocity: float,
    axes: str = "mfp",
    interpolation: str = "linear",
    guesses=None,
    tol: float = 1e-11,
):
    """The complete converged root set at one condition: list of Root filling the state.

    One root per mode is iterated p-k style from ``guesses`` (default: in-vacuo values),
    then the set is completed with the real roots at the real-root frequency.
    Returns (roots, system, aero).
    """
    if axes not in AXES:
        raise ValueError(f"axes must be one of {AXES}, got {axes!r}")
    if not (density > 0 and np.isfinite(density)):
        raise ValueError(f"density must be positive and finite, got {density}")
    if not (velocity > 0 and np.isfinite(velocity)):
        raise ValueError(f"velocity must be positive and finite, got {velocity}")
    aero = Aerodynamics(model, interpolation)
    system = (_mfp_system if axes == "mfp" else _body_system)(model, aero, density, velocity)
    om_r = real_root_omega(model, velocity)
    if guesses is None:
        # Elastic modes start from their in-vacuo roots; the low-frequency (rigid-body) roots
        # are found from the real-root system by fill_real_roots below.
        wmax = max(g[0] for g in system.guesses)
        guesses = [g for g in system.guesses if g[0] > 1e-4 * wmax]
    roots = converge_roots(
        system.A,
        guesses,
        om_r,
        tol,
        describe=lambda i: f"root {i + 1} at velocity {velocity:g}, {axes} axes",
    )
    where = f"{model.source}: {axes}-axis roots at velocity {velocity:g}"
    roots = fill_real_roots(system.A, roots, system.n_states, om_r, where)
    return roots, system, aero


def build_rom(
    model: ModalModel,
    density: float,
    velocity: float,
    axes: str = "mfp",
    interpolation: str = "linear",
    guesses=None,
    tol: float = 1e-11,
) -> ReducedOrderModel:
    """Build the p-transform reduced-order model at one flight condition (METHOD.md Sec. 4-6).

    Parameters
    ----------
    model : ModalModel (units are its own).
    density : air density (kg/m^3 or slug/ft^3).
    velocity : true airspeed U (m/s or ft/s).
    axes : "mfp" (mean-flight-path axes, Sec. 3) or "body" (Sec. 5; needs rigid-body modes).
    interpolation : "linear" or "smooth" in k.
    guesses : optional per-mode (omega, eigenvalue, state vector) to start from, e.g. the
        roots at a neighbouring flight condition.

    Returns
    -------
    ReducedOrderModel
    """
    roots, system, _ = converged_roots(model, density, velocity, axes, interpolation, guesses, tol)
    ns = system.n_states
    # Order: real roots first (rigid-body-like, low frequency), then pairs by frequency.
    roots = sorted(roots, key=lambda r: (not r.is_real, r.eigenvalue.imag, r.eigenvalue.real))
    omegas = np.array([r.omega for r in roots])
    uniq, inv = np.unique(omegas, return_inverse=True)
    mats = system.A(uniq)
    w_all, V_all = np.linalg.eig(mats)
    T = np.zeros((ns, ns))
    Ahat = np.zeros((ns, ns))
    Bhat = np.zeros((ns, len(input_names(model))))
    blocks = [1 if r.is_real else 2 for r in roots]
    starts = np.concatenate([[0], np.cumsum(blocks)[:-1]]).astype(int)
    for u in range(uniq.size):
        basis, pairs, reals, chains = _real_basis(mats[u], w_all[u], V_all[u])
        left = np.linalg.inv(basis)
        Bu = system.B(float(uniq[u]))
        members = [n for n in range(len(roots)) if inv[n] == u]
        free_real = list(reals)  # (eigen index, basis column), in cluster order
        for n in members:
            r, c = roots[n], starts[n]
            if r.is_real:
                cand = [
                    t
                    for t in free_real
                    if abs(w_all[u][t[0]].real - r.eigenvalue.real) <= 1e-7 * max(1.0, abs(r.eigenvalue))
                ]
                if not cand:
                    raise ValueError(
                        f"{model.source}: real root {r.eigenvalue.real:.6g} not found at its fit frequency"
                    )
                t = cand[0]
                free_real.remove(t)
                T[:, c] = basis[:, t[1]]
                Ahat[c, c] = r.eigenvalue.real
                rows = left[t[1]][None, :]
                r._column = t[1]
            else:
                j = _match(w_all[u], V_all[u], r)
                cols = pairs[j]
                T[:, c : c + 2] = basis[:, cols]
                sg, om = w_all[u][j].real, w_all[u][j].imag
                Ahat[c : c + 2, c : c + 2] = [[sg, om], [-om, sg]]
                rows = left[cols]
            Bhat[c : c + blocks[n]] = rows @ Bu
        # Jordan chains of defective real roots: A x2 = lam x2 + x1
        col_of = {roots[n]._column: starts[n] for n in members if roots[n].is_real}
        for c1, c2 in chains:
            if c1 in col_of and c2 in col_of:
                Ahat[col_of[c1], col_of[c2]] = 1.0
    col = int(sum(blocks))
    if col != ns:
        raise ValueError(f"{model.source}: roots fill {col} of {ns} states")
    cond = np.linalg.cond(T)
    if not np.isfinite(cond) or cond > 1e13:
        raise ValueError(
            f"{model.source}: the p-transform matrix T_hat is singular (condition {cond:.2e}) at "
            f"velocity {velocity:g}, {axes} axes: two roots share an eigenvector"
        )
    Tinv = np.linalg.inv(T)
    A = T @ Ahat @ Tinv
    B = T @ Bhat
    coupling = _coupling(T, Tinv, mats, inv, blocks, [r.eigenvalue for r in roots])

    # Outputs: elastic displacements, then station accelerations.
    el_modes = model.elastic_indices
    C_rows = [np.eye(ns)[system.disp_rows]]
    D_rows = [np.zeros((len(system.disp_rows), B.shape[1]))]
    out_names = [model.mode_labels[i] for i in el_modes]
    if model.station_names:
        acc_A = system.accel_S @ A + system.accel_K  # e_ddot = S (A z + B d) + K z
        acc_B = system.accel_S @ B
        phi = model.station_modes.reshape(-1, model.n_modes)
        C_rows.append(phi @ acc_A)
        D_rows.append(phi @ acc_B)
        out_names += [f"{s}_acc_{ax}" for s in model.station_names for ax in "XYZ"]
    uniq_roots = np.array([r.eigenvalue for r in roots])
    return ReducedOrderModel(
        A=A,
        B=B,
        C=np.vstack(C_rows),
        D=np.vstack(D_rows),
        state_names=system.state_names,
        input_names=tuple(input_names(model)),
        output_names=tuple(out_names),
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
    )


def _real_basis(A: np.ndarray, w: np.ndarray, V: np.ndarray):
    """A real basis of eigenvectors of A: (basis, pairs, reals, chains).

    ``pairs[j]`` = the two basis columns (Phi_R, Phi_I) of eigenvalue j (Im > 0);
    ``reals`` = list of (eigen index, basis column) of the real eigenvalues; ``chains`` =
    (column of x1, column of x2) for defective real eigenvalues, where the eigen-solver's
    repeated vector is replaced by a generalized eigenvector x2, (A - lam I) x2 = x1 (a rigid
    mode with no aerodynamic force, such as fore-aft f in mean-flight-path axes, moves as
    f0 + u t: a Jordan block, not two eigenvectors).
    """
    n = A.shape[0]
    basis = np.zeros((n, n))
    pairs, reals, chains = {}, [], []
    col = 0
    real_idx = []
    for j in np.argsort(w.real):
        lam = complex(w[j])
        if abs(lam.imag) <= REAL_ROOT_TOL * max(1.0, abs(lam)):
            real_idx.append(j)
        elif lam.imag > 0:
            v = V[:, j]
            basis[:, col], basis[:, col + 1] = v.real, v.imag
            pairs[j] = [col, col + 1]
            col += 2
    # cluster repeated real eigenvalues and repair defective ones
    done = set()
    for j in real_idx:
        if j in done:
            continue
        lam = w[j].real
        cl = [t for t in real_idx if t not in done and abs(w[t].real - lam) <= 1e-7 * max(1.0, abs(lam))]
        done.update(cl)
        if len(cl) == 1:
            v = np.real(V[:, cl[0]])
            basis[:, col] = v / np.linalg.norm(v)
            reals.append((cl[0], col))
            col += 1
            continue
        # A repeated real eigenvalue: its eigenvectors are the null space of A - lam I
        # (the eigen-solver's vectors are unreliable there). Fewer null vectors than the
        # multiplicity means a defective eigenvalue: complete it with generalized vectors.
        M = A - lam * np.eye(n)
        _, s_, vt = np.linalg.svd(M)
        g = int(np.sum(s_ <= 1e-12 * max(s_[0], 1.0)))
        g = min(len(cl), max(g, 1))
        null = vt[n - g :].T
        k = 0
        for v in null.T:
            basis[:, col] = v
            reals.append((cl[k], col))
            k += 1
            col += 1
            if k < len(cl) and len(cl) - g > len([c for c in chains if c[0] >= col - k]):
                x = np.linalg.lstsq(M, v, rcond=None)[0]
                x -= null @ (null.T @ x)
                basis[:, col] = x
                reals.append((cl[k], col))
                chains.append((col - 1, col))
                k += 1
                col += 1
    if col != n:
        raise ValueError(f"eigenvector basis has {col} of {n} columns")
    return basis, pairs, reals, chains


def _match(w: np.ndarray, V: np.ndarray, r: Root) -> int:
    """Index of root r among the eigenvalues w (with eigenvectors V) at its fit frequency."""
    d = np.abs(w - r.eigenvalue)
    tol = 1e-6 * max(1.0, abs(r.eigenvalue))
    cand = np.flatnonzero(d <= max(tol, d.min() * (1 + 1e-9)))
    if r.is_real:
        cand = np.array([j for j in cand if abs(w[j].imag) <= REAL_ROOT_TOL * max(1.0, abs(w[j]))] or cand)
    if cand.size > 1:
        return int(cand[np.argmax(mac(V[:, cand], r.vector))])
    return int(cand[0])


def _coupling(T, Tinv, mats, inv, blocks, roots) -> np.ndarray:
    """Neglected coupling of each block (METHOD.md Section 4).

    The rows of block n of T_hat^-1 A_bar(omega_n) T_hat hold the block itself and the
    coupling C_nm to every other block m, which the p-transform neglects. The size of the
    coupling is measured scale-free (independent of how the eigenvectors are normalised) by
    max over m of sqrt(|C_nm| |C_mn|) / |lambda_n - lambda_m|: first-order perturbation
    theory moves root n by about that ratio squared times |lambda_n - lambda_m|. Blocks
    converged at the same fit frequency are uncoupled exactly and are skipped.
    """
    starts = np.concatenate([[0], np.cumsum(blocks)[:-1]])
    full = np.vstack([Tinv[c : c + s] @ mats[u] @ T for c, s, u in zip(starts, blocks, inv, strict=True)])
    out = np.zeros(len(blocks))
    for n, (cn, sn) in enumerate(zip(starts, blocks, strict=True)):
        worst = 0.0
        for m, (cm, sm) in enumerate(zip(starts, blocks, strict=True)):
            if m == n or inv[m] == inv[n]:
                continue
            cnm = np.linalg.norm(full[cn : cn + sn, cm : cm + sm], 2)
            cmn = np.linalg.norm(full[cm : cm + sm, cn : cn + sn], 2)
            gap = abs(roots[n] - roots[m])
            if gap > 0:
                worst = max(worst, np.sqrt(cnm * cmn) / gap)
        out[n] = worst
    return out
