"""Quasi-steady part and dynamic increments of the reduced-order model (docs/method.md §7).

Partition the state z = (z_R, z_D) into rigid-body states R and elastic states D, and the
inputs delta into static ones S (control deflections dc, gust angles wg/U) and dynamic ones
Y (dc_dot, dc_ddot, wg_dot/U). Static residualization of the elastic states (z_D_dot = 0):

    A_AE = - A_RD A_DD^-1 A_DR,     B_AE = - A_RD A_DD^-1 B_DS

(the paper's Eq. 26 is printed without the minus sign; setting z_D_dot = A_DR z_R + A_DD z_D
+ B_DS d_S = 0 gives z_D = -A_DD^-1 (A_DR z_R + B_DS d_S), and substituting into the R rows
gives the minus), and

    A_QS = A_RR + A_AE,   B_QS = B_RS + B_AE                              (Eq. 25)
    Delta_G_A = A - pad(A_RR) - pad(A_AE),   Delta_G_B = B - pad(B_RS) - pad(B_AE)   (Eq. 29)

where pad places an R-by-R (R-by-S) block in the R rows and R (S) columns of a zero matrix.
With the elastic states at their quasi-static values and no dynamic inputs, the R rows of
Delta_G_A z + Delta_G_B delta vanish: the nonlinear simulation's trim and steady manoeuvres
are kept (it already holds the quasi-static flexibility).

An RFA model (docs/method.md §13) also has aerodynamic lag states x, driven by the rigid-body
rates (and attitude, through w = h_dot - U theta) as well as by the elastic rates and input
rates. Split x = x_R + x_E by its drive: x_R_dot = A_LL x_R + A_LR z_R is the lag of the
rigid-body aerodynamics, which the nonlinear simulation holds (quasi-steadily) already. It is
replaced by its quasi-static value x_R = -A_LL^-1 A_LR z_R (the rigid columns' aerodynamics
to first order in s, as the p-transform has them), so the state x keeps only x_E:

    A'[:, R] = A[:, R] - A[:, L] A_LL^-1 A_LR   (rows outside L),   A'[L, R] = 0

and the split above is made on A' with D = elastic and lag states. A_QS and B_QS are
unchanged (the substitution is exact at zero frequency); the increment's rigid rows keep
only the elastic and input-driven deviations.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.statespace import InputGroup, ReducedOrderModel


@dataclass(frozen=True)
class Increments:
    """Quasi-steady matrices and dynamic increments of a ROM (docs/method.md §7).

    Index arrays: ``r_idx``/``d_idx`` into the states (rigid, elastic), ``s_idx``/``y_idx``
    into the inputs (static, dynamic). ``state_names``/``input_names`` as in the ROM;
    ``input_groups`` the ROM's :meth:`~.statespace.ReducedOrderModel.input_derivatives`
    (per static input, the columns of its rate and acceleration; docs/method.md §16).

    Attributes
    ----------
    A_QS, B_QS : numpy.ndarray, shape (nR, nR), (nR, nS)
        Quasi-steady rigid-body state and input matrices.
    A_AE, B_AE : numpy.ndarray, shape (n, n), (n, n_inputs)
        The aeroelastic (full ROM) matrices.
    dGA, dGB : numpy.ndarray, shape (n, n), (n, n_inputs)
        Dynamic increments: the full matrices minus the quasi-steady part.
    r_idx, d_idx : numpy.ndarray of int
        State indices of the rigid (nR) and the dynamic (nD) states: the elastic states, then
        the static correction's filter states (docs/method.md §10; their rows and columns of
        the rigid-body rows are zero, so they do not change the quasi-steady part).
    s_idx, y_idx : numpy.ndarray of int
        Input indices of the static (nS) and dynamic (rate, acceleration) inputs.
    state_names, input_names : tuple of str
        The ROM's state and input names.
    input_groups : tuple of InputGroup
        Per static input, its rate and acceleration columns.
    A, B : numpy.ndarray, shape (n, n), (n, n_inputs)
        The state and input matrices the split was made on: the ROM's own, or for an RFA
        model with ``lag_split="rigid-quasi-static"`` those with the rigid-driven lag part
        quasi-static (the lag states then hold x_E; docs/method.md §13). The coupled loop's
        states follow these matrices.
    l_idx : numpy.ndarray of int
        State indices of the aerodynamic lag states (a subset of ``d_idx``; empty for the
        p-transform).
    """

    A_QS: np.ndarray
    B_QS: np.ndarray
    A_AE: np.ndarray
    B_AE: np.ndarray
    dGA: np.ndarray
    dGB: np.ndarray
    r_idx: np.ndarray
    d_idx: np.ndarray
    s_idx: np.ndarray
    y_idx: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    input_groups: tuple[InputGroup, ...] = ()
    A: np.ndarray | None = None
    B: np.ndarray | None = None
    l_idx: np.ndarray = field(default_factory=lambda: np.zeros(0, int))

    def quasi_static_elastic(
        self, A: np.ndarray, B: np.ndarray, z_R: np.ndarray, d_S: np.ndarray
    ) -> np.ndarray:
        """z_D = -A_DD^-1 (A_DR z_R + B_DS d_S): the elastic states in static equilibrium.

        Parameters
        ----------
        A : numpy.ndarray, shape (n, n)
            The ROM's state matrix.
        B : numpy.ndarray, shape (n, n_inputs)
            The ROM's input matrix.
        z_R : numpy.ndarray, shape (nR,)
            Rigid-body states, in the ROM's state units.
        d_S : numpy.ndarray, shape (nS,)
            Static inputs (surface positions rad, gust angles rad).

        Returns
        -------
        numpy.ndarray, shape (nD,)
            The elastic states ``z_D`` (docs/method.md §7).
        """
        r, d, s = self.r_idx, self.d_idx, self.s_idx
        rhs = A[np.ix_(d, r)] @ z_R + B[np.ix_(d, s)] @ d_S
        return -np.linalg.solve(A[np.ix_(d, d)], rhs)


LAG_SPLITS = ("rigid-quasi-static", "none")


def lag_states(rom: ReducedOrderModel) -> np.ndarray:
    """Indices of the aerodynamic lag states of an RFA ROM (``lag...``, docs/method.md §13).

    Parameters
    ----------
    rom : ReducedOrderModel

    Returns
    -------
    numpy.ndarray of int, shape (nL,)
        The dynamic (non-rigid) states named ``lag...`` by :func:`~.rfa.state_space`; empty
        for a p-transform ROM.
    """
    d = np.asarray(rom.elastic_states, int)
    return np.array([i for i in d if rom.state_names[i].startswith("lag")], int)


def split_rigid_lags(A: np.ndarray, r: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """The state matrix with the rigid-driven part of the lag states quasi-static (§13).

    Parameters
    ----------
    A : numpy.ndarray, shape (n, n)
        State matrix of an RFA ROM.
    r, lags : numpy.ndarray of int
        Rigid-body and lag state indices.

    Returns
    -------
    numpy.ndarray, shape (n, n)
        A' with A'[:, R] = A[:, R] - A[:, L] A_LL^-1 A_LR outside the L rows and
        A'[L, R] = 0 (docs/method.md §13): the lag states then hold only their elastic-
        and input-driven part.
    """
    A2 = np.array(A, float, copy=True)
    if lags.size == 0:
        return A2
    x_r = -np.linalg.solve(A[np.ix_(lags, lags)], A[np.ix_(lags, r)])  # x_R = x_r z_R
    other = np.setdiff1d(np.arange(A.shape[0]), lags)
    A2[np.ix_(other, r)] += A[np.ix_(other, lags)] @ x_r
    A2[np.ix_(lags, r)] = 0.0
    return A2


def displacement_rows(rom: ReducedOrderModel, increments: Increments, labels) -> np.ndarray:
    """The ROM's elastic-coordinate output rows on the dynamic states x_D (docs/method.md §7, §10).

    Parameters
    ----------
    rom : ReducedOrderModel
        The ROM (its outputs named by the elastic modes' labels).
    increments : Increments
        Its dynamic increments (``d_idx``).
    labels : sequence of str
        Elastic mode labels, the rows' order.

    Returns
    -------
    numpy.ndarray, shape (len(labels), nD)
        The elastic displacements per unit x_D: the elastic states, plus, with the static
        correction, Delta on its filter states.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import strip_aircraft
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> rom = build_rom(strip_aircraft("symmetric", n_elastic=2, n_k=20), 1.225, 60.0, axes="body")
    >>> displacement_rows(rom, dynamic_increments(rom), ["sym1", "sym2"]).shape
    (2, 6)
    """
    rows = [rom.index(lab, "output") for lab in labels]
    return rom.C[np.ix_(rows, np.asarray(increments.d_idx, int))]


def dynamic_increments(rom: ReducedOrderModel, lag_split: str = "rigid-quasi-static") -> Increments:
    """Delta_G_A, Delta_G_B and the quasi-steady part of a body-axis ROM (docs/method.md §7).

    Parameters
    ----------
    rom : ReducedOrderModel
        A body-axis ROM (it needs rigid-body states), in the model's units.
    lag_split : {"rigid-quasi-static", "none"}
        For a ROM with aerodynamic lag states (an RFA, :func:`lag_states`):
        ``"rigid-quasi-static"`` makes the rigid-driven part of the lags quasi-static before
        the split (:func:`split_rigid_lags`, docs/method.md §13), so the increment holds no
        rigid-body unsteady aerodynamics; ``"none"`` splits the ROM as it is (the lag
        states' lag behind the rigid motion then goes into the increment). No effect on a
        ROM without lag states (the p-transform).

    Returns
    -------
    Increments
        A_QS (nR, nR), B_QS (nR, nS), A_AE, B_AE, and the increments dGA (n, n) and
        dGB (n, n_inputs) with the index sets of the partition.

    Examples
    --------
    With the elastic states at their quasi-static values and no dynamic inputs, the
    rigid rows of the increment vanish:

    >>> import numpy as np
    >>> from aeroelastic_jsbsim.sources.examples import strip_aircraft
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> rom = build_rom(strip_aircraft("symmetric", n_elastic=2, n_k=20), 1.225, 60.0, axes="body")
    >>> inc = dynamic_increments(rom)
    >>> [rom.state_names[i] for i in inc.r_idx]
    ['u', 'w', 'q', 'theta']
    >>> z_R, d_S = np.array([1.0, 0.5, 0.01, 0.02]), np.array([0.01, 0.0])
    >>> z = np.zeros(rom.n_states)
    >>> z[inc.r_idx], z[inc.d_idx] = z_R, inc.quasi_static_elastic(rom.A, rom.B, z_R, d_S)
    >>> delta = np.zeros(rom.B.shape[1])
    >>> delta[inc.s_idx] = d_S
    >>> bool(np.abs((inc.dGA @ z + inc.dGB @ delta)[inc.r_idx]).max() < 1e-12)
    True
    """
    if lag_split not in LAG_SPLITS:
        raise ValueError(f"lag_split must be one of {LAG_SPLITS}, got {lag_split!r}")
    A, B = rom.A, rom.B
    r = np.asarray(rom.rigid_states, int)
    d = np.r_[np.asarray(rom.elastic_states, int), np.asarray(rom.filter_states, int)]
    if r.size == 0:
        raise InputError("the ROM has no rigid-body states: build it in body axes from a free-free model")
    lags = lag_states(rom)
    if lags.size and lag_split == "rigid-quasi-static":
        A = split_rigid_lags(A, r, lags)
    s = rom.static_inputs  # the explicit input groups (docs/method.md §16), not the names
    y = rom.dynamic_inputs
    A_RD, A_DD, A_DR = A[np.ix_(r, d)], A[np.ix_(d, d)], A[np.ix_(d, r)]
    B_DS = B[np.ix_(d, s)]
    if d.size:
        X = np.linalg.solve(A_DD, np.hstack([A_DR, B_DS]))
        A_AE = -A_RD @ X[:, : r.size]
        B_AE = -A_RD @ X[:, r.size :]
    else:
        A_AE = np.zeros((r.size, r.size))
        B_AE = np.zeros((r.size, s.size))
    A_RR = A[np.ix_(r, r)]
    B_RS = B[np.ix_(r, s)]
    dGA = A.copy()
    dGA[np.ix_(r, r)] -= A_RR + A_AE
    dGB = B.copy()
    dGB[np.ix_(r, s)] -= B_RS + B_AE
    return Increments(
        A_QS=A_RR + A_AE,
        B_QS=B_RS + B_AE,
        A_AE=A_AE,
        B_AE=B_AE,
        dGA=dGA,
        dGB=dGB,
        r_idx=r,
        d_idx=d,
        s_idx=s,
        y_idx=y,
        state_names=rom.state_names,
        input_names=rom.input_names,
        input_groups=rom.input_derivatives(),
        A=A,
        B=B,
        l_idx=lags,
    )
