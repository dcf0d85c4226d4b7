"""Body-axis first-order system (docs/method.md §5, the paper's Eq. 12-23, general form).

Kinematics at mean speed U in level flight (the aircraft moves toward -X, paper axes X aft,
Y starboard, Z up):

    f_dot = u,  g_dot = v - U psi,  h_dot = w + U theta,  phi_dot = p,  theta_dot = q,  psi_dot = r.

Substituted into mu e_ddot + gamma e_dot + kappa e = qbar (alpha e + beta e_dot) + inputs, with
every aerodynamic term in a rigid-body displacement moved into an equivalent acceleration
term (x = -x_ddot / omega^2, harmonic motion at omega), the rigid-body columns change as:

- mass increments (added to mu) on the columns of u_dot, v_dot, w_dot, p_dot:
  qbar omega^-2 alpha_(m, f|g|h|phi); on q_dot: qbar omega^-2 (alpha_(m,theta) + U beta_(m,h));
  on r_dot: qbar omega^-2 (alpha_(m,psi) - U beta_(m,g));
- the displacement columns (alpha) of f, g, h, phi, theta, psi are removed;
- the rate coefficient of q gets - U (omega^-2 alpha_(m,h) + mu_(m,h)/qbar), that of r gets
  + U (omega^-2 alpha_(m,g) + mu_(m,g)/qbar) (from mu h_ddot = mu (w_dot + U q) and likewise g).

For the symmetric set this is the paper's Eq. 15-17.

omega -> 0: the quotients alpha/omega^2 are taken after removing the steady (k = 0) value
of their numerator, which vanishes for rigid-body motion: Re Q(0) of a translation (or
roll) column, and Re Q_theta(0) + b lim Im Q_h / k (pitching by theta while climbing at
U theta changes no angle of attack), likewise for psi and g. What remains grows like k^2
for three-dimensional aerodynamics, so the quotient has the finite limit of the low-k
expansion (aero.LowK): (b/U)^2 (R2_theta + b I3_h) etc. The steady residual that is removed
is checked: a residual larger than ``IDENTITY_TOL`` of the column's steady force means the
rigid-body modes or the GAF signs do not follow docs/method.md §1, and is an error.

State vector z = (rigid rates u v w p q r, rigid angles phi theta, elastic rates, elastic
displacements), keeping the entries of the rigid set the model has (symmetric: u w q theta,
the paper's Eq. 19; antisymmetric: v p r phi, Eq. 22). f, g, h and psi leave the state. No
gravity terms: gravity lives in the nonlinear simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.aero import Aerodynamics
from aeroelastic_jsbsim.method.flutter import input_forces_batch
from aeroelastic_jsbsim.model.modal import RIGID_LABELS, ModalModel

RATE_NAME = {"f": "u", "g": "v", "h": "w", "phi": "p", "theta": "q", "psi": "r"}
"""Body-axis rate of each rigid-body coordinate."""

IDENTITY_TOL = 0.05


@dataclass(frozen=True)
class BodyLayout:
    """Where each mode and state sits in the body-axis system (docs/method.md §5).

    Attributes
    ----------
    state_names : tuple of str
        Names of the n states (rigid rates, angles, elastic rates and displacements).
    rigid_modes, elastic_modes, angle_modes : tuple of int
        Model indices of the rigid modes (in ``RIGID_LABELS`` order), the elastic modes,
        and phi, theta (those present).
    rate_pos : numpy.ndarray of int, shape (N,)
        ``z[rate_pos[i]]`` is the rate of model mode i.
    disp_modes, disp_pos : numpy.ndarray of int
        Model indices whose displacement is a state (angles, elastic) and the state
        position of each.
    n_rigid_states : int
        Number of rigid-body states (rates and angles).
    """

    state_names: tuple[str, ...]
    rigid_modes: tuple[int, ...]  # model indices of rigid modes, in RIGID_LABELS order
    elastic_modes: tuple[int, ...]
    angle_modes: tuple[int, ...]  # model indices of phi, theta (those present)
    # permutation: z[rate_pos[i]] is the rate of model mode i; z[disp_pos[j]] the displacement
    rate_pos: np.ndarray
    disp_modes: np.ndarray  # model indices whose displacement is a state (angles, elastic)
    disp_pos: np.ndarray
    n_rigid_states: int


def body_layout(model: ModalModel) -> BodyLayout:
    """State layout of the body-axis system (docs/method.md §5).

    Parameters
    ----------
    model : ModalModel
        A free-free model with rigid-body modes labelled from ``f g h phi theta psi``.

    Returns
    -------
    BodyLayout
        The state names and the positions of each mode's rate and displacement.

    Raises
    ------
    ValueError
        Naming the model file, when it has no rigid-body modes.
    """
    idx = {lab: model.index_of(lab) for lab in RIGID_LABELS}
    rigid = tuple(idx[lab] for lab in RIGID_LABELS if idx[lab] is not None)
    if not rigid:
        raise InputError(
            f"{model.source}: body axes need rigid-body modes (labels {', '.join(RIGID_LABELS)})"
        )
    elastic = tuple(int(i) for i in model.elastic_indices)
    angles = tuple(idx[lab] for lab in ("phi", "theta") if idx[lab] is not None)
    names = [RATE_NAME[model.mode_labels[i]] for i in rigid]
    names += [model.mode_labels[i] for i in angles]
    names += [f"{model.mode_labels[i]}_rate" for i in elastic]
    names += [model.mode_labels[i] for i in elastic]
    n = model.n_modes
    rate_pos = np.empty(n, int)
    for p, i in enumerate(rigid):
        rate_pos[i] = p
    nr = len(rigid) + len(angles)
    for p, i in enumerate(elastic):
        rate_pos[i] = nr + p
    disp_modes = np.array(list(angles) + list(elastic), int)
    disp_pos = np.array(
        [len(rigid) + p for p in range(len(angles))] + [nr + len(elastic) + p for p in range(len(elastic))],
        int,
    )
    return BodyLayout(tuple(names), rigid, elastic, angles, rate_pos, disp_modes, disp_pos, nr)


def _check_free_free(model: ModalModel) -> None:
    rig = model.rigid_indices
    for name in ("stiffness", "damping"):
        a = getattr(model, name)
        scale = max(np.max(np.abs(a)), np.finfo(float).tiny)
        worst = np.max(np.abs(a[:, rig])) / scale if rig.size else 0.0
        if worst > 1e-9:
            raise InputError(
                f"{model.source}: array '{name}' must be zero on the rigid-body columns for body axes "
                f"(free-free model); largest relative value {worst:.2e}"
            )


class BodyAxisSystem:
    """A~(omega), B~(omega) of the paper's Eq. 18 for one flight condition.

    Parameters
    ----------
    model : ModalModel
        Free-free model with unit rigid-body modes (labels f g h phi theta psi), zero
        stiffness and damping on the rigid-body columns.
    aero : Aerodynamics
        The GAF tables of that model.
    density, velocity : float
        Flight condition in the model's units (kg/m^3 and m/s, or slug/ft^3 and ft/s).

    Raises
    ------
    ValueError
        Naming the array, when the model is not free-free or the rigid-body columns of the
        GAF do not follow docs/method.md §1 (their steady force does not vanish).

    Examples
    --------
    >>> from aeroelastic_jsbsim.method.aero import Aerodynamics
    >>> from aeroelastic_jsbsim.sources.examples import strip_aircraft
    >>> model = strip_aircraft("symmetric", n_elastic=2, n_k=20)
    >>> bas = BodyAxisSystem(model, Aerodynamics(model), 1.225, 60.0)
    >>> bas.state_matrices([0.0, 5.0]).shape == (2, bas.n_states, bas.n_states)
    True
    """

    def __init__(self, model: ModalModel, aero: Aerodynamics, density: float, velocity: float):
        _check_free_free(model)
        self.model, self.aero = model, aero
        self.density, self.velocity = float(density), float(velocity)
        self.qbar = 0.5 * density * velocity**2
        self.layout = body_layout(model)
        idx = {lab: model.index_of(lab) for lab in RIGID_LABELS}
        self.idx = idx
        lk = aero.motion.lowk
        b, U = aero.b, velocity
        # Steady residuals removed before dividing by omega^2, and their k^2 limits.
        n = model.n_modes
        self._r0 = np.zeros((n, n))  # per column: steady value removed from the numerator
        self._lim = np.zeros((n, n))  # per column: (numerator - steady)/omega^2 as omega -> 0
        self._combo = {}
        for lab in RIGID_LABELS:
            i = idx[lab]
            if i is None:
                continue
            partner, sign = {"theta": ("h", 1.0), "psi": ("g", -1.0)}.get(lab, (None, 0.0))
            j = idx.get(partner) if partner else None
            r0 = lk.R0[:, i].copy()
            lim = lk.R2[:, i].copy()
            if j is not None:
                # numerator alpha_i + sign U beta_j = Re Q_i + sign b Im Q_j / k
                r0 = r0 + sign * b * lk.I1[:, j]
                lim = lim + sign * b * lk.I3[:, j]
                self._combo[i] = (j, sign)
            self._r0[:, i] = r0
            self._lim[:, i] = lim * (b / U) ** 2
            steady = np.linalg.norm(lk.R0[:, i]) if j is not None else np.linalg.norm(lk.R0)
            if np.linalg.norm(r0) > IDENTITY_TOL * max(steady, np.finfo(float).tiny):
                what = (
                    f"Re Q[:, {lab}] + {'+' if sign > 0 else '-'} b Im Q[:, {partner}]/k"
                    if j is not None
                    else (f"Re Q[:, {lab}]")
                )
                raise InputError(
                    f"{model.source}: array 'gaf': {what} does not vanish as k -> 0 "
                    f"(relative {np.linalg.norm(r0) / max(steady, np.finfo(float).tiny):.2e}); "
                    "the rigid-body "
                    "modes or the GAF signs do not follow docs/method.md §1 (X aft, Y starboard, Z up)"
                )

    @property
    def n_states(self) -> int:
        """Length of the body-axis state vector z."""
        return len(self.layout.state_names)

    def _second_order(self, omegas: np.ndarray):
        """M_b, C_b (rate coefficient, right-hand side), K_b (stiffness) for each omega."""
        model, aero = self.model, self.aero
        U, qbar = self.velocity, self.qbar
        omegas = np.atleast_1d(np.asarray(omegas, float))
        n = model.n_modes
        m = omegas.size
        pos = omegas > 0
        alpha, beta = aero.first_order_batch(omegas, U)  # the one fit, omega -> 0 switch included
        M = np.broadcast_to(model.mass, (m, n, n)).copy()
        C = qbar * beta - model.damping
        K = model.stiffness - qbar * alpha
        w2 = np.where(pos, omegas, 1.0) ** 2
        for lab in RIGID_LABELS:
            i = self.idx[lab]
            if i is None:
                continue
            num = alpha[:, :, i].copy()
            if i in self._combo:
                j, sign = self._combo[i]
                num += sign * U * beta[:, :, j]
            qv = (num - self._r0[:, i]) / w2[:, None]
            qv[~pos] = self._lim[:, i]
            M[:, :, i] += qbar * qv
            K[:, :, i] = model.stiffness[:, i]  # displacement columns of rigid modes removed
        # kinematic coupling of h and g into the q and r columns
        if self.idx["h"] is not None and self.idx["theta"] is not None:
            ih, it = self.idx["h"], self.idx["theta"]
            hq = alpha[:, :, ih] - self._r0[:, ih]
            hq = hq / w2[:, None]
            hq[~pos] = self._lim[:, ih]
            C[:, :, it] -= U * (qbar * hq + model.mass[:, ih])
        if self.idx["g"] is not None and self.idx["psi"] is not None:
            ig, ip = self.idx["g"], self.idx["psi"]
            gq = alpha[:, :, ig] - self._r0[:, ig]
            gq = gq / w2[:, None]
            gq[~pos] = self._lim[:, ig]
            C[:, :, ip] += U * (qbar * gq + model.mass[:, ig])
        return M, C, K

    def state_matrices(self, omegas) -> np.ndarray:
        """A~(omega) of the paper's Eq. 18 at each frequency (docs/method.md §5).

        Parameters
        ----------
        omegas : array_like, shape (m,)
            Fit frequencies (rad/s, >= 0).

        Returns
        -------
        numpy.ndarray, shape (m, n_states, n_states)
            The state matrices (1/s).
        """
        M, C, K = self._second_order(omegas)
        lay = self.layout
        m = M.shape[0]
        ns = self.n_states
        Minv = np.linalg.inv(M)
        A = np.zeros((m, ns, ns))
        rp = lay.rate_pos
        A[:, rp[:, None], rp[None, :]] = Minv @ C
        dm = lay.disp_modes
        A[:, rp[:, None], lay.disp_pos[None, :]] = -(Minv @ K[:, :, dm])
        A[:, lay.disp_pos, rp[dm]] = 1.0
        return A

    def quadratic_form(self):
        """The same system as a quadratic eigenproblem on the rates.

        (lambda^2 M_b - lambda C_b + K~) x = 0 on the rates x (model order), with K~ the
        stiffness of the displaced coordinates (angles, elastic) in their rate columns, since
        their displacement is x / lambda.

        Returns
        -------
        roots.QuadraticForm
            The frequency-dependent (M_b, C_b, K~) on the N rates, for the root solvers.
        """
        from aeroelastic_jsbsim.method.roots import QuadraticForm

        lay = self.layout
        dm = lay.disp_modes

        def matrices(omegas):
            M, C, K = self._second_order(omegas)
            Kt = np.zeros_like(K)
            Kt[:, :, dm] = K[:, :, dm]
            return M, -C, Kt

        def from_q(x, lam):
            z = np.zeros((x.shape[0], self.n_states), complex)
            z[:, lay.rate_pos] = x
            z[:, lay.disp_pos] = x[:, dm] / lam[:, None]
            return z

        return QuadraticForm(matrices, lambda z: z[:, lay.rate_pos], from_q)

    def input_matrix(self, omega) -> np.ndarray:
        """Input matrix B~(omega) of the paper's Eq. 18.

        Shape (n_states, n_inputs), inputs as ``flutter.input_names``; (m, n_states,
        n_inputs) for an array of m frequencies (rad/s).

        Parameters
        ----------
        omega : float or array_like, shape (m,)
            Fit frequencies (rad/s, >= 0).

        Returns
        -------
        numpy.ndarray, shape (n_states, n_inputs) or (m, n_states, n_inputs)
            Input matrix, per rad of surface or gust angle (and its rate, acceleration).
        """
        om = np.atleast_1d(np.asarray(omega, float))
        M, _, _ = self._second_order(om)
        force = input_forces_batch(self.model, self.aero, om, self.velocity, self.qbar)
        B = np.zeros((om.size, self.n_states, force.shape[2]))
        B[:, self.layout.rate_pos] = np.linalg.solve(M, force)
        return B if np.ndim(omega) else B[0]

    def acceleration_map(self):
        """(S, K): generalized accelerations e_ddot (model order) = S z_dot + K z.

        f_ddot = u_dot, g_ddot = v_dot - U r, h_ddot = w_dot + U q (docs/method.md §6),
        rotations and elastic coordinates: their rates' derivatives.

        Returns
        -------
        S, K : numpy.ndarray, shape (N, n_states)
            The maps from the state derivative and the state to the N generalized
            accelerations (model units, per s^2).
        """
        lay = self.layout
        n = self.model.n_modes
        S = np.zeros((n, self.n_states))
        S[np.arange(n), lay.rate_pos] = 1.0
        K = np.zeros((n, self.n_states))
        U = self.velocity
        if self.idx["g"] is not None and self.idx["psi"] is not None:
            K[self.idx["g"], lay.rate_pos[self.idx["psi"]]] = -U
        if self.idx["h"] is not None and self.idx["theta"] is not None:
            K[self.idx["h"], lay.rate_pos[self.idx["theta"]]] = U
        return S, K
