"""The root machinery of the p-k solution and the p-transform (docs/method.md §4, §15).

One home for everything that finds, follows and completes the roots of a frequency-dependent
first-order system z_dot = A(omega) z:

- :func:`converge_roots` iterates each root's fit frequency omega until it equals the root's own
  |Im lambda| (p-k style), by Rayleigh refinement of the root's eigenpair (``_rayleigh_qep``)
  or by full eigen-solutions that pick the eigenvalue by eigenvector correlation (:func:`mac`);
- :func:`follow_roots` continues a set of roots in speed, one root per tracked mode, halving
  the speed step until every root continues its own branch (eigenvector correlation, no
  jump, no two modes on one root);
- :func:`roots_from_vacuum` starts that continuation from the in-vacuo roots (speed 0);
- :func:`fill_real_roots` completes the root set with real roots (and the oscillatory
  rigid-body roots) of the real-root system, chosen by association with the modes whose
  branches are real, never by counting.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.model.modal import ModalModel

SystemFunction = Callable[[np.ndarray], np.ndarray]
"""omegas (m,) -> stacked real state matrices (m, n, n)."""

ZERO_ROOT = 1e-9
"""|lambda| (rad/s) below which a root is a zero root (a free rigid-body motion): its damping
ratio is reported as 0 (neutral), not as the +-1 of a real root whose sign is round-off."""


def damping_ratio(eigenvalue: complex) -> float:
    """Damping ratio zeta = -Re(lambda) / |lambda| (positive stable).

    0 (neutral) for a zero root (|lambda| <= :data:`ZERO_ROOT`), whose sign is round-off.

    Parameters
    ----------
    eigenvalue : complex
        The root lambda (1/s).

    Returns
    -------
    float
        zeta (dimensionless; positive stable, 1 for a stable real root).

    Examples
    --------
    >>> damping_ratio(-3 + 4j), damping_ratio(0j)
    (0.6, 0.0)
    """
    mag = abs(eigenvalue)
    return float(-eigenvalue.real / mag) if mag > ZERO_ROOT else 0.0


REAL_ROOT_TOL = 1e-9
"""A root is real when |Im lambda| <= REAL_ROOT_TOL * max(1, |lambda|) (rad/s)."""


class ConvergenceError(InputError, RuntimeError):
    """A root did not converge; the message names the mode and the flight condition."""


@dataclass(frozen=True)
class QuadraticForm:
    """A first-order system z_dot = A(omega) z written as (lambda^2 M + lambda C + K) x = 0.

    Attributes
    ----------
    matrices : callable
        ``matrices(omegas)`` with omegas shape (m,) (rad/s) -> (M, C, K), each stacked
        (m, nq, nq).
    to_q : callable
        Maps state vectors (rows, shape (r, n)) to x (shape (r, nq)).
    from_q : callable
        ``from_q(x, lam)`` maps x and the eigenvalues (1/s) back to state vectors.
    """

    matrices: Callable[[np.ndarray], tuple]
    to_q: Callable[[np.ndarray], np.ndarray]
    from_q: Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class Root:
    """One converged root of a frequency-dependent system (the paper's Eq. 8, docs/method.md §4).

    Attributes
    ----------
    eigenvalue : complex
        The root (1/s), Im >= 0.
    vector : numpy.ndarray of complex, shape (n,)
        Its right eigenvector (unit norm, largest component real).
    omega : float
        The fit frequency at which it was converged (rad/s, equal to Im eigenvalue, or the
        real-root frequency).
    iterations : int
        Fit-frequency iterations taken.
    is_real : bool
        Whether it is a real root.
    """

    eigenvalue: complex
    vector: np.ndarray
    omega: float
    iterations: int = 0
    is_real: bool = False

    @property
    def frequency_hz(self) -> float:
        """Frequency Im(lambda) / 2 pi (Hz); 0 for a real root."""
        return 0.0 if self.is_real else self.eigenvalue.imag / (2 * np.pi)

    @property
    def damping_ratio(self) -> float:
        """Damping ratio, as :func:`damping_ratio` of the eigenvalue."""
        return damping_ratio(self.eigenvalue)


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion |a^H b|^2 / (|a|^2 |b|^2) between columns of a and vector b.

    Parameters
    ----------
    a : numpy.ndarray, shape (n, m)
        Vectors as columns (complex or real).
    b : numpy.ndarray, shape (n,)
        The reference vector.

    Returns
    -------
    numpy.ndarray, shape (m,)
        MAC of each column with ``b``, in [0, 1] (0 for a zero column).

    Examples
    --------
    >>> import numpy as np
    >>> mac(np.eye(2), np.array([1.0, 1.0]))
    array([0.5, 0.5])
    """
    a = np.asarray(a)
    num = np.abs(np.conj(a).T @ b) ** 2
    den = np.sum(np.abs(a) ** 2, axis=0) * np.vdot(b, b).real
    return num / np.where(den > 0, den, 1.0)


def _normalise(v: np.ndarray) -> np.ndarray:
    v = v / np.linalg.norm(v)
    i = int(np.argmax(np.abs(v)))
    return v * (abs(v[i]) / v[i])


def _is_real(lam: complex) -> bool:
    return abs(lam.imag) <= REAL_ROOT_TOL * max(1.0, abs(lam))


def _select(
    w: np.ndarray, V: np.ndarray, ref_vec: np.ndarray, ref_lam: complex, exclude=(), nearest: bool = False
) -> int:
    """Index of the eigenvalue (Im >= 0) that continues the root with ``ref_vec``.

    Primary criterion: MAC with the reference vector. Among candidates within 0.02 of the
    best MAC, the eigenvalue nearest the reference eigenvalue wins. With ``nearest`` the
    eigenvalue nearest ``ref_lam`` wins outright (continuity along one branch, used when two
    close modes trade places from step to step).
    """
    cand = np.flatnonzero(w.imag >= -REAL_ROOT_TOL * np.maximum(1.0, np.abs(w)))
    if exclude:
        # an excluded root is excluded along its branch: eigenvalues barely move with omega
        keep = [j for j in cand if all(abs(w[j] - e) > 2e-3 * max(1.0, abs(e)) for e in exclude)]
        cand = np.array(keep if keep else cand, int)
    if nearest:
        return int(cand[np.argmin(np.abs(w[cand] - ref_lam))])
    m = mac(V[:, cand], ref_vec)
    close = cand[m >= m.max() - 0.02]
    return int(close[np.argmin(np.abs(w[close] - ref_lam))])


def converge_roots(
    sysfun: SystemFunction,
    guesses: Sequence[tuple[float, complex, np.ndarray]],
    omega_real: float = 0.0,
    tol: float = 1e-11,
    max_iter: int = 200,
    describe: Callable[[int], str] = lambda i: f"root {i + 1}",
    exclude: Sequence[Sequence[complex]] | None = None,
    local: bool = True,
    qep: QuadraticForm | None = None,
) -> list[Root]:
    """Converge each root so that its fit frequency equals |Im eigenvalue| (docs/method.md §4).

    With ``local`` (the default) each step refines the root's own eigenpair by Rayleigh
    quotient iteration from the previous step's (a few linear solves instead of a full
    eigen-solution); a root whose converged eigenvector no longer correlates with its guess
    (MAC < ``LOCAL_MAC_MIN``) is converged again with full eigen-solutions, where every step
    picks the eigenvalue by MAC with the guess. ``qep``, when given, is the same system as a
    quadratic eigenproblem of half the size, used for the local refinement.

    Parameters
    ----------
    sysfun : callable
        omegas shape (m,) (rad/s) -> A(omega) stacked (m, n, n) (1/s); evaluated for all
        unconverged roots at once.
    guesses : sequence of (float, complex, numpy.ndarray)
        Per root, (starting omega in rad/s, reference eigenvalue 1/s, reference state vector
        shape (n,)): the in-vacuo values or the root at the previous flight condition.
    omega_real : float
        Fit frequency of real roots (rad/s); 0 takes the k -> 0 limit of the data.
        Oscillatory roots are fitted at their own frequency, however low.
    tol : float
        Convergence tolerance on the fit frequency, relative (absolute below 1 rad/s).
    max_iter : int
        Most fit-frequency iterations per root.
    describe : callable
        ``describe(i)`` names root i in error messages (mode and flight condition).
    exclude : sequence of sequence of complex, optional
        Per root, eigenvalues (1/s) it must not converge onto (along their branch).
    local : bool
        Refine each root's own eigenpair (Rayleigh) rather than solve the full eigenproblem.
    qep : QuadraticForm, optional
        The same system as a quadratic eigenproblem, for the local refinement.

    Returns
    -------
    list of Root
        One per guess, in their order.

    Raises
    ------
    ConvergenceError
        Naming the root, when it does not converge in ``max_iter`` steps.

    Examples
    --------
    A system that does not depend on frequency converges at its own eigenvalue:

    >>> import numpy as np
    >>> A = np.array([[-0.4, -4.0], [1.0, 0.0]])
    >>> sysfun = lambda om: np.broadcast_to(A, (len(om), 2, 2))
    >>> (root,) = converge_roots(sysfun, [(2.0, 2j, np.array([2j, 1.0]))])
    >>> complex(np.round(root.eigenvalue, 6)), bool(np.isclose(root.omega, root.eigenvalue.imag))
    ((-0.2+1.989975j), True)
    """
    m = len(guesses)
    omega = np.array([g[0] if g[0] > 0 else omega_real for g in guesses], float)
    ref_lam = [complex(g[1]) for g in guesses]
    ref_vec = [np.asarray(g[2]) for g in guesses]
    ref_vec0 = list(ref_vec)
    exclude = exclude or [()] * m
    if any(exclude):
        local = False
    prev = np.full(m, np.nan)
    prev_g = np.full(m, np.nan)
    done = np.zeros(m, bool)
    out: list[Root | None] = [None] * m
    history = [[] for _ in range(m)]
    cur = [v.astype(complex) for v in ref_vec]
    use_local = np.full(m, bool(local))
    nearest = np.zeros(m, bool)
    for it in range(1, max_iter + 1):
        act = np.flatnonzero(~done)
        if act.size == 0:
            break
        loc = use_local[act]
        loc0 = loc.copy()  # rows that were refined locally (lam_loc, vec_loc follow this order)
        mats = sysfun(omega[act]) if (qep is None or not np.all(loc)) else None
        if np.any(loc):
            lam0 = np.array([ref_lam[i] for i in act[loc]])
            x0 = np.stack([cur[i] for i in act[loc]])
            if qep is None:
                lam_loc, vec_loc = _rayleigh(mats[loc], lam0, x0, steps=3)
            else:
                lam_loc, xq = _rayleigh_qep(*qep.matrices(omega[act[loc]]), lam0, qep.to_q(x0), steps=3)
                with np.errstate(divide="ignore", invalid="ignore"):
                    vec_loc = qep.from_q(xq, lam_loc)
            # a step that lands far from where the root was is not trusted: full solutions
            jump = ~np.isfinite(lam_loc) | (np.abs(lam_loc - lam0) > 0.25 * np.maximum(1.0, np.abs(lam0)))
            if np.any(jump):
                use_local[act[loc][jump]] = False
                loc = use_local[act]
        if np.any(~loc):
            if mats is None:
                mats = sysfun(omega[act])
            w_all, V_all = np.linalg.eig(mats[~loc])
        pos_loc = np.cumsum(loc0) - 1
        pos_full = np.cumsum(~loc) - 1
        for row, i in enumerate(act):
            if loc[row]:
                lam, vec = complex(lam_loc[pos_loc[row]]), vec_loc[pos_loc[row]]
            else:
                w, V = w_all[pos_full[row]], V_all[pos_full[row]]
                j = _select(w, V, ref_vec[i], ref_lam[i], exclude[i], nearest[i])
                lam, vec = complex(w[j]), V[:, j]
            cur[i] = vec
            real = _is_real(lam)
            target = omega_real if real else abs(lam.imag)
            history[i].append(target)
            g = target - omega[i]  # residual of the fixed point omega = Im lambda(omega)
            scale = max(abs(omega[i]), 1.0)
            if abs(g) <= tol * scale:
                out[i] = Root(lam, _normalise(vec), float(omega[i]), it, real)
                done[i] = True
                continue
            new = target
            h = history[i]
            if len(h) >= 4 and abs(h[-1] - h[-3]) <= 1e-6 * scale and abs(h[-1] - h[-2]) > 1e-3 * scale:
                # A 2-cycle between two roots that each correlate best with the reference at the
                # other's frequency: follow the current root's own eigenvector from here on.
                ref_vec[i] = vec
                h.clear()
            elif len(h) == 15 and not nearest[i]:
                # Still cycling (close modes trading places): follow one branch by continuity.
                nearest[i] = True
                use_local[i] = False
            # Secant acceleration of the fixed-point map once two residuals exist.
            if np.isfinite(prev[i]) and not real:
                dg = g - prev_g[i]
                dw = omega[i] - prev[i]
                if dg != 0 and dw != 0:
                    slope = dg / dw
                    if slope < -1e-3:  # fixed-point map contracting or oscillating: Newton-secant is safe
                        cand = omega[i] - g / slope
                        # a slowly contracting map (slope near 0) needs a step of many residuals
                        if cand > 0 and abs(cand - omega[i]) <= max(5 * abs(g), 0.1 * scale):
                            new = cand
            prev[i], prev_g[i] = omega[i], g
            ref_lam[i] = lam
            omega[i] = new if new > 0 else omega_real
    if local:
        # Roots that wandered off their guess (or did not converge) are done again the safe way.
        redo = [
            i for i in range(m) if not done[i] or mac(out[i].vector[:, None], ref_vec0[i])[0] < LOCAL_MAC_MIN
        ]
        if redo:
            again = converge_roots(
                sysfun,
                [guesses[i] for i in redo],
                omega_real,
                tol,
                max_iter,
                lambda j: describe(redo[j]),
                [exclude[i] for i in redo],
                local=False,
            )
            for i, r in zip(redo, again, strict=True):
                out[i] = r
        return out  # type: ignore[return-value]
    for i in np.flatnonzero(~done):
        tail = ", ".join(f"{h:.6g}" for h in history[i][-4:])
        raise ConvergenceError(
            f"{describe(i)}: p-k iteration did not converge in {max_iter} steps "
            f"(last fit frequencies {tail} rad/s)"
        )
    return out  # type: ignore[return-value]


def _rayleigh_qep(M, C, K, lam0: np.ndarray, x0: np.ndarray, steps: int = 6):
    """Newton / nonlinear Rayleigh iteration for (lambda^2 M + lambda C + K) x = 0, batched.

    y = P(lam)^-1 P'(lam) x, lam <- lam - (x^H x) / (x^H y), x <- y / |y| (Ruhe's inverse
    iteration for nonlinear eigenproblems; quadratic convergence). x is the displacement
    part of the first-order state vector (lambda x, x).
    """
    x = x0 / np.linalg.norm(x0, axis=1, keepdims=True)
    lam = lam0.astype(complex).copy()
    for _ in range(steps):
        sh = (lam * (1 + 1e-13) + 1e-13)[:, None, None]
        if M is None:  # linear problem: P = lam C + K
            P, dP = sh * C + K, np.broadcast_to(C, K.shape)
        else:  # P = K + lam (C + lam M), dP = C + 2 lam M, with few temporaries
            P = M * sh
            dP = P + P
            dP += C
            P += C
            P *= sh
            P += K
        y = np.linalg.solve(P, (dP @ x[:, :, None]))[:, :, 0]
        xy = np.einsum("ij,ij->i", x.conj(), y)
        with np.errstate(divide="ignore", invalid="ignore"):
            new = sh[:, 0, 0] - 1.0 / xy
        x = y / np.linalg.norm(y, axis=1, keepdims=True)
        step = np.abs(new - lam)
        lam = new
        if np.all(step <= 1e-14 * np.maximum(1.0, np.abs(lam))):
            break
    lam = np.where(np.abs(lam.imag) <= 1e-12 * np.maximum(1.0, np.abs(lam)), lam.real + 0j, lam)
    return lam, x


LOCAL_MAC_MIN = 0.5
"""A locally refined root whose eigenvector correlates less than this with its guess is
converged again with full eigen-solutions."""


def _rayleigh(mats: np.ndarray, lam0: np.ndarray, x0: np.ndarray, steps: int = 6):
    """Rayleigh quotient iteration, batched: the eigenpair of each matrix nearest (lam0, x0).

    The linear case P(lam) = A - lam I of ``_rayleigh_qep``: y = (A - lam I)^-1 x,
    lam <- lam + (x^H x) / (x^H y), x <- y / |y|.
    """
    n = mats.shape[-1]
    return _rayleigh_qep(None, -np.eye(n)[None], mats, lam0, x0, steps)


REAL_GROUP_TOL = 1e-6
"""Eigenvalues of the real-root system with |Im| <= REAL_GROUP_TOL * max(1, |lambda|) belong to
its real group. Defective clusters (a rigid mode with no aerodynamic force, such as fore-aft f
in mean-flight-path axes, moves as f0 + u t) come out of an eigen-solver as real eigenvalues or
pairs with Im ~ sqrt(machine epsilon): they stay in the group."""


def real_group_mask(w: np.ndarray) -> np.ndarray:
    """Which eigenvalues belong to the real group (see :data:`REAL_GROUP_TOL`).

    Parameters
    ----------
    w : numpy.ndarray of complex, shape (n,)
        Eigenvalues (1/s).

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
        True for the members of the real group.
    """
    return np.abs(w.imag) <= REAL_GROUP_TOL * np.maximum(1.0, np.abs(w))


def _same(a: Root, b: Root) -> bool:
    if a.is_real != b.is_real:
        return False
    if abs(a.eigenvalue - b.eigenvalue) > 1e-7 * max(1.0, abs(a.eigenvalue)):
        return False
    if a.is_real:
        # distinct eigenvectors of a repeated real root are distinct roots
        return mac(a.vector[:, None], b.vector)[0] > 0.999
    return True


def in_vacuo_guesses(model: ModalModel) -> list[tuple[float, complex, np.ndarray]]:
    """Roots of each mode without aerodynamics, the starting guesses of the continuation.

    Parameters
    ----------
    model : ModalModel
        The model (its generalized mass and stiffness).

    Returns
    -------
    list of (float, complex, numpy.ndarray)
        Per mode in model order, (in-vacuo omega rad/s, eigenvalue i omega 1/s, state vector
        shape (2N,) in MFP state order: rates, then displacements).

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> [round(w, 3) for w, _, _ in in_vacuo_guesses(typical_section())]
    [12.517, 32.218]
    """
    import scipy.linalg

    n = model.n_modes
    w2, phi = scipy.linalg.eigh(model.stiffness, model.mass)
    w = np.sqrt(np.clip(w2, 0, None))
    # assign each eigenvector to the mode it is most made of (modal models are often diagonal)
    order = np.full(n, -1)
    weight = np.abs(phi) ** 2
    free = np.ones(n, bool)
    for j in np.argsort(w):
        i = int(np.argmax(np.where(free, weight[:, j], -1)))
        order[i], free[i] = j, False
    out = []
    for i in range(n):
        j = order[i]
        vec = np.concatenate([1j * w[j] * phi[:, j], phi[:, j]]).astype(complex)
        out.append((float(w[j]), complex(0.0, w[j]), vec))
    return out


# --------------------------------------------------------------------------- completion
def fill_real_roots(
    sysfun: SystemFunction,
    roots: list[Root],
    n_states: int,
    omega_real: float,
    what: str,
    tol: float = 1e-11,
    qep: QuadraticForm | None = None,
    branch_states: np.ndarray | None = None,
) -> list[Root]:
    """Complete a root set so it fills the state dimension exactly, each root once.

    docs/method.md §4.

    ``roots`` holds one root per tracked mode. Each oscillatory one fills two states; two
    tracked modes on the same oscillatory root are an error (a mode is never dropped). The
    states left belong to the modes whose branches are real: the rigid-body modes and any
    tracked mode whose root has collapsed onto the real axis (``branch_states`` marks their
    states). They are filled from the eigen-solution of the real-root system A(omega_real),
    by association: its eigenvalues are taken in order of the share of their eigenvector in
    those states, a real one for one state, a pair for two; a pair (short period, Dutch roll)
    is then converged p-k style at its own frequency. Real eigenvalues of A(omega_real) that
    belong to oscillatory branches (for Theodorsen strips the k -> 0 damping is inflated and
    A(0) of a bending/torsion pair can be overdamped) are never taken.

    Parameters
    ----------
    sysfun : callable
        The system (see :func:`converge_roots`).
    roots : list of Root
        The tracked roots, one per tracked mode.
    n_states : int
        State dimension n.
    omega_real : float
        Real-root fit frequency (rad/s).
    what : str
        Names the model and condition in error messages.
    tol : float
        Convergence tolerance of the pairs converged here (relative).
    qep : QuadraticForm, optional
        The system as a quadratic eigenproblem (see :func:`converge_roots`).
    branch_states : numpy.ndarray of bool, shape (n_states,), optional
        The states of the real-branch modes. Default: none when every tracked root is
        oscillatory, else every state.

    Returns
    -------
    list of Root
        The real roots (ascending), then the oscillatory ones. Real roots carry the
        eigen-solver's vector (unreliable inside a defective cluster: the p-transform takes
        the cluster's invariant subspace instead).

    Raises
    ------
    ValueError
        Naming ``what`` and the mode, when the states cannot be filled one to one.
    """
    osc = [r for r in roots if not r.is_real]
    for i, r in enumerate(osc):
        for s in osc[:i]:
            if _same(r, s):
                raise InputError(
                    f"{what}: two tracked modes converged onto the same root {r.eigenvalue:.6g} rad/s; "
                    "follow them in speed from lower speed (a sweep), or give guesses"
                )
    needed = n_states - 2 * len(osc)
    if needed < 0:
        raise InputError(
            f"{what}: {len(osc)} oscillatory roots need {2 * len(osc)} states, there are {n_states}"
        )
    if needed == 0:
        return list(osc)
    if branch_states is None:
        branch_states = np.ones(n_states, bool)
    branch_states = np.asarray(branch_states, bool)
    A0 = sysfun(np.array([omega_real]))[0]
    w, V = np.linalg.eig(A0)
    group = real_group_mask(w)
    items = [j for j in range(w.size) if group[j] or w[j].imag > 0]
    p = np.abs(V) ** 2
    share = p[branch_states].sum(axis=0) / np.maximum(p.sum(axis=0), np.finfo(float).tiny)
    # Oscillatory eigenvalues that continue a tracked pair are not candidates.
    taken_osc = set()
    for r in osc:
        d = np.abs(w - r.eigenvalue) / max(1.0, abs(r.eigenvalue))
        j = int(np.argmin(np.where(group | (w.imag <= 0), np.inf, d)))
        if np.isfinite(d[j]) and d[j] < 0.5 and mac(V[:, [j]], r.vector)[0] > 0.5:
            taken_osc.add(j)
    order = sorted((j for j in items if j not in taken_osc), key=lambda j: (-share[j], abs(w[j])))
    chosen_real: list[int] = []
    extra: list[Root] = []
    left = needed
    for j in order:
        if left == 0:
            break
        if group[j]:
            chosen_real.append(j)
            left -= 1
            continue
        if left < 2:
            continue
        lam = complex(w[j])
        try:
            (r,) = converge_roots(sysfun, [(lam.imag, lam, V[:, j])], omega_real, tol, qep=qep)
        except ConvergenceError:
            continue
        if r.is_real or any(_same(r, u) for u in osc + extra):
            continue
        extra.append(r)
        left -= 2
    if left != 0:
        raise InputError(
            f"{what}: the real-branch modes have {needed} states, but the real-root system offers "
            f"only {needed - left} roots associated with them"
        )
    chosen_real.sort(key=lambda j: w[j].real)
    reals = [
        Root(complex(w[j].real, 0.0), _normalise(V[:, j].real.astype(complex)), omega_real, 0, True)
        for j in chosen_real
    ]
    return reals + osc + extra


# --------------------------------------------------------------------------- continuation
SystemAt = Callable[[float], tuple]
"""velocity -> (sysfun, qep, omega_real) of the system at that speed."""

FOLLOW_MAC_MIN = 0.7
"""A root continues its branch over a speed step when its eigenvector correlates at least this
well (MAC) with the one at the previous speed."""

FOLLOW_JUMP_MAX = 0.2
"""... and when it lands within this fraction of max(|lambda|, the largest |lambda| of the set
/ 100) of the root predicted by linear extrapolation in speed."""

FOLLOW_MIN_STEP = 1e-4
"""Smallest speed step (relative) of the continuation before it gives up."""


COLLAPSE_STEP = 0.01
"""A root that leaves its oscillatory branch for the real axis is accepted only over a speed
step at most this fraction of the speed (the collapse is confirmed, not stepped over)."""


def _check_step(old, new, pred, describe, small_step=True, min_step=False):
    """Return None when every root in ``new`` continues its branch from ``old``, else the reason.

    On the smallest step (``min_step``) a jump, or a change of eigenvector, is accepted: the
    p-k fixed point of the branch has ended there (a fold: Im lambda(omega) = omega has no
    nearby solution any more), and the root continues on the fixed point its iteration
    reaches. Two modes on one root are never accepted.
    """
    scale = max(abs(r.eigenvalue) for r in old) if old else 1.0
    for i, (a, b, p) in enumerate(zip(old, new, pred, strict=True)):
        if a.is_real and b.is_real:
            continue
        if abs(a.eigenvalue) >= 1e-3 * scale and not min_step:
            # (the eigenvectors of a cluster of near-zero rigid-body roots are not defined)
            m = mac(b.vector[:, None], a.vector)[0]
            if m < FOLLOW_MAC_MIN:
                return f"{describe(i)}: the eigenvector changes over the step (MAC {m:.2f})"
        if b.is_real and not a.is_real:
            if not small_step:
                return f"{describe(i)}: the root collapses onto the real axis (confirmed on a small step)"
            continue
        ref = max(abs(a.eigenvalue), 1e-2 * scale, 1e-9)
        if abs(b.eigenvalue - p) > FOLLOW_JUMP_MAX * ref and not min_step:
            return f"{describe(i)}: the root jumps from {a.eigenvalue:.4g} to {b.eigenvalue:.4g}"
    for i, b in enumerate(new):
        for j in range(i):
            if not b.is_real and _same(b, new[j]):
                return f"{describe(i)} and {describe(j)} converge onto the same root {b.eigenvalue:.6g}"
    return None


def follow_roots(
    system_at: SystemAt,
    v_from: float,
    v_to: float,
    roots: Sequence[Root],
    tol: float = 1e-11,
    describe: Callable[[int], str] = lambda i: f"root {i + 1}",
    previous: tuple[float, Sequence[Root]] | None = None,
) -> list[Root]:
    """Continue ``roots`` (converged at speed ``v_from``) to speed ``v_to``, one per mode.

    Each step starts every root from its value extrapolated linearly in speed and converges
    it (:func:`converge_roots`); the step is accepted when every root continues its own
    branch (eigenvector MAC >= ``FOLLOW_MAC_MIN`` with the previous speed, no jump larger than
    ``FOLLOW_JUMP_MAX``, no two modes on one root), else halved. Intermediate speeds are
    converged to 1e-9, the last to ``tol``.

    Parameters
    ----------
    system_at : callable
        velocity (m/s or ft/s) -> (sysfun, qep, omega_real) of the system at that speed.
    v_from, v_to : float
        Speeds (model units, m/s or ft/s); either order.
    roots : sequence of Root
        Converged roots at ``v_from``.
    tol : float
        Convergence tolerance at ``v_to`` (relative).
    describe : callable
        ``describe(i)`` names root i in error messages.
    previous : (float, sequence of Root), optional
        (speed, roots) one step before ``v_from``, for the first extrapolation.

    Returns
    -------
    list of Root
        The roots at ``v_to``, in the order of ``roots``.

    Raises
    ------
    ConvergenceError
        Naming the mode, when the step falls below ``FOLLOW_MIN_STEP``.
    """
    cur_v, cur = float(v_from), list(roots)
    prev = previous
    step = v_to - v_from
    while cur_v != v_to:
        nxt = v_to if abs(v_to - cur_v) <= abs(step) * (1 + 1e-12) else cur_v + step
        last = nxt == v_to
        sysfun, qep, om_r = system_at(nxt)
        guesses, pred = [], []
        for i, r in enumerate(cur):
            lam, om = r.eigenvalue, r.omega
            if prev is not None and not r.is_real and not prev[1][i].is_real and prev[0] != cur_v:
                t = (nxt - cur_v) / (cur_v - prev[0])
                lam = lam + t * (lam - prev[1][i].eigenvalue)
                om = max(om + t * (om - prev[1][i].omega), 0.0) or r.omega
            guesses.append((om_r if r.is_real else om, lam, r.vector))
            pred.append(lam)
        reason = None
        try:
            new = converge_roots(
                sysfun, guesses, om_r, tol if last else max(tol, 1e-9), describe=describe, qep=qep
            )
        except ConvergenceError as exc:
            new, reason = None, str(exc)
        if new is not None:
            h = abs(nxt - cur_v)
            at_min = h <= 2 * FOLLOW_MIN_STEP * abs(nxt)
            if at_min:
                new = _separate(sysfun, qep, om_r, guesses, new, cur, tol)
            reason = _check_step(cur, new, pred, describe, h <= COLLAPSE_STEP * abs(nxt), at_min)
        if reason is None:
            prev = (cur_v, cur)
            cur_v, cur = nxt, new
            step *= 1.5
            continue
        if abs(step) <= FOLLOW_MIN_STEP * abs(nxt):
            raise ConvergenceError(
                f"{reason}, at velocity {nxt:g} (continuation from {v_from:g}; "
                f"step {abs(step):.3g} is the smallest tried)"
            )
        step *= 0.5
    return cur


def _separate(sysfun, qep, om_r, guesses, new, cur, tol):
    """Separate two modes on one oscillatory root (the p-k fixed point of one branch has ended).

    The mode that correlates worse with its previous root is converged again, by full
    eigen-solutions, with that root excluded (it continues on another root, often a real one).
    """
    new = list(new)
    for _ in range(len(new)):
        clash = next(
            (
                (j, i)
                for i in range(len(new))
                for j in range(i)
                if not new[i].is_real and _same(new[i], new[j])
            ),  # noqa: E501
            None,
        )
        if clash is None:
            break
        a, b = clash
        ma = mac(new[a].vector[:, None], cur[a].vector)[0]
        mb = mac(new[b].vector[:, None], cur[b].vector)[0]
        loser = b if mb <= ma else a
        try:
            (again,) = converge_roots(
                sysfun, [guesses[loser]], om_r, tol, exclude=[[new[loser].eigenvalue]], local=False
            )
        except ConvergenceError:
            break
        if _same(again, new[loser]):
            break
        new[loser] = again
    return new


def roots_from_vacuum(
    system_at: SystemAt,
    velocity: float,
    guesses: Sequence[tuple[float, complex, np.ndarray]],
    tol: float = 1e-11,
    describe: Callable[[int], str] = lambda i: f"root {i + 1}",
) -> list[Root]:
    """The roots at ``velocity`` followed in speed from the in-vacuo ``guesses`` (speed 0).

    The in-vacuo roots are the roots at zero dynamic pressure; :func:`follow_roots` continues
    them to ``velocity``, in one step when every root lands on its own branch (eigenvector,
    no jump, no two modes on one root), in as many as it takes otherwise. Zero-frequency
    (rigid-body) guesses are not checked by eigenvector: their roots at speed are
    combinations of them.

    Parameters
    ----------
    system_at : callable
        velocity (m/s or ft/s) -> (sysfun, qep, omega_real) of the system at that speed.
    velocity : float
        The target speed (m/s or ft/s).
    guesses : sequence of (float, complex, numpy.ndarray)
        The in-vacuo roots, e.g. from :func:`in_vacuo_guesses`.
    tol : float
        Convergence tolerance at ``velocity`` (relative).
    describe : callable
        ``describe(i)`` names root i in error messages.

    Returns
    -------
    list of Root
        The roots at ``velocity``, in the order of ``guesses``.
    """
    wmax = max((g[0] for g in guesses), default=0.0)
    start = [
        Root(complex(g[1]), np.asarray(g[2], complex), float(g[0]), 0, g[0] <= 1e-4 * wmax) for g in guesses
    ]
    return follow_roots(system_at, 0.0, float(velocity), start, tol, describe)
