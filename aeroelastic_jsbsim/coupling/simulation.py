"""The flexible aircraft in JSBSim.

Trim, attach (ROM at the trim point), frame loop, publishing, divergence.

``docs/method.md §7-9`` (the paper's Eq. 1-2). JSBSim trims first (the rigid aircraft: the
increments vanish at trim, ``docs/method.md §7``), then the ROM is built at the trim point
(:func:`~.rom_at`) and the coupler attached (:class:`~.Coupler`).

Frame loop: one matrix product of :class:`~.Coupler` per frame, bound property reads
and writes. Published properties (JSBSim units and axes):
``aeroelastic/<mode>`` (elastic coordinates, model units: ft per the model's mode scaling),
``aeroelastic/<station>/accel-{x,y,z}-ft_sec2`` (specific force at the station, JSBSim body
axes x fwd, y right, z down: rigid part F_total/m + w_dot x r + w x (w x r) from JSBSim,
plus the elastic part Phi_s eps_ddot from the ROM) and ``aeroelastic/<station>/nz-g``
(= -accel_z / g0: 0.995 in level flight at 20,000 ft, README "CSV columns").
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import AircraftConfig, AircraftConfigError, rom_at
from aeroelastic_jsbsim.aircraft.mass_check import check_mass
from aeroelastic_jsbsim.coupling.coupler import Coupler, TrimPoint, input_channels, input_columns
from aeroelastic_jsbsim.coupling.disturbances import InputSignal
from aeroelastic_jsbsim.coupling.schedule import FlightCondition, RomSchedule, ScheduleSettings, scheduled_rom
from aeroelastic_jsbsim.gusts.feed import FEED_PREFIX, GustFeed, GustFeedError, InputHistory, feed_names
from aeroelastic_jsbsim.gusts.fields import OneMinusCosineField, field_extent_ft
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import build_augmented_aircraft, surface_command_gains
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimInputError, JSBSimLink, JSBSimLinkError, TrimResult

FEED_FFT_PAD_S = 2.0
"""Zeros appended (s) to a fed gust's record before the FFT of its generalized forces
(:meth:`~.FlexibleSimulation.set_gust_field`, :func:`~aeroelastic_jsbsim.gusts.response.fft_length`):
the zone kernel's wrap-around. flex737, the CS-25 sweep at 25,000 ft, Mach 0.7 (H 30-350 ft up
and down, records of 2.7-3.6 s at a quarter frame): 2 s (4096 lines) against 10 s (8192)
changes the fed forces by at most 6.5e-7 (s), 7.5e-5 (s_dot) and 5.1e-4 (s_ddot) of their
largest values, the logged histories by at most 2.1e-6 of each column's largest value (tail-tip
acceleration, H 350 ft) and their peaks by 1.4e-7, and makes the precompute 2 to 2.4 times
cheaper (docs/campaigns.md)."""

_FEED_CHUNK_FRAMES = 240
"""Frames of fed gust readings computed at a time (:meth:`~.FlexibleSimulation.set_gust_field`)."""


class SimulationDiverged(JSBSimInputError):
    """NaN or an elastic response beyond the bound during a run: the case given diverges.

    E.g. above its flutter speed: an answer about the input, not a bug.
    """


def published_names(
    config: AircraftConfig, elastic_labels: Sequence[str], monitor_names: Sequence[str] = ()
) -> list[str]:
    """Names under ``aeroelastic/`` this package publishes for an aircraft.

    Parameters
    ----------
    config : AircraftConfig
        The aircraft (its stations).
    elastic_labels : sequence of str
        The elastic modes published (``aeroelastic/<mode>``).
    monitor_names : sequence of str
        Monitor stations whose section loads are published
        (``loads/<monitor>/{shear-lbf,bending-lbft,torque-lbft}``).

    Returns
    -------
    list of str
        The names, below ``aeroelastic/``: modes, ``<station>/accel-{x,y,z}-ft_sec2``,
        ``<station>/nz-g``, then the loads.
    """
    from aeroelastic_jsbsim.coupling.loop_loads import LOAD_PROPERTY_SUFFIX

    out = list(elastic_labels)
    for s in config.stations_in:
        out += [f"{s}/accel-{k}-ft_sec2" for k in "xyz"] + [f"{s}/nz-g"]
    out += [f"loads/{m}/{c}" for m in monitor_names for c in LOAD_PROPERTY_SUFFIX]
    return out


class FlexibleSimulation:
    """JSBSim plus the ROM's dynamic increments (``docs/method.md §8``, the paper's Eq. 1-2).

    Parameters
    ----------
    config : AircraftConfig
        The aircraft folder (:func:`~.load_aircraft_dir`).
    rigid : bool
        JSBSim alone (no increments, no elastic states), with the rigid station accelerations
        still published, for side-by-side runs.
    dt_s : float
        Frame time, s (default 1/120).
    output_dir : path, optional
        JSBSim's output folder (default the current one).
    publish_every : int
        Frames between updates of the ``aeroelastic/`` properties (0: never, the fastest loop).
    mach_policy : str
        'interpolate' or 'nearest' (:func:`~.rom_at`).
    divergence_bound : float
        Largest |elastic displacement| (model units) before :class:`SimulationDiverged`.
    evaluate_every : int
        Frames between evaluations of the published vector (logs, divergence check).
    script : path, optional
        A JSBSim script to load instead of the bare aircraft.
    allow_mass_mismatch : bool
        Run even when the model's rigid-body mass, CG or inertia differ from JSBSim's at the
        trim beyond 2 % (:func:`~.mass_check.check_mass`); the mismatch is then a warning.
    Gusts: every gust is a field fed from Python (:meth:`set_gust_field`,
    :mod:`~aeroelastic_jsbsim.gusts.feed`): JSBSim's rigid aircraft meets it at its
    aerodynamic reference point through ``atmosphere/gust-{north,east,down}-fps`` (JSBSim's
    own turbulence is switched off at :meth:`attach`) and the ROM takes it on the force path
    of the model's gust zones (docs/method.md §11): its gust inputs are the generalized forces
    of every mode, precomputed from the field by FFT with the zone GAFs and their exact delays;
    their static residualization is removed from the rigid rows like any static input
    (docs/method.md §7), so that JSBSim's own gust response is not counted twice. A model
    without gust zones takes no gust; the zones are vertical, so is the gust.
    aero : str
        The aerodynamic model: 'ptransform' (default), 'roger' or 'minimum-state'
        (:func:`~.rom_at`; an RFA's lag states are dynamic states of the increments,
        docs/method.md §7, §13).
    n_lags : int, optional
        Lag roots of an RFA model (its default when None).
    loads : bool
        Section loads at the model's monitor stations (:mod:`~.loop_loads`: 1 g trim loads plus
        increments), published as ``aeroelastic/loads/<monitor>/{shear-lbf,bending-lbft,
        torque-lbft}`` and in :attr:`loads` (needs monitors, stations and a US model).
    loads_rigid_inertia : str
        The loads' inertia of the rigid motion (:func:`~.loop_load_map`): 'rom'
        (default, the ROM's rigid accelerations) or 'jsbsim' (JSBSim's); rigid runs: JSBSim's.
    static_correction : bool
        The p-transform ROM with the 0 Hz correction (default, docs/method.md §10: its filter
        states are dynamic states of the increments and the published elastic displacements
        and loads carry its Delta x); False: the paper's pure form. No effect on an RFA.
    rom_schedule : bool or ScheduleSettings
        The ROM follows the flight's Mach and dynamic pressure (default; :mod:`~.coupling.schedule`,
        its settings, or False: the ROM of the trim point all run long). Flexible
        p-transform runs only (RFA models keep the ROM of the trim); a gust's generalized
        forces stay those of the attach point's Mach.
    keep_network_outputs : bool
        Keep the JSBSim aircraft's own network outputs (the run-time patch strips them by
        default, :func:`~.aircraft_xml.augment_aircraft_tree`).

    Examples
    --------
    >>> from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    >>> sim = FlexibleSimulation(load_aircraft_dir("aircraft/flex737"))  # doctest: +SKIP
    >>> sim.trim(altitude_ft=20000, mach=0.65)  # JSBSim trims, ROM built, coupler on  # doctest: +SKIP
    >>> while sim.time_s < 10:  # doctest: +SKIP
    ...     sim.step()
    """

    def __init__(
        self,
        config: AircraftConfig,
        rigid: bool = False,
        dt_s: float = units.SEC_PER_FRAME_120HZ,
        output_dir: str | os.PathLike | None = None,
        publish_every: int = 1,
        mach_policy: str = "interpolate",
        divergence_bound: float = 50.0,
        evaluate_every: int = 60,
        script: str | os.PathLike | None = None,
        allow_mass_mismatch: bool = False,
        aero: str = "ptransform",
        n_lags: int | None = None,
        loads: bool = False,
        loads_rigid_inertia: str = "rom",
        static_correction: bool = True,
        loops: Sequence[str] = (),
        loop_gains: dict[str, float] | None = None,
        open_loops: Sequence[str] = (),
        rom_schedule: bool | ScheduleSettings = True,
        keep_network_outputs: bool = False,
    ):
        from aeroelastic_jsbsim.method.methods import AERO_METHODS
        from aeroelastic_jsbsim.model.modal import load_model

        t_init = time.perf_counter()
        if aero not in AERO_METHODS:
            raise AircraftConfigError(f"aero model must be one of {AERO_METHODS}, not {aero!r}")
        self.aero = aero
        self.n_lags = n_lags
        self.static_correction = bool(static_correction)

        self.config = config
        self.rigid = rigid
        self.allow_mass_mismatch = bool(allow_mass_mismatch)
        self.feed: GustFeed | None = None
        self.mach_policy = mach_policy
        self.publish_every = int(publish_every)
        self.evaluate_every = int(evaluate_every)
        self.divergence_bound = float(divergence_bound)
        if rom_schedule is True:
            rom_schedule = ScheduleSettings()
        self.schedule_settings = rom_schedule or None
        self.schedule: RomSchedule | None = None
        m0 = load_model(config.models[0][1])
        self.elastic_labels = [m0.mode_labels[i] for i in m0.elastic_indices]
        self.gust_forces = m0.n_gust_zones > 0  # the force path of the zones (else: no gust)
        missing = [s for s in config.stations_in if s not in m0.station_names]
        if missing:
            raise AircraftConfigError(
                f"stations {missing} of the TOML are not in the model {config.models[0][1].name}"
            )
        self.loads_on = bool(loads)
        self.loads_rigid_inertia = loads_rigid_inertia
        if self.loads_on and not (m0.n_monitors and config.stations_in and m0.units == "US"):
            raise AircraftConfigError(
                f"section loads (--loads, loads=True) need monitor stations in the model (monitor_names; "
                f"{config.models[0][1].name} has {m0.n_monitors}), [stations] in the aircraft TOML "
                f"({len(config.stations_in)}) and US units (the model's: {m0.units})"
            )
        self.monitor_names = list(m0.monitor_names) if self.loads_on else []
        self.sensors, self.loops = _sensors_and_loops(config, m0, loops, loop_gains, open_loops)
        self.loop_gains = dict(loop_gains or {})
        self.open_loops = tuple(open_loops)
        self.loop_returns: dict[str, str] = {}

        def patch(root):
            from aeroelastic_jsbsim.jsbsim_io.fcs_patch import patch_fcs

            notes, returns = patch_fcs(
                root, self.sensors, config.stations_in, self.loops, self.loop_gains, self.open_loops
            )
            self.loop_returns.update(returns)
            return notes

        self.aircraft = build_augmented_aircraft(
            config.jsbsim_aircraft,
            published_properties=published_names(config, self.elastic_labels, self.monitor_names),
            fcs_patch=patch if (self.sensors or self.loops) else None,
            keep_network_outputs=keep_network_outputs,
            loading=config.loading,  # a mass case's tank contents and payload, before the trim
        )
        self.link = JSBSimLink(self.aircraft, dt_s, output_dir, load_model=script is None)
        if script is not None:
            self.link.load_script(script)
            if not self.link.fdm.run_ic():
                raise JSBSimInputError(f"JSBSim's run_ic failed for script {script}")
        for name, spec in config.controls.items():
            try:
                self.link.node(spec.prop)
            except JSBSimLinkError as exc:
                raise AircraftConfigError(f"control {name!r}: {exc}") from exc
        gains = surface_command_gains(self.aircraft.xml_path, [c.prop for c in config.controls.values()])
        self.command_gain = {k: gains.get(c.prop, 1.0) for k, c in config.controls.items()}
        self.coupled = False
        self.rom = None
        self.trim_result: TrimResult | None = None
        self.inputs: list[InputSignal] = []
        self._cmd_trim: dict[str, float] = {}
        self._frame = 0
        self.notes: list[str] = []
        self.warnings: list[str] = []  # limits reached: Mach outside the model table, saturation
        self.n_q = len(self.elastic_labels)
        self.published = np.zeros(self.n_q + 4 * len(config.stations_in))
        self._run = self.link.fdm.run
        self._rec_buf: np.ndarray | None = None  # record_frames: the frame vectors, one row a frame
        self._rec_t = np.empty(0)
        self._rec_n = 0
        self._rec_done: list[tuple[np.ndarray, np.ndarray]] = []
        # campaign cost breakdown (s): jsbsim_load_s (this constructor), trim_s, attach_s, rom_s
        self.setup_timings: dict[str, float] = {"jsbsim_load_s": time.perf_counter() - t_init}

    # -- trim ----------------------------------------------------------------------------
    def trim(
        self,
        altitude_ft: float = 20000.0,
        mach: float | None = None,
        kcas: float | None = None,
        bank_deg: float = 0.0,
        load_factor: float | None = None,
        mode: str | None = None,
    ) -> TrimResult:
        """Initial condition and JSBSim's trim, then :meth:`attach`.

        Parameters
        ----------
        altitude_ft : float
            Altitude above sea level (ft).
        mach : float, optional
            Mach number (Mach 0.65 when neither ``mach`` nor ``kcas`` is given).
        kcas : float, optional
            Calibrated airspeed (kt).
        bank_deg : float
            Bank angle of a steady coordinated turn (deg).
        load_factor : float, optional
            Pull-up trim at this load factor (g).
        mode : str, optional
            JSBSim's trim mode (default: 'level'; 'turn' when bank_deg != 0; 'pullup' when
            load_factor is given).

        Returns
        -------
        TrimResult
            The trimmed state.

        Raises
        ------
        TrimError
            JSBSim could not trim (its reason in the message).
        """
        if mach is None and kcas is None:
            mach = 0.65
        link = self.link
        link.set_initial_conditions(
            altitude_ft, mach=mach, kcas=kcas, bank_deg=bank_deg, load_factor=load_factor
        )
        if mode is None:
            mode = "pullup" if load_factor is not None else ("turn" if abs(bank_deg) > 0 else "level")
        t0 = time.perf_counter()
        res = link.trim(mode)
        t1 = time.perf_counter()
        self.attach(res)
        self.setup_timings.update(trim_s=t1 - t0, attach_s=time.perf_counter() - t1)
        return res

    def attach(self, trim_res: TrimResult | None = None) -> None:
        """Take the current (trimmed) JSBSim state as the trim point and switch the coupling on.

        Checks the model's rigid-body mass, CG and inertia against JSBSim's there
        (:func:`~aeroelastic_jsbsim.aircraft.mass_check.check_mass`: refused beyond 2 % unless
        ``allow_mass_mismatch``), builds the ROM there and couples it (rigid mode: only the station
        publishing).

        Parameters
        ----------
        trim_res : TrimResult, optional
            The trim to record (default: the current state, mode ``"attached"``).
        """
        link = self.link
        self.warnings.extend(check_mass(self.config, link, allow=self.allow_mass_mismatch))
        self.trim_result = trim_res or link.trim_result("attached")
        self.trim_point = trim_point(link, sorted({c.prop for c in self.config.controls.values()}))
        mp = link.mass_properties()
        self.mass = mp
        fdm = link.fdm
        lv = units.velocity_scale_to_model(self.config.units)
        rho = fdm["atmosphere/rho-slugs_ft3"]
        if self.config.units == "SI":
            rho *= units.KGM3_PER_SLUGFT3
        mach = fdm["velocities/mach"]
        t_rom = time.perf_counter()
        self.rom_condition = FlightCondition(mach, fdm["aero/qbar-psf"], rho, self.trim_point.vtrue_fps * lv)
        scheduled = self.schedule_settings is not None and not self.rigid and self.aero == "ptransform"
        if scheduled:
            rom, model, note = scheduled_rom(
                self.config,
                self.rom_condition,
                self.mach_policy,
                gust_forces=self.gust_forces,
                static_correction=self.static_correction,
            )
            note += "; the ROM follows Mach and qbar (coupling/schedule.py)"
        else:
            rom, model, note = rom_at(
                self.config,
                mach,
                rho,
                self.trim_point.vtrue_fps * lv,
                self.mach_policy,
                self.aero,
                self.n_lags,
                gust_forces=self.gust_forces,
                static_correction=self.static_correction,
            )
        if self.gust_forces:
            from aeroelastic_jsbsim.aircraft.config import mach_weights
            from aeroelastic_jsbsim.model.modal import load_model

            self._force_models = [
                (load_model(self.config.models[i][1]), w)
                for i, w in mach_weights(self.config, mach, self.mach_policy)
            ]
            note += "; gust by the force path (zone GAFs, exact delays)"
        self.setup_timings["rom_s"] = time.perf_counter() - t_rom
        self.rom, self.model = rom, model
        self._transfer_caches: dict = {}  # gust-force transfer functions of this trim point
        self._force_memo: tuple = (None, None, None)  # the last 1-cosine gust's forces (_force_history)
        self.notes.append(note)
        machs = [m for m, _ in self.config.models]
        if not self.rigid and not (min(machs) - 1e-3 <= mach <= max(machs) + 1e-3):
            self.warnings.append(
                f"Mach {mach:.3f} is outside the model table (Mach {min(machs):g} to {max(machs):g}): "
                f"the ROM uses the end model, {note}"
            )
        self._trim_raw = None
        self.increments, fc = self._coupler_for(rom, model)
        self.coupler = fc
        fc.start()
        n_fast = fc.n_raw - 6  # the last 6 (forces, angular accelerations) only for publishing
        # per-frame reads: only the readings that can reach an output (Coupler.live_raw)
        fed_raw = [j for j in range(n_fast) if fc.raw_props[j].startswith(FEED_PREFIX)]
        live = [j for j in range(n_fast) if fc.live_raw[j] and j not in set(fed_raw)]
        # the frame vector x = vec[order] (Coupler.frame_layout): history head x[:na],
        # the constant 1, the raw readings x[na + 1 :] (the live ones first), and the product
        # Fx @ x[lo:hi] over F's non-zero columns only
        # the fed gust readings are known in advance: their part of the product, F_fed @ fed,
        # is computed for a chunk of frames at once (:meth:`_feed_chunk`) and added to the product
        order, lo, hi, fx, f_fed, n_dead = fc.frame_layout(live, known=fed_raw)
        self._n_dead = n_dead  # history no output reads (the fed inputs'): not updated
        self._layout = (order, lo, hi, fed_raw)
        na, nraw = fc.n_aug, fc.n_raw
        raw_order = [int(c) - fc.raw_offset for c in order[na + 1 :]]
        self._order = order
        self._pos = np.argsort(order)  # vec index -> index in x
        self._x = x = fc.vec[order]
        self._x_raw = x[na + 1 :]
        self._out = np.zeros(fc.n_out - n_dead)
        self._F = np.asfortranarray(fx)  # column-major: numpy's gemv is ~25 % faster here
        self._F_fed_T = np.ascontiguousarray(f_fed.T)  # (n_fed, n_out)
        self._feed_zero = None  # the no-gust chunk (_feed_chunk)
        self._feed_i = None  # the current frame's row of the fed readings (_sync_fed)
        self._x_in = x[lo:hi]
        x_raw = self._x_raw
        self._getters_all = [
            (lambda k=k: float(x_raw[k]))
            if fc.raw_props[j].startswith(FEED_PREFIX)
            else link.node(fc.raw_props[j]).get_double_value
            for k, j in enumerate(raw_order)
        ]  # a fed reading is written by the frame itself: its getter returns what is there
        fed = [k for k, j in enumerate(raw_order) if fc.raw_props[j].startswith(FEED_PREFIX)]
        self._fast_slots = [k for k in range(len(live)) if k not in set(fed)]  # positions in x_raw
        j0 = fc.raw_props.index(feed_names(fc.fed_inputs)[0]) if fc.fed_inputs else 0
        self._feed_dst = np.array(fed, int)
        contiguous = len(fed) > 0 and fed == list(range(fed[0], fed[0] + len(fed)))
        self._feed_at = slice(fed[0], fed[0] + len(fed)) if contiguous else self._feed_dst  # in x_raw
        self._feed_src = np.array([raw_order[k] - j0 for k in fed], int)
        self._gust_setters = [
            link.node(f"atmosphere/gust-{a}-fps").set_double_value for a in ("north", "east", "down")
        ]
        self._turb_type_at_attach = link.fdm["atmosphere/turb-type"]
        link.fdm["atmosphere/turb-type"] = 0
        self._wind_record = None  # take_jsbsim_gusts: JSBSim's wind at the reference point, per frame
        self._slots_pub = np.array([k for k, j in enumerate(raw_order) if j >= n_fast])
        self._slots_fast = np.array([k for k, j in enumerate(raw_order) if j < n_fast])
        self._getters_pub = [self._getters_all[k] for k in self._slots_pub]
        self._wsetters = link.wrench_setters()
        self._sensor_setters = [link.node(f"{s.prop}-elastic").set_double_value for s in self.sensors]
        self._pub_setters = [
            link.node(f"aeroelastic/{n}").set_double_value
            for n in published_names(self.config, self.elastic_labels, self.monitor_names)
        ]
        self._run = link.fdm.run
        self._gust_loads = None
        self._rho_trim = rho
        if self.loads_on:
            self._trim_raw = np.array([link.get(p) for p in fc.raw_props[-6:]])
        P = self._published_map(fc, rom, model, self.increments)
        self._P = np.ascontiguousarray(P[:, order])
        self._cmd_nodes = {k: link.node(c.command) for k, c in self.config.controls.items() if c.command}
        self._cmd_trim = {k: n.get_double_value() for k, n in self._cmd_nodes.items()}
        self.n_q = len(self.elastic_labels)
        self.published = np.zeros(self._P.shape[0])
        self.coupled = True
        link.set_external_wrench(np.zeros(6))
        self._x_raw[:nraw] = [g() for g in self._getters_all]  # the others keep their trim values
        self._next_check = self._next_own = self._frame + 1
        self.set_gust_field({})
        if scheduled:
            self.schedule = RomSchedule(self, self.schedule_settings, self.rom_condition)
        self.step = self._make_frame()  # step() is the frame itself from now on
        self._evaluate(x, write=self.publish_every > 0)
        self._trim_state = link.trimmed_state()
        self._restored = False
        self._attached = (x.copy(), self._frame, list(self.warnings), list(self.notes))

    def reset_to_trim(self) -> None:
        """Back to the trim point of :meth:`attach`, as if just attached.

        JSBSim at the trimmed
        state (:meth:`~.JSBSimLink.restore_trimmed_state`, no new trim), the coupler's frame
        vector, frame count, inputs, gust field and warnings as at the attach; the ROM, the
        coupler and the gust-force transfer functions are kept. A campaign runs every case of
        a flight condition from here (:mod:`~.campaigns.envelope`); the first call restores twice
        (the first restore after JSBSim's trim leaves a different engine state), so every case
        starts from the same state whatever ran before.
        """
        if not self.coupled:
            raise JSBSimLinkError("reset_to_trim needs an attached simulation (trim first)")
        if self.schedule is not None:
            raise JSBSimLinkError("reset_to_trim keeps the ROM of the attach: it needs rom_schedule=False")
        self.link.set_external_wrench(np.zeros(6))  # before the restore's run_ic evaluates the forces
        for _ in range(1 if self._restored else 2):
            self.link.restore_trimmed_state(self._trim_state)
        self._restored = True
        self._rec_buf, self._rec_n, self._rec_done = None, 0, []
        self._feed_i = None  # x0 holds the fed readings of the attach
        x0, frame0, warnings, notes = self._attached
        self._x[:] = x0
        self._out[:] = 0.0
        self._frame = frame0
        self.inputs = []
        self.warnings, self.notes = list(warnings), list(notes)
        self.link.fdm["atmosphere/turb-type"] = 0
        self.link.set_external_wrench(np.zeros(6))
        self._x_raw[: self.coupler.n_raw] = [g() for g in self._getters_all]
        self._next_check = self._next_own = self._frame + 1
        self.set_gust_field({})
        self._evaluate(self._x, write=self.publish_every > 0)

    def _coupler_for(self, rom, model):
        """The increments of a ROM and its :class:`~.Coupler` about the trim point of :meth:`attach`.

        Pure arrays: the ROM schedule calls it off the frame path.
        """
        from aeroelastic_jsbsim.method.increments import displacement_rows, dynamic_increments

        increments = dynamic_increments(rom)
        channels = input_channels(increments)
        missing = [ch.name for ch in channels if ch.kind == "control" and ch.name not in self.config.controls]
        if missing:
            raise AircraftConfigError(f"no [controls] entry for ROM control input(s) {missing}")
        # eps_ddot rows (elastic rates' derivatives) for the station accelerations
        names = list(rom.state_names)
        rate_rows = [names.index(f"{lab}_rate") for lab in self.elastic_labels]
        r_idx, d_idx = increments.r_idx, increments.d_idx
        a = increments.A[rate_rows]  # the matrix the split was made on (an RFA's, docs/method.md §13)
        bcols = input_columns(rom.B[rate_rows], channels)
        st_idx = [list(model.station_names).index(st) for st in self.config.stations_in]
        phi_el = np.asarray(model.station_modes)[st_idx][:, :, model.elastic_indices]
        d_names = [names[i] for i in d_idx]
        arms = np.array(
            [units.structural_to_body_arm_ft(p, self.mass.cg) for p in self.config.stations_in.values()]
        ).reshape(-1, 3)
        fc = Coupler(
            increments,
            self.link.dt_s,
            self.trim_point,
            self.config.controls,
            model_units=self.config.units,
            gust_axes=self.config.gust_axes,
            accel_rows=(a[:, r_idx], a[:, d_idx]),
            accel_cols_b=np.hstack(bcols),
            station_modes_el=phi_el,
            disp_rows=displacement_rows(rom, increments, self.elastic_labels),
            station_arms_ft=arms,
            sensor_rows=sensor_rows(self.sensors, model, d_names, self.elastic_labels),
        )
        return increments, fc

    def _published_map(self, fc: Coupler, rom, model, increments) -> np.ndarray:
        """The published vector's map on the coupler's frame vector, in ``Coupler.vec`` order.

        ``Coupler.P``, the section loads' rows appended with ``loads``.
        """
        P = fc.P_rigid if self.rigid else fc.P
        if not self.loads_on:
            return P
        from aeroelastic_jsbsim.coupling.loop_loads import loop_load_map

        rows = loop_load_map(
            model,
            rom,
            increments,
            fc,
            rom.density,
            rom.velocity,
            self._trim_raw,
            self.rigid,
            self.loads_rigid_inertia,
        )
        return np.vstack([P, rows])

    def _make_frame(self) -> Callable[[], bool]:
        """The whole coupled frame (what :meth:`step` is once coupled).

        Inputs, JSBSim's gust at its reference point, ``run()``, the live readings and the fed gust
        readings (one slice of the precomputed table, :meth:`set_gust_field`) into x, the frame count
        and, when due, :meth:`_check` (the published vector is a map of the history before this
        frame's update), one ``Fx.dot(x[lo:hi], out)``, the history copied back (one memoryview
        slice), the six wrench writes. The fed readings' part of the product is precomputed for a
        chunk of frames (:meth:`_feed_chunk`) and added. Everything the frame touches is bound in
        advance (bound node methods, views): no per-frame allocation beyond Python floats. Rigid mode:
        no readings, product or writes (the readings are taken on the evaluation frames). While
        :meth:`record_frames` is on, the frame vector the published map reads is also copied into the
        record.
        """
        sim, run = self, self._run
        dot = self._F.dot  # the method: no __array_function__ dispatch (~0.4 us less than np.dot)
        x, xin, out = self._x, self._x_in, self._out
        na, nd = self.coupler.n_aug, self._n_dead
        r = memoryview(self._x_raw)
        reads = [(j, self._getters_all[j]) for j in self._fast_slots]
        hist, out_hist = memoryview(x[nd:na]), memoryview(out[: na - nd])
        wrench = out[na - nd : na - nd + 6]
        sens = out[na - nd + 6 :]
        sens_set = self._sensor_setters
        set_fx, set_fy, set_fz, set_mx, set_my, set_mz = self._wsetters
        set_n, set_e, set_d = self._gust_setters
        rigid = self.rigid
        record = self._wind_record
        add = np.add

        def frame() -> bool:
            if sim.inputs:
                sim._apply_inputs()
            i = sim._frame + 1 - sim._feed_frame0
            if not sim._feed_lo <= i < sim._feed_hi:
                sim._feed_chunk(i)
            i = sim._feed_i = i - sim._feed_lo  # the fed readings' row (x takes it when read: _sync_fed)
            ned = sim._feed_ned
            if ned is not None:  # None: JSBSim's gust stays at the zero set by _feed_chunk
                gn, ge, gd = ned[i]
                set_n(gn)
                set_e(ge)
                set_d(gd)
            ok = run()
            if record is not None:
                record()
            n = sim._frame = sim._frame + 1
            if rigid:
                if n >= sim._next_check:
                    sim._check(x)
                if sim._rec_buf is not None:
                    sim._take(x)
                return ok
            for j, get in reads:
                r[j] = get()
            if n >= sim._next_check:  # P is the map of [history_{k-1} | readings_k]: before the update
                sim._check(x)
            if sim._rec_buf is not None:  # the published map's input (after a ROM switch's eta)
                sim._take(x)
            dot(xin, out)
            fo = sim._feed_out
            if fo is not None:  # None: no gust in this chunk
                add(out, fo[i], out)  # the fed gust readings' part (known in advance)
            hist[:] = out_hist
            fx, fy, fz, mx, my, mz = wrench.tolist()
            set_fx(fx)
            set_fy(fy)
            set_fz(fz)
            set_mx(mx)
            set_my(my)
            set_mz(mz)
            for put, v in zip(sens_set, sens.tolist(), strict=True):
                put(v)
            return ok

        return frame

    def set_gust_field(
        self,
        fields: dict,
        t0_s: float | None = None,
        duration_s: float | None = None,
    ) -> GustFeed:
        """The gust field from now on (after :meth:`attach`; docs/method.md §11).

        Parameters
        ----------
        fields : dict
            'w' (vertical, + up) -> a :class:`~aeroelastic_jsbsim.gusts.fields.GustField`
            (ft, ft/s TAS); {} for no gust. A lateral field ('v') needs lateral gust zones,
            which no model has yet: refused.
        t0_s : float, optional
            Time (s) at which the gust reference point is at field position 0 (default now);
            it moves at the trim true airspeed U.
        duration_s : float, optional
            How long from now (s) the generalized gust forces are computed (zero after);
            default until the field's end has passed the rearmost zone, plus 2 s.

        Returns
        -------
        GustFeed
            The feed (its ``input_table`` gives what each ROM gust input receives).
        """
        if not self.coupled:
            raise JSBSimLinkError("set_gust_field needs a trimmed (attached) FlexibleSimulation")
        fc = self.coupler
        self._gust_loads = None
        lscale = 1.0 if self.config.units == "US" else float(units.si_to_us_length(1.0))
        t0 = self.time_s if t0_s is None else float(t0_s)
        src = self.config.models[0][1].name
        if "v" in fields:
            raise GustFeedError(
                f"a lateral gust needs lateral gust zones: {src}'s gust zones (gust_zone_names, "
                "gust_zone_gaf) take a vertical gust only (docs/gusts.md)"
            )
        if fields and not self.gust_forces:
            raise GustFeedError(f"{src} has no gust zones (gust_zone_names): it takes no gust")
        self.feed = GustFeed(
            fields=dict(fields),
            airspeed_fps=self.trim_point.vtrue_fps,
            t0_s=t0,
            inputs=list(fc.fed_inputs),
            heading_rad=float(self.trim_point.body_state[8]),
            reference_offset_ft=self._jsbsim_gust_offset_ft(lscale),
            history=self._force_history(fields, t0, lscale, duration_s) if fields else None,
        )
        self._feed_frame0, self._feed_time0 = self._frame, self.time_s
        self._feed_lo = self._feed_hi = 0
        return self.feed

    def _jsbsim_gust_offset_ft(self, lscale: float) -> float:
        """JSBSim's aerodynamic reference point aft of the model's gust reference point (ft).

        ``metrics/aero-rp-x-in``, structural frame: where the rigid aircraft meets the field on
        the force path (:class:`~aeroelastic_jsbsim.gusts.feed.GustFeed`, ``reference_offset_ft``).
        """
        x_rp = self.link.get("metrics/aero-rp-x-in") / units.IN_PER_FT
        return float(x_rp - float(self.model.gust_reference_x) * lscale)

    def _force_history(
        self, fields: dict, t0_s: float, lscale: float, duration_s: float | None
    ) -> InputHistory:
        """The force path's fed inputs: the generalized gust forces per unit qbar of every mode.

        (:func:`~aeroelastic_jsbsim.gusts.response.zone_force_history`, the Mach table's models
        blended with the ROM's weights) from now on, sampled at a quarter frame (a frame beyond
        30 s).
        """
        from aeroelastic_jsbsim.gusts.response import ZoneForceKernel, fft_length, zone_force_history

        names = list(self.coupler.fed_inputs)
        u = self.trim_point.vtrue_fps
        start = self.time_s
        m0 = self._force_models[0][0]
        if duration_s is None:
            end = field_extent_ft(fields["w"]) if "w" in fields else 0.0
            rear = (float(np.max(m0.gust_zone_x)) - float(m0.gust_reference_x)) * lscale
            duration_s = max(0.0, t0_s + end / u - start) + rear / u + 2.0
        if not (np.isfinite(duration_s) and duration_s > 0):
            raise GustFeedError(f"duration_s must be positive, got {duration_s!r}")
        sub = 4 if duration_s <= 30.0 else 1
        dts = self.link.dt_s / sub
        t = start + dts * np.arange(int(np.ceil(duration_s / dts)) + 2)
        w_field, sign = fields.get("w"), 1.0
        if isinstance(w_field, OneMinusCosineField) and w_field.amplitude_fps < 0.0:
            # a down gust is the up gust's exact negative: computed as that, so that the two
            # share one computation (below) and give the same bits alone or one after the other
            sign, w_field = -1.0, dataclasses.replace(w_field, amplitude_fps=-w_field.amplitude_fps)
            fields = {**fields, "w": w_field}
        memo = (w_field, float(t0_s), float(start), float(duration_s))
        if not isinstance(w_field, OneMinusCosineField):
            memo = None
        elif self._force_memo[0] == memo:
            _, values, loads = self._force_memo
            if loads is not None:
                self._gust_loads = (start, dts, sign * loads)
            return InputHistory(names, start, dts, sign * values)
        values = np.zeros((t.size, len(names), 3))
        loads = None
        n_fft = fft_length(t.size, dts, FEED_FFT_PAD_S)
        if "w" in fields and self.loads_on:  # the gust's direct loads, rigid or flexible
            from aeroelastic_jsbsim.coupling.loop_loads import gust_load_history, gust_load_transfer

            w = fields["w"].derivatives(u * (t - t0_s))[0]
            qbar = 0.5 * self._rho_trim * u**2
            key = ("loads", n_fft, dts)
            if key not in self._transfer_caches:
                # column-major: ZoneForceKernel.history reads it one output at a time
                self._transfer_caches[key] = np.asfortranarray(
                    gust_load_transfer(self._force_models, u, dts, n_fft)
                )
            tr = self._transfer_caches[key]
            loads = gust_load_history(self._force_models, u, w, dts, qbar, tr)
            self._gust_loads = (start, dts, sign * loads)
        if "w" in fields and not self.rigid:
            lv = units.velocity_scale_to_model(self.config.units)
            w = fields["w"].derivatives(u * (t - t0_s))[0] * lv
            col = {f"gust_force_{lab}": i for i, lab in enumerate(m0.mode_labels)}
            key = ("modes", n_fft, dts)
            if key not in self._transfer_caches:  # the Mach blend's transfer (linear in the model)
                tr = ZoneForceKernel.build(self._force_models, u * lv, dts, n_fft).transfer
                self._transfer_caches[key] = np.asfortranarray(tr[:, [col[n] for n in names]])
            values += zone_force_history(m0, u * lv, w, dts, transfer=self._transfer_caches[key])
        if memo is not None:
            self._force_memo = (memo, values, loads)
        return InputHistory(names, start, dts, sign * values)

    def take_jsbsim_gusts(self, window_s: float = 2.0) -> None:
        """Gusts that JSBSim itself computes during the run, not known in advance, on the force path.

        A script's ``atmosphere/cosine-gust/...``, turbulence or ``atmosphere/gust-*-fps``.

        docs/method.md §11. The wind JSBSim computes is taken as the gust at the gust
        reference point (the nose of flex737). The gust reaches each zone later,
        tau_z = (x_z - x0) / U, so each zone's value is taken from the history already seen
        there: after every ``run()`` the vertical gust JSBSim computed
        (``atmosphere/total-wind-down-fps`` less the steady ``wind-down-fps`` and less what
        is set here) is recorded, and every few frames the generalized gust forces of the
        next frames are computed from the last ``window_s`` of that record with the zones'
        kernel (:class:`~aeroelastic_jsbsim.gusts.response.ZoneForceKernel`, the same as for
        a known field). They are exact while the next frames lie within the smallest zone
        delay (flex737: 65 ms, 7.8 frames; the forces are computed 4 frames at a time and
        reach 5 frames ahead). JSBSim's rigid aircraft meets JSBSim's cosine gust where it
        meets a known field, at its aerodynamic reference point x_rp aft of the reference
        point (:meth:`set_gust_field`): its cosine gust (the total wind less steady wind,
        turbulence and what is set here) is cancelled and applied again x_rp / U later
        through ``atmosphere/gust-*-fps`` (the cancellation uses the gust at the next frame,
        extrapolated quadratically from the last three: smooth for a 1-cosine gust).
        Turbulence, rough from frame to frame, is left where JSBSim applies it (at once). A
        script's own ``atmosphere/gust-*-fps`` is then overwritten. JSBSim's turbulence
        setting at :meth:`attach` is restored. The zones are vertical: a lateral gust
        reaches JSBSim's rigid aircraft only.

        Parameters
        ----------
        window_s : float
            Record kept (s): longer than the zones' force memory.
        """
        from collections import deque

        from aeroelastic_jsbsim.gusts.response import ZoneForceKernel, zone_delays

        if not self.coupled or self.rigid or not self.gust_forces:
            return
        dt = self.link.dt_s
        lv = units.velocity_scale_to_model(self.config.units)
        u = self.trim_point.vtrue_fps * lv
        tau_min = float(min(np.min(zone_delays(m.fine_model(), u)) for m, _ in self._force_models))
        every = min(4, int(np.floor(tau_min / dt)) - 1)
        if every < 1:
            raise GustFeedError(
                f"the first gust zone is {tau_min * 1e3:.1f} ms behind the gust reference point: a gust "
                f"JSBSim computes needs at least 2 frames ({2e3 * dt:.1f} ms)"
            )
        n_win = int(np.ceil(window_s / dt))
        n_fft = int(2 ** np.ceil(np.log2(2 * (n_win + every + 1))))
        self._jsb_kernel = ZoneForceKernel.build(self._force_models, u, dt, n_fft)
        self._jsb_every, self._jsb_window = every, deque([0.0] * n_win, maxlen=n_win)
        m0 = self._force_models[0][0]
        col = {f"gust_force_{lab}": i for i, lab in enumerate(m0.mode_labels)}
        self._jsb_cols = [col[n] for n in self.coupler.fed_inputs]
        node = self.link.node
        axes = ("north", "east", "down")
        total = [node(f"atmosphere/total-wind-{a}-fps").get_double_value for a in axes]
        steady = [node(f"atmosphere/wind-{a}-fps").get_double_value for a in axes]
        turb = [node(f"atmosphere/turb-{a}-fps").get_double_value for a in axes]
        put = list(self._gust_setters)
        delay = self._jsbsim_gust_offset_ft(1.0 if self.config.units == "US" else 1 / 0.3048) / (
            self.trim_point.vtrue_fps * dt
        )
        n_keep = int(np.ceil(delay)) + 4
        cos_hist = deque([np.zeros(3)] * n_keep, maxlen=n_keep)  # JSBSim's cosine gust, NED
        applied = np.zeros(3)  # what gust-*-fps holds now
        append = self._jsb_window.append
        d0 = int(np.floor(delay))
        frac = delay - d0

        def record() -> None:
            tot = np.array([total[a]() - steady[a]() for a in range(3)])
            tb = np.array([turb[a]() for a in range(3)])
            cos = tot - tb - applied
            cos_hist.append(cos)
            append(-(cos[2] + tb[2]) * lv)  # the gust at the reference point, + up, model units
            h = cos_hist  # h[-1] = t_k; the next frame t_{k+1}: its value extrapolated
            nxt = 3.0 * h[-1] - 3.0 * h[-2] + h[-3]
            late = (
                (1.0 - frac) * h[-d0] + frac * h[-d0 - 1] if d0 >= 1 else (1.0 - delay) * nxt + delay * h[-1]
            )
            applied[:] = late - nxt
            for a in range(3):
                put[a](float(applied[a]))

        self._wind_record = record
        self.link.fdm["atmosphere/turb-type"] = self._turb_type_at_attach
        self._gust_setters = [lambda v: None] * 3
        self._feed_frame0, self._feed_time0 = self._frame, self.time_s
        self._feed_lo = self._feed_hi = 0
        self.notes.append(
            f"gusts JSBSim computes: zone forces from the wind at the gust reference point "
            f"({every} frames at a time, first zone {tau_min * 1e3:.0f} ms behind it)"
        )
        self.step = self._make_frame()

    def _feed_chunk(self, i: int) -> None:
        """Fed rows for frames i .. i + chunk (frame i ends at time0 + i dt)."""
        if self._wind_record is not None:
            return self._jsbsim_gust_chunk(i)
        n = _FEED_CHUNK_FRAMES
        if not self.feed.fields and self.feed.history is None:  # no gust: zeros, made once
            if self._feed_zero is None:
                self._feed_zero = np.zeros((n, self._feed_src.size))
            # nothing to add to the product nor to write to JSBSim's gust (zero from here on)
            self._feed_ned, self._feed_rows, self._feed_out = None, self._feed_zero, None
            for put in self._gust_setters:
                put(0.0)
            self._feed_lo, self._feed_hi = i, i + n
            return None
        t = self._feed_time0 + self.link.dt_s * np.arange(i, i + n)
        ned, rows = self.feed.frame_rows(t, self.link.dt_s)
        self._feed_ned = ned.tolist()
        self._feed_rows = np.ascontiguousarray(rows[:, self._feed_src])
        self._feed_out = self._feed_rows @ self._F_fed_T  # the fed readings' part of each product
        self._feed_lo, self._feed_hi = i, i + n

    def _jsbsim_gust_chunk(self, i: int) -> None:
        """:meth:`take_jsbsim_gusts`: the fed rows of frames i .. i + every - 1.

        From the wind recorded up to frame i - 1 (the last sample is t_{i-1}; frame i ends at t_i).
        """
        m = self._jsb_every
        w = np.fromiter(self._jsb_window, float, len(self._jsb_window))
        f = self._jsb_kernel.history(np.concatenate([w, np.zeros(m + 1)]))[w.size - 1 :, self._jsb_cols]
        prev = f[:m, :, :1]  # the window reaches back one sample more: t_{i-1} .. t_{i+m}
        rows = np.concatenate([f[1 : m + 1], f[2 : m + 2], prev], axis=2)
        self._feed_rows = np.ascontiguousarray(rows.reshape(m, -1)[:, self._feed_src])
        self._feed_out = self._feed_rows @ self._F_fed_T
        self._feed_ned = None  # JSBSim's gust is its own (the setters are off, take_jsbsim_gusts)
        self._feed_lo, self._feed_hi = i, i + m

    @property
    def wrench(self) -> np.ndarray:
        """The force and moment the last frame wrote.

        Returns
        -------
        numpy.ndarray, shape (6,)
            Fx, Fy, Fz (lbf), L, M, N (lbf ft), JSBSim body axes.
        """
        k = self.coupler.n_aug - self._n_dead
        return self._out[k : k + 6].copy()

    @property
    def reads_per_frame(self) -> int:
        """JSBSim properties read every coupled frame (those that can reach an output)."""
        return len(self._fast_slots)

    @property
    def frame_count(self) -> int:
        """Frames run since the simulation was created."""
        return self._frame

    def frame_state(self) -> np.ndarray:
        """A copy of the coupler's frame vector in ``Coupler.vec`` order.

        Returns
        -------
        numpy.ndarray
            ``[eta, z_R, s, s_prev | raw readings | 1]`` (model units; eta are the elastic states,
            equal to x_D at zero input rates).
        """
        self._sync_fed()
        return self._x[self._pos].copy()

    def set_frame_state(self, vec: np.ndarray) -> None:
        """Overwrite the coupler's frame vector (order of :meth:`frame_state`).

        Parameters
        ----------
        vec : numpy.ndarray
            The frame vector.
        """
        self._x[:] = np.asarray(vec, float)[self._order]

    @property
    def q(self) -> np.ndarray:
        """Elastic displacements (model units), at the last evaluated frame."""
        return self.published[: self.n_q]

    @property
    def station_accel(self) -> np.ndarray:
        """(n_stations, 3) specific force at the stations (ft/s^2, JSBSim body axes)."""
        return self.published[self.n_q : self._n_pub_st].reshape(-1, 4)[:, :3]

    @property
    def station_nz(self) -> np.ndarray:
        """Load factor -a_z / g0 at the stations (level flight: (g(h) - Earth spin) cos(theta) / g0)."""
        return self.published[self.n_q : self._n_pub_st].reshape(-1, 4)[:, 3]

    @property
    def _n_pub_st(self) -> int:
        return self.n_q + 4 * len(self.config.stations_in)

    @property
    def loads(self) -> np.ndarray:
        """(n_monitors, 3) section loads at the last evaluated frame (``loads=True``).

        Shear lbf, bending lbf ft, torque lbf ft, in each monitor's axes.
        """
        return self.published[self._n_pub_st :].reshape(-1, 3)

    # -- the frame -----------------------------------------------------------------------
    def published_rows(self, frames: np.ndarray, times_s: np.ndarray) -> np.ndarray:
        """The published vector of many frames at once (what ``published`` is at each).

        Parameters
        ----------
        frames : numpy.ndarray, shape (n, n_x)
            Frame vectors as :meth:`record_frames` records them (the simulation's internal
            order: the published map's input ``[history_{k-1} | readings_k]``).
        times_s : numpy.ndarray, shape (n,)
            JSBSim's time at each (s): the gust's direct loads are interpolated there.

        Returns
        -------
        numpy.ndarray, shape (n, n_published)
            ``[q | per station ax, ay, az, nz | section loads]`` per frame; each row the same
            bits as the one-frame evaluation (a stacked matrix-vector product, not a
            matrix-matrix one, whose sums are ordered differently).
        """
        x = np.asarray(frames, float)
        pub = np.matmul(self._P, x[:, :, None])[:, :, 0]
        if self._gust_loads is not None:
            t0, dts, tab = self._gust_loads
            i = (np.asarray(times_s, float) - t0) / dts
            j = i.astype(int)  # toward zero, as int()
            ok = np.flatnonzero((j >= 0) & (j < tab.shape[0] - 1))
            if ok.size:
                jj, f = j[ok], (i[ok] - j[ok])[:, None]
                pub[ok, self._n_pub_st :] += tab[jj] + f * (tab[jj + 1] - tab[jj])
        return pub

    def divergence(self, published: np.ndarray, times_s: np.ndarray) -> tuple[int, str] | None:
        """The first diverged frame of these, and what :class:`SimulationDiverged` says.

        A frame diverges when its published vector is not finite or its elastic displacements
        pass ``divergence_bound``.

        Parameters
        ----------
        published : numpy.ndarray, shape (n, n_published)
            :meth:`published_rows`.
        times_s : numpy.ndarray, shape (n,)
            The frames' times (s), for the message.

        Returns
        -------
        (int, str) or None
            The row and the message; None when every frame is within the bound.
        """
        pub = np.atleast_2d(published)
        bad_nan = ~np.isfinite(pub.sum(axis=1))  # a NaN or inf anywhere makes the sum non-finite
        q = pub[:, : self.n_q]
        bound = self.divergence_bound
        bad = np.flatnonzero(
            bad_nan | (q.max(axis=1, initial=-np.inf) > bound) | (-q.min(axis=1, initial=np.inf) > bound)
        )
        if not bad.size:
            return None
        k = int(bad[0])
        t = float(np.atleast_1d(times_s)[k])
        if bad_nan[k]:
            return k, f"NaN in the coupled state at t = {t:.3f} s"
        return k, f"elastic response beyond the bound {bound:g} at t = {t:.3f} s"

    def record_frames(self, capacity: int) -> None:
        """Record the published vector of every frame from now on (``capacity`` 0: stop).

        The frame copies the vector the published map reads (and JSBSim's time) into a buffer
        of ``capacity`` rows; :meth:`take_recorded` evaluates them in one stacked product
        (:meth:`published_rows`) and empties it: call it at least every ``capacity`` frames.
        A log that needs the published vector every frame
        (:mod:`~aeroelastic_jsbsim.coupling.logs`) records it so instead of evaluating every
        frame. A ROM switch (:mod:`~.coupling.schedule`) first evaluates the frames recorded under the map
        it replaces.

        Parameters
        ----------
        capacity : int
            Rows of the buffer (frames between two :meth:`take_recorded`).
        """
        if not self.coupled:
            raise JSBSimLinkError("record_frames needs an attached simulation (trim first)")
        n = max(0, int(capacity))
        self._rec_buf = np.empty((n, self._x.size)) if n else None
        self._rec_t = np.empty(n)
        self._rec_n, self._rec_done = 0, []

    def take_recorded(self) -> tuple[np.ndarray, np.ndarray]:
        """The published vectors of the frames recorded since the last call; the record emptied.

        See :meth:`record_frames`.

        Returns
        -------
        published : numpy.ndarray, shape (n, n_published)
            One row per frame, as ``published`` would have been after it.
        times_s : numpy.ndarray, shape (n,)
            JSBSim's time at each frame (s).
        """
        self._settle_record()
        done, self._rec_done = self._rec_done, []
        if not done:
            return np.empty((0, self._P.shape[0])), np.empty(0)
        if len(done) == 1:
            return done[0]
        return np.vstack([d[0] for d in done]), np.concatenate([d[1] for d in done])

    def _settle_record(self) -> None:
        """Evaluate the frames recorded so far with the published map in use.

        Before a ROM switch overwrites it.
        """
        k = self._rec_n
        if k:
            t = self._rec_t[:k].copy()
            self._rec_done.append((self.published_rows(self._rec_buf[:k], t), t))
            self._rec_n = 0

    def _take(self, x: np.ndarray) -> None:
        """The frame's record (:meth:`record_frames`): the readings only published, then x."""
        self._read_for_evaluation()
        k = self._rec_n
        if k >= self._rec_buf.shape[0]:
            raise RuntimeError(f"the frame record is full ({k} frames): take_recorded was not called")
        self._rec_buf[k] = x
        self._rec_t[k] = self.link.fdm.get_sim_time()
        self._rec_n = k + 1

    def _sync_fed(self) -> None:
        """The fed gust readings of the current frame into x.

        The frame's product takes their precomputed part instead, so x holds them only when
        read: evaluation, record, state.
        """
        i = self._feed_i
        if i is None or not self._feed_dst.size:
            return
        self._x_raw[self._feed_at] = self._feed_rows[i]

    def _read_for_evaluation(self) -> None:
        """The readings the frame's product does not take but the published map does."""
        self._sync_fed()
        if self.rigid:
            ga = self._getters_all
            self._x_raw[self._slots_fast] = [ga[k]() for k in self._slots_fast]
        self._x_raw[self._slots_pub] = [g() for g in self._getters_pub]

    def _evaluate(self, vec: np.ndarray, write: bool) -> None:
        """Published quantities from the frame vector; checks for divergence.

        Writes the ``aeroelastic/`` properties when ``write``.
        """
        t = np.array([self.time_s])
        pub = self.published_rows(vec[None, :], t)[0]
        self.published = pub
        bad = self.divergence(pub[None, :], t)
        if bad is not None:
            raise SimulationDiverged(bad[1])
        if write:
            for st, v in zip(self._pub_setters, pub.tolist(), strict=True):
                st(v)

    def set_inputs(self, inputs: Sequence[InputSignal]) -> None:
        """Surface inputs applied from the next frame on (added to the trim commands).

        Parameters
        ----------
        inputs : sequence of InputSignal
            The signals (several on one channel add up).
        """
        for sig in inputs:
            if sig.channel not in self._cmd_nodes:
                raise AircraftConfigError(f"no command property for input channel {sig.channel!r}")
        self.inputs = list(inputs)

    def input_saturation(self, t_end_s: float) -> list[str]:
        """Warnings for the inputs whose command leaves JSBSim's -1..1 range before ``t_end_s``.

        The command is the trim's plus the input, normalised; the surface then stops at its limit.

        Parameters
        ----------
        t_end_s : float
            End of the run (s).

        Returns
        -------
        list of str
            One warning per channel that saturates (when, and the limit in deg).
        """
        out = []
        n = int(np.floor((t_end_s + 1e-9 - self.time_s) / self.link.dt_s)) + 1
        for ch in sorted({s.channel for s in self.inputs}):
            first, peak = None, 0.0
            for i0 in range(0, n, 12000):  # in blocks: memory does not grow with the run's length
                t = self.time_s + np.arange(i0, min(i0 + 12000, n)) * self.link.dt_s
                d = sum(np.array([s.value_deg(x) for x in t]) for s in self.inputs if s.channel == ch)
                cmd = self._cmd_trim[ch] + d * units.RAD_PER_DEG / self.command_gain[ch]
                bad = np.flatnonzero(np.abs(cmd) > 1.0 + 1e-9)
                if bad.size and first is None:
                    first = float(t[bad[0]])
                peak = max(peak, float(np.max(np.abs(d))))
            if first is not None:
                lim = self.command_gain[ch] * units.DEG_PER_RAD
                out.append(
                    f"{ch} saturates from t = {first:.2f} s: the input asks for "
                    f"{peak:.4g} deg about trim, the surface stops at +-{lim:.4g} deg"
                )
        return out

    def _apply_inputs(self) -> None:
        t = self.time_s
        tot: dict[str, float] = {}
        for sig in self.inputs:
            tot[sig.channel] = tot.get(sig.channel, 0.0) + sig.value_deg(t) * units.RAD_PER_DEG
        for ch, d in tot.items():
            self._cmd_nodes[ch].set_double_value(self._cmd_trim[ch] + d / self.command_gain[ch])

    def step(self) -> bool:
        """One JSBSim frame with the coupling; False when a script ends.

        Once coupled (:meth:`attach`) the instance's ``step`` is the frame of ``_make_frame``
        itself. Cost (flex737, all modes, with the static correction): ``run()``, 9 bound reads,
        one 88 x 87 ``dot`` into a preallocated buffer (plus the fed gust's precomputed part
        while a gust is fed), an 80-double copy, six wrench and two sensor writes; on publishing
        frames also the ``aeroelastic/`` writes, and every ``evaluate_every`` frames the published
        vector (6 more reads, one product) for the divergence check; every 120 frames the force
        location follows the CG; while :meth:`record_frames` is on, 6 reads and a copy of the
        frame vector.

        Returns
        -------
        bool
            True while JSBSim runs on.
        """
        if self.inputs:
            self._apply_inputs()
        self._frame += 1
        return self._run()

    def _check(self, vec: np.ndarray) -> None:
        """Evaluation/publishing/CG-following on the frames due; schedules the next one."""
        fr = self._frame
        sch = self.schedule
        if sch is not None and fr >= sch.next_frame:
            sch.on_frame(fr)
            self.rom_condition = sch.current
        if fr >= self._next_own:  # the simulation's own: evaluation, publishing, CG
            pe = self.publish_every
            ev = max(1, self.evaluate_every)
            write = pe > 0 and fr % pe == 0
            if write or fr % ev == 0:
                self._read_for_evaluation()
                self._evaluate(vec, write)
            if fr % 120 == 0:
                self.link.update_force_location()
            nxt = [fr + ev - fr % ev, fr + 120 - fr % 120]
            if pe > 0:
                nxt.append(fr + pe - fr % pe)
            self._next_own = min(nxt)
        self._next_check = self._next_own if sch is None else min(self._next_own, sch.next_frame)

    @property
    def time_s(self) -> float:
        """JSBSim's simulation time (s)."""
        return self.link.fdm.get_sim_time()

    def close(self) -> None:
        """Close the ROM schedule's workers and JSBSim, and delete the augmented aircraft's scratch folder."""
        if self.schedule is not None:
            self.schedule.close()
        self.link.close()
        self.aircraft.cleanup()


def _sensors_and_loops(config, model, loops, loop_gains, open_loops):
    """The sensors and the loops a simulation patches into JSBSim (docs/ase.md).

    Every sensor of the TOML; the loops engaged in the TOML or named in ``loops``, ``loop_gains`` or
    ``open_loops``. Refuses a rate gyro on a model without ``station_rotations``.
    """
    src = config.models[0][1].name
    for s in config.sensors:
        if s.station not in config.stations_in:
            raise AircraftConfigError(
                f"sensor {s.name!r}: station {s.station!r} is not in the TOML's [stations]"
            )
        if s.station not in model.station_names:
            raise AircraftConfigError(f"sensor {s.name!r}: station {s.station!r} is not in the model {src}")
        if s.kind == "rate_gyro" and model.station_rotations is None:
            raise AircraftConfigError(
                f"sensor {s.name!r} is a rate gyro, but the model {src} has no array 'station_rotations' "
                "(rotation shapes at the stations)"
            )
    for name in [*loops, *(loop_gains or {}), *open_loops]:
        if name not in config.loops:
            known = ", ".join(config.loops) or "none"
            raise AircraftConfigError(f"no loop {name!r} in the aircraft TOML (loops: {known})")
    asked = {*loops, *(loop_gains or {}), *open_loops}
    chosen = [lp for lp in config.loops.values() if lp.engaged or lp.name in asked]
    for lp in chosen:
        if lp.system is not None and not lp.system.is_file():
            raise AircraftConfigError(f"loop {lp.name!r}: system file {lp.system} not found")
    return tuple(config.sensors), tuple(chosen)


def sensor_rows(sensors, model, d_names: Sequence[str], elastic_labels: Sequence[str]) -> list:
    """The coupler's sensor rows (:class:`~.Coupler` ``sensor_rows``): each sensor's elastic part.

    The elastic part of each sensor in JSBSim body axes. The station shapes are fixed to the
    structure, so they are taken from the paper's axes (X aft, Y right, Z up) to the body axes
    by ``PAPER_TO_JSBSIM`` alone. Rate gyro: ``(axis row of PAPER_TO_JSBSIM @
    station_rotations) @ q_dot`` (rad/s) on the elastic rate states; accelerometer: the same of
    ``station_modes @ q_ddot`` (ft/s^2, model lengths converted). ``docs/method.md §9`` (the
    axes), docs/ase.md (the sensors).

    Parameters
    ----------
    sensors : sequence of SensorSpec
        The sensors (:func:`~aeroelastic_jsbsim.aircraft.config.parse_sensors`): kind, station,
        JSBSim body axis.
    model : ModalModel
        The model: its ``station_names``, ``station_modes`` and (for a rate gyro)
        ``station_rotations``.
    d_names : sequence of str
        Names of the elastic states of the increment system (``<label>_rate`` among them).
    elastic_labels : sequence of str
        Labels of the elastic modes, in the model's elastic order.

    Returns
    -------
    list of (str, numpy.ndarray)
        Per sensor: ``("x_d", row)`` for a rate gyro, row of shape (len(d_names),) on the
        elastic states (rad/s per unit rate); ``("eps_dd", row)`` for an accelerometer, row of
        shape (n_elastic,) on the elastic accelerations (ft/s^2 per unit).
    """
    el = model.elastic_indices
    names = list(model.station_names)
    lv = units.velocity_scale_to_model(model.units)
    rows = []
    for s in sensors:
        i = names.index(s.station)
        t = s.axis_sign * units.PAPER_TO_JSBSIM[s.axis_index]
        if s.kind == "rate_gyro":
            shape = t @ np.asarray(model.station_rotations)[i][:, el]
            row = np.zeros(len(d_names))
            for lab, v in zip(elastic_labels, shape, strict=True):
                row[list(d_names).index(f"{lab}_rate")] = v
            rows.append(("x_d", row))
        else:
            rows.append(("eps_dd", t @ np.asarray(model.station_modes)[i][:, el] / lv))
    return rows


def trim_point(link: JSBSimLink, surfaces: Iterable[str] = ()) -> TrimPoint:
    """The current (trimmed) JSBSim state as the perturbation reference.

    Parameters
    ----------
    link : JSBSimLink
        The JSBSim instance, trimmed.
    surfaces : iterable of str
        JSBSim properties of the surface positions (rad) to record.

    Returns
    -------
    TrimPoint
        Body state, wind, the surface positions (rad), true airspeed, mass and inertia matrix.
    """
    mp = link.mass_properties()
    return TrimPoint(
        body_state=link.body_state_array(),
        wind_body_fps=link.wind_body_fps(),
        surfaces_rad={p: link.get(p) for p in surfaces},
        vtrue_fps=link.get("velocities/vt-fps"),
        mass_slug=mp.mass,
        inertia_slug_ft2=mp.inertia,
    )
