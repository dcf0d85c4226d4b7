"""The ROM follows the flight: rebuilt on Mach and dynamic pressure during a run, off the frame path.

The ROM of :class:`~.coupling.simulation.FlexibleSimulation` is built at the trim point. A piloted or
scripted flight changes speed and height, and with them Mach and dynamic pressure, so the
elastic roots of the trim would be kept where they no longer hold. :class:`RomSchedule`
watches JSBSim's Mach and dynamic pressure. When they have moved by half the tolerance
(default 0.01 in Mach, 2 % in qbar) from the condition the ROM in use was built for, it builds
the ROM of the condition predicted a few frames ahead in a worker thread
(:func:`scheduled_rom`: the Mach table's GAFs blended in Mach, :func:`~.aircraft.config.model_at_mach`,
then the p-transform, so its roots are the p-k roots of that condition) and switches to it at
a fixed frame. The switch frame depends on the simulated state only, never on how long the
build took, so runs are reproducible. In real time (``ScheduleSettings.block`` False) a build
not done by then defers the switch instead of stalling the frame.

The switch (docs/method.md §7-8, the coupler's variables) carries the state in physical
coordinates: the elastic states x_D are modal displacements and rates, the p-transform's
physical coordinates (docs/method.md §6), and z_R and the input history are the same
readings about the same trim point. What is kept of x_D (``ScheduleSettings.carry``):

- ``'deviation'`` (default): its deviation from the quasi-static equilibrium
  ``x_qs = -A_DD^-1 (A_DR z_R + B_DS s)`` (docs/method.md §7), i.e. x_D moves by
  ``x_qs(new ROM) - x_qs(old ROM)`` at the same z_R and inputs, the change of the elastic
  equilibrium that the change of condition itself gives. The dynamic part is kept, nothing
  rings;
- ``'state'``: x_D itself. Exact when the ROM is rebuilt every frame (the time-varying
  system), but a switch after a finite change of condition then leaves x_D at the old
  equilibrium and the elastic modes ring about the new one (measured in docs/realtime.md).

Then the coupler's eta is recomputed for the new model from ``x_D = eta + E1 s + E2 s_dot``.
Rebuilds were chosen over a grid computed before the run by measurement (docs/realtime.md):
a grid that keeps the tolerance needs a node every 0.02 in Mach and every 4 % in qbar over an
envelope known only as it is flown.

The Mach table's ends: beyond them the end model is used and the run warns once.
"""

from __future__ import annotations

import concurrent.futures
from dataclasses import dataclass, field

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import AircraftConfig, model_at_mach


class ScheduleError(RuntimeError):
    """A scheduled ROM that cannot take over the frame (a different coupler structure)."""


@dataclass(frozen=True)
class FlightCondition:
    """Where a ROM is built.

    Mach, dynamic pressure (psf), density and true airspeed in the model's units
    (US: slug/ft^3, ft/s).
    """

    mach: float
    qbar_psf: float
    density: float
    velocity: float


@dataclass(frozen=True)
class ScheduleSettings:
    """How closely the ROM follows the flight.

    ``mach_tol`` and ``qbar_tol`` (relative): the largest distance allowed between the
    current condition and the ROM's; a build starts when the distance passes ``trigger`` times
    them, at the frames checked (every ``check_every``), for the condition predicted
    ``latency_frames`` ahead (linear in the last two checks), and takes over at that frame.
    ``threaded``: build in a worker thread (else at the switch frame itself).
    ``ScheduleSettings(trigger=0, check_every=1, latency_frames=0, threaded=False)`` rebuilds
    at every frame (the offline reference of ``scripts/schedule_dive.py``). ``carry``: what
    a switch keeps of the elastic states (:data:`CARRY`). ``block``: a build not finished at
    its switch frame is waited for (reproducible runs); False (real time): the switch is
    deferred to the first frame after the build is done (counted in ``RomSchedule.deferred``).
    """

    mach_tol: float = 0.01
    qbar_tol: float = 0.02
    trigger: float = 0.5
    check_every: int = 4
    latency_frames: int = 24
    threaded: bool = True
    carry: str = "deviation"
    block: bool = True

    def __post_init__(self) -> None:
        if self.carry not in CARRY:
            raise ValueError(f"carry must be one of {CARRY}, not {self.carry!r}")


