"""One loop of JSBSim's flight control system through the flexible aircraft, broken and analysed.

docs/ase.md. At a trim point of a :class:`~.FlexibleSimulation` built with the loop open
(``open_loops=[name]``; every other loop closed in JSBSim):

- **plant** (surface position rad -> sensor): the coupled linearization of
  :func:`checks.linearize_coupled` (JSBSim's rigid A8 by finite differences on the R rows plus
  the ROM's increments dGA, dGB) with the surface's columns: JSBSim's own derivative
  d(derivatives)/d(surface) by finite differences of its command, plus the increments' columns
  of the surface, its rate and its acceleration; the sensor's output row (the rigid rate of the
  gyro's axis plus its elastic row, :func:`simulation.sensor_rows`). Rigid: JSBSim's A8 and
  column alone, the rigid rate as output.
- **FCS**: :mod:`fcs_linear` on the patched XML: forward (the break's injection -> surface) and
  feedback (sensor -> what the loop returns at the break).
- **broken loop** ``L(jw) = -feedback(jw) P(jw) forward(jw)`` (negative-feedback convention:
  the loop closes with ``u = returned``), the surface-rate and -acceleration columns taken
  exactly as ``jw`` and ``-w^2`` times theirs.
- **margins**: python-control's ``stability_margins`` on ``frd(L, w)`` (every crossing);
  **critical gain factor**: the smallest factor on the loop gain at which a closed-loop root
  crosses into the right half plane (state space, bisection), with its frequency and the
  plant mode nearest to it; **roots against gain** on a grid of factors.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from aeroelastic_jsbsim.ase.fcs_linear import components, path_system
from aeroelastic_jsbsim.coupling.checks import _DERIV_PROPS, jsbsim_fd_rigid
from aeroelastic_jsbsim.coupling.coupler import input_channels
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation, sensor_rows
from aeroelastic_jsbsim.jsbsim_io.fcs_patch import LOOP_ROOT, SENSOR_SYSTEM

MIL_F_9490D = (
    {"band": "below 0.06 Hz", "gain_margin_db": 4.5, "phase_margin_deg": 30.0},
    {"band": "0.06 Hz to the first aeroelastic mode", "gain_margin_db": 6.0, "phase_margin_deg": 45.0},
    {"band": "first aeroelastic mode and above", "gain_margin_db": 8.0, "phase_margin_deg": 60.0},
)
"""The margin requirements used (docs/ase.md), at airspeeds V0min..V0max: MIL-F-9490D
§3.1.3.6 as quoted by secondary sources (6 dB / 45 deg; 8 dB / 60 deg for aeroelastic modes);
the 0.06 Hz band (4.5 dB / 30 deg) and the split at the first aeroelastic mode are from memory
of the table's layout, not from a primary source (the table itself was not found). A crossing
belongs to the aeroelastic band from 0.8 times the first elastic in-vacuo frequency."""


def _band(f_hz: float, first_elastic_hz: float) -> dict:
    if f_hz < 0.06:
        return MIL_F_9490D[0]
    return MIL_F_9490D[2 if f_hz >= 0.8 * first_elastic_hz else 1]


def jsbsim_fd_surface(
    sim: FlexibleSimulation, command_prop: str, surface_prop: str, h: float = 0.01
) -> np.ndarray:
    """JSBSim's derivative with respect to one surface at the trim point.

    d(u v w p q r phi theta derivatives)/d(surface, rad), shape (8,):
    central differences of its command ``command_prop`` (+-h, normalised), evaluated by
    ``run_ic()`` (nothing integrated) like :func:`checks.jsbsim_fd_rigid`; JSBSim is left at
    the trim state.

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed.
    command_prop : str
        The normalised command moving the surface (``fcs/elevator-cmd-norm``).
    surface_prop : str
        The surface position (rad).
    h : float
        Step of the command.

    Returns
    -------
    numpy.ndarray, shape (8,)
        JSBSim body axes and units, per radian of the surface.
    """
    f = sim.link.fdm
    state = {
        "ic/u-fps": f["velocities/u-fps"],
        "ic/v-fps": f["velocities/v-fps"],
        "ic/w-fps": f["velocities/w-fps"],
        "ic/p-rad_sec": f["velocities/p-rad_sec"],
        "ic/q-rad_sec": f["velocities/q-rad_sec"],
        "ic/r-rad_sec": f["velocities/r-rad_sec"],
        "ic/phi-rad": f["attitude/phi-rad"],
        "ic/theta-rad": f["attitude/theta-rad"],
        "ic/psi-true-rad": f["attitude/psi-rad"],
        "ic/h-sl-ft": f["position/h-sl-ft"],
        "ic/lat-geod-rad": f["position/lat-geod-rad"],
        "ic/long-gc-rad": f["position/long-gc-rad"],
    }
    c0 = f[command_prop]

    def run(c):
        for k, v in state.items():
            f[k] = v
        f[command_prop] = c
        f.run_ic()
        return np.array([f[p] for p in _DERIV_PROPS]), f[surface_prop]

    (d1, s1), (d0, s0) = run(c0 + h), run(c0 - h)
    run(c0)
    sim.link.set_external_wrench(np.zeros(6))
    if abs(s1 - s0) < 1e-12:
        raise ValueError(f"{command_prop} does not move {surface_prop} (is the surface saturated?)")
    return (d1 - d0) / (s1 - s0)


@dataclass
class Plant:
    """A linear plant from a surface to a sensor.

    ``x' = A x + b0 d + b1 d' + b2 d''``, ``y = c x`` (surface d rad, sensor y);
    ``labels``: the state names; ``elastic``: indices of the elastic displacement states.
    """

    A: np.ndarray
    b: np.ndarray  # (n, 3): b0, b1, b2
    c: np.ndarray  # (n,)
    labels: list[str]
    elastic: dict[str, int] = field(default_factory=dict)

    def response(self, s: np.ndarray) -> np.ndarray:
        """P(s) at complex frequencies, exact in the input derivatives.

        Parameters
        ----------
        s : numpy.ndarray
            Complex frequencies (1/s).

        Returns
        -------
        numpy.ndarray
            Complex, one per frequency (sensor units per radian of surface).
        """
        n = self.A.shape[0]
        out = np.empty(s.size, complex)
        for k, sk in enumerate(np.ravel(s)):
            rhs = self.b[:, 0] + sk * self.b[:, 1] + sk**2 * self.b[:, 2]
            out[k] = self.c @ np.linalg.solve(sk * np.eye(n) - self.A, rhs)
        return out

    def state_space(self):
        """The plant as a proper python-control system.

        Inputs (d, d_dot): states eta = x - E1 d - E2 d_dot
        (``docs/method.md §8``, the coupler's change of variable), so that it is proper.

        Returns
        -------
        control.StateSpace
            Inputs (d, d_dot), one output (the sensor).
        """
        import control

        a, b0, b1, b2 = self.A, self.b[:, 0], self.b[:, 1], self.b[:, 2]
        e2 = b2
        e1 = b1 + a @ b2
        bb = (b0 + a @ e1)[:, None]
        c = self.c
        return control.ss(a, np.hstack([bb, np.zeros_like(bb)]), c[None, :], [[float(c @ e1), float(c @ e2)]])


def coupled_plant(sim: FlexibleSimulation, surface_prop: str, sensor, rigid: bool) -> Plant:
    """The plant of the module note, flexible or rigid.

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed, coupled, the loop open.
    surface_prop : str
        The surface position the loop drives (a ``[controls]`` ``jsbsim_property``).
    sensor : SensorSpec
        A rate gyro.
    rigid : bool
        JSBSim's rigid A8 alone.

    Returns
    -------
    Plant
    """
    cfg = sim.config
    ctl = [k for k, c in cfg.controls.items() if c.prop == surface_prop]
    if not ctl:
        raise ValueError(f"no [controls] entry drives {surface_prop!r}")
    spec = cfg.controls[ctl[0]]
    if spec.command is None:
        raise ValueError(f"control {ctl[0]!r} has no command_property")
    a8 = jsbsim_fd_rigid(sim)
    b8 = jsbsim_fd_surface(sim, spec.command, surface_prop)
    axis = sensor.axis_index
    if sensor.kind != "rate_gyro":
        raise ValueError(f"sensor {sensor.name!r}: the loop analysis takes rate gyros only")
    c8 = np.zeros(8)
    c8[3 + axis] = sensor.axis_sign
    names8 = ["u", "v", "w", "p", "q", "r", "phi", "theta"]
    if rigid:
        return Plant(a8, np.column_stack([b8, np.zeros(8), np.zeros(8)]), c8, names8)
    inc = sim.increments
    s_map = sim.coupler.measurement_matrix
    s_inv = np.linalg.pinv(s_map)
    r = np.asarray(inc.r_idx)
    d = np.asarray(inc.d_idx)
    a = np.array(inc.dGA, float)
    a[np.ix_(r, r)] += s_map @ a8 @ s_inv
    ch = next(c for c in input_channels(inc) if c.kind == "control" and c.name == ctl[0])
    b = np.zeros((a.shape[0], 3))
    for j, col in enumerate((ch.col, ch.col_rate, ch.col_accel)):
        if col is not None:
            b[:, j] = spec.sign * np.asarray(inc.dGB, float)[:, col]
    b[r, 0] += s_map @ b8
    c = np.zeros(a.shape[0])
    c[r] = c8 @ s_inv
    names = list(inc.state_names)
    d_names = [names[i] for i in d]
    ((_, row),) = sensor_rows([sensor], sim.model, d_names, sim.elastic_labels)
    c[d] += row
    elastic = {lab: names.index(lab) for lab in sim.elastic_labels if lab in names}
    return Plant(a, b, c, names, elastic)


@dataclass
class LoopAnalysis:
    """What :func:`analyse_loop` found (frequencies in Hz, margins in dB and deg)."""

    loop: str
    trim: dict
    omega: np.ndarray
    response: dict  # 'flexible' / 'rigid' -> L(jw)
    margins: dict  # 'flexible' / 'rigid' -> dict
    roots_vs_gain: dict  # 'flexible' / 'rigid' -> (factors, roots list)
    criteria: tuple = MIL_F_9490D
    notes: list = field(default_factory=list)

    def to_json(self) -> dict:
        """JSON-ready dict: the flexible margins at the top level, ``rigid`` beside them.

        Returns
        -------
        dict
        """

        def locus(kind):  # per gain factor the 6 least-stable closed-loop roots (Im >= 0), 1/s
            factors, roots = self.roots_vs_gain[kind]
            rows = []
            for k, r in zip(factors, roots, strict=True):
                r = r[r.imag >= 0]
                r = r[np.argsort(-r.real)][:6]
                rows.append({"factor": float(k), "roots": [[float(z.real), float(z.imag)] for z in r]})
            return rows

        out = {"loop": self.loop, "trim": self.trim, **self.margins["flexible"]}
        out["roots_vs_gain"] = locus("flexible")
        out["rigid"] = {**self.margins["rigid"], "roots_vs_gain": locus("rigid")}
        out["criteria"] = {
            "source": "MIL-F-9490D 3.1.3.6 as quoted by secondary sources",
            "table": list(self.criteria),
        }
        out["notes"] = list(self.notes)
        return out


def _margins(L: np.ndarray, w: np.ndarray, first_elastic_hz: float) -> dict:
    """Every crossing of L(jw) (frd) and the criteria's verdict."""
    import control

    gm, pm, sm, wpc, wgc, wms = control.stability_margins(control.frd(L, w), returnall=True)
    gm, pm, wpc, wgc = (np.atleast_1d(np.asarray(x, float)) for x in (gm, pm, wpc, wgc))
    keep = wpc > 1.01 * w[0]
    crossings = [
        {"frequency_hz": float(f / 2 / np.pi), "gain_margin_db": float(20 * np.log10(g))}
        for g, f in zip(gm[keep], wpc[keep], strict=True)
        if np.isfinite(g) and g > 0
    ]
    pcross = [
        {"frequency_hz": float(f / 2 / np.pi), "phase_margin_deg": float(p)}
        for p, f in zip(pm, wgc, strict=True)
        if np.isfinite(p)
    ]
    up = [c for c in crossings if c["gain_margin_db"] > 0]
    gm_db = min((c["gain_margin_db"] for c in up), default=float("inf"))
    ok = True
    for c in up:
        req = _band(c["frequency_hz"], first_elastic_hz)["gain_margin_db"]
        c["required_db"] = req
        ok &= c["gain_margin_db"] >= req
    for c in pcross:
        c["phase_margin_deg"] = abs(c["phase_margin_deg"])  # distance of the phase from -180 deg
        req = _band(c["frequency_hz"], first_elastic_hz)["phase_margin_deg"]
        c["required_deg"] = req
        ok &= c["phase_margin_deg"] >= req
    pm_deg = min((c["phase_margin_deg"] for c in pcross if c["frequency_hz"] >= 0.06), default=float("inf"))
    return {
        "gain_margin_db": gm_db,
        "phase_margin_deg": pm_deg,
        "phase_margin_below_0.06hz_deg": min(
            (c["phase_margin_deg"] for c in pcross if c["frequency_hz"] < 0.06), default=float("inf")
        ),
        "stability_margin": float(np.min(np.abs(1 + L))),
        "phase_crossovers": crossings,
        "gain_crossovers": pcross,
        "meets_criteria": bool(ok),
    }


def _loop_ss(plant: Plant, fw, bk, dt_s: float):
    """The broken loop as python-control state space.

    -bk * P * [fw; fw_dot] (fw_dot exact when fw is strictly
    proper, else through s / (1 + s dt/2), the coupler's backward difference).
    """
    import control

    p = plant.state_space()
    if np.allclose(fw.D, 0):
        fwd = control.ss(fw.A, fw.B, np.vstack([fw.C, fw.C @ fw.A]), np.vstack([fw.D, fw.C @ fw.B]))
    else:
        der = control.ss(control.tf([1.0, 0.0], [dt_s / 2, 1.0]))
        fwd = control.append(control.ss(fw), control.ss(fw) * der)
        fwd = control.ss(fwd.A, fwd.B @ np.ones((2, 1)), fwd.C, fwd.D @ np.ones((2, 1)))
    return -1.0 * (bk * p * fwd)


def _unstable(lss, k: float) -> tuple[bool, np.ndarray]:
    a, b, c, d = (np.asarray(x, float) for x in (lss.A, lss.B, lss.C, lss.D))
    m = 1.0 + k * d[0, 0]
    acl = a - k * b @ c / m
    roots = np.linalg.eigvals(acl)
    return bool(np.max(roots.real) > 0.0), roots


def critical_gain(lss, k_max: float = 100.0) -> tuple[float, complex | None]:
    """The critical gain factor and the root that crosses.

    Parameters
    ----------
    lss : control.StateSpace
        The broken loop L (SISO, negative-feedback convention).
    k_max : float
        Largest factor searched.

    Returns
    -------
    factor : float
        Smallest k (0 < k <= k_max) at which ``feedback(k L)`` has a root with positive real
        part (bisection on a log grid); inf if none up to k_max.
    root : complex or None
        The crossing root there.
    """
    grid = np.geomspace(0.01, k_max, 400)
    prev = grid[0]
    if _unstable(lss, prev)[0]:
        return 0.0, None
    for k in grid[1:]:
        if _unstable(lss, k)[0]:
            lo, hi = prev, k
            for _ in range(60):
                mid = np.sqrt(lo * hi)
                lo, hi = (lo, mid) if _unstable(lss, mid)[0] else (mid, hi)
            _, r = _unstable(lss, hi)
            z = r[np.argmax(r.real)]
            return float(hi), complex(z)
        prev = k
    return float("inf"), None


def _mode_of(plant: Plant, z: complex) -> str:
    """The plant mode that the root ``z`` comes from.

    Among the plant's roots within 25 % of
    |z|, the one with the largest loop residue |c v_j| |u_j^H b| / |lambda_j - z| (a mode the
    loop neither moves nor sees is not it), named by the elastic displacement state dominating
    its eigenvector; 'rigid-body' below 0.5 Hz or without elastic states.
    """
    import scipy.linalg

    lam, vl, vr = scipy.linalg.eig(plant.A, left=True, right=True)
    if not plant.elastic or abs(z.imag) < 2 * np.pi * 0.5:
        return "rigid-body"
    b = plant.b[:, 0] + z * plant.b[:, 1] + z**2 * plant.b[:, 2]
    near = np.flatnonzero(np.abs(np.abs(lam) - abs(z)) < 0.25 * abs(z))
    if near.size == 0:
        return "rigid-body"
    score = [
        abs(plant.c @ vr[:, j])
        * abs(vl[:, j].conj() @ b)
        / abs(vl[:, j].conj() @ vr[:, j])
        / (abs(lam[j] - z) + 1e-9)
        for j in near
    ]
    v = vr[:, near[int(np.argmax(score))]]
    return max(plant.elastic, key=lambda lab: abs(v[plant.elastic[lab]]))


def short_period(plant: Plant, lss, k: float) -> complex | None:
    """The closed-loop short-period root at gain factor ``k``.

    The plant's open-loop root between
    0.5 and 10 rad/s whose eigenvector is most pitch rate (q), followed root by root along the
    gain from 0 to ``k``.

    Parameters
    ----------
    plant : Plant
        The open-loop plant (its state labels hold ``q``).
    lss : control.StateSpace
        The broken loop.
    k : float
        Gain factor.

    Returns
    -------
    complex or None
        The root (1/s), None without an open-loop short period.
    """
    lam, vec = np.linalg.eig(plant.A)
    iq = plant.labels.index("q")
    cand = [j for j in range(lam.size) if 0.5 < lam[j].imag < 10.0]
    if not cand:
        return None
    z = lam[max(cand, key=lambda j: abs(vec[iq, j]) / np.linalg.norm(vec[:, j]))]
    for g in np.geomspace(1e-6, k, 200):
        roots = _unstable(lss, g)[1]
        z = roots[np.argmin(np.abs(roots - z))]
    return complex(z)


def analyse_loop(
    sim: FlexibleSimulation,
    loop: str,
    omega: np.ndarray | None = None,
    factors: np.ndarray | None = None,
) -> LoopAnalysis:
    """The loop ``loop`` at the trim point (module note).

    Parameters
    ----------
    sim : FlexibleSimulation
        Trimmed, built with ``loops=[loop]``, ``open_loops=[loop]``.
    loop : str
        The loop's name.
    omega : numpy.ndarray, optional
        Frequencies (rad/s) of the response (default 0.005 to 25 Hz, 3000 points).
    factors : numpy.ndarray, optional
        Gain factors of the roots-against-gain table (default 0.1 to 10).

    Returns
    -------
    LoopAnalysis
    """
    if loop not in sim.open_loops:
        raise ValueError(f"build the simulation with open_loops=[{loop!r}]")
    f = sim.link.fdm
    root = ET.parse(sim.aircraft.xml_path).getroot()
    comps = components(root, lambda p: f[p], skip_systems=[SENSOR_SYSTEM])
    ret = sim.loop_returns[loop]
    inject = f"{LOOP_ROOT}/{loop}/inject"
    # the sensor feeding the loop and the surface it drives
    sensors = {s.prop: s for s in sim.sensors}
    fb_inputs = [p for c in comps for _, p in c.inputs if p in sensors]
    surfaces = {c.prop for c in sim.config.controls.values()}
    found = []
    for sp in dict.fromkeys(fb_inputs):
        try:
            bk = path_system(comps, [sp], [ret])
            found.append((sensors[sp], bk))
        except Exception:
            continue
    if len(found) != 1:
        raise ValueError(f"loop {loop!r}: {len(found)} sensors feed its break (one expected)")
    sensor, bk = found[0]
    if sensor.lag_per_s is not None:
        import control

        bk = bk * control.ss(control.tf([sensor.lag_per_s], [1.0, sensor.lag_per_s]))
    fw, surface = None, None
    for sp in sorted(surfaces):
        try:
            sys_ = path_system(comps, [inject], [sp])
        except Exception:
            continue
        if np.any(np.abs(sys_.D) > 0) or sys_.nstates:
            fw, surface = sys_, sp
            break
    if fw is None:
        raise ValueError(f"loop {loop!r}: its break drives none of the [controls] surfaces")
    w = np.geomspace(2 * np.pi * 0.005, 2 * np.pi * 25.0, 3000) if omega is None else np.asarray(omega)
    s = 1j * w
    fwr, bkr = fw(s).reshape(-1), bk(s).reshape(-1)
    first_el = float(min(sim.model.in_vacuo_frequencies()[sim.model.elastic_indices]) / 2 / np.pi)
    dt = sim.link.dt_s
    out_resp, out_m, out_roots = {}, {}, {}
    factors = np.geomspace(0.1, 10.0, 41) if factors is None else np.asarray(factors)
    for kind in ("flexible", "rigid"):
        plant = coupled_plant(sim, surface, sensor, rigid=kind == "rigid")
        L = -bkr * plant.response(s) * fwr
        out_resp[kind] = L
        m = _margins(L, w, first_el)
        lss = _loop_ss(plant, fw, bk, dt)
        kc, z = critical_gain(lss)
        m["critical_gain_factor"] = kc
        m["critical_frequency_hz"] = None if z is None else float(abs(z.imag) / 2 / np.pi)
        m["critical_mode"] = None if z is None else _mode_of(plant, z)
        m["nominal_stable"] = not _unstable(lss, 1.0)[0]
        # the gain margin is the critical factor's (negative when the nominal loop is unstable):
        # the frequency-response crossings alone miss the side the instability comes from when
        # the loop is improper (a static forward path); docs/ase.md
        m["frequency_response_gain_margin_db"] = m["gain_margin_db"]
        m["gain_margin_db"] = (
            float(20 * np.log10(kc)) if 0 < kc < np.inf else (float("inf") if kc else -np.inf)
        )
        if z is not None:
            need = _band(m["critical_frequency_hz"], first_el)["gain_margin_db"]
            m["meets_criteria"] = bool(m["meets_criteria"] and m["gain_margin_db"] >= need)
        m["meets_criteria"] = bool(m["meets_criteria"] and m["nominal_stable"])
        sp = short_period(plant, lss, 1.0)
        sp0 = short_period(plant, lss, 1e-6)
        m["short_period_damping_ratio"] = None if sp is None else float(-sp.real / abs(sp))
        m["short_period_damping_ratio_open"] = None if sp0 is None else float(-sp0.real / abs(sp0))
        out_m[kind] = m
        out_roots[kind] = (factors, [_unstable(lss, k)[1] for k in factors])
    tr = sim.trim_result
    trim = {
        "altitude_ft": tr.altitude_ft,
        "mach": tr.mach,
        "kcas": tr.kcas,
        "surface": surface,
        "sensor": sensor.name,
        "first_elastic_hz": first_el,
    }
    notes = [
        "other loops closed through their rigid-body sensor values only (JSBSim's A8)",
        "FCS: continuous-time models of JSBSim's components (JSBSim runs their Tustin form at the "
        "frame rate)",
    ]
    return LoopAnalysis(loop, trim, w, out_resp, out_m, out_roots, notes=notes)


def plot_loop(result: LoopAnalysis, path) -> None:
    """Nichols chart and Bode plot of a loop, written to a PNG.

    Nichols chart (with the MIL-F-9490D exclusion boxes around -180 deg, 0 dB) and Bode plot
    of the broken loop, flexible and rigid, written to ``path`` (PNG).

    Parameters
    ----------
    result : LoopAnalysis
        From :func:`analyse_loop`.
    path : str or Path
        The PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    fig, (ax_n, ax_m, ax_p) = plt.subplots(1, 3, figsize=(15, 5))
    hz = result.omega / 2 / np.pi
    for kind, style in (("flexible", "-"), ("rigid", "--")):
        L = result.response[kind]
        mag = 20 * np.log10(np.abs(L))
        ph = np.degrees(np.unwrap(np.angle(L)))
        ax_n.plot(ph, mag, style, label=kind)
        ax_m.semilogx(hz, mag, style, label=kind)
        ax_p.semilogx(hz, ph, style, label=kind)
    lo, hi = ax_n.get_xlim()
    for c in range(int(np.floor((lo + 180) / 360)) - 1, int(np.ceil((hi + 180) / 360)) + 1):
        centre = -180 + 360 * c
        for req, col in ((MIL_F_9490D[1], "tab:red"), (MIL_F_9490D[0], "tab:orange")):
            g, p = req["gain_margin_db"], req["phase_margin_deg"]
            ax_n.add_patch(Rectangle((centre - p, -g), 2 * p, 2 * g, alpha=0.15, color=col))
    ax_n.set_xlim(lo, hi)
    ax_n.set_xlabel("phase of L (deg)")
    ax_n.set_ylabel("|L| (dB)")
    ax_n.set_title(f"Nichols: {result.loop} (boxes: 6 dB/45 deg, 8 dB/60 deg)")
    ax_m.set_ylabel("|L| (dB)")
    ax_p.set_ylabel("phase (deg)")
    for ax in (ax_m, ax_p):
        ax.set_xlabel("frequency (Hz)")
        ax.grid(True, which="both", alpha=0.3)
    ax_m.axhline(0, color="k", lw=0.5)
    ax_n.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
