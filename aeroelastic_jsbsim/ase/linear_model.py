"""The coupled linear model at a trim point, exported for control design (docs/ase.md).

States: the increments' own (the rigid body u v w p q r phi theta in the paper's trim axes,
then the elastic rates, displacements and, for an RFA, its lag states: ``docs/method.md §7``);
the matrix is JSBSim's rigid A8 (finite differences, :func:`checks.jsbsim_fd_rigid`) taken to
those axes on the R rows plus the increments' dGA (the coupled linearization of
:func:`checks.linearize_coupled`). Inputs: every control of the aircraft TOML with its rate and
acceleration (rad, rad/s, rad/s^2 of the JSBSim surface position), B = the increments' dGB
columns (times the control's sign) plus JSBSim's own derivative per radian of the surface on
the R rows (:func:`loop.jsbsim_fd_surface`). Outputs: every rate-gyro sensor (rad/s, JSBSim
body axes: the rigid rate plus its elastic row) and the elastic displacements (model units).
The flight control system is not inside: its linear model is :func:`fcs_linear.path_system`.
The result is a :class:`~aeroelastic_jsbsim.method.statespace.ReducedOrderModel`
(``save`` to ``.npz`` or ``.mat``, ``to_control()``, ``frequency_response``).
"""

from __future__ import annotations

import numpy as np

from aeroelastic_jsbsim.ase.loop import jsbsim_fd_surface
from aeroelastic_jsbsim.coupling.checks import jsbsim_fd_rigid
from aeroelastic_jsbsim.coupling.coupler import input_channels
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation, sensor_rows
from aeroelastic_jsbsim.method.statespace import ReducedOrderModel


def coupled_linear_model(sim: FlexibleSimulation) -> ReducedOrderModel:
    """The coupled linear model of the module note at the current trim point.

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed and coupled (flexible). Loops should be open or absent: JSBSim's A8 holds
        whatever FCS loops are closed in JSBSim, through their rigid-body sensor values.

    Returns
    -------
    ReducedOrderModel
        Body axes, the model's units; inputs ``<control>``, ``<control>_rate``,
        ``<control>_accel``; outputs ``sensor_<name>`` (rad/s) and ``<mode>`` (displacements).

    Raises
    ------
    ValueError
        For a rigid simulation, or a control without a command property.
    """
    if sim.rigid:
        raise ValueError("the coupled linear model needs a flexible simulation")
    inc = sim.increments
    cfg = sim.config
    a8 = jsbsim_fd_rigid(sim)
    s_map = sim.coupler.measurement_matrix
    s_inv = np.linalg.pinv(s_map)
    r = np.asarray(inc.r_idx)
    d = np.asarray(inc.d_idx)
    a = np.array(inc.dGA, float)
    a[np.ix_(r, r)] += s_map @ a8 @ s_inv
    names = list(inc.state_names)
    cols, in_names, order, base = [], [], [], []
    for ch in input_channels(inc):
        if ch.kind != "control":
            continue
        spec = cfg.controls[ch.name]
        if spec.command is None:
            raise ValueError(f"control {ch.name!r} has no command_property: JSBSim's derivative needs it")
        b8 = jsbsim_fd_surface(sim, spec.command, spec.prop)
        col0 = len(cols)
        for k, (j, suffix) in enumerate(((ch.col, ""), (ch.col_rate, "_rate"), (ch.col_accel, "_accel"))):
            if j is None:
                continue
            b = spec.sign * np.asarray(inc.dGB, float)[:, j]
            if k == 0:
                b = b.copy()
                b[r] += s_map @ b8
            cols.append(b)
            in_names.append(ch.name + suffix)
            order.append(k)
            base.append(col0)
    bmat = np.column_stack(cols)
    d_names = [names[i] for i in d]
    gyros = [s for s in sim.sensors if s.kind == "rate_gyro"]
    rows, out_names = [], []
    for s, (_, row) in zip(gyros, sensor_rows(gyros, sim.model, d_names, sim.elastic_labels), strict=True):
        c8 = np.zeros(8)
        c8[3 + s.axis_index] = s.axis_sign
        c = np.zeros(a.shape[0])
        c[r] = c8 @ s_inv
        c[d] += row
        rows.append(c)
        out_names.append(f"sensor_{s.name}")
    for lab in sim.elastic_labels:
        c = np.zeros(a.shape[0])
        c[names.index(lab)] = 1.0
        rows.append(c)
        out_names.append(lab)
    cmat = np.array(rows)
    lam = np.linalg.eigvals(a)
    elastic = [i for i in d if not names[i].startswith("lag")]
    return ReducedOrderModel(
        A=a,
        B=bmat,
        C=cmat,
        D=np.zeros((cmat.shape[0], bmat.shape[1])),
        state_names=tuple(names),
        input_names=tuple(in_names),
        output_names=tuple(out_names),
        axes="body",
        density=float(sim.rom.density),
        velocity=float(sim.rom.velocity),
        mach=float(sim.rom.mach),
        units=sim.rom.units,
        roots=lam[lam.imag >= 0],
        input_order=np.array(order, int),
        input_base=np.array(base, int),
        input_kinds=tuple("control" for _ in in_names),
        rigid_states=r,
        elastic_states=np.array(elastic, int),
    )
