"""Frequency response: the reduced-order model's, and the direct solution with the full Q(k).

The direct frequency-domain solution of the modal equations (docs/method.md §1, §3, §14) for
harmonic motion e = e0 exp(i omega t) under one static input u = u0 exp(i omega t) (a control
deflection dc or a gust angle wg/U):

    [-omega^2 mu + i omega gamma + kappa - qbar Q(k)] e0 = f(omega) u0,
    f = qbar Qc(k) + omega^2 mu_c          (control, per radian),
    f = qbar Qg(k)                          (gust, per unit wg/U),

with Q(k) interpolated in the table at every frequency (no approximation in frequency).
Outputs are named as the ROM's: elastic modal coordinates by label, and station
accelerations ``<station>_acc_X|Y|Z`` = -omega^2 Phi_s e0 in the paper's axes. This is the
reference of the paper's Fig. 1-2. The ROM's response is C (i omega I - A)^-1 B_eff + D_eff
with the input's derivative columns combined, B_eff = B_u + i omega B_u_rate - omega^2 B_u_accel.
"""

from __future__ import annotations

import numpy as np

from aeroelastic_jsbsim.errors import InputKeyError
from aeroelastic_jsbsim.method.aero import GafTable
from aeroelastic_jsbsim.method.statespace import ReducedOrderModel
from aeroelastic_jsbsim.model.modal import ModalModel


def input_columns(rom: ReducedOrderModel, name: str) -> tuple[list[int], list[int]]:
    """Columns of a static input and its derivatives, with their orders (docs/method.md §16).

    From the ROM's explicit input groups (never from names).

    Parameters
    ----------
    rom : ReducedOrderModel
        The ROM.
    name : str
        A control or ``gust_<g>``.

    Returns
    -------
    columns : list of int
        Columns of B and D holding the input, its rate and its acceleration (those it has).
    orders : list of int
        The derivative order of each column (0, 1, 2).

    Raises
    ------
    KeyError
        ``name`` is not a static input (the message names them).
    """
    groups = {g.name: g for g in rom.input_derivatives()}
    if name not in groups:
        have = f"inputs are {', '.join(groups)}" if groups else "the model has no controls or gusts"
        raise InputKeyError(f"no input named {name!r}; {have}")
    g = groups[name]
    pairs = [(c, o) for c, o in ((g.col, 0), (g.col_rate, 1), (g.col_accel, 2)) if c is not None]
    return [c for c, _ in pairs], [o for _, o in pairs]


def rom_response(rom: ReducedOrderModel, control: str, omegas: np.ndarray, outputs=None) -> np.ndarray:
    """ROM response of ``outputs`` (names; default all) to the static input ``control``.

    A thin call to :meth:`~.frequency_response`.

    Parameters
    ----------
    rom : ReducedOrderModel
        The ROM.
    control : str
        A control (per radian) or ``gust_<g>`` (per unit w_g/U).
    omegas : numpy.ndarray, shape (m,)
        Circular frequencies (rad/s).
    outputs : sequence of str, optional
        Output names (``rom.output_names``); default all.

    Returns
    -------
    numpy.ndarray of complex, shape (m, n_outputs)
        The response per unit input (output units per rad, or per unit w_g/U).

    Examples
    --------
    >>> import numpy as np
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> rom = build_rom(typical_section(flap=True), 1.225, 50.0)
    >>> rom_response(rom, "flap", np.array([1.0, 10.0]), ["pitch"]).shape
    (2, 1)
    """
    return rom.frequency_response(control, np.asarray(omegas, float), outputs)


def _input_force(
    model: ModalModel, name: str, kr: np.ndarray, omegas: np.ndarray, qbar: float, interpolation
):
    """Generalized force per unit static input ``name`` at each frequency: (m, N) complex."""
    if name in model.control_names:
        c = model.control_names.index(name)
        Qc = GafTable(model.k, model.control_gaf[:, :, c], interpolation)(kr)
        return qbar * Qc + omegas[:, None] ** 2 * model.control_mass[:, c]
    gusts = [f"gust_{g}" for g in model.gust_names]
    if name in gusts:
        g = gusts.index(name)
        return qbar * GafTable(model.k, model.gust_gaf[:, :, g], interpolation)(kr)
    raise InputKeyError(f"no input named {name!r}; inputs are {', '.join(list(model.control_names) + gusts)}")


