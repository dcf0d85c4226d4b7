"""Section loads at monitor stations by force summation (docs/method.md §12).

The load of monitor m (shear, bending, torque; :data:`~aeroelastic_jsbsim.model.modal.LOAD_COMPONENTS`)
is the resultant of the external forces on the part outboard of the station: the aerodynamic
box forces and the inertial forces of the lumped masses,

    L(omega) = qbar [Q_L(k) e + Q_Lc(k) dc + Q_Lg(k) wg/U] + omega^2 M_L e      (harmonic),
    L(t)     = L_aero(t) - M_L e_ddot(t),

with Q_L the model's ``monitor_*gaf`` arrays and M_L its ``monitor_inertia``. Force summation
(not mode displacement) because the modes here are a truncated set of a stick model: the
aerodynamic and inertial forces are known box by box and mass by mass, so the loads need no
modal convergence, and they are algebraic in the ROM's states and inputs.

As output rows of the p-transform ROM (mean-flight-path axes, state z = [e_dot; e]):

- e_ddot = (A z + B u)[:N] exactly as the ROM's own accelerations;
- the aerodynamic load of the states takes, for each root, the first-order fit of Q_L at that
  root's own fit frequency (docs/method.md §2, §4), applied to the root's part of the state,
  P_n z with P_n = T_hat[:, n] T_hat^-1[n, :]; this is the same approximation the ROM makes of
  the generalized forces, so loads and motion are consistent;
- the input columns (controls, gusts) take the quasi-steady fit (the k -> 0 limit), as do the
  real (rigid-body) roots' input rows of the ROM: the unsteady lag of a gust's direct load
  (Sears) is not represented without states, which is why short gusts come out high.
- the static correction's filter states (docs/method.md §10) carry the elastic displacement
  Delta x the ROM misses at 0 Hz: its load is the quasi-steady one, qbar Re Q_L(0) Delta x.

:func:`root_load_rows` is that projection, once: these output rows and the coupled loop's
loads (:mod:`aeroelastic_jsbsim.coupling.loop_loads`) both use it.

The 1 g loads: the rigid-body trim of lift and pitching moment at the reference point with the
elastic deformation it causes (:func:`trim_loads`), and gravity g along -Z on every mass.
Not included: the control surfaces' rotation inertia about their hinges (their masses move
with the structure and are included).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.aero import GafTable
from aeroelastic_jsbsim.method.flutter import ZERO_STEADY_FORCE
from aeroelastic_jsbsim.method.statespace import ReducedOrderModel
from aeroelastic_jsbsim.model.modal import LOAD_COMPONENTS, ModalModel


def load_unit_suffix(units: str) -> tuple[str, str]:
    """(force, moment) unit suffixes of output names: ('lbf', 'lbft') or ('N', 'Nm').

    Parameters
    ----------
    units : {"US", "SI"}
        The model's units.

    Returns
    -------
    tuple of str
        The force and moment suffixes.
    """
    return ("lbf", "lbft") if units == "US" else ("N", "Nm")


def load_output_names(model: ModalModel) -> tuple[str, ...]:
    """Load output names, monitor by monitor.

    Parameters
    ----------
    model : ModalModel
        A model with monitor stations.

    Returns
    -------
    tuple of str
        ``<monitor>_shear_lbf``, ``<monitor>_bending_lbft``, ``<monitor>_torque_lbft`` (US units;
        N and Nm for SI), in the order of ``model.monitor_names``.
    """
    force, moment = load_unit_suffix(model.units)
    units = dict(zip(LOAD_COMPONENTS, (force, moment, moment), strict=True))
    return tuple(f"{m}_{c}_{units[c]}" for m in model.monitor_names for c in LOAD_COMPONENTS)


def _tables(model: ModalModel, gust_gaf: np.ndarray, interpolation: str):
    nk, nm = model.n_load_k, model.n_monitors
    k = model.load_k

    def tab(a, name):
        return GafTable(k, np.asarray(a).reshape(nk, 3 * nm, -1), interpolation, name)

    return (
        tab(model.monitor_gaf, "monitor_gaf"),
        tab(model.monitor_control_gaf, "monitor_control_gaf"),
        tab(gust_gaf, "monitor_gust_gaf"),
    )


def _first_order(tab: GafTable, omega: float, velocity: float, b: float):
    """(alpha, beta) of a table at omega (rad/s); omega = 0: the k -> 0 limit."""
    if omega == 0.0:
        return tab.lowk.R0, tab.lowk.I1 * (b / velocity)
    q = tab(omega * b / velocity)
    return q.real, q.imag / omega


def root_load_rows(
    rom: ReducedOrderModel,
    model: ModalModel,
    table: GafTable,
    modes,
    zero_cols=(),
) -> np.ndarray:
    """Aerodynamic loads of the modes' motion as rows on the ROM's states (docs/method.md §12).

    For each group of roots fitted at one frequency omega (``rom.fit_omegas``), the load GAF's
    first-order fit there, alpha + beta s with alpha = Re Q_L(k), beta = Im Q_L(k) / omega
    (the k -> 0 limit at omega = 0), applied to that group's part of the state,
    P z with P = T_hat[:, g] T_hat^-1[g, :]; the same approximation the ROM makes of the
    generalized forces. A ROM without ``T_hat`` (one interpolated in Mach) takes the
    quasi-steady fit on the whole state. The static correction's filter states get the
    quasi-steady load of the elastic displacement they add, qbar Re Q_L(0) Delta (Delta: the
    elastic-coordinate output rows' filter columns, docs/method.md §10).

    Parameters
    ----------
    rom : ReducedOrderModel
        A p-transform ROM of ``model`` (any axes), its states named ``<label>_rate`` and
        ``<label>`` for every mode of ``modes``.
    model : ModalModel
        The model it was built from.
    table : GafTable
        Load GAF on the model's modes, shape (nk, n_loads, N) (e.g. ``monitor_gaf``).
    modes : sequence of int
        The modes whose motion is taken (model order).
    zero_cols : sequence of int
        Modes whose k = 0 force is taken as zero (their R0 is subtracted, ``ZERO_STEADY_FORCE``).

    Returns
    -------
    numpy.ndarray, shape (n_loads, rom.n_states)
        Loads per unit state, model units.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> m = typical_section(flap=True)
    >>> rom = build_rom(m, 1.225, 15.7)
    >>> root_load_rows(rom, m, GafTable(m.k, m.gaf), [0, 1]).shape   # the generalized forces
    (2, 6)
    """
    U, b, qbar = rom.velocity, model.ref_length, rom.qbar
    names = list(rom.state_names)
    labels = [model.mode_labels[i] for i in modes]
    modes = np.asarray(modes, int)
    rate_rows = [names.index(f"{lab}_rate") for lab in labels]
    disp_rows = [names.index(lab) for lab in labels]
    zero = [i for i, j in enumerate(modes) if j in set(zero_cols)]
    n_f = rom.filter_states.size
    n0 = rom.n_states - n_f
    if rom.T_hat is None or rom.fit_omegas is None or rom.block_sizes is None:
        groups = [(0.0, np.eye(n0))]
    else:
        T, Tinv = rom.T_hat, np.linalg.inv(rom.T_hat)
        starts = np.concatenate([[0], np.cumsum(rom.block_sizes)[:-1]]).astype(int)
        omegas = np.asarray(rom.fit_omegas, float)
        groups = []
        for om in np.unique(omegas):
            sizes = zip(starts, rom.block_sizes, omegas, strict=True)
            cols = np.concatenate([np.arange(c, c + s) for c, s, w in sizes if w == om])
            groups.append((float(om), np.real(T[:, cols] @ Tinv[cols, :])))
    rows = np.zeros((table.table.shape[1], rom.n_states))
    r0 = table.lowk.R0[:, modes]
    for om, P in groups:
        alpha, beta = _first_order(table, om, U, b)
        alpha, beta = alpha[:, modes].copy(), beta[:, modes]
        if zero:
            alpha[:, zero] -= r0[:, zero]
        rows[:, :n0] += qbar * (beta @ P[rate_rows] + alpha @ P[disp_rows])
    if n_f:
        el = list(model.elastic_indices)
        outs = [rom.output_names.index(model.mode_labels[i]) for i in el]
        delta = rom.C[np.ix_(outs, rom.filter_states)]  # (n_elastic, n_static)
        rows[:, rom.filter_states] += qbar * table.lowk.R0[:, el] @ delta
    return rows


def add_load_outputs(
    rom: ReducedOrderModel,
    model: ModalModel,
    interpolation: str = "linear",
    monitor_gust_gaf: np.ndarray | None = None,
) -> ReducedOrderModel:
    """The ROM with the monitor loads appended as output rows (module docstring).

    Parameters
    ----------
    rom : ReducedOrderModel
        A p-transform ROM of ``model`` in mean-flight-path axes (``build_rom(axes="mfp")``).
    model : ModalModel
        With monitor stations; the one the ROM was built from.
    interpolation : str
        GAF interpolation in k ("linear" or "smooth").
    monitor_gust_gaf : (nk, nm, 3, ng) complex, optional
        Load GAF of the ROM's gust inputs when they are not the model's ``gust_names`` (e.g.
        the zones' ``monitor_gust_zone_gaf``). Default: ``model.monitor_gust_gaf``.

    Returns
    -------
    ReducedOrderModel
        Outputs :func:`load_output_names` added after the ROM's own (model units).

    Examples
    --------
    >>> # rom = add_load_outputs(build_rom(model, rho, V), model)   # model with monitors
    """
    if not model.n_monitors:
        raise InputError(f"{model.source}: the model has no monitor stations (monitor_names)")
    if rom.axes != "mfp":
        raise ValueError("load outputs need a ROM in mean-flight-path axes (axes='mfp')")
    if rom.T_hat is None or rom.fit_omegas is None or rom.block_sizes is None:
        raise ValueError("load outputs need the ROM's T_hat, block sizes and fit frequencies")
    n = model.n_modes
    if rom.n_states - rom.filter_states.size != 2 * n:
        raise ValueError(f"ROM has {rom.n_states} states, the model 2N = {2 * n} (and its filter states)")
    gg = model.monitor_gust_gaf if monitor_gust_gaf is None else monitor_gust_gaf
    tab_m, tab_c, tab_g = _tables(model, gg, interpolation)
    U, b, qbar = rom.velocity, model.ref_length, rom.qbar
    zero_cols = [i for i in (model.index_of(lab) for lab in ZERO_STEADY_FORCE) if i is not None]
    nl = 3 * model.n_monitors
    C_aero = root_load_rows(rom, model, tab_m, range(n), zero_cols)
    M_L = np.asarray(model.monitor_inertia).reshape(nl, n)
    C = C_aero - M_L @ rom.A[:n]
    D = -M_L @ rom.B[:n]
    # input feedthrough of the aerodynamic loads: quasi-steady (k -> 0) fits
    names = rom.input_names
    gust_inputs = [s for s in names if s.startswith("gust_") and not s.endswith("_rate")]
    for tab, base_names in ((tab_c, model.control_names), (tab_g, gust_inputs)):
        if not base_names or tab.table.shape[2] == 0:
            continue
        a0, b0 = _first_order(tab, 0.0, U, b)
        for j, name in enumerate(base_names):
            D[:, names.index(name)] += qbar * a0[:, j]
            D[:, names.index(name + "_rate")] += qbar * b0[:, j]
    return ReducedOrderModel(
        **{
            **_fields(rom),
            "C": np.vstack([rom.C, C]),
            "D": np.vstack([rom.D, D]),
            "output_names": tuple(rom.output_names) + load_output_names(model),
            "D_rate": None if rom.D_rate is None else np.vstack([rom.D_rate, np.zeros((nl, rom.n_inputs))]),
            "D_accel": None
            if rom.D_accel is None
            else np.vstack([rom.D_accel, np.zeros((nl, rom.n_inputs))]),
        }
    )


def _fields(rom: ReducedOrderModel) -> dict:
    from dataclasses import fields

    return {f.name: getattr(rom, f.name) for f in fields(rom)}


@dataclass(frozen=True)
class TrimLoads:
    """Steady level flight at load factor n_z (docs/method.md §12).

    theta : rad, the rigid pitch (angle of attack) of the trim; elevator : rad; elastic :
    (N,) the modal coordinates (rigid entries 0 except theta); loads : (nm, 3) model units,
    aerodynamic plus gravity; aero_loads, gravity_loads : the two parts (nm, 3).
    """

    theta: float
    elevator: float
    coordinates: np.ndarray
    loads: np.ndarray
    aero_loads: np.ndarray
    gravity_loads: np.ndarray


def trim_loads(
    model: ModalModel,
    density: float,
    velocity: float,
    gravity: float,
    load_factor: float = 1.0,
    flexible: bool = True,
    elevator: str = "elevator",
) -> TrimLoads:
    """Loads of the trimmed aircraft at ``load_factor`` g (steady aerodynamics, k -> 0).

    Unknowns: the pitch angle theta (angle of attack), the elevator and (``flexible``) the
    elastic coordinates; equations: the generalized forces of the h and theta modes and of the
    elastic modes, with the weight (``gravity`` along -Z, model units) as generalized force
    -g mu[:, h] (the mode h is a unit translation along +Z; the reference point is the CG).
    Lift is along +Z in the paper's axes (docs/method.md §12).

    Parameters
    ----------
    model : ModalModel
        A free-flying model with monitor stations (rigid modes about the CG).
    density : float
        Air density (kg/m^3 or slug/ft^3).
    velocity : float
        True airspeed (m/s or ft/s).
    gravity : float
        Acceleration of gravity in the model's units (9.80665 m/s^2 or 32.174 ft/s^2).
    load_factor : float
        The trimmed load factor (g).
    flexible : bool
        Solve for the elastic deflection too (False: the rigid aircraft's loads).
    elevator : str
        The control that trims pitch.

    Returns
    -------
    TrimLoads
        Pitch angle (rad), elevator (rad), elastic coordinates, and the shear, bending and torque
        at each monitor: total, aerodynamic and gravity/inertial parts.
    """
    ih, it = model.index_of("h"), model.index_of("theta")
    if ih is None or it is None:
        raise InputError(f"{model.source}: trim loads need the rigid modes h and theta")
    if elevator not in model.control_names:
        raise InputError(f"{model.source}: no control named {elevator!r} to trim with")
    qbar = 0.5 * density * velocity**2
    q0 = GafTable(model.k, model.gaf).lowk.R0
    qc0 = GafTable(model.k, model.control_gaf).lowk.R0[:, model.control_names.index(elevator)]
    el = model.elastic_indices if flexible else np.array([], int)
    n = model.n_modes
    weight = -gravity * load_factor * model.mass[:, ih]  # generalized weight (load_factor g)
    # unknowns x = [theta, elevator, e_el]; equations rows h, theta, elastic
    rows = np.r_[ih, it, el].astype(int)
    A = np.zeros((rows.size, rows.size))
    A[:, 0] = -qbar * q0[rows, it]
    A[:, 1] = -qbar * qc0[rows]
    if el.size:
        A[:, 2:] = model.stiffness[np.ix_(rows, el)] - qbar * q0[np.ix_(rows, el)]
    x = np.linalg.solve(A, weight[rows])  # K e - qbar (Q0 e + Qc0 dc) = -n g mu[:, h]
    e = np.zeros(n)
    e[it] = x[0]
    e[el] = x[2:]
    delta = float(x[1])
    ml0 = GafTable(model.load_k, model.monitor_gaf.reshape(model.n_load_k, -1, n)).lowk.R0
    mlc0 = GafTable(
        model.load_k, model.monitor_control_gaf.reshape(model.n_load_k, -1, model.n_controls)
    ).lowk.R0
    aero = qbar * (ml0 @ e + mlc0[:, model.control_names.index(elevator)] * delta)
    grav = -gravity * load_factor * np.asarray(model.monitor_inertia)[:, :, ih].reshape(-1)
    nm = model.n_monitors
    return TrimLoads(
        float(x[0]), delta, e, (aero + grav).reshape(nm, 3), aero.reshape(nm, 3), grav.reshape(nm, 3)
    )
