"""Rational function approximations of the GAF: Roger and Karpel's minimum-state (docs/method.md §13).

Both fit the tabulated motion, control and gust columns together, xi = (e, dc, wg/U), with
p = ik (k = omega b / U) and f_aero = qbar Q(p) xi:

- Roger:          Q(p) ~ A0 + A1 p + A2 p^2 + sum_l L_l p / (p + beta_l),
- minimum-state:  Q(p) ~ A0 + A1 p + A2 p^2 + D (p I - R)^-1 E p,   R = -diag(beta),

with real matrices. The value at k = 0 is held exactly, A0 = Re Q(0), and on the rigid-body
columns also the slope, A1 + sum_l L_l / beta_l = d Im Q / dk (0), both from the low-k limit
of the table (aero.LowK);
the columns of the rigid translations and roll (flutter.ZERO_STEADY_FORCE) get A0 = 0, as in
the p-k system. The slope matters for free-free models: the rigid-body identities (pitching
while climbing at U theta changes no angle of attack, docs/method.md §5) hold between the
steady value of one column and the slope of another, and a fit that misses them by a little
turns the zero roots into slow divergences. The apparent-mass term A2 is always fitted.
Instead of the slope, one reduced frequency ``constrain_k`` can be matched exactly: A1 and A2
are then eliminated through the two real equations at that k.

Both fits reduce to the same linear form per element (i, j): with A1, A2 eliminated
(projected out in the weighted least squares, or substituted from the constraint),

    y~_ij = G~ c_ij,   G~ (2 nk, nL) the real and imaginary parts of p/(p + beta_l),

Roger solves c_ij = L_l[i, j] for all elements at once (one lstsq, many right-hand sides);
its lag roots are optimised by nonlinear least squares on log beta (variable projection:
the linear coefficients are re-solved at every beta), from starts spread over the modal
reduced frequencies and from the 1.7 k_ref (l/(nL+1))^2 rule, the roots kept inside
[k_min/10, k_max] of the table and at least LAG_RATIO apart. The roots are chosen by the
motion and control columns; the gust columns, whose penetration delay exp(-i k x/b) no few
lags can follow, get their own coefficients at the same roots. The minimum-state roots are
those of the optimised Roger fit with the same nL; its D, E are fitted by alternating least
squares (D fixed: E by one lstsq; E fixed: D by one lstsq), from several starts (a rank-one
reduction of the Roger lag matrices at the same roots, and random D), with a capped number
of iterations; the error never rises from one half-step to the next. The elements are
weighted by 1/max|Q| of their column, the measure of ``fit_error``; zero k weights drop
points of the table from the fit (and from ``fit_error``). A fit whose apparent mass A2
exceeds the structural mass at the flight condition (mu - qbar tau^2 A2 not positive
definite: spurious fast divergent roots) is refused by :func:`state_space`.

State space in MFP axes (tau = b/U; p -> tau d/dt), z = (e_dot, e, lag states)::

    M_bar e_ddot = -K_bar e - C_bar e_dot + qbar x_aero
                   + qbar (A0_u u + tau A1_u u_dot + tau^2 A2_u u_ddot) - mu_c dc_ddot,
    M_bar = mu - qbar tau^2 A2_ee,  C_bar = gamma - qbar tau A1_ee,  K_bar = kappa - qbar A0_ee,

Roger: x_aero = sum_l x_l, x_l_dot = -(beta_l/tau) x_l + L_l,e e_dot + L_l,u u_dot (N nL
states); minimum-state: x_aero = D x_a, x_a_dot = -(beta/tau) x_a + E_e e_dot + E_u u_dot
(nL states). u = (dc, wg/U): the gust columns need wg_ddot/U as an input (``gust_<g>_accel``),
since their A2 is kept. Body axes (:func:`body_state_space`) are the same realization in the
body-axis coordinates of docs/method.md §5.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.aero import GafTable
from aeroelastic_jsbsim.method.flutter import ZERO_STEADY_FORCE
from aeroelastic_jsbsim.model.modal import ModalModel

METHODS = ("roger", "minimum-state")
EMPTY_COLUMN = 1e-6
"""A column whose max |Q| is below this fraction of its group's largest is empty (numerical
noise, e.g. the drag-free f column of a doublet-lattice model); its error is measured against
that group floor instead."""


@dataclass(frozen=True)
class RationalFit:
    """A fitted rational approximation of [Q | Qc | Qg] (docs/method.md §13).

    Attributes
    ----------
    method : "roger" or "minimum-state".
    lags : (nL,) lag roots beta_l (reduced frequency, > 0).
    A0, A1, A2 : (N, m) real, m = N + nc + ng columns (motion, control, gust).
    lag_matrices : (nL, N, m) real: L_l (Roger), D[:, l] E[l, :] (minimum-state).
    D, E : (N, nL), (nL, m) for minimum-state, None for Roger.
    k : (nk,) the fitted table.
    column_error : (m,) largest |Q_fit - Q| over the table and rows, over max |Q| of the column.
    n_motion, n_control, n_gust : column groups.
    iterations : alternating iterations of the retained minimum-state start (0 for Roger).
    """

    method: str
    lags: np.ndarray
    A0: np.ndarray
    A1: np.ndarray
    A2: np.ndarray
    lag_matrices: np.ndarray
    D: np.ndarray | None
    E: np.ndarray | None
    k: np.ndarray
    column_error: np.ndarray
    n_motion: int
    n_control: int
    n_gust: int
    iterations: int = 0

    @property
    def n_lags(self) -> int:
        """Number of lag roots nL."""
        return self.lags.size

    @property
    def n_lag_states(self) -> int:
        """N nL for Roger, nL for minimum-state."""
        return self.n_lags * (self.n_motion if self.method == "roger" else 1)

    @property
    def fit_error(self) -> float:
        """Largest error over the table relative to max |Q| of each column (all columns)."""
        return float(np.max(self.column_error)) if self.column_error.size else 0.0

    def group_error(self, group: str) -> float:
        """``fit_error`` over the "motion", "control" or "gust" columns only (0 if none).

        Parameters
        ----------
        group : {"motion", "control", "gust"}
            The columns.

        Returns
        -------
        float
            Largest column error of the group (relative to each column's largest |Q|).
        """
        n, c = self.n_motion, self.n_control
        sl = {"motion": slice(0, n), "control": slice(n, n + c), "gust": slice(n + c, None)}[group]
        e = self.column_error[sl]
        return float(np.max(e)) if e.size else 0.0

    def __call__(self, k) -> np.ndarray:
        """The fitted Q at reduced frequencies ``k``: complex (nk, N, m) (or (N, m) for a scalar)."""
        kv = np.atleast_1d(np.asarray(k, float))
        p = 1j * kv[:, None, None]
        q = self.A0 + self.A1 * p + self.A2 * p**2
        for b, lag in zip(self.lags, self.lag_matrices, strict=True):
            q = q + lag * (p / (p + b))
        return q[0] if np.ndim(k) == 0 else q


# ----------------------------------------------------------------------------------- the data
def gaf_columns(model: ModalModel) -> np.ndarray:
    """[Q | Qc | Qg] over the model's table: complex (nk, N, N + nc + ng).

    Parameters
    ----------
    model : ModalModel
        The modal model.

    Returns
    -------
    numpy.ndarray of complex, shape (nk, N, N + nc + ng)
        Motion, control and gust GAF columns side by side.
    """
    return np.concatenate([model.gaf, model.control_gaf, model.gust_gaf], axis=2)


def _steady(model: ModalModel) -> np.ndarray:
    """A0 = Re Q(0) of every column from the low-k expansion (aero.LowK), clean rigid columns."""
    a0 = GafTable(model.k, gaf_columns(model)).lowk.R0.copy()
    for lab in ZERO_STEADY_FORCE:
        i = model.index_of(lab)
        if i is not None:
            a0[:, i] = 0.0
    return a0


def _column_scale(model: ModalModel, q: np.ndarray) -> np.ndarray:
    """Max |Q| per column, floored at EMPTY_COLUMN of its group's largest."""
    colmax = np.max(np.abs(q), axis=(0, 1))
    n, nc = model.n_modes, model.n_controls
    out = np.empty_like(colmax)
    for sl in (slice(0, n), slice(n, n + nc), slice(n + nc, None)):
        c = colmax[sl]
        if c.size:
            out[sl] = np.maximum(c, EMPTY_COLUMN * max(c.max(), np.finfo(float).tiny))
    return out


def column_errors(model: ModalModel, fit_q: np.ndarray, q: np.ndarray | None = None) -> np.ndarray:
    """Per column: max over k and rows of |fit_q - Q|, over max |Q| of the column (the table).

    Parameters
    ----------
    model : ModalModel
        The modal model (its table).
    fit_q : numpy.ndarray of complex, shape (nk, N, N + nc + ng)
        The fitted columns on the table's k.
    q : numpy.ndarray of complex, optional
        The columns fitted to (default :func:`gaf_columns` of ``model``).

    Returns
    -------
    numpy.ndarray, shape (N + nc + ng,)
        Relative error of each column.
    """
    q = gaf_columns(model) if q is None else q
    return np.max(np.abs(fit_q - q), axis=(0, 1)) / _column_scale(model, q)


@dataclass
class _Problem:
    """The fit data in the eliminated form y~ = G~(beta) c (see the module docstring)."""

    k: np.ndarray
    y: np.ndarray  # (2 nk, N, m) real: Re, Im of Q - A0, weighted by row
    wk: np.ndarray  # (2 nk,) sqrt of the k weights
    colw: np.ndarray  # (m,) 1 / column scale
    kc: float | None
    yc: np.ndarray | None = None  # (2, N, m) Re, Im of Q(kc) - A0
    i1: np.ndarray | None = None  # (N, m) slope d Im Q / dk at k = 0 (aero.LowK.I1)
    slope: np.ndarray | None = None  # (m,) bool: columns whose slope at k = 0 is held

    def basis(self, lags):
        """G (2nk, nL) of p/(p+beta) and X (2nk, 2) of (p, p^2), weighted rows."""
        p = 1j * self.k[:, None]
        g = p / (p + np.asarray(lags)[None, :])
        G = np.vstack([g.real, g.imag]) * self.wk[:, None]
        kk = self.k
        X = np.vstack([np.column_stack([0 * kk, -(kk**2)]), np.column_stack([kk, 0 * kk])]) * self.wk[:, None]
        return G, X

    def eliminated(self, lags):
        """(G~, y~, recover) with A1, A2 eliminated.

        G~ (m, 2nk, nL) per column (two kinds: the slope-held columns and the others), y~ (2nk, N, m);
        recover(c) -> (A1, A2) from lag coefficients c (nL, N, m).
        """
        G, X = self.basis(lags)
        m = self.y.shape[2]
        if self.kc is not None:
            # exact at kc: -kc^2 A2 + Re lag(kc) = Re y(kc),  kc A1 + Im lag(kc) = Im y(kc)
            kc = self.kc
            pc = 1j * kc
            gc = pc / (pc + np.asarray(lags))
            S = np.array([[0.0, 1.0 / kc], [-1.0 / kc**2, 0.0]])  # (A1, A2) = S (Re, Im)
            Gc = np.vstack([gc.real, gc.imag])
            yc = self.yc
            Gt = G - X @ (S @ Gc)
            yt = self.y - np.einsum("ab,bij->aij", X @ S, yc)

            def recover_kc(c):
                th = np.einsum("ab,bij->aij", S, yc - np.einsum("al,lij->aij", Gc, c))
                return th[0], th[1]

            return np.broadcast_to(Gt, (m,) + Gt.shape), yt, recover_kc
        # free columns: A1, A2 projected out
        Xp = np.linalg.pinv(X)
        Gf = G - X @ (Xp @ G)
        yf = self.y - np.einsum("ab,bij->aij", X @ Xp, self.y)
        # slope-held columns: A1 = I1 - sum_l c_l / beta_l; A2 projected out
        inv_b = 1.0 / np.asarray(lags)
        x1, x2 = X[:, :1], X[:, 1:]
        P = np.eye(X.shape[0]) - x2 @ np.linalg.pinv(x2)
        G1 = G - x1 @ inv_b[None, :]
        y1 = self.y - np.einsum("a,ij->aij", x1[:, 0], self.i1)
        x2p = np.linalg.pinv(x2)[0]
        mask = self.slope
        Gt = np.where(mask[:, None, None], (P @ G1)[None], Gf[None])
        yt = np.where(mask[None, None, :], np.einsum("ab,bij->aij", P, y1), yf)

        def recover(c):
            th = np.einsum("ba,aij->bij", Xp, self.y - np.einsum("al,lij->aij", G, c))
            a1s = self.i1 - np.einsum("l,lij->ij", inv_b, c)
            a2s = np.einsum("a,aij->ij", x2p, y1 - np.einsum("al,lij->aij", G1, c))
            return np.where(mask, a1s, th[0]), np.where(mask, a2s, th[1])

        return Gt, yt, recover


def _problem(model: ModalModel, weights, constrain_k) -> tuple[_Problem, np.ndarray, np.ndarray]:
    q = gaf_columns(model)
    k = np.asarray(model.k, float)
    if weights is not None:
        wts = np.asarray(weights, float)
        if wts.shape != k.shape or np.any(wts < 0) or not np.all(np.isfinite(wts)):
            raise InputError(
                f"weights must be >= 0 and finite, one per tabulated k ({k.size}), got {weights}"
            )
        # zero weights drop those reduced frequencies from the fit (and from the error)
        keep_w = np.asarray(weights, float) > 0
        if keep_w.sum() < 3:
            raise InputError("weights must keep at least 3 tabulated reduced frequencies")
        model = model.replace(
            k=k[keep_w],
            gaf=model.gaf[keep_w],
            control_gaf=model.control_gaf[keep_w],
            gust_gaf=model.gust_gaf[keep_w],
        )
        q, k, weights = q[keep_w], k[keep_w], np.asarray(weights, float)[keep_w]
    a0 = _steady(model)
    keep = k > 0
    kf, qf = k[keep], q[keep]
    w = np.ones(kf.size) if weights is None else np.asarray(weights, float)[keep]
    if w.shape != kf.shape or np.any(w <= 0) or not np.all(np.isfinite(w)):
        raise InputError(f"weights must be >= 0 and finite, one per tabulated k ({k.size}), got {weights}")
    wk = np.sqrt(np.concatenate([w, w]))
    r = qf - a0
    y = np.concatenate([r.real, r.imag], axis=0) * wk[:, None, None]
    slope = np.zeros(q.shape[2], bool)
    slope[model.rigid_indices] = True
    prob = _Problem(kf, y, wk, 1.0 / _column_scale(model, q), None, i1=GafTable(k, q).lowk.I1, slope=slope)
    if constrain_k is not None:
        kc = float(constrain_k)
        if not (k[0] <= kc <= k[-1]) or kc <= 0:
            raise InputError(f"constrain_k must lie in the table (0, {k[-1]:g}], got {constrain_k}")
        qc = GafTable(k, q, "smooth")(kc) - a0
        prob.kc = kc
        prob.yc = np.stack([qc.real, qc.imag])
    return prob, q, a0, k


# ----------------------------------------------------------------------------------- starts
def modal_reduced_frequencies(model: ModalModel, velocity: float | None) -> np.ndarray:
    """Reduced frequencies k = omega b / U of the elastic in-vacuo modes inside the table.

    Parameters
    ----------
    model : ModalModel
        The modal model.
    velocity : float or None
        True airspeed U (model units); None spreads four k geometrically over the table.

    Returns
    -------
    numpy.ndarray
        The modal k, clipped to the table's positive range.
    """
    k = np.asarray(model.k, float)
    kpos = k[k > 0]
    if velocity is None:
        return np.geomspace(kpos[0] if kpos.size else 1e-2, k[-1], 4)
    w = model.in_vacuo_frequencies()[model.elastic_indices]
    km = w * model.ref_length / float(velocity)
    km = km[(km > 0)]
    return np.clip(km, kpos[0], k[-1]) if km.size else np.geomspace(kpos[0], k[-1], 4)


def initial_lags(model: ModalModel, n_lags: int, velocity: float | None = None, extra_k=()) -> np.ndarray:
    """Lag roots spread geometrically over the modal (and ``extra_k``) reduced frequencies.

    From half the lowest to 1.5 times the highest (within the table).

    Parameters
    ----------
    model : ModalModel
        The modal model.
    n_lags : int
        Number of lag roots.
    velocity : float, optional
        True airspeed (model units) of the modal k; None spreads over the table.
    extra_k : sequence of float
        Further reduced frequencies (e.g. the flutter k).

    Returns
    -------
    numpy.ndarray, shape (n_lags,)
        Lag roots (reduced frequency).
    """
    km = np.concatenate([modal_reduced_frequencies(model, velocity), np.asarray(extra_k, float)])
    k = np.asarray(model.k, float)
    lo = max(0.5 * km.min(), k[k > 0][0])
    hi = min(1.5 * km.max(), k[-1])
    if hi <= lo:
        hi = lo * 4
    return np.geomspace(lo, hi, n_lags)


def _check_lags(n_lags) -> int:
    if int(n_lags) != n_lags or n_lags < 1:
        raise InputError(f"number of lags must be a positive integer, got {n_lags}")
    return int(n_lags)


# ----------------------------------------------------------------------------------- Roger
def _roger_solve(prob: _Problem, lags, cols=slice(None)):
    """Lag coefficients of the columns ``cols`` at fixed lag roots, weighted residuals."""
    Gt, yt, recover = prob.eliminated(lags)
    idx = np.arange(yt.shape[2])[cols]
    nL = Gt.shape[2]
    c = np.zeros((nL, yt.shape[1], idx.size))
    resid = np.empty((yt.shape[0], yt.shape[1], idx.size))
    # the columns of each kind (slope held or not) share one basis and are solved together
    for ps in (np.flatnonzero(prob.slope[idx]), np.flatnonzero(~prob.slope[idx])):
        if ps.size == 0:
            continue
        g = Gt[idx[ps[0]]]
        y = yt[:, :, idx[ps]]
        sol, *_ = np.linalg.lstsq(g, y.reshape(y.shape[0], -1), rcond=None)
        c[:, :, ps] = sol.reshape((nL,) + y.shape[1:])
        resid[:, :, ps] = y - np.einsum("al,lij->aij", g, c[:, :, ps])
    return c, resid * prob.colw[idx], recover


LAG_RATIO = 1.2
"""Smallest ratio between neighbouring optimised lag roots, held by a penalty. Without it the
least squares drifts toward coincident roots (a double pole is a better delay model), whose
coefficients grow without bound and cancel: an ill-conditioned state space."""


def _optimise_lags(prob: _Problem, starts, cols, optimise: bool) -> np.ndarray:
    """Lag roots minimising the weighted squared error of the columns ``cols``.

    Variable projection: nonlinear least squares on log beta, the lag coefficients re-solved
    linearly, best of ``starts``; roots within [k_min / 10, k_max] of the table, neighbours at
    least LAG_RATIO apart.
    """
    k = prob.k
    lo, hi = np.log(k[0] * 0.1), np.log(k[-1])
    gap = np.log(LAG_RATIO)

    def residual(x, weight):
        xs = np.sort(x)
        r = _roger_solve(prob, np.exp(xs), cols)[1].ravel()
        return np.concatenate([r, weight * np.maximum(gap - np.diff(xs), 0.0)])

    best = None
    for b0 in starts:
        x = np.log(np.sort(b0))
        if optimise:
            # distinct, inside the bounds
            x = np.clip(x + 1e-3 * np.arange(x.size), lo + 1e-9, hi - 1e-9)
            scale = np.sqrt(np.sum(_roger_solve(prob, np.exp(x), cols)[1] ** 2))
            x = least_squares(
                residual, x, bounds=(lo, hi), diff_step=1e-4, max_nfev=15 * x.size, args=(10 * scale,)
            ).x
        lags = np.exp(np.sort(x))
        cost = float(np.sum(_roger_solve(prob, lags, cols)[1] ** 2))
        if best is None or cost < best[0]:
            best = (cost, lags)
    return best[1]


def _lag_starts(model, n_lags, velocity, extra_k, lags, k):
    if lags is not None:
        b = np.sort(np.asarray(lags, float))
        if b.size != n_lags or np.any(b <= 0) or not np.all(np.isfinite(b)):
            raise InputError(f"lags must be {n_lags} positive reduced frequencies, got {lags}")
        return [b]
    kref = modal_reduced_frequencies(model, velocity).max()
    # the modal spread, and the ZAERO-style rule 1.7 k_ref (l / (nL + 1))^2
    rule = np.maximum(1.7 * kref * (np.arange(1, n_lags + 1) / (n_lags + 1)) ** 2, k[0])
    return [initial_lags(model, n_lags, velocity, extra_k), rule]


def _lag_columns(model: ModalModel) -> slice:
    """Columns whose error chooses the lag roots: motion and control.

    The gust columns, with their penetration delay exp(-i k x / b), take the same roots with their
    own coefficients.
    """
    return slice(0, model.n_modes + model.n_controls)


def roger_fit(
    model: ModalModel,
    n_lags: int = 4,
    velocity: float | None = None,
    lags=None,
    optimise: bool = True,
    constrain_k: float | None = None,
    weights=None,
    extra_k=(),
) -> RationalFit:
    """Roger's RFA of the model's motion, control and gust columns (docs/method.md §13).

    Parameters
    ----------
    model : ModalModel.
    n_lags : number of lag roots nL (N nL lag states).
    velocity : airspeed (model units) whose modal reduced frequencies k = omega b/U start the
        lag roots; None spreads them over the table.
    lags : starting lag roots (reduced frequency), overriding the modal starts.
    optimise : optimise the lag roots (nonlinear least squares on log beta, the coefficients
        linear and re-solved at each step). False keeps the starting roots.
    constrain_k : a reduced frequency where the fit is exact (the value at k = 0 always is),
        instead of the slope at k = 0.
    weights : optional weight >= 0 per tabulated k (least-squares weights); a zero weight
        drops that k from the fit and from ``fit_error`` (e.g. a table that extends far above
        the modal reduced frequencies, whose high-k points would otherwise drive A2).
    extra_k : further reduced frequencies (e.g. the flutter k) for the starting spread.

    Returns
    -------
    RationalFit

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> fit = roger_fit(typical_section(flap=True), 4)
    >>> fit.n_lag_states
    8
    """
    n_lags = _check_lags(n_lags)
    prob, q, a0, k_fit = _problem(model, weights, constrain_k)
    starts = _lag_starts(model, n_lags, velocity, extra_k, lags, prob.k)
    lags = _optimise_lags(prob, starts, _lag_columns(model), optimise)
    c, _, recover = _roger_solve(prob, lags)
    A1, A2 = recover(c)
    fit = RationalFit(
        "roger",
        lags,
        a0,
        A1,
        A2,
        c,
        None,
        None,
        k_fit,
        np.zeros(q.shape[2]),
        model.n_modes,
        model.n_controls,
        model.n_gusts,
    )
    return _with_error(model, fit, q)


def _with_error(model, fit: RationalFit, q) -> RationalFit:
    err = column_errors(model, fit(fit.k), q)
    return RationalFit(**{**fit.__dict__, "column_error": err})


# ----------------------------------------------------------------------------------- minimum-state
def minimum_state_fit(
    model: ModalModel,
    n_lags: int | None = None,
    velocity: float | None = None,
    lags=None,
    constrain_k: float | None = None,
    weights=None,
    n_starts: int = 4,
    max_iter: int = 300,
    tol: float = 1e-9,
    seed: int = 0,
    extra_k=(),
    optimise_lags: bool = True,
) -> RationalFit:
    """Karpel's minimum-state RFA by alternating least squares (docs/method.md §13).

    Parameters
    ----------
    model : ModalModel
        The modal model.
    n_lags : int, optional
        Lag states nL (default max(4, ceil(N/2))).
    velocity, lags, constrain_k, weights, extra_k
        As :func:`roger_fit`.
    n_starts : int
        Starting D matrices: a rank-one reduction of the Roger lag matrices at the same roots,
        then random ones (seeded by ``seed``); the best fit is kept.
    max_iter : int
        Cap on alternating iterations per start.
    tol : float
        Stop when the weighted squared error falls by less than this fraction in one iteration.
    seed : int
        Seed of the random starting D matrices (the same seed, the same fit).
    optimise_lags : bool
        The lag roots R = -diag(beta) are those of an optimised Roger fit with nL lags (motion
        and control columns); False (or given ``lags``) keeps the starting roots.

    Returns
    -------
    RationalFit
        With D, E set.
    """
    n = model.n_modes
    n_lags = _check_lags(max(4, -(-n // 2)) if n_lags is None else n_lags)
    if int(n_starts) < 1 or int(max_iter) < 1:
        raise ValueError(f"n_starts and max_iter must be >= 1, got {n_starts}, {max_iter}")
    prob, q, a0, k_fit = _problem(model, weights, constrain_k)
    cols = _lag_columns(model)
    starts = _lag_starts(model, n_lags, velocity, extra_k, lags, prob.k)
    lags = _optimise_lags(prob, starts, cols, optimise_lags and lags is None)
    Gt, yt, recover = prob.eliminated(lags)
    w = prob.colw
    wd = np.zeros_like(w)  # the D step (the lag shapes) sees the motion and control columns
    wd[cols] = w[cols]
    na, _, m = yt.shape
    rng = np.random.default_rng(seed)
    # rank-one reduction of the Roger lag matrices at these roots (column-weighted)
    c_roger = _roger_solve(prob, lags)[0]
    d_starts = []
    Dr = np.empty((n, n_lags))
    for lag in range(n_lags):
        u, s, _ = np.linalg.svd(c_roger[lag] * wd, full_matrices=False)
        Dr[:, lag] = u[:, 0] * s[0]
    d_starts.append(Dr)
    for _ in range(int(n_starts) - 1):
        d_starts.append(rng.standard_normal((n, n_lags)))
    groups = [g for g in (np.flatnonzero(prob.slope), np.flatnonzero(~prob.slope)) if g.size]
    y_e = [yt[:, :, g].transpose(1, 0, 2).reshape(n * na, g.size) for g in groups]  # rows (i, a)
    y_d = (yt * wd).transpose(2, 0, 1).reshape(m * na, n)  # rows (j, a), column i
    best = None
    for D in d_starts:
        D = D / np.maximum(np.max(np.abs(D), axis=0), np.finfo(float).tiny)
        prev = np.inf
        iters = 0
        for it in range(1, int(max_iter) + 1):
            iters = it
            E = np.empty((n_lags, m))
            for g, ye in zip(groups, y_e, strict=True):
                ME = (Gt[g[0]][None, :, :] * D[:, None, :]).reshape(n * na, n_lags)
                E[:, g] = np.linalg.lstsq(ME, ye, rcond=None)[0]
            MD = (wd[:, None, None] * Gt * E.T[:, None, :]).reshape(m * na, n_lags)
            Dt, res, *_ = np.linalg.lstsq(MD, y_d, rcond=None)
            D = Dt.T
            scale = np.maximum(np.max(np.abs(D), axis=0), np.finfo(float).tiny)
            D, E = D / scale, E * scale[:, None]
            cost = float(np.sum(res)) if res.size else float(np.sum((MD @ Dt - y_d) ** 2))
            if np.isfinite(prev) and prev - cost <= tol * prev:
                break
            prev = cost
        if best is None or cost < best[0]:
            best = (cost, D, E, iters)
    _, D, E, it = best
    c = np.einsum("il,lj->lij", D, E)
    A1, A2 = recover(c)
    fit = RationalFit(
        "minimum-state",
        lags,
        a0,
        A1,
        A2,
        c,
        D,
        E,
        k_fit,
        np.zeros(m),
        n,
        model.n_controls,
        model.n_gusts,
        it,
    )
    return _with_error(model, fit, q)


def fit(model: ModalModel, method: str, n_lags: int | None = None, velocity: float | None = None, **kw):
    """``roger_fit`` or ``minimum_state_fit`` by name (``METHODS``); n_lags None: 4 for Roger.

    Parameters
    ----------
    model : ModalModel
        The modal model.
    method : {"roger", "minimum-state"}
        The fit.
    n_lags : int, optional
        Lag roots (Roger default 4, minimum-state max(4, ceil(N/2))).
    velocity : float, optional
        True airspeed (model units) of the modal reduced frequencies that start the lag roots.
    **kw
        Further options of the fit.

    Returns
    -------
    RationalFit
        The fit.
    """
    if method == "roger":
        return roger_fit(model, 4 if n_lags is None else n_lags, velocity, **kw)
    if method == "minimum-state":
        return minimum_state_fit(model, n_lags, velocity, **kw)
    raise InputError(f"RFA method must be one of {METHODS}, got {method!r}")


# ----------------------------------------------------------------------------------- state space
def rfa_input_layout(model: ModalModel):
    """Explicit input groups of an RFA model (docs/method.md §16).

    As the p-transform's, plus the gusts' accelerations (order 2), which drive the gust columns'
    apparent mass A2.

    Parameters
    ----------
    model : ModalModel
        The modal model (its controls and gusts).

    Returns
    -------
    InputLayout
        The input names and their groups (:func:`~aeroelastic_jsbsim.method.statespace.input_layout`).
    """
    from aeroelastic_jsbsim.method.statespace import input_layout

    return input_layout(model, gust_accel=True)


def rfa_input_names(model: ModalModel) -> list[str]:
    """Inputs of an RFA model, as :func:`rfa_input_layout` names them.

    Parameters
    ----------
    model : ModalModel
        The modal model.

    Returns
    -------
    list of str
        ``<control>``, ``<control>_rate``, ``<control>_accel``, ``gust_<g>``, ... in column order.
    """
    return list(rfa_input_layout(model).names)


def state_space(fit: RationalFit, model: ModalModel, density: float, velocity: float):
    """(A, B, state_names) of the RFA model in MFP axes at one flight condition (module docstring).

    Parameters
    ----------
    fit : RationalFit
        The Roger or minimum-state fit.
    model : ModalModel
        The modal model it was fitted to (units its own).
    density : float
        Air density (kg/m^3 or slug/ft^3).
    velocity : float
        True airspeed (m/s or ft/s).

    Returns
    -------
    A : numpy.ndarray, shape (n, n)
        State matrix, z = (e_dot, e, lag states).
    B : numpy.ndarray, shape (n, n_inputs)
        Input matrix, inputs as :func:`rfa_input_names`.
    state_names : tuple of str
        The states' names.

    Raises
    ------
    ValueError
        A density or velocity not positive, a fit of another model, or an apparent mass that
        makes mu - qbar tau^2 A2 not positive definite.
    """
    if not (density > 0 and np.isfinite(density)):
        raise InputError(f"density must be positive and finite, got {density}")
    if not (velocity > 0 and np.isfinite(velocity)):
        raise InputError(f"velocity must be positive and finite, got {velocity}")
    n, nc, ng = model.n_modes, model.n_controls, model.n_gusts
    if fit.n_motion != n or fit.A0.shape[1] != n + nc + ng:
        raise InputError(f"{model.source}: the RFA was fitted to another model ({fit.A0.shape} columns)")
    qbar = 0.5 * density * velocity**2
    tau = model.ref_length / velocity
    ee = slice(0, n)
    Mb = model.mass - qbar * tau**2 * fit.A2[:, ee]
    Cb = model.damping - qbar * tau * fit.A1[:, ee]
    Kb = model.stiffness - qbar * fit.A0[:, ee]
    if np.min(np.linalg.eigvalsh(0.5 * (Mb + Mb.T))) <= 0:
        raise InputError(
            f"{model.source}: the fitted apparent mass A2 exceeds the structural mass at qbar "
            f"{qbar:g} (mu - qbar tau^2 A2 is not positive definite): the high-k points of the table "
            "drive A2; drop them from the fit (zero weights) or add lags"
        )
    Minv = np.linalg.inv(Mb)
    nl = fit.n_lags
    labels = model.mode_labels
    if fit.method == "roger":
        na = n * nl
        lag_names = [f"lag{l + 1}_{lab}" for l in range(nl) for lab in labels]
        drive = fit.lag_matrices.reshape(na, -1)  # rows (l, i), columns xi
        decay = np.repeat(fit.lags / tau, n)
        out = np.tile(np.eye(n), (1, nl))  # x_aero = sum_l x_l
    else:
        na = nl
        lag_names = [f"lag{l + 1}" for l in range(nl)]
        drive = fit.E
        decay = fit.lags / tau
        out = fit.D
    ns = 2 * n + na
    A = np.zeros((ns, ns))
    A[:n, :n] = -Minv @ Cb
    A[:n, n : 2 * n] = -Minv @ Kb
    A[:n, 2 * n :] = qbar * Minv @ out
    A[n : 2 * n, :n] = np.eye(n)
    A[2 * n :, :n] = drive[:, :n]
    A[2 * n :, 2 * n :] = -np.diag(decay)
    names = rfa_input_names(model)
    B = np.zeros((ns, len(names)))
    col = 0
    for j in range(nc + ng):
        xi = n + j
        force = [qbar * fit.A0[:, xi], qbar * tau * fit.A1[:, xi], qbar * tau**2 * fit.A2[:, xi]]
        if j < nc:
            force[2] = force[2] - model.control_mass[:, j]
        for d in range(3):
            B[:n, col + d] = Minv @ force[d]
        B[2 * n :, col + 1] = drive[:, xi]
        col += 3
    states = [f"{lab}_rate" for lab in labels] + list(labels) + lag_names
    return A, B, tuple(states)


def body_state_space(fit: RationalFit, model: ModalModel, density: float, velocity: float):
    """(A, B, state_names, C_acc, D_acc) of the RFA model in body axes (docs/method.md §5, §13).

    The MFP realization of :func:`state_space` in new coordinates: the body rates
    u = f_dot, v = g_dot + U psi, w = h_dot - U theta, p, q, r = the rotation rates (the
    kinematics of docs/method.md §5), and the lag states shifted by the heading,
    x~ = x + (U / d) L_g psi (d = beta / tau the lag's decay, L_g its drive by g_dot), so that
    their equations see v instead of g_dot - ... and no psi. The displacements f, g, h leave
    the state (their columns vanish: no steady force, and the lags are driven by rates), and
    so does psi: its remaining column is the steady identity Re Q_psi(0) - b dIm Q_g/dk (0),
    which the fit holds as the table has it (the slope of the rigid columns is held); it must
    be below body_axes.IDENTITY_TOL of the column's steady force.

    Parameters
    ----------
    fit : RationalFit
        The fit.
    model : ModalModel
        The modal model (with rigid-body modes).
    density : float
        Air density (model units).
    velocity : float
        True airspeed (model units).

    Returns
    -------
    A, B : numpy.ndarray
        State and input matrices. State order: body_axes.body_layout (rigid rates, angles,
        elastic rates and displacements), then the lag states.
    state_names : tuple of str
        The states' names.
    C_acc, D_acc : numpy.ndarray
        The station accelerations Phi e_ddot (paper axes), the same physical rows as in MFP axes.
    """
    from aeroelastic_jsbsim.method.body_axes import IDENTITY_TOL, body_layout

    lay = body_layout(model)
    A, B, names = state_space(fit, model, density, velocity)
    n, ns, U = model.n_modes, A.shape[0], float(velocity)
    idx = {lab: model.index_of(lab) for lab in ("f", "g", "h", "phi", "theta", "psi")}
    S = np.eye(ns)
    g, h, th, ps = idx["g"], idx["h"], idx["theta"], idx["psi"]
    if g is not None and ps is not None:
        S[g, n + ps] = U  # v = g_dot + U psi
        decay = -np.diag(A)[2 * n :]
        S[2 * n :, n + ps] = U * A[2 * n :, g] / decay  # x~ = x + (U/d) L_g psi
    if h is not None and th is not None:
        S[h, n + th] = -U  # w = h_dot - U theta
    Sinv = np.linalg.inv(S)
    An = S @ A @ Sinv
    Bn = S @ B
    phi = model.station_modes.reshape(-1, n)
    C_acc = phi @ A[:n] @ Sinv
    D_acc = phi @ B[:n]
    drop = [n + idx[lab] for lab in ("f", "g", "h", "psi") if idx[lab] is not None]
    keep = (
        [lay.rate_pos.tolist().index(p) for p in range(len(lay.rigid_modes))]
        + [n + i for i in lay.angle_modes]
        + [int(i) for i in lay.elastic_modes]
        + [n + int(i) for i in lay.elastic_modes]
        + list(range(2 * n, ns))
    )
    # rigid rates in body order: lay.rigid_modes are model indices in RIGID_LABELS order
    keep[: len(lay.rigid_modes)] = list(lay.rigid_modes)
    rest = [j for j in range(ns) if j not in drop]
    for j in drop:
        col = np.linalg.norm(An[rest, j])
        if col == 0.0:
            continue
        ref = np.linalg.norm(A[rest, j])
        if j != (n + ps if ps is not None else -1) or col > IDENTITY_TOL * max(ref, np.finfo(float).tiny):
            raise InputError(
                f"{model.source}: body axes: the state {names[j]} does not leave the RFA model "
                f"(its column keeps {col / max(ref, np.finfo(float).tiny):.2e} of its force)"
            )
    lag_names = [names[j] for j in range(2 * n, ns)]
    kp = np.array(keep)
    return An[np.ix_(kp, kp)], Bn[kp], tuple(lay.state_names) + tuple(lag_names), C_acc[:, kp], D_acc


def build_rfa_rom(
    model: ModalModel,
    density: float,
    velocity: float,
    method: str = "roger",
    n_lags: int | None = None,
    fit_result: RationalFit | None = None,
    axes: str = "mfp",
    **fit_options,
):
    """The RFA reduced-order model at one flight condition (docs/method.md §13).

    Parameters
    ----------
    model : ModalModel.
    density, velocity : flight condition (model units).
    method : "roger" or "minimum-state".
    n_lags : lag roots (Roger default 4, minimum-state default max(4, ceil(N/2))).
    fit_result : a fit already made for this model (the RFA is independent of the flight
        condition), instead of fitting again.
    axes : "mfp" (:func:`state_space`) or "body" (:func:`body_state_space`; needs rigid modes).
    fit_options : passed to :func:`roger_fit` / :func:`minimum_state_fit`.

    Returns
    -------
    (ReducedOrderModel, RationalFit)

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> rom, f = build_rfa_rom(typical_section(flap=True), 1.225, 40.0, "roger", 4)
    >>> rom.n_states, f.n_lag_states
    (12, 8)
    """
    if axes not in ("mfp", "body"):
        raise InputError(f"axes must be 'mfp' or 'body', got {axes!r}")
    f = fit(model, method, n_lags, velocity, **fit_options) if fit_result is None else fit_result
    n = model.n_modes
    if axes == "mfp":
        A, B, states = state_space(f, model, density, velocity)
        phi = model.station_modes.reshape(-1, n)
        el, rig = model.elastic_indices, model.rigid_indices
        layout = (phi @ A[:n], phi @ B[:n], n + el, np.concatenate([rig, n + rig]))
    else:
        from aeroelastic_jsbsim.method.body_axes import body_layout

        A, B, states, C_acc, D_acc = body_state_space(f, model, density, velocity)
        lay = body_layout(model)
        layout = (C_acc, D_acc, lay.disp_pos[len(lay.angle_modes) :], np.arange(lay.n_rigid_states))
    rom = rom_from_state_space(model, A, B, states, rfa_input_names(model), density, velocity, axes, *layout)
    return rom, f


def rom_from_state_space(
    model: ModalModel,
    A,
    B,
    state_names,
    input_names,
    density,
    velocity,
    axes,
    C_acc,
    D_acc,
    disp_rows,
    rigid_states,
):
    """A ReducedOrderModel (the p-transform's state-space object) from state-space matrices.

    Outputs as ptransform.build_rom (the elastic displacements at ``disp_rows``, then the
    station accelerations C_acc z + D_acc delta, paper axes); roots the eigenvalues of A with
    Im >= 0; no p-transform fields (T_hat, A_hat, B_hat, blocks: None). Every state not in
    ``rigid_states`` (the lag states too) is a dynamic (elastic) state. The input groups are
    :func:`rfa_input_layout`'s.

    Parameters
    ----------
    model : ModalModel
        The modal model.
    A, B : numpy.ndarray
        State and input matrices.
    state_names, input_names : sequence of str
        Their names.
    density, velocity : float
        The flight condition (model units).
    axes : {"mfp", "body"}
        The axes of the realization.
    C_acc, D_acc : numpy.ndarray
        Station-acceleration rows.
    disp_rows : sequence of int
        The states of the elastic displacements (the displacement outputs).
    rigid_states : sequence of str
        The rigid-body states (all others are dynamic).

    Returns
    -------
    ReducedOrderModel
        The RFA model as the package's state-space object.
    """
    from aeroelastic_jsbsim.method.statespace import ReducedOrderModel, output_rows

    layout = rfa_input_layout(model)
    if tuple(input_names) != layout.names:
        raise ValueError(f"RFA inputs {tuple(input_names)} are not the layout's {layout.names}")

    ns = A.shape[0]
    eig = np.linalg.eigvals(A)
    pairs = eig[eig.imag > 1e-9 * np.maximum(1.0, np.abs(eig))]
    reals = eig[np.abs(eig.imag) <= 1e-9 * np.maximum(1.0, np.abs(eig))].real + 0j
    roots = np.concatenate([np.sort_complex(reals), pairs[np.argsort(pairs.imag)]])
    C, D, out_names = output_rows(model, ns, B.shape[1], disp_rows, C_acc, D_acc)
    rigid = np.asarray(rigid_states, int)
    return ReducedOrderModel(
        A=A,
        B=B,
        C=C,
        D=D,
        state_names=tuple(state_names),
        input_names=tuple(input_names),
        output_names=out_names,
        axes=axes,
        density=float(density),
        velocity=float(velocity),
        mach=float(model.mach),
        units=model.units,
        roots=roots,
        input_order=layout.order,
        input_base=layout.base,
        input_kinds=layout.kinds,
        rigid_states=rigid,
        elastic_states=np.setdiff1d(np.arange(ns), rigid),
    )


def n_lag_states(rom) -> int:
    """Number of aerodynamic lag states of a state-space model (0 for the p-transform).

    Parameters
    ----------
    rom : ReducedOrderModel
        The model.

    Returns
    -------
    int
        The states whose names start with ``lag``.

    Examples
    --------
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> n_lag_states(build_rom(typical_section(), 1.225, 50.0))
    0
    """
    return sum(1 for s in rom.state_names if s.startswith("lag"))
