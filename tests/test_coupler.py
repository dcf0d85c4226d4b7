"""The coupler (coupler.Coupler), the one frame map the simulation runs.

- Its discretisation against exact solutions (FOH of x' = a x + b t, a free decay, a forced
  response through value, rate and acceleration columns against a fine-step ODE solution).
- The coupled loop's one-frame map (with its predictor) reproduces the elastic root.
- Signs of the wrench and of the measurements; the wrench reaches JSBSim as F/m.
- The production frame inside FlexibleSimulation (flex737, 10 s elevator doublet) against a
  reference step of the discretised equations written out below from the coupler's design note
  (``docs/method.md §8``): to 1e-12 per frame; the one-frame-late scheme, written out here
  only, is far from it.

Measured figures are printed (``pytest -s``) as well as asserted.
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.signal
from synthetic_increments import SyntheticIncrements

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import ControlSpec, load_aircraft_dir
from aeroelastic_jsbsim.coupling.coupler import Coupler, TrimPoint, foh_discretisation, input_channels
from aeroelastic_jsbsim.coupling.disturbances import InputSignal
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation, trim_point
from aeroelastic_jsbsim.gusts.feed import FEED_PREFIX
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import FORCE_NAME, MOMENT_NAME, build_augmented_aircraft
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimLink

DT = 1.0 / 120.0
AC = Path(__file__).resolve().parent.parent / "aircraft" / "flex737"
ELEVATOR = {"elevator": ControlSpec("fcs/elevator-pos-rad")}


def elastic_system(f_hz=2.5, zeta=0.02, rigid=("w", "q", "theta"), b_rate=0.0, b_accel=0.0, k_rigid=0.0):
    """One elastic mode (eta) driven by the elevator (and, with k_rigid, by w and q; and
    feeding w_dot, q_dot back), in a paper-axes increment system built as docs/method.md §7."""
    wn = 2 * np.pi * f_hz
    names = list(rigid) + ["eta1_rate", "eta1"]
    n = len(names)
    ir = {s: i for i, s in enumerate(names)}
    A = np.zeros((n, n))
    A[ir["eta1_rate"], ir["eta1_rate"]] = -2 * zeta * wn
    A[ir["eta1_rate"], ir["eta1"]] = -(wn**2)
    A[ir["eta1"], ir["eta1_rate"]] = 1.0
    if "theta" in ir:
        A[ir["theta"], ir["q"]] = 1.0
    A[ir["w"], ir["w"]], A[ir["q"], ir["q"]], A[ir["q"], ir["w"]] = -1.2, -1.5, -0.01
    A[ir["eta1_rate"], ir["w"]] = 0.02 * wn * k_rigid
    A[ir["eta1_rate"], ir["q"]] = 2.0 * wn * k_rigid
    A[ir["w"], ir["eta1_rate"]], A[ir["w"], ir["eta1"]] = 0.5 * k_rigid, 30.0 * k_rigid
    A[ir["q"], ir["eta1_rate"]], A[ir["q"], ir["eta1"]] = 0.002 * k_rigid, 0.3 * k_rigid
    inputs = ["elevator", "elevator_rate", "elevator_accel"]
    B = np.zeros((n, 3))
    B[ir["eta1_rate"]] = [wn**2 * 0.1, b_rate, b_accel]
    r = np.array([ir[s] for s in rigid])
    d = np.array([ir["eta1_rate"], ir["eta1"]])
    A_AE = -A[np.ix_(r, d)] @ np.linalg.solve(A[np.ix_(d, d)], A[np.ix_(d, r)])
    dGA = A.copy()
    dGA[np.ix_(r, r)] -= A[np.ix_(r, r)] + A_AE
    inc = SyntheticIncrements(dGA, B.copy(), r, d, names, inputs)
    return inc, A, A[np.ix_(r, r)] + A_AE


def unit_trim(alpha0=0.0, mass=1.0, J=None):
    J = np.eye(3) if J is None else J
    surfaces = {"fcs/elevator-pos-rad": 0.0}
    return TrimPoint(np.r_[np.zeros(9), alpha0, 0.0], np.zeros(3), surfaces, 700.0, mass, J)


def fit_mode(x, dt):
    """Frequency (Hz) and damping ratio of a sampled single-mode free decay (Prony, order 2)."""
    X = np.column_stack([x[1:-1], x[:-2]])
    c1, c2 = np.linalg.lstsq(X, x[2:], rcond=None)[0]
    mu = np.roots([1.0, -c1, -c2])
    lam = np.log(mu[0].astype(complex)) / dt
    return abs(lam.imag) / (2 * np.pi), -lam.real / abs(lam)


# ---------------------------------------------------------------------------------------
# Discretisation
# ---------------------------------------------------------------------------------------


def test_input_channels_and_foh():
    inc = SyntheticIncrements(
        None, None, None, None, [], ["elevator", "elevator_rate", "elevator_accel", "gust_w", "gust_w_rate"]
    )
    ch = input_channels(inc)
    assert [(c.name, c.kind, c.col, c.col_rate, c.col_accel) for c in ch] == [
        ("elevator", "control", 0, 1, 2),
        ("gust_w", "gust", 3, 4, None),
    ]
    with pytest.raises(ValueError, match="twice"):
        input_channels(SyntheticIncrements(None, None, None, None, [], ["a", "a"]))
    # scalar x' = a x + b u with u = t: exact solution
    a, b, h = -3.0, 2.0, 0.1
    phi, g0, g1 = foh_discretisation(np.array([[a]]), np.array([[b]]), h)
    x1 = phi[0, 0] * 0.0 + g0[0, 0] * 0.0 + g1[0, 0] * h
    exact = b * (np.exp(a * h) - 1 - a * h) / a**2
    assert x1 == pytest.approx(exact, rel=1e-12)
    assert phi[0, 0] == pytest.approx(np.exp(a * h), rel=1e-14)


def test_elastic_root_reproduced_at_120hz():
    inc, A, _ = elastic_system(f_hz=7.3, zeta=0.03)
    c = Coupler(inc, DT, unit_trim(), ELEVATOR)
    lam = c.discretisation.discrete_elastic_roots()
    lam = lam[np.argmax(lam.imag)]
    wn = 2 * np.pi * 7.3
    assert abs(lam) == pytest.approx(wn, rel=1e-10)
    assert -lam.real / abs(lam) == pytest.approx(0.03, abs=1e-10)
    # and from the frame map's free response (no rigid motion, no input)
    c.start(elastic_state=[0.0, 1.0])
    raw = np.zeros(c.n_raw)
    hist = [c.frame(raw, publish=True)[1][1] for _ in range(int(6.0 / DT))]
    f_fit, z_fit = fit_mode(np.array(hist), DT)
    wd = wn * np.sqrt(1 - 0.03**2)
    assert f_fit == pytest.approx(wd / (2 * np.pi), rel=1e-4) and z_fit == pytest.approx(0.03, abs=1e-4)


def test_forced_response_with_rate_and_accel_inputs():
    """Elevator sine through value, rate and accel columns: the FOH + derivative-elimination
    scheme against a fine-step reference of the continuous D rows."""
    from scipy.integrate import solve_ivp

    inc, A, _ = elastic_system(b_rate=40.0, b_accel=0.8)
    c = Coupler(inc, DT, unit_trim(), ELEVATOR)
    assert c.raw_props[8:] == ["fcs/elevator-pos-rad"]
    w = 2 * np.pi * 1.7
    amp = np.radians(1.0)

    def u(t):  # starts at rest (the coupler starts from trim: input and its rate zero)
        return amp * (1 - np.cos(w * t)), amp * w * np.sin(w * t), amp * w**2 * np.cos(w * t)

    d = inc.d_idx
    Add, Bd = A[np.ix_(d, d)], inc.dGB[d]
    sol = solve_ivp(
        lambda t, x: Add @ x + Bd @ np.array(u(t)),
        (0, 3.0),
        np.zeros(2),
        t_eval=np.arange(1, 361) * DT,
        rtol=1e-11,
        atol=1e-13,
        method="DOP853",
    )
    c.start()
    raw = np.zeros(c.n_raw)
    got = []
    for k in range(1, 361):
        raw[8] = u(k * DT)[0]
        got.append(c.frame(raw, publish=True)[1].copy())
    got = np.array(got)
    err = np.abs(got[:, 1] - sol.y[1]).max() / np.abs(sol.y[1]).max()
    err_rate = np.abs(got[:, 0] - sol.y[0]).max() / np.abs(sol.y[0]).max()
    print(
        f"\nforced response (elevator 1.7 Hz via value/rate/accel columns): max relative error "
        f"{err:.2e} (eta), {err_rate:.2e} (eta_rate: backward-difference input rate)"
    )
    # eta: the FOH interpolation error of a 1.7 Hz input sampled at 120 Hz (h^2/8 |u''| ~ 1e-3)
    assert err < 2e-3 and err_rate < 2e-2


def one_frame_map(c, a_nl):
    """The coupled loop's linear one-frame map, JSBSim's frame order emulated: propagate with
    the previous derivatives, then derivatives with the wrench written before the frame.
    State: rigid perturbations z, their derivatives, the coupler's history, the R-row
    accelerations of the last wrench."""
    kinv = np.linalg.pinv(c.discretisation.K)
    s_inv = np.linalg.pinv(c.measurement_matrix)
    nr, na = a_nl.shape[0], c.n_aug
    slot = {"u": 0, "v": 1, "w": 2, "p": 3, "q": 4, "r": 5}

    def frame(X):
        z, f, hist, W = np.split(X, np.cumsum([nr, nr, na]))
        z = z + DT * f
        f = a_nl @ z + W
        raw = np.zeros(c.n_raw)
        raw[:8] = s_inv @ z  # JSBSim readings of that perturbation
        c.vec[:na] = hist
        acc = kinv @ c.frame(raw)[0]
        Wn = np.array([acc[slot[s]] if s in slot else 0.0 for s in c.rigid_names])
        return np.concatenate([z, f, c.vec[:na], Wn])

    n = 3 * nr + na
    return np.column_stack([frame(e) for e in np.eye(n)])


@pytest.mark.parametrize("k_rigid", [0.0, 1.0, 3.0])
def test_coupled_loop_reproduces_elastic_root(k_rigid):
    inc, A, a_nl = elastic_system(k_rigid=k_rigid)
    lc = np.linalg.eigvals(A)
    target = lc[np.argmax(lc.imag)]
    c = Coupler(inc, DT, unit_trim(), ELEVATOR)
    c.start()
    mu = np.linalg.eigvals(one_frame_map(c, a_nl))
    lam = np.log(mu[np.abs(mu) > 1e-12].astype(complex)) / DT
    got = lam[np.argmin(np.abs(lam - target))]
    zeta_err = abs(-got.real / abs(got) + target.real / abs(target))
    freq_err = float(abs(abs(got) / abs(target) - 1))
    print(f"\nk_rigid {k_rigid}: freq rel err {freq_err:.2e}, damping err {zeta_err:.2e}")
    assert freq_err < 2e-3 and zeta_err < 1e-3


def test_increment_signs_and_wrench():
    """An increment 'paper Z up' acceleration k * elevator -> body force m k d (sin a0, 0, -cos a0)."""
    a0, m = np.radians(3.0), 3325.0
    J = np.diag([5.9e5, 1.5e6, 2.0e6])
    names = ["u", "w", "q", "theta"]
    dGB = np.zeros((4, 1))
    dGB[1, 0] = 2.0  # w row: paper Z (up) acceleration per rad of elevator
    dGB[2, 0] = -0.5  # q row: pitch acceleration (nose up positive in both axes)
    inc = SyntheticIncrements(np.zeros((4, 4)), dGB, np.arange(4), np.array([], int), names, ["elevator"])
    c = Coupler(inc, DT, unit_trim(a0, m, J), ELEVATOR)
    c.start()
    raw = np.zeros(c.n_raw)
    raw[8] = 0.01
    c.frame(raw)  # a held deflection: from the second frame on the predicted input is 0.01
    wr = c.frame(raw)[0]
    np.testing.assert_allclose(wr[:3], m * 2.0 * 0.01 * np.array([np.sin(a0), 0.0, -np.cos(a0)]), rtol=1e-12)
    pitch = J @ units.paper_stability_to_jsbsim_body([0.0, -0.5 * 0.01, 0.0], a0)
    np.testing.assert_allclose(wr[3:], pitch, rtol=1e-12, atol=1e-9)
    assert wr[4] < 0  # nose-down pitch acceleration in both axes sets
    # measurement side: a JSBSim body w increment (down) at alpha0 is paper w negative
    z = c.measurement_matrix @ np.r_[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert z[1] == pytest.approx(-np.cos(a0)) and z[0] == pytest.approx(-np.sin(a0))
    with pytest.raises(ValueError, match="no ControlSpec"):
        Coupler(inc, DT, unit_trim(a0, m, J), {})


# ---------------------------------------------------------------------------------------
# In JSBSim, with a synthetic increment system
# ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def aug():
    a = build_augmented_aircraft("737")
    yield a
    a.cleanup()


def cruise(aug):
    link = JSBSimLink(aug)
    link.set_initial_conditions(altitude_ft=20000.0, kcas=280.0)
    link.trim("level")
    return link


def test_coupler_in_jsbsim(aug):
    """Synthetic elastic mode driven by the 737's elevator, coupled to JSBSim by a plain loop
    (read the coupler's properties, one frame, write the wrench): the elastic state decays at
    the ROM's frequency and damping, JSBSim receives the wrench the coupler computes, and with
    increments whose R rows vanish the run equals the rigid one."""
    f_hz, zeta = 3.1, 0.025
    inc, _, _ = elastic_system(f_hz=f_hz, zeta=zeta)
    rigid_link, flex_link = cruise(aug), cruise(aug)
    controls = {"elevator": ControlSpec("fcs/elevator-pos-rad", -1.0)}  # JSBSim TED+ -> paper
    c = Coupler(inc, DT, trim_point(flex_link, ["fcs/elevator-pos-rad"]), controls)
    nodes = [flex_link.node(p) for p in c.raw_props]
    c.start()
    wrench = np.zeros(6)
    hist, hist_fz, sent_fz = [], [], []
    for k in range(int(6.0 / DT)):
        cmd = 0.05 if 60 <= k < 120 else (-0.05 if 120 <= k < 180 else 0.0)
        flex_link.set("fcs/elevator-cmd-norm", cmd)
        rigid_link.set("fcs/elevator-cmd-norm", cmd)
        flex_link.set_external_wrench(wrench)
        sent_fz.append(wrench[2])
        flex_link.step()
        rigid_link.step()
        wrench, pub = c.frame([n.get_double_value() for n in nodes], publish=True)
        hist.append(pub[1])
        hist_fz.append(flex_link.get("forces/fbz-external-lbs"))
    # the R rows are zero here (dGA has no R-D coupling): same trajectory as the rigid run
    assert flex_link.get("position/h-sl-ft") == rigid_link.get("position/h-sl-ft")
    np.testing.assert_allclose(hist_fz, sent_fz, atol=1e-9)
    x = np.array(hist)[200:]
    assert np.abs(x).max() > 1e-4  # the doublet excited the mode
    f_fit, z_fit = fit_mode(x, DT)
    wd = 2 * np.pi * f_hz * np.sqrt(1 - zeta**2)
    print(f"\ncoupled free decay: {f_fit:.5f} Hz (ROM {wd / 2 / np.pi:.5f}), zeta {z_fit:.5f} (ROM {zeta})")
    assert f_fit == pytest.approx(wd / (2 * np.pi), rel=1e-3) and z_fit == pytest.approx(zeta, abs=1e-3)


def test_coupler_applies_r_rows(aug):
    """With R-D coupling, the wrench is what the R rows ask for: JSBSim's w_dot minus the
    rigid run's equals the predicted increment to first order, with the right sign."""
    inc, _, _ = elastic_system(k_rigid=1.0)
    link, ref = cruise(aug), cruise(aug)
    tp = trim_point(link, ["fcs/elevator-pos-rad"])
    c = Coupler(inc, DT, tp, {"elevator": ControlSpec("fcs/elevator-pos-rad", -1.0)})
    c.start(elastic_state=[0.0, 0.01])  # an elastic displacement: R rows 30 * 0.01 paper up
    wrench, _ = c.frame([link.get(p) for p in c.raw_props])  # at trim: no rigid motion, no input
    link.set_external_wrench(wrench)
    link.step()
    ref.step()
    dwdot = link.get("accelerations/wdot-ft_sec2") - ref.get("accelerations/wdot-ft_sec2")
    dudot = link.get("accelerations/udot-ft_sec2") - ref.get("accelerations/udot-ft_sec2")
    a0 = tp.alpha0_rad
    acc_up = -(np.cos(a0) * dwdot - np.sin(a0) * dudot)  # paper Z (up) component
    # corrector: x_D(t1) = Phi x0; predictor: x_D(t2) = Phi^2 x0 (no rigid motion, no input)
    phi = c.discretisation.Phi
    x_pred = phi @ phi @ np.array([0.0, 0.01])
    assert acc_up == pytest.approx(0.5 * x_pred[0] + 30.0 * x_pred[1], rel=1e-6)
    assert acc_up > 0


# ---------------------------------------------------------------------------------------
# The production frame against a reference step of the discretised equations
# ---------------------------------------------------------------------------------------

DOUBLET = InputSignal("elevator", "doublet", amplitude_deg=2.0, start_s=1.0, period_s=4.0, ramp_s=0.1)
WRENCH_PROPS = [f"external_reactions/{FORCE_NAME}/{k}" for k in "xyz"] + [
    f"external_reactions/{MOMENT_NAME}/{k}" for k in "lmn"
]


def production_run(tmp_path, seconds: float = 10.0) -> dict:
    """flex737 trimmed at 20000 ft, Mach 0.65, a 10 s elevator doublet; after every frame the
    coupler's JSBSim readings, the wrench the frame wrote, and the published displacements."""
    cfg = load_aircraft_dir(AC)
    sim = FlexibleSimulation(cfg, output_dir=tmp_path, publish_every=0, evaluate_every=1)
    sim.trim(20000.0, mach=0.65)
    sim.set_inputs([DOUBLET])
    # the fed gust readings are 0 without a gust field (set_gust_field({}) at the attach)
    raw_nodes = [
        (lambda: 0.0) if p.startswith(FEED_PREFIX) else sim.link.node(p).get_double_value
        for p in sim.coupler.raw_props
    ]
    wrench_nodes = [sim.link.node(p).get_double_value for p in WRENCH_PROPS]
    raws, wrenches, q = [], [], []
    for _ in range(int(round(seconds / sim.link.dt_s))):
        sim.step()
        raws.append([g() for g in raw_nodes])
        wrenches.append([g() for g in wrench_nodes])
        q.append(sim.q.copy())
    out = {
        "increments": sim.increments,
        "trim": sim.trim_point,
        "controls": cfg.controls,
        "gust_axes": cfg.gust_axes,
        "units": cfg.units,
        "raw_props": list(sim.coupler.raw_props),
        "elastic_labels": list(sim.elastic_labels),
        # the ROM's elastic-coordinate output rows on the dynamic states: the elastic states
        # and the static correction's filter states (their Delta x, docs/method.md §10)
        "disp_rows": sim.rom.C[
            np.ix_([sim.rom.output_names.index(lab) for lab in sim.elastic_labels], sim.increments.d_idx)
        ],
        "dt": sim.link.dt_s,
        "raw": np.array(raws),
        "wrench": np.array(wrenches),
        "q": np.array(q),
    }
    sim.close()
    return out


def reference_step(run: dict, predict: bool) -> tuple[np.ndarray, np.ndarray]:
    """The discretised equations, one frame at a time, from the readings of a run.

    Elastic rows (D): x_D' = A_DD x_D + A_DR z_R + b0 s + b1 s' + b2 s'' (b0, b1, b2 the
    dGB columns of each signal, its rate and its acceleration). Change of variables
    x_D = eta + E1 s + E2 s', E2 = b2, E1 = b1 + A_DD b2, so that
    eta' = A_DD eta + A_DR z_R + (b0 + A_DD b1 + A_DD^2 b2) s; eta advanced by the
    first-order-hold discretisation of scipy.signal.cont2discrete('foh'); s', s'' backward
    differences. Prediction: z, s extrapolated linearly to the next frame and eta advanced to
    it. Rigid rows (R): accelerations u v w p q r (paper stability axes, model units) ->
    JSBSim body force m T (a_u, a_v, a_w) and moment J T (a_p, a_q, a_r), T = T_bs P.
    Returns the wrench (frames, 6) and the published elastic displacements, the ROM's
    elastic-coordinate output rows on x_D (frames, n_q).
    """
    inc, trim, dt = run["increments"], run["trim"], run["dt"]
    names = list(inc.state_names)
    r, d = np.asarray(inc.r_idx), np.asarray(inc.d_idx)
    a_full, b_full = np.asarray(inc.dGA, float), np.asarray(inc.dGB, float)
    chans = input_channels(inc)

    def cols(attr):
        return np.column_stack(
            [
                b_full[:, getattr(ch, attr)] if getattr(ch, attr) is not None else np.zeros(len(names))
                for ch in chans
            ]
        )

    b0, b1, b2 = cols("col"), cols("col_rate"), cols("col_accel")
    a_dd, a_dr = a_full[np.ix_(d, d)], a_full[np.ix_(d, r)]
    e2 = b2[d]
    e1 = b1[d] + a_dd @ b2[d]
    b_s = b0[d] + a_dd @ b1[d] + a_dd @ a_dd @ b2[d]
    nz, ns = len(r), len(chans)
    ad, bd, _, dd, _ = scipy.signal.cont2discrete(
        (a_dd, np.hstack([a_dr, b_s]), np.eye(len(d)), np.zeros((len(d), nz + ns))), dt, method="foh"
    )
    # measurements: JSBSim body perturbations -> paper stability axes (phi changes sign, theta not)
    lv = units.velocity_scale_to_model(run["units"])
    c = units.body_to_paper_stability_matrix(trim.alpha0_rad, trim.beta0_rad)
    props = run["raw_props"]
    body = np.array([props.index(p) for p in ("velocities/u-fps", "velocities/v-fps", "velocities/w-fps")])
    rates = np.array([props.index(f"velocities/{k}-rad_sec") for k in "pqr"])
    t_bp = units.stability_to_body(trim.alpha0_rad, trim.beta0_rad) @ units.PAPER_TO_JSBSIM
    rows = {s: i for i, s in enumerate(names)}

    def measure(raw):
        vel = lv * c @ (raw[body] - trim.body_state[0:3])
        om = c @ (raw[rates] - trim.body_state[3:6])
        dphi = raw[props.index("attitude/phi-rad")] - trim.body_state[6]
        dtheta = raw[props.index("attitude/theta-rad")] - trim.body_state[7]
        value = {
            "u": vel[0],
            "v": vel[1],
            "w": vel[2],
            "p": om[0],
            "q": om[1],
            "r": om[2],
            "phi": -dphi,
            "theta": dtheta,
        }
        z = np.array([value[names[i]] for i in r])
        s = np.zeros(ns)  # gust channels: no gust
        for k, ch in enumerate(chans):
            if ch.kind == "control":
                spec = run["controls"][ch.name]
                s[k] = spec.sign * (raw[props.index(spec.prop)] - trim.surfaces_rad[spec.prop])
        return z, s

    def wrench(z, x, s, sd, sdd):
        state = np.zeros(len(names))
        state[r], state[d] = z, x
        acc = a_full @ state + b0 @ s + b1 @ sd + b2 @ sdd
        a = np.array([acc[rows[k]] if k in rows and rows[k] in r else 0.0 for k in "uvwpqr"])
        return np.r_[trim.mass_slug * t_bp @ a[:3] / lv, np.asarray(trim.inertia_slug_ft2) @ t_bp @ a[3:]]

    xi = np.zeros(len(d))  # scipy's FOH state: eta = xi + dd u
    z_prev, s_prev, s_prev2, u_prev = np.zeros(nz), np.zeros(ns), np.zeros(ns), np.zeros(nz + ns)
    w_out, x_out = [], []
    for raw in run["raw"]:
        z, s = measure(raw)
        u = np.r_[z, s]
        xi = ad @ xi + bd @ u_prev
        eta = xi + dd @ u
        sd, sdd = (s - s_prev) / dt, (s - 2 * s_prev + s_prev2) / dt**2
        x = eta + e1 @ s + e2 @ sd
        if predict:
            z_hat, s_hat = 2 * z - z_prev, 2 * s - s_prev
            eta_hat = ad @ xi + bd @ u + dd @ np.r_[z_hat, s_hat]
            sd_hat, sdd_hat = (s_hat - s) / dt, (s_hat - 2 * s + s_prev) / dt**2
            x_hat = eta_hat + e1 @ s_hat + e2 @ sd_hat
            w_out.append(wrench(z_hat, x_hat, s_hat, sd_hat, sdd_hat))
        else:
            w_out.append(wrench(z, x, s, sd, sdd))
        x_out.append(x)
        z_prev, s_prev2, s_prev, u_prev = z, s_prev, s, u
    return np.array(w_out), np.array(x_out) @ run["disp_rows"].T


def _wrench_difference(a, b):
    """Per frame: |F_a - F_b| / max_t |F_b| and |M_a - M_b| / max_t |M_b|, the larger."""
    df = np.linalg.norm(a[:, :3] - b[:, :3], axis=1) / np.linalg.norm(b[:, :3], axis=1).max()
    dm = np.linalg.norm(a[:, 3:] - b[:, 3:], axis=1) / np.linalg.norm(b[:, 3:], axis=1).max()
    return np.maximum(df, dm)


@pytest.fixture(scope="module")
def doublet_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("coupler_reference")
    return production_run(tmp)


def test_production_frame_equals_reference_step(doublet_runs):
    """The wrench the production frame wrote into JSBSim, frame by frame, against the reference
    step fed with the same JSBSim readings (relative to the run's largest force and moment)."""
    run = doublet_runs
    w_ref, q_ref = reference_step(run, True)
    ew = _wrench_difference(run["wrench"], w_ref)
    print(
        f"\n{len(ew)} frames, max per-frame |wrench - reference| / max|wrench| "
        f"{ew.max():.2e}; largest |F| {np.linalg.norm(w_ref[:, :3], axis=1).max():.1f} lbf, "
        f"|M| {np.linalg.norm(w_ref[:, 3:], axis=1).max():.1f} lbf ft"
    )
    assert len(ew) == 1200
    assert np.abs(w_ref[:, 2]).max() > 100.0  # the doublet acts
    assert ew.max() < 1e-12
    # what the simulation publishes (aeroelastic/<mode>, the CSV's elastic columns): x_D(t_k)
    eq = np.abs(run["q"] - q_ref).max(axis=1) / np.abs(q_ref).max()
    print(f"published elastic displacements: max per-frame difference / max|x_D| {eq.max():.2e}")
    assert eq.max() < 1e-12
    # the check can fail: the other scheme's reference is far from this run's frames
    w_other, _ = reference_step(run, False)  # the one-frame-late scheme
    assert _wrench_difference(run["wrench"], w_other).max() > 1e-3


def test_coupler_frame_publishes_reference_displacements(doublet_runs):
    """Coupler.frame(publish=True) on the same readings: the elastic displacements x_D(t_k)
    of the reference step (relative to their largest value), with the predictor on."""
    run = doublet_runs
    sim_like = Coupler(
        run["increments"],
        run["dt"],
        run["trim"],
        run["controls"],
        model_units=run["units"],
        gust_axes=run["gust_axes"],
        disp_rows=run["disp_rows"],
    )
    assert sim_like.raw_props == run["raw_props"][: sim_like.n_raw]
    sim_like.start()
    q, w = [], []
    for raw in run["raw"]:
        wr, pub = sim_like.frame(raw[: sim_like.n_raw], publish=True)
        q.append(pub.copy())
        w.append(wr.copy())
    w_ref, q_ref = reference_step(run, True)
    eq = np.abs(np.array(q) - q_ref).max(axis=1) / np.abs(q_ref).max()
    print(f"\nCoupler.frame published x_D: max per-frame difference / max|x_D| {eq.max():.2e}")
    assert np.abs(q_ref).max() > 1e-2 and eq.max() < 1e-12
    assert _wrench_difference(np.array(w), w_ref).max() < 1e-12


def test_channels_come_from_the_rom_input_groups_not_from_names():
    """A control named ``x_rate`` is a control with its own rate and acceleration columns."""
    import dataclasses

    from aeroelastic_jsbsim.method.increments import dynamic_increments
    from aeroelastic_jsbsim.method.ptransform import build_rom
    from aeroelastic_jsbsim.sources.examples import strip_aircraft

    m = strip_aircraft("symmetric")
    names = ("x_rate",) + tuple(m.control_names[1:])
    inc = dynamic_increments(build_rom(dataclasses.replace(m, control_names=names), 1.225, 60.0, axes="body"))
    ch = {c.name: c for c in input_channels(inc)}
    assert set(ch) == set(names) | {"gust_vertical"}
    x = ch["x_rate"]
    assert (x.kind, x.col_rate - x.col, x.col_accel - x.col) == ("control", 1, 2)
    assert inc.input_names[x.col] == "x_rate" and inc.input_names[x.col_rate] == "x_rate_rate"