CARRY = ("deviation", "state")
"""What a switch keeps of the elastic states x_D (module note): 'deviation', their deviation
from the quasi-static equilibrium of the ROM (the default), or 'state', x_D itself."""


@dataclass
class Switch:
    """One switch of the ROM in use.

    Frame, time (s), the condition left and the one taken, and the wrench (JSBSim body axes,
    lbf, lbf ft) computed for the same readings with the old and with the new model.
    """

    frame: int
    time_s: float
    old: FlightCondition
    new: FlightCondition
    wrench_old: np.ndarray
    wrench_new: np.ndarray


def scheduled_rom(
    config: AircraftConfig,
    cond: FlightCondition,
    mach_policy: str = "interpolate",
    gust_forces: bool = False,
    static_correction: bool = True,
):
    """The p-transform body-axis ROM at ``cond``.

    The GAFs are blended in Mach (:func:`~.aircraft.config.model_at_mach`), so the ROM's roots are
    the p-k roots of that condition (docs/method.md §4-6).

    Parameters
    ----------
    config : AircraftConfig
        The aircraft folder (its Mach table).
    cond : FlightCondition
        Mach, density and velocity (model units) of the build.
    mach_policy : str
        'interpolate' (blend the two neighbours) or 'nearest'.
    gust_forces : bool
        The ROM of the blend's fine table with unit generalized-force gust inputs (the coupled
        loop's force path, :func:`~aeroelastic_jsbsim.gusts.response.force_input_model`), as
        :func:`~aeroelastic_jsbsim.aircraft.config.rom_at` builds it at the trim point.
    static_correction : bool
        The p-transform's 0 Hz correction (docs/method.md §10).

    Returns
    -------
    (ReducedOrderModel, ModalModel, str)
        The ROM, the (blended) modal model and a note.

    Examples
    --------
    >>> from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    >>> cfg = load_aircraft_dir("aircraft/flex737")  # doctest: +SKIP
    >>> rom, _, note = scheduled_rom(cfg, FlightCondition(0.55, 166.0, 1.07e-3, 561.0))  # doctest: +SKIP
    """
    from aeroelastic_jsbsim.method.methods import build_by_method

    model, note = model_at_mach(config, cond.mach, mach_policy)
    rom_model = model
    if gust_forces:
        from aeroelastic_jsbsim.gusts.response import force_input_model

        rom_model = force_input_model(model)
    rom, _ = build_by_method(
        rom_model, cond.density, cond.velocity, "ptransform", axes="body", static_correction=static_correction
    )
    return rom, model, note