def direct_modal_response(
    model: ModalModel,
    density: float,
    velocity: float,
    control,
    omegas: np.ndarray,
    interpolation: str = "smooth",
) -> np.ndarray:
    """Direct solution with the full Q(k): modal coordinates per unit static input.

    Parameters
    ----------
    model : ModalModel (units its own).
    density, velocity : flight condition (kg/m^3 and m/s, or slug/ft^3 and ft/s).
    control : a control name (per radian) or ``gust_<g>`` (per unit wg/U); or a list of
        them (one factorisation per frequency serves them all).
    omegas : (m,) circular frequencies, rad/s, > 0 (a free-free model is singular at 0).
    interpolation : "linear" or "smooth" in k.

    Returns
    -------
    (m, N) complex array e0 (model order; rigid-body coordinates included); (m, N, n_inputs)
    for a list of inputs.
    """
    names = [control] if isinstance(control, str) else list(control)
    omegas = np.asarray(omegas, float)
    qbar = 0.5 * density * velocity**2
    kr = omegas * model.ref_length / velocity
    f = np.stack([_input_force(model, n, kr, omegas, qbar, interpolation) for n in names], axis=-1)
    Q = GafTable(model.k, model.gaf, interpolation)(kr)
    w = omegas[:, None, None]
    Z = -(w**2) * model.mass + 1j * w * model.damping + model.stiffness - qbar * Q
    out = np.linalg.solve(Z, f)
    return out[:, :, 0] if isinstance(control, str) else out


def output_map(model: ModalModel, outputs) -> tuple[np.ndarray, np.ndarray]:
    """Rows mapping modal displacements and accelerations to the named outputs.

    Parameters
    ----------
    model : ModalModel
        The modal model (its labels and stations).
    outputs : sequence of str
        Elastic mode labels (displacements) and ``<station>_acc_X|Y|Z`` (paper axes).

    Returns
    -------
    Pd, Pa : numpy.ndarray, shape (n_outputs, N)
        output = Pd e0 + Pa e0_ddot.

    Raises
    ------
    KeyError
        An unknown output (the message names the valid ones).
    """
    n = model.n_modes
    Pd = np.zeros((len(outputs), n))
    Pa = np.zeros((len(outputs), n))
    elastic = [model.mode_labels[i] for i in model.elastic_indices]
    accel = [f"{s}_acc_{ax}" for s in model.station_names for ax in "XYZ"]
    for r, name in enumerate(outputs):
        if name in elastic:
            Pd[r, model.mode_labels.index(name)] = 1.0
        elif name in accel:
            j = accel.index(name)
            Pa[r] = model.station_modes[j // 3, j % 3]
        else:
            raise InputKeyError(f"no output named {name!r}; outputs are {', '.join(elastic + accel)}")
    return Pd, Pa


def direct_outputs(
    model: ModalModel,
    density: float,
    velocity: float,
    control,
    omegas: np.ndarray,
    outputs,
    interpolation: str = "smooth",
) -> np.ndarray:
    """Direct solution of the named outputs (as the ROM's) per unit static input.

    The modal equations with the full Q(k) at each frequency (docs/method.md §14).

    Parameters
    ----------
    model : ModalModel
        The modal model (units its own).
    density, velocity : float
        Flight condition (kg/m^3 and m/s, or slug/ft^3 and ft/s).
    control : str or list of str
        A control (per radian) or ``gust_<g>`` (per unit w_g/U); or a list of them.
    omegas : numpy.ndarray, shape (m,)
        Circular frequencies (rad/s), > 0.
    outputs : sequence of str
        Output names as the ROM's (:func:`output_map`).
    interpolation : {"smooth", "linear"}
        Interpolation of Q(k) in k.

    Returns
    -------
    numpy.ndarray of complex
        Shape (m, n_outputs); (m, n_outputs, n_inputs) when ``control`` is a list.
    """
    omegas = np.asarray(omegas, float)
    Pd, Pa = output_map(model, list(outputs))
    e = direct_modal_response(model, density, velocity, control, omegas, interpolation)
    if isinstance(control, str):
        return e @ Pd.T - (omegas[:, None] ** 2) * (e @ Pa.T)
    return np.einsum("on,wni->woi", Pd, e) - (omegas[:, None, None] ** 2) * np.einsum("on,wni->woi", Pa, e)


def direct_response(
    model: ModalModel,
    density: float,
    velocity: float,
    control: str,
    omegas: np.ndarray,
    stations=None,
    interpolation: str = "smooth",
) -> np.ndarray:
    """Direct solution with the full Q(k): station accelerations per unit of ``control``.

    Per radian of a control, or per unit wg/U of a gust input ``gust_<g>``.

    Parameters
    ----------
    model : ModalModel
        The modal model (its own units).
    density, velocity : float
        Flight condition (kg/m^3 and m/s, or slug/ft^3 and ft/s).
    control : str
        Name of the control input.
    omegas : array_like, shape (n_omega,)
        Circular frequencies (rad/s).
    stations : sequence of str, optional
        Station names (default all).
    interpolation : {"smooth", "linear"}
        Interpolation of Q(k) in k.

    Returns
    -------
    numpy.ndarray, complex, shape (n_omega, 3 * n_stations)
        Accelerations per radian (length/s^2/rad), ordered as the ROM's
        ``<station>_acc_X|Y|Z`` outputs (paper axes).
    """
    names = list(model.station_names) if stations is None else list(stations)
    for s in names:
        if s not in model.station_names:
            raise InputKeyError(f"no station named {s!r}; stations are {', '.join(model.station_names)}")
    outs = [f"{s}_acc_{ax}" for s in names for ax in "XYZ"]
    return direct_outputs(model, density, velocity, control, omegas, outs, interpolation)
