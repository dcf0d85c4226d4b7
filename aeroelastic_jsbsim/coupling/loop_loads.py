"""Section loads at the monitor stations in the coupled JSBSim loop (docs/method.md §12).

The load of monitor m is the 1 g trim load (:func:`~.trim_loads` at the trim density and
airspeed, flexible unless the run is rigid) plus an increment that is linear in the
coupler's frame vector (``coupler.Coupler.maps``), by force summation like
:func:`~.add_load_outputs`:

- inertia of the rigid motion: ``-M_L[rigid] a_rigid``, with a_rigid (default, 'rom') the
  body-axis ROM's rigid accelerations at the state JSBSim flies (u_dot, v_dot - U r,
  w_dot + U q, p_dot, q_dot, r_dot for f, g, h, phi, theta, psi, docs/method.md §5), so that
  the increments are in equilibrium with the model's aerodynamics that the other terms use;
  or ('jsbsim', and always in rigid runs) JSBSim's own specific force at the CG
  (``forces/fb{x,y,z}-total-lbs`` / m, minus trim) and angular accelerations
  (``accelerations/{p,q,r}dot-rad_sec2``, minus trim), body to structural (paper) axes. The
  two differ by the difference between JSBSim's rigid aerodynamics and the model's;
- inertia of the elastic motion: ``-M_L[elastic] eps_ddot`` with eps_ddot the body-axis
  ROM's elastic accelerations (the rows the station accelerations use);
- aerodynamics of the elastic motion: for each root, the first-order fit of the load GAF at
  that root's fit frequency applied to the root's part of the ROM state, and the quasi-steady
  load of the static correction's elastic displacement (:func:`~.gusts.loads.root_load_rows`, as
  :func:`~.gusts.loads.add_load_outputs`; quasi-steady, k -> 0, for a ROM without ``T_hat``);
- aerodynamics of the rigid motion: quasi-steady, ``qbar (b / U) I1_L`` on the body rates
  (u v w p q r for f g h phi theta psi; the steady columns of the angles cancel against the
  climb they cause, docs/method.md §5);
- controls: quasi-steady ``qbar (R0_Lc delta + (b / U) I1_Lc delta_dot)`` (rigid runs, whose
  frame keeps no input history: without the rate term);
- gusts: on the force path the direct load of the gust field, exact (FFT with the monitor
  zone GAF ``monitor_gust_zone_gaf`` and the zone delays, :func:`~.zone_force_history`),
  added at each evaluation from a table; on the column path quasi-steady with
  ``monitor_gust_gaf``.

Not included: the unsteady lag of the rigid motion's aerodynamic load (JSBSim's own
aerodynamics carry the rigid aircraft; its distribution over the span is taken
quasi-steady), the rotation inertia of the control surfaces about their hinges and the
w x (w x r) terms of the rigid motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.gusts.loads import load_output_names, root_load_rows, trim_loads
from aeroelastic_jsbsim.method.aero import GafTable
from aeroelastic_jsbsim.method.body_axes import RATE_NAME
from aeroelastic_jsbsim.model.modal import RIGID_LABELS, ModalModel

LOAD_PROPERTY_SUFFIX = ("shear-lbf", "bending-lbft", "torque-lbft")
"""JSBSim property names under ``aeroelastic/loads/<monitor>/``, in LOAD_COMPONENTS order."""


def _low_k(model: ModalModel, gaf: np.ndarray):
    nk = model.n_load_k
    return GafTable(model.load_k, np.asarray(gaf).reshape(nk, 3 * model.n_monitors, -1)).lowk


LOAD_PARTS = ("trim", "rigid_inertia", "rigid_aero", "inputs", "elastic_inertia", "elastic_aero")
"""The terms of :func:`loop_load_parts`, in the module docstring's order (trim: the 1 g load;
inputs: the controls' and the column path's gust loads). The force path's direct gust load is
not a map of the frame vector (:func:`gust_load_history`)."""


def loop_load_map(
    model: ModalModel,
    rom,
    increments,
    coupler,
    density: float,
    velocity: float,
    trim_readings: np.ndarray,
    rigid: bool = False,
    rigid_inertia: str = "rom",
) -> np.ndarray:
    """Rows (3 nm, n_vec) on the coupler's frame vector: the monitor loads (module docstring).

    The sum of :func:`loop_load_parts`.

    Parameters
    ----------
    model, rom, increments, coupler, density, velocity, trim_readings, rigid, rigid_inertia
        As :func:`loop_load_parts`.

    Returns
    -------
    numpy.ndarray, shape (3 nm, n_vec)
        Loads (lbf, lbf ft) in :func:`~.load_output_names` order, monitor axes.
    """
    parts = loop_load_parts(
        model, rom, increments, coupler, density, velocity, trim_readings, rigid, rigid_inertia
    )
    return sum(parts[k] for k in LOAD_PARTS if k in parts)


def loop_load_parts(
    model: ModalModel,
    rom,
    increments,
    coupler,
    density: float,
    velocity: float,
    trim_readings: np.ndarray,
    rigid: bool = False,
    rigid_inertia: str = "rom",
) -> dict[str, np.ndarray]:
    """The monitor loads' map on the coupler's frame vector, term by term (module docstring).

    Parameters
    ----------
    model : ModalModel
        The model the ROM was built from (with monitors; US units).
    rom : ReducedOrderModel
        The body-axis ROM of the coupled run.
    increments : IncrementSystem
        Its dynamic increments (``r_idx``, ``d_idx``).
    coupler : Coupler
        Built with stations (its ``maps`` carry eps_ddot and the force readings).
    density, velocity : float
        Trim density (slug/ft^3) and true airspeed (ft/s).
    trim_readings : (6,) float
        ``forces/fb{x,y,z}-total-lbs`` and ``accelerations/{p,q,r}dot-rad_sec2`` at trim.
    rigid : bool
        Rigid trim loads and no elastic terms (the rigid inertia then JSBSim's).
    rigid_inertia : str
        'rom' (default): the inertia of the rigid motion from the body-axis ROM's rigid
        accelerations at the state JSBSim flies (the loads in equilibrium with the model's
        aerodynamics); 'jsbsim': from JSBSim's specific force and angular accelerations.

    Returns
    -------
    dict of str to numpy.ndarray, each shape (3 nm, n_vec)
        The rows of each term of :data:`LOAD_PARTS` (a rigid run has no elastic terms), loads
        (lbf, lbf ft) in :func:`~.load_output_names` order, monitor axes, per unit frame vector;
        their product with the frame vector (``FlexibleSimulation.frame_state``) is each term's
        load (the decomposition of ``scripts/short_gust_check.py``).
    """
    if not model.n_monitors:
        raise ValueError(f"{model.source}: the model has no monitor stations (monitor_names)")
    if model.units != "US":
        raise ValueError(f"{model.source}: loads in the JSBSim loop need a US-unit model")
    maps = coupler.maps
    if "eps_dd" not in maps:
        raise ValueError("loads in the loop need the coupler's stations (accelerations)")
    n = model.n_modes
    nl = 3 * model.n_monitors
    nv = coupler.n_vec
    qbar = 0.5 * density * velocity**2
    b = model.ref_length
    M_L = np.asarray(model.monitor_inertia).reshape(nl, n)
    lowk = _low_k(model, model.monitor_gaf)
    tl = trim_loads(model, density, velocity, units.G0_FTPS2, 1.0, flexible=not rigid)
    parts = {k: np.zeros((nl, nv)) for k in LOAD_PARTS}
    parts["trim"][:, maps["one"]] = tl.loads.reshape(-1)
    out = parts["rigid_inertia"]
    # rigid inertia: the ROM's rigid accelerations (paper axes), or JSBSim's specific force
    # and angular acceleration (body -> paper axes)
    labels = list(model.mode_labels)
    m_slug = coupler.trim.mass_slug
    of, oa = maps["force"], maps["ang_acc"]
    t_pb = units.PAPER_TO_JSBSIM.T
    names = list(rom.state_names)
    Z = np.zeros((rom.n_states, nv))
    Z[np.asarray(increments.r_idx, int)] = maps["z"]
    Z[np.asarray(increments.d_idx, int)] = maps["x_d"]
    if rigid_inertia not in ("rom", "jsbsim"):
        raise ValueError(f"rigid_inertia must be 'rom' or 'jsbsim', not {rigid_inertia!r}")
    if rigid:
        rigid_inertia = "jsbsim"
    if rigid_inertia == "rom":
        from aeroelastic_jsbsim.coupling.coupler import input_columns

        b0, b1, b2 = input_columns(rom.B, coupler.channels)
        zdot = rom.A @ Z + b0 @ maps["s"] + b1 @ maps["sd"] + b2 @ maps["sdd"]
        for lab in RIGID_LABELS:
            if lab in labels and RATE_NAME[lab] in names:
                acc = zdot[names.index(RATE_NAME[lab])]
                if lab == "h" and "q" in names:
                    acc = acc + velocity * Z[names.index("q")]
                if lab == "g" and "r" in names:
                    acc = acc - velocity * Z[names.index("r")]
                out -= np.outer(M_L[:, labels.index(lab)], acc)
    for k, lab in enumerate(RIGID_LABELS):
        if lab not in labels or rigid_inertia == "rom":
            continue
        col = M_L[:, labels.index(lab)]
        if k < 3:
            rows, start, scale = t_pb[k], of, 1.0 / m_slug
        else:
            rows, start, scale = t_pb[k - 3], oa, 1.0
        for a in range(3):
            out[:, start + a] -= col * rows[a] * scale
            out[:, maps["one"]] += col * rows[a] * scale * trim_readings[(0 if k < 3 else 3) + a]
    # rigid aerodynamics, quasi-steady on the body rates (z_R, paper axes)
    out = parts["rigid_aero"]
    rigid_names = list(coupler.rigid_names)
    z = maps["z"]
    for lab in RIGID_LABELS:
        if lab in labels and RATE_NAME[lab] in rigid_names:
            j = labels.index(lab)
            out += qbar * (b / velocity) * np.outer(lowk.I1[:, j], z[rigid_names.index(RATE_NAME[lab])])
    # controls and (column path) gusts, quasi-steady
    lc = _low_k(model, model.monitor_control_gaf)
    lg = _low_k(model, model.monitor_gust_gaf)
    out = parts["inputs"]
    for k, ch in enumerate(coupler.channels):
        if ch.kind == "control" and ch.name in model.control_names:
            j, lk = model.control_names.index(ch.name), lc
        elif ch.kind == "gust" and ch.name.removeprefix("gust_") in model.gust_names:
            j, lk = model.gust_names.index(ch.name.removeprefix("gust_")), lg
        else:
            continue
        out += qbar * np.outer(lk.R0[:, j], maps["s"][k])
        if not rigid:  # a rigid run keeps no input history: no backward-difference rate
            out += qbar * (b / velocity) * np.outer(lk.I1[:, j], maps["sd"][k])
    if rigid:
        del parts["elastic_inertia"], parts["elastic_aero"]
        return parts
    el = np.asarray(model.elastic_indices, int)
    parts["elastic_inertia"] -= M_L[:, el] @ maps["eps_dd"]
    # elastic aerodynamics: each root's first-order fit on its part of the ROM state, and
    # the static correction's displacement (loads.root_load_rows)
    tab = GafTable(model.load_k, np.asarray(model.monitor_gaf).reshape(model.n_load_k, nl, n))
    c_el = root_load_rows(rom, model, tab, el)
    parts["elastic_aero"] += c_el @ Z
    return parts


def gust_load_transfer(models_weights, velocity: float, dt_s: float, n: int) -> np.ndarray:
    """The monitor loads' gust transfer function, blended over the Mach table's models.

    :func:`~.gusts.response.zone_transfer` of the monitor zone GAF, with the models' weights.

    Parameters
    ----------
    models_weights : sequence of (ModalModel, float)
        The Mach table's models (with gust zones and monitors) and their weights.
    velocity : float
        True airspeed U, ft/s.
    dt_s : float
        Sample time, s.
    n : int
        FFT length (:func:`~.gusts.response.fft_length`).

    Returns
    -------
    numpy.ndarray of complex, shape (n // 2 + 1, 3 nm)
        Per unit qbar and gust velocity, in :func:`~.gusts.loads.load_output_names` order.
    """
    from aeroelastic_jsbsim.gusts.response import ZoneForceKernel

    out = None
    for m, weight in models_weights:
        fm = m.fine_model()
        g = np.asarray(fm.monitor_gust_zone_gaf).reshape(fm.n_load_k, 3 * fm.n_monitors, -1)
        t = ZoneForceKernel.build([(m, weight)], velocity, dt_s, n, zone_gaf=g).transfer
        out = t if out is None else out + t
    return out


def gust_load_history(
    models_weights, velocity: float, w_ref: np.ndarray, dt_s: float, qbar: float, transfer=None
):
    """Direct aerodynamic loads of a vertical gust on the force path (docs/method.md §11-12).

    The monitor zone GAF with the zone delays, by FFT (:func:`~.zone_force_history`),
    blended over the Mach table's models.

    Parameters
    ----------
    models_weights : sequence of (ModalModel, float)
        The Mach table's models (with gust zones and monitors) and their weights.
    velocity : float
        True airspeed U, ft/s.
    w_ref : numpy.ndarray, shape (nt,)
        Vertical gust (+Z up, ft/s) at the gust reference point at times i dt_s.
    dt_s : float
        Sample time, s.
    qbar : float
        Dynamic pressure, psf.
    transfer : numpy.ndarray, optional
        :func:`gust_load_transfer` for this U, dt_s and FFT length, already computed.

    Returns
    -------
    numpy.ndarray, shape (nt, 3 nm)
        Loads (lbf, lbf ft) in :func:`~.load_output_names` order.
    """
    from aeroelastic_jsbsim.gusts.response import fft_length, zone_force_history

    if transfer is None:
        transfer = gust_load_transfer(models_weights, velocity, dt_s, fft_length(np.size(w_ref), dt_s))
    m0 = models_weights[0][0]
    return zone_force_history(m0, velocity, w_ref, dt_s, transfer=transfer, orders=1)[:, :, 0] * qbar


@dataclass(frozen=True)
class LoopLoadTerms:
    """The loop's section loads and their terms, frame by frame (:func:`run_load_terms`).

    Attributes
    ----------
    t : numpy.ndarray, shape (nt,)
        JSBSim time (s), from the start of the run.
    loads : numpy.ndarray, shape (nt, 3 nm)
        The published loads (lbf, lbf ft), :func:`~.load_output_names` order.
    parts : dict of str to numpy.ndarray, each shape (nt, 3 nm)
        The terms of :data:`LOAD_PARTS` (:func:`loop_load_parts` on the frame vector each load
        was evaluated from) and ``gust``, the force path's direct gust load; their sum is
        ``loads``.
    rigid_states : numpy.ndarray, shape (nt, nR)
        z_R, the rigid-body states JSBSim flies, increments from trim (paper trim flight-path
        axes, model units: ft/s, rad/s, rad).
    rigid_names : tuple of str
        Their names (``u v w p q r phi theta``).
    station_accel : numpy.ndarray, shape (nt, n_stations, 3)
        ``FlexibleSimulation.station_accel`` (ft/s^2, JSBSim body axes).
    """

    t: np.ndarray
    loads: np.ndarray
    parts: dict
    rigid_states: np.ndarray
    rigid_names: tuple
    station_accel: np.ndarray


def run_load_terms(sim, until_s: float) -> LoopLoadTerms:
    """Step a coupled simulation to ``until_s``, recording its loads term by term.

    The loads published at frame k are the map of the frame vector [history_{k-1} |
    readings_k] (the frame's product comes after): the vector is recorded at each evaluation,
    and each term is :func:`loop_load_parts`' rows of the ROM flying at that frame (a
    scheduled run switches ROMs, ``coupling/schedule.py``) on it; the direct gust load is the
    table the simulation interpolates.

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed and coupled (not rigid), with ``loads=True`` and ``evaluate_every=1``; the gust
        field set.
    until_s : float
        JSBSim time to stop at (s).

    Returns
    -------
    LoopLoadTerms
        From the current frame to ``until_s``, both included.

    Raises
    ------
    ValueError
        For a rigid run, one without loads, or one that does not evaluate every frame.
    """
    if sim.rigid or not sim.loads_on or sim.evaluate_every != 1:
        raise ValueError("the load terms need a flexible run with loads=True and evaluate_every=1")
    cache: dict = {}

    def maps_now():  # the load map's terms of the ROM flying now (a scheduled run switches ROMs)
        key = id(sim.rom)
        if key not in cache:
            fc = sim.coupler
            rows = loop_load_parts(
                sim.model,
                sim.rom,
                sim.increments,
                fc,
                sim.rom.density,
                sim.rom.velocity,
                sim._trim_raw,
                False,
                sim.loads_rigid_inertia,
            )
            cache[key] = (rows, fc.maps["z"])
        return cache[key]

    seen = []  # the frame vectors the loads were evaluated from (Coupler.vec order)
    evaluate = sim._evaluate

    def recording(vec, write):
        seen.append((np.asarray(vec)[sim._pos].copy(), maps_now()))
        evaluate(vec, write)

    first = (sim.frame_state(), maps_now())  # the current frame's loads: evaluated from this
    t, loads, acc, terms, z = [], [], [], [], []
    sim._evaluate = recording
    try:
        while True:
            vec, (rows, z_rows) = seen[-1] if seen else first
            t.append(sim.time_s)
            loads.append(sim.loads.reshape(-1).copy())
            acc.append(sim.station_accel.copy())
            terms.append({k: r @ vec for k, r in rows.items()})
            z.append(z_rows @ vec)
            if sim.time_s >= until_s - 1e-9:
                break
            sim.step()
    finally:
        del sim._evaluate  # the class's method again
    t = np.array(t)
    parts = {k: np.array([d[k] for d in terms]) for k in terms[0]}

    gust = np.zeros((t.size, 3 * sim.model.n_monitors))
    if sim._gust_loads is not None:
        t0, dts, tab = sim._gust_loads
        tt = t0 + dts * np.arange(tab.shape[0])
        inside = (t >= tt[0]) & (t < tt[-1])
        for j in range(gust.shape[1]):
            gust[:, j] = np.where(inside, np.interp(t, tt, tab[:, j]), 0.0)
    parts["gust"] = gust
    z = np.array(z)
    return LoopLoadTerms(t, np.array(loads), parts, z - z[0], tuple(sim.coupler.rigid_names), np.array(acc))


__all__ = [
    "LOAD_PROPERTY_SUFFIX",
    "gust_load_history",
    "gust_load_transfer",
    "LOAD_PARTS",
    "LoopLoadTerms",
    "load_output_names",
    "loop_load_map",
    "loop_load_parts",
    "run_load_terms",
]