@dataclass
class RomSchedule:
    """The schedule of one coupled simulation (module note).

    Made by the simulation's ``attach``; its frame calls :meth:`on_frame` at
    ``next_frame``.

    Attributes
    ----------
    current : FlightCondition
        The condition the ROM in use was built for.
    switches : list of Switch
    builds : int
        ROMs built after the first.
    max_mach_error, max_qbar_error : float
        The largest |Mach - ROM Mach| and |qbar / ROM qbar - 1| seen at the checked frames.
    deferred, max_deferral : int
        Switches deferred because their build was not done (``block=False``), and the largest
        deferral in frames.
    """

    sim: object
    settings: ScheduleSettings
    current: FlightCondition
    switches: list[Switch] = field(default_factory=list)
    builds: int = 0
    max_mach_error: float = 0.0
    max_qbar_error: float = 0.0
    next_frame: int = 0
    deferred: int = 0
    max_deferral: int = 0
    _pending: tuple | None = None
    _last: tuple | None = None
    _warned: bool = False
    _pool: concurrent.futures.ThreadPoolExecutor | None = None

    def __post_init__(self) -> None:
        link = self.sim.link
        self._nodes = [
            link.node(p).get_double_value
            for p in ("velocities/mach", "aero/qbar-psf", "atmosphere/rho-slugs_ft3", "velocities/vt-fps")
        ]
        self._lv = units.velocity_scale_to_model(self.sim.config.units)
        self._rho_scale = units.KGM3_PER_SLUGFT3 if self.sim.config.units == "SI" else 1.0
        machs = [m for m, _ in self.sim.config.models]
        self._table = (min(machs), max(machs))
        self.next_frame = self.sim.frame_count + 1

    def condition(self) -> FlightCondition:
        """JSBSim's current condition.

        Returns
        -------
        FlightCondition
        """
        m, q, rho, vt = (g() for g in self._nodes)
        return FlightCondition(m, q, rho * self._rho_scale, vt * self._lv)

    def distance(self, cond: FlightCondition) -> tuple[float, float]:
        """How far ``cond`` is from the ROM's condition.

        Parameters
        ----------
        cond : FlightCondition

        Returns
        -------
        (float, float)
            |Mach - ROM Mach| and |qbar / ROM qbar - 1|.
        """
        c = self.current
        return abs(cond.mach - c.mach), abs(cond.qbar_psf / c.qbar_psf - 1.0)

    def on_frame(self, frame: int) -> None:
        """Switch to a ROM due now, check the condition, start a build when it has moved.

        Called at a due frame, after JSBSim's ``run()`` and before the coupler's product.

        Parameters
        ----------
        frame : int
            The simulation's frame count.
        """
        s = self.settings
        if self._pending is not None and frame >= self._pending[0]:
            due, cond, job = self._pending
            if job is not None and not s.block and not job.done():
                if frame == due:
                    self.deferred += 1
                self.next_frame = frame + 1
                return
            self._pending = None
            self.max_deferral = max(self.max_deferral, frame - due)
            built = job.result() if job is not None else self._build(cond)
            self._switch(frame, cond, *built)
        gm, gq, grho, gvt = self._nodes  # the checked frame's fast path: two reads, no objects
        m, q = gm(), gq()
        c = self.current
        dm, dq = abs(m - c.mach), abs(q / c.qbar_psf - 1.0)
        if dm > self.max_mach_error:
            self.max_mach_error = dm
        if dq > self.max_qbar_error:
            self.max_qbar_error = dq
        lo, hi = self._table
        if not self._warned and not lo - 1e-3 <= m <= hi + 1e-3:
            self._warned = True
            self.sim.warnings.append(
                f"Mach {m:.3f} at t = {self.sim.time_s:.2f} s is outside the model table "
                f"(Mach {lo:g} to {hi:g}): the ROM uses the end model from there"
            )
        now = (frame, m, q, grho(), gvt())
        if self._pending is None and (dm > s.trigger * s.mach_tol or dq > s.trigger * s.qbar_tol):
            target = self._predict(now)
            due = frame + s.latency_frames
            if s.latency_frames == 0:
                self._switch(frame, target, *self._build(target))
            else:
                if s.threaded and self._pool is None:
                    self._pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="rom-schedule")
                job = self._pool.submit(self._build, target) if s.threaded else None
                self._pending = (due, target, job)
        self._last = now
        nxt = frame + max(1, s.check_every)
        if self._pending is not None:
            nxt = min(nxt, self._pending[0])
        self.next_frame = nxt

    def _predict(self, now: tuple) -> FlightCondition:
        """The condition ``latency_frames`` ahead, linear in the last two checks.

        ``now`` and the last check are JSBSim's readings (frame, Mach, qbar psf, rho
        slug/ft^3, vt ft/s).
        """
        n = self.settings.latency_frames
        frame, m, q, rho, vt = now
        if self._last is not None and n > 0 and self._last[0] < frame:
            k = n / (frame - self._last[0])
            m, q, rho, vt = (b + k * (b - a) for a, b in zip(self._last[1:], now[1:], strict=True))
        return FlightCondition(m, q, rho * self._rho_scale, vt * self._lv)

    def _build(self, cond: FlightCondition):
        sim = self.sim
        rom, model, note = scheduled_rom(
            sim.config,
            cond,
            sim.mach_policy,
            gust_forces=sim.gust_forces,
            static_correction=sim.static_correction,
        )
        increments, fc = sim._coupler_for(rom, model)
        return rom, model, note, increments, fc, sim._published_map(fc, rom, model, increments)

    def _switch(self, frame, cond, rom, model, note, increments, fc, p_new) -> None:
        """The new model takes the frame (module note).

        F and P are overwritten in place (the frame's bound product sees them) and eta is
        recomputed so that x_D is kept.
        """
        sim = self.sim
        sim._settle_record()  # frames recorded for a log: evaluated with the map replaced here
        old = sim.coupler
        order, lo, hi, fed_raw = sim._layout
        na, n_dead = old.n_aug, sim._n_dead
        if fc.n_aug != na or fc.n_vec != old.n_vec or not np.array_equal(fc.live_raw, old.live_raw):
            raise ScheduleError(
                f"the ROM at Mach {cond.mach:.3f}, qbar {cond.qbar_psf:.1f} psf has another structure"
            )
        # rows as the frame's product has them (the dead history rows left out), columns: the
        # product's x[lo:hi] and the fed readings' (their part is precomputed per chunk)
        rows = np.concatenate([order[n_dead:na], np.arange(na, fc.n_out)])
        f_rows = fc.F[rows]
        known = np.asarray([fc.raw_offset + j for j in fed_raw], int)
        outside = np.ones(order.size, bool)
        outside[lo:hi] = False
        outside[np.isin(order, known)] = False
        if np.any(f_rows[:, order[outside]]):
            raise ScheduleError(f"the ROM at Mach {cond.mach:.3f} uses columns the frame does not multiply")
        x, pos = sim._x, sim._pos
        w_old = sim._F[na - n_dead :] @ x[lo:hi]
        nd, ns = old.n_elastic, len(old.channels)
        o_s = nd + len(old.rigid_names)
        vec = x[pos]
        s1, s2 = vec[o_s : o_s + ns], vec[o_s + ns : o_s + 2 * ns]
        sd = (s1 - s2) / sim.link.dt_s
        d_old, d_new = old.discretisation, fc.discretisation
        eta = vec[:nd] + (d_old.E1 - d_new.E1) @ s1 + (d_old.E2 - d_new.E2) @ sd
        if self.settings.carry == "deviation":
            z = vec[nd:o_s]
            eta += _quasi_static(increments, old.channels, z, s1) - _quasi_static(
                sim.increments, old.channels, z, s1
            )
        x[pos[:nd]] = eta
        sim._F[:] = f_rows[:, order[lo:hi]]
        sim._F_fed_T[:] = f_rows[:, known].T
        sim._feed_zero = None  # the no-gust chunk is made again with the new map
        if sim._feed_out is not None:
            sim._feed_out = sim._feed_rows @ sim._F_fed_T
        sim._P[:] = p_new[:, order]
        w_new = sim._F[na - n_dead :] @ x[lo:hi]
        sim.coupler, sim.increments, sim.rom, sim.model = fc, increments, rom, model
        self.switches.append(Switch(frame, sim.time_s, self.current, cond, w_old, w_new))
        self.current = cond
        self.builds += 1

    def summary(self) -> str:
        """One line: switches, largest distances from the condition at the checked frames.

        Returns
        -------
        str
        """
        return (
            f"ROM schedule: {len(self.switches)} switches, the ROM in use at most {self.max_mach_error:.4f} "
            f"in Mach and {100 * self.max_qbar_error:.2f} % in qbar from the flight (checked every "
            f"{self.settings.check_every} frames)"
            + (
                f"; {self.deferred} switches deferred (build not done), by at most {self.max_deferral} frames"
                if self.deferred
                else ""
            )
        )

    def close(self) -> None:
        """Stop the worker thread (a pending build is dropped)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


def _quasi_static(inc, channels, z_r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The elastic states' quasi-static equilibrium at ``z_r`` and the channel signals ``s``.

    :meth:`increments.Increments.quasi_static_elastic` in the coupler's variables.
    """
    full = np.zeros(inc.B.shape[1])
    for k, ch in enumerate(channels):
        if ch.col is not None:
            full[ch.col] = s[k]
    return inc.quasi_static_elastic(inc.A, inc.B, z_r, full[inc.s_idx])
