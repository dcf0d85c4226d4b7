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
(= -accel_z / g0: +1 in level flight).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import AircraftConfig, AircraftConfigError, rom_at
from aeroelastic_jsbsim.aircraft.mass_check import check_mass
from aeroelastic_jsbsim.coupling.coupler import Coupler, TrimPoint, input_channels, input_columns
from aeroelastic_jsbsim.coupling.disturbances import InputSignal
from aeroelastic_jsbsim.gusts.feed import (
    FEED_PREFIX,
    GustFeed,
    GustFeedError,
    InputHistory,
    feed_names,
    field_extent_ft,
    gust_input_offsets,
)
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import build_augmented_aircraft, surface_command_gains
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimLink, JSBSimLinkError, TrimResult


class SimulationDiverged(JSBSimLinkError):
    """NaN or an elastic response beyond the bound during a run."""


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
    quiet : bool
        Silence JSBSim's console output.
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
    predict : bool
        The coupler's predictor (default) or the one-frame-late increment (for comparison).
    allow_mass_mismatch : bool
        Run even when the model's rigid-body mass, CG or inertia differ from JSBSim's at the
        trim beyond 2 % (:func:`~.check_mass`); the mismatch is then a warning.
    gust_feed : bool
        Gusts fed from Python (:mod:`~.feed`, :meth:`set_gust_field`): a known field drives
        JSBSim's rigid aircraft at the gust reference point through
        ``atmosphere/gust-{north,east,down}-fps`` (set before every ``run()``) and each ROM
        gust input at its own position, with exact rates. JSBSim's own turbulence is
        switched off at :meth:`attach`; do not start its cosine gust.
    aero : str
        The aerodynamic model: 'ptransform' (default), 'roger' or 'minimum-state'
        (:func:`~.rom_at`; an RFA's lag states are dynamic states of the increments,
        docs/method.md §7, §13).
    n_lags : int, optional
        Lag roots of an RFA model (its default when None).
    gust_path : str
        How the ROM takes a fed gust: 'forces' (the model's gust zones, docs/method.md §11:
        the ROM's inputs are the generalized forces of every mode, precomputed from the known
        field by FFT with the zone GAFs and their exact delays at :meth:`set_gust_field`;
        their static residualization is removed from the rigid rows like any static input,
        docs/method.md §7, so that JSBSim's own gust response is not counted twice),
        'columns' (the model's gust columns, referenced at the gust reference point), or
        'auto' (default): 'forces' with ``gust_feed``, the p-transform and a model with gust
        zones, else 'columns'. The force path takes vertical gusts only.
    loads : bool
        Section loads at the model's monitor stations (:mod:`~.loop_loads`: 1 g trim loads plus
        increments), published as ``aeroelastic/loads/<monitor>/{shear-lbf,bending-lbft,
        torque-lbft}`` and in :attr:`loads` (needs monitors, stations and a US model).
    loads_rigid_inertia : str
        The loads' inertia of the rigid motion (:func:`~.loop_load_map`): 'rom'
        (default, the ROM's rigid accelerations) or 'jsbsim' (JSBSim's); rigid runs: JSBSim's.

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
        quiet: bool = True,
        publish_every: int = 1,
        mach_policy: str = "interpolate",
        divergence_bound: float = 50.0,
        evaluate_every: int = 60,
        script: str | os.PathLike | None = None,
        predict: bool = True,
        allow_mass_mismatch: bool = False,
        gust_feed: bool = False,
        aero: str = "ptransform",
        n_lags: int | None = None,
        gust_path: str = "auto",
        loads: bool = False,
        loads_rigid_inertia: str = "rom",
    ):
        from aeroelastic_jsbsim.aircraft.config import AERO_METHODS
        from aeroelastic_jsbsim.model.modal import load_model

        if aero not in AERO_METHODS:
            raise AircraftConfigError(f"aero model must be one of {AERO_METHODS}, not {aero!r}")
        self.aero = aero
        self.n_lags = n_lags

        self.config = config
        self.rigid = rigid
        self.predict = bool(predict)
        self.allow_mass_mismatch = bool(allow_mass_mismatch)
        self.gust_feed = bool(gust_feed)
        self.feed: GustFeed | None = None
        self.mach_policy = mach_policy
        self.publish_every = int(publish_every)
        self.evaluate_every = int(evaluate_every)
        self.divergence_bound = float(divergence_bound)
        m0 = load_model(config.models[0][1])
        self.elastic_labels = [m0.mode_labels[i] for i in m0.elastic_indices]
        if gust_path not in ("auto", "forces", "columns"):
            raise AircraftConfigError(f"gust_path must be 'auto', 'forces' or 'columns', not {gust_path!r}")
        if gust_path == "forces" and not (self.gust_feed and aero == "ptransform" and m0.n_gust_zones):
            raise AircraftConfigError(
                "gust_path='forces' needs gust_feed=True, the p-transform and a model with gust zones "
                f"({config.models[0][1].name} has {m0.n_gust_zones})"
            )
        self.gust_forces = gust_path == "forces" or (
            gust_path == "auto" and self.gust_feed and aero == "ptransform" and m0.n_gust_zones > 0
        )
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
        self.aircraft = build_augmented_aircraft(
            config.jsbsim_aircraft,
            published_properties=published_names(config, self.elastic_labels, self.monitor_names),
        )
        self.link = JSBSimLink(self.aircraft, dt_s, quiet, output_dir, load_model=script is None)
        if script is not None:
            self.link.load_script(script)
            if not self.link.fdm.run_ic():
                raise JSBSimLinkError(f"JSBSim's run_ic failed for script {script}")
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
        res = link.trim(mode)
        self.attach(res)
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
        rom, model, note = rom_at(
            self.config,
            mach,
            rho,
            self.trim_point.vtrue_fps * lv,
            self.mach_policy,
            self.aero,
            self.n_lags,
            gust_forces=self.gust_forces,
        )
        if self.gust_forces:
            from aeroelastic_jsbsim.aircraft.config import mach_weights
            from aeroelastic_jsbsim.model.modal import load_model

            self._force_models = [
                (load_model(self.config.models[i][1]), w)
                for i, w in mach_weights(self.config, mach, self.mach_policy)
            ]
            note += "; gust by the force path (zone GAFs, exact delays)"
        self.rom, self.model = rom, model
        self.notes.append(note)
        machs = [m for m, _ in self.config.models]
        if not self.rigid and not (min(machs) - 1e-3 <= mach <= max(machs) + 1e-3):
            self.warnings.append(
                f"Mach {mach:.3f} is outside the model table (Mach {min(machs):g} to {max(machs):g}): "
                f"the ROM uses the end model, {note}"
            )
        from aeroelastic_jsbsim.method.increments import dynamic_increments

        self.increments = dynamic_increments(rom)
        channels = input_channels(self.increments)
        missing = [ch.name for ch in channels if ch.kind == "control" and ch.name not in self.config.controls]
        if missing:
            raise AircraftConfigError(f"no [controls] entry for ROM control input(s) {missing}")
        # eps_ddot rows (elastic rates' derivatives) for the station accelerations
        names = list(rom.state_names)
        rate_rows = [names.index(f"{lab}_rate") for lab in self.elastic_labels]
        r_idx, d_idx = self.increments.r_idx, self.increments.d_idx
        a = self.increments.A[rate_rows]  # the matrix the split was made on (an RFA's, docs/method.md §13)
        bcols = input_columns(rom.B[rate_rows], channels)
        st_idx = [list(model.station_names).index(st) for st in self.config.stations_in]
        phi_el = np.asarray(model.station_modes)[st_idx][:, :, model.elastic_indices]
        d_names = [names[i] for i in d_idx]
        arms = np.array(
            [units.structural_to_body_arm_ft(p, mp.cg) for p in self.config.stations_in.values()]
        ).reshape(-1, 3)
        fc = Coupler(
            self.increments,
            link.dt_s,
            self.trim_point,
            self.config.controls,
            model_units=self.config.units,
            gust_axes=self.config.gust_axes,
            predict=self.predict,
            gust_coupled=True,
            accel_rows=(a[:, r_idx], a[:, d_idx]),
            accel_cols_b=np.hstack(bcols),
            station_modes_el=phi_el,
            disp_sel=[d_names.index(lab) for lab in self.elastic_labels],
            station_arms_ft=arms,
            gust_feed=self.gust_feed,
        )
        self.coupler = fc
        fc.start()
        n_fast = fc.n_raw - 6  # the last 6 (forces, angular accelerations) only for publishing
        # per-frame reads: only the readings that can reach an output (Coupler.live_raw)
        live = [j for j in range(n_fast) if fc.live_raw[j]]
        # the frame vector x = vec[order] (Coupler.frame_layout): history head x[:na],
        # the constant 1, the raw readings x[na + 1 :] (the live ones first), and the product
        # Fx @ x[lo:hi] over F's non-zero columns only
        order, lo, hi, fx = fc.frame_layout(live)
        na, nraw = fc.n_aug, fc.n_raw
        raw_order = [int(c) - fc.raw_offset for c in order[na + 1 :]]
        self._order = order
        self._pos = np.argsort(order)  # vec index -> index in x
        self._x = x = fc.vec[order]
        self._x_raw = x[na + 1 :]
        self._out = np.zeros(fc.n_out)
        self._F = np.asfortranarray(fx)  # column-major: numpy's gemv is ~25 % faster here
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
        if self.gust_feed:
            j0 = fc.raw_props.index(feed_names(fc.fed_inputs)[0]) if fc.fed_inputs else 0
            self._feed_dst = np.array(fed, int)
            self._feed_src = np.array([raw_order[k] - j0 for k in fed], int)
            self._gust_setters = [
                link.node(f"atmosphere/gust-{a}-fps").set_double_value for a in ("north", "east", "down")
            ]
            link.fdm["atmosphere/turb-type"] = 0
        self._slots_pub = np.array([k for k, j in enumerate(raw_order) if j >= n_fast])
        self._slots_fast = np.array([k for k, j in enumerate(raw_order) if j < n_fast])
        self._getters_pub = [self._getters_all[k] for k in self._slots_pub]
        self._wsetters = link.wrench_setters()
        self._pub_setters = [
            link.node(f"aeroelastic/{n}").set_double_value
            for n in published_names(self.config, self.elastic_labels, self.monitor_names)
        ]
        self._run = link.fdm.run
        P = fc.P_rigid if self.rigid else fc.P
        self._gust_loads = None
        self._rho_trim = rho
        if self.loads_on:
            from aeroelastic_jsbsim.coupling.loop_loads import loop_load_map

            trim_raw = np.array([link.get(p) for p in fc.raw_props[-6:]])
            P = np.vstack(
                [
                    P,
                    loop_load_map(
                        model,
                        rom,
                        self.increments,
                        fc,
                        rho,
                        self.trim_point.vtrue_fps * lv,
                        trim_raw,
                        self.rigid,
                        self.loads_rigid_inertia,
                    ),
                ]
            )
        self._P = np.ascontiguousarray(P[:, order])
        self._cmd_nodes = {k: link.node(c.command) for k, c in self.config.controls.items() if c.command}
        self._cmd_trim = {k: n.get_double_value() for k, n in self._cmd_nodes.items()}
        self.n_q = len(self.elastic_labels)
        self.published = np.zeros(self._P.shape[0])
        self.coupled = True
        link.set_external_wrench(np.zeros(6))
        self._x_raw[:nraw] = [g() for g in self._getters_all]  # the others keep their trim values
        self._next_check = self._frame + 1
        if self.gust_feed:
            self.set_gust_field({})
        self.step = self._make_frame()  # step() is the frame itself from now on
        self._evaluate(x, write=self.publish_every > 0)

    def _make_frame(self) -> Callable[[], bool]:
        """The whole coupled frame (what :meth:`step` is once coupled).

        Inputs, ``run()``, the live readings into x, the frame count and, when due, ``_check``
        (the published vector is a map of the history before this frame's update), one
        ``Fx.dot(x[lo:hi], out)``, the history copied back (one memoryview slice), the six wrench
        writes. Everything the frame touches is bound in advance (bound node methods, views): no
        per-frame allocation beyond Python floats. Rigid mode: no readings, product or writes (the
        readings are taken on the evaluation frames).
        """
        sim, run = self, self._run
        dot = self._F.dot  # the method: no __array_function__ dispatch (~0.4 us less than np.dot)
        x, xin, out = self._x, self._x_in, self._out
        na = self.coupler.n_aug
        r = memoryview(self._x_raw)
        reads = [(j, self._getters_all[j]) for j in self._fast_slots]
        hist, out_hist = memoryview(x[:na]), memoryview(out[:na])
        wrench = out[na:]
        set_fx, set_fy, set_fz, set_mx, set_my, set_mz = self._wsetters

        if self.gust_feed:
            return self._make_fed_frame()
        if self.rigid:

            def frame() -> bool:
                if sim.inputs:
                    sim._apply_inputs()
                ok = run()
                n = sim._frame = sim._frame + 1
                if n >= sim._next_check:
                    sim._check(x)
                return ok

            return frame

        def frame() -> bool:
            if sim.inputs:
                sim._apply_inputs()
            ok = run()
            for j, get in reads:
                r[j] = get()
            n = sim._frame = sim._frame + 1
            if n >= sim._next_check:  # P is the map of [history_{k-1} | readings_k]: before the update
                sim._check(x)
            dot(xin, out)
            hist[:] = out_hist
            fx, fy, fz, mx, my, mz = wrench.tolist()
            set_fx(fx)
            set_fy(fy)
            set_fz(fz)
            set_mx(mx)
            set_my(my)
            set_mz(mz)
            return ok

        return frame

    def _make_fed_frame(self) -> Callable[[], bool]:
        """The frame of ``_make_frame`` with the gust fed from Python.

        Before ``run()`` JSBSim's gust at the reference point, after it the fed gust readings (one
        slice of the precomputed table, :meth:`set_gust_field`) next to JSBSim's readings.
        """
        sim, run = self, self._run
        dot = self._F.dot
        x, xin, out = self._x, self._x_in, self._out
        na = self.coupler.n_aug
        r = memoryview(self._x_raw)
        reads = [(j, self._getters_all[j]) for j in self._fast_slots]
        hist, out_hist = memoryview(x[:na]), memoryview(out[:na])
        wrench = out[na:]
        set_fx, set_fy, set_fz, set_mx, set_my, set_mz = self._wsetters
        set_n, set_e, set_d = self._gust_setters
        dst = self._feed_dst
        lo_hi = (int(dst[0]), int(dst[-1]) + 1) if dst.size else (0, 0)
        contiguous = dst.size == 0 or bool(np.all(np.diff(dst) == 1))
        x_raw = self._x_raw
        rigid = self.rigid

        def frame() -> bool:
            if sim.inputs:
                sim._apply_inputs()
            i = sim._frame + 1 - sim._feed_frame0
            if not sim._feed_lo <= i < sim._feed_hi:
                sim._feed_chunk(i)
            i -= sim._feed_lo
            gn, ge, gd = sim._feed_ned[i]
            set_n(gn)
            set_e(ge)
            set_d(gd)
            ok = run()
            if contiguous:
                x_raw[lo_hi[0] : lo_hi[1]] = sim._feed_rows[i]
            else:
                x_raw[dst] = sim._feed_rows[i]
            n = sim._frame = sim._frame + 1
            if rigid:
                if n >= sim._next_check:
                    sim._check(x)
                return ok
            for j, get in reads:
                r[j] = get()
            if n >= sim._next_check:
                sim._check(x)
            dot(xin, out)
            hist[:] = out_hist
            fx, fy, fz, mx, my, mz = wrench.tolist()
            set_fx(fx)
            set_fy(fy)
            set_fz(fz)
            set_mx(mx)
            set_my(my)
            set_mz(mz)
            return ok

        return frame

    def set_gust_field(
        self,
        fields: dict,
        t0_s: float | None = None,
        chunk_frames: int = 1200,
        duration_s: float | None = None,
    ) -> GustFeed:
        """The known gust field from now on (needs ``gust_feed=True`` and :meth:`attach`).

        Parameters
        ----------
        fields : dict
            'w' (vertical, + up) and/or 'v' (lateral, + starboard) -> a field of
            :mod:`~.feed` (ft, ft/s TAS); {} for no gust.
        t0_s : float, optional
            Time (s) at which the gust reference point is at field position 0 (default now);
            it moves at the trim true airspeed U.
        chunk_frames : int
            Frames of inputs computed at a time.
        duration_s : float, optional
            The force path (``gust_path``): how long from now (s) the generalized gust forces
            are computed (zero after); default until the field's end has passed the rearmost
            zone, plus 2 s.

        Returns
        -------
        GustFeed
            The feed (its ``input_table`` gives what each ROM gust input receives).
        """
        if not (self.gust_feed and self.coupled):
            raise JSBSimLinkError("set_gust_field needs FlexibleSimulation(gust_feed=True), trimmed")
        fc = self.coupler
        self._gust_loads = None
        lscale = 1.0 if self.config.units == "US" else float(units.si_to_us_length(1.0))
        t0 = self.time_s if t0_s is None else float(t0_s)
        self.feed = GustFeed(
            fields=dict(fields),
            airspeed_fps=self.trim_point.vtrue_fps,
            t0_s=t0,
            inputs=list(fc.fed_inputs),
            input_axes={ch: self.config.gust_axes.get(ch, "w") for ch in fc.fed_inputs},
            offsets_ft=gust_input_offsets(self.model, fc.fed_inputs, lscale),
            heading_rad=float(self.trim_point.body_state[8]),
            reference_offset_ft=self._jsbsim_gust_offset_ft(lscale) if self.gust_forces else 0.0,
            history=self._force_history(fields, t0, lscale, duration_s) if self.gust_forces else None,
        )
        self._feed_frame0, self._feed_time0 = self._frame, self.time_s
        self._feed_chunk_frames = int(chunk_frames)
        self._feed_lo = self._feed_hi = 0
        return self.feed

    def _jsbsim_gust_offset_ft(self, lscale: float) -> float:
        """JSBSim's aerodynamic reference point aft of the model's gust reference point (ft).

        ``metrics/aero-rp-x-in``, structural frame: where the rigid aircraft meets the field on the
        force path (:class:`~aeroelastic_jsbsim.gusts.feed.GustFeed`, ``reference_offset_ft``).
        """
        x_rp = self.link.get("metrics/aero-rp-x-in") / units.IN_PER_FT
        return float(x_rp - float(self.model.gust_reference_x) * lscale)

    def _force_history(
        self, fields: dict, t0_s: float, lscale: float, duration_s: float | None
    ) -> InputHistory:
        """The force path's fed inputs, from now on.

        The generalized gust forces per unit qbar of every mode
        (:func:`~aeroelastic_jsbsim.gusts.response.zone_force_history`, the Mach table's models
        blended with the ROM's weights), sampled at a quarter frame (a frame beyond 30 s).
        """
        from aeroelastic_jsbsim.gusts.response import zone_force_history

        if "v" in fields:
            raise GustFeedError("the gust force path takes vertical gusts only: give gust_path='columns'")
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
        values = np.zeros((t.size, len(names), 3))
        if "w" in fields and self.loads_on:  # the gust's direct loads, rigid or flexible
            from aeroelastic_jsbsim.coupling.loop_loads import gust_load_history

            w = fields["w"].derivatives(u * (t - t0_s))[0]
            qbar = 0.5 * self._rho_trim * u**2
            self._gust_loads = (start, dts, gust_load_history(self._force_models, u, w, dts, qbar))
        if "w" in fields and not self.rigid:
            lv = units.velocity_scale_to_model(self.config.units)
            w = fields["w"].derivatives(u * (t - t0_s))[0] * lv
            col = {f"gust_force_{lab}": i for i, lab in enumerate(m0.mode_labels)}
            for m, weight in self._force_models:
                f = zone_force_history(m, u * lv, w, dts)
                values += weight * f[:, [col[n] for n in names]]
        return InputHistory(names, start, dts, values)

    def _feed_chunk(self, i: int) -> None:
        """Fed rows for frames i .. i + chunk (frame i ends at time0 + i dt)."""
        n = self._feed_chunk_frames
        t = self._feed_time0 + self.link.dt_s * np.arange(i, i + n)
        ned, rows = self.feed.frame_rows(t, self.link.dt_s)
        self._feed_ned = ned.tolist()
        self._feed_rows = np.ascontiguousarray(rows[:, self._feed_src])
        self._feed_lo, self._feed_hi = i, i + n

    def frame_variant(
        self, reads: bool = True, product: bool = True, writes: bool = True
    ) -> Callable[[], bool]:
        """The coupled frame with parts left out, for profiling (``scripts/bench_coupling.py --profile``).

        ``run()``, then the per-frame reads, the matrix product and the six wrench writes where asked,
        without inputs, frame count or evaluation.

        Parameters
        ----------
        reads : bool
            Do the per-frame reads.
        product : bool
            Do the matrix product.
        writes : bool
            Do the six wrench writes.

        Returns
        -------
        callable
            ``frame() -> bool``, False when JSBSim stops.
        """
        if not self.coupled or self.rigid:
            raise JSBSimLinkError("frame_variant needs a trimmed flexible (not rigid) simulation")
        run = self._run
        r = memoryview(self._x_raw)
        gets = [(j, self._getters_all[j]) for j in self._fast_slots] if reads else []
        dot = self._F.dot if product else None
        xin, out = self._x_in, self._out
        wrench = out[self.coupler.n_aug :]
        puts = self._wsetters if writes else []

        def frame() -> bool:
            ok = run()
            for j, get in gets:
                r[j] = get()
            if dot is not None:
                dot(xin, out)
            for put, value in zip(puts, wrench.tolist(), strict=False):
                put(value)
            return ok

        return frame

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
        """Load factor -a_z / g0 at the stations (+1 in level flight)."""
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
    def _evaluate(self, vec: np.ndarray, write: bool) -> None:
        """Published quantities from the frame vector; checks for divergence.

        Writes the ``aeroelastic/`` properties when ``write``.
        """
        pub = self._P @ vec
        if self._gust_loads is not None:
            t0, dts, tab = self._gust_loads
            i = (self.time_s - t0) / dts
            j = int(i)
            if 0 <= j < tab.shape[0] - 1:
                pub[self._n_pub_st :] += tab[j] + (i - j) * (tab[j + 1] - tab[j])
        self.published = pub
        if not math.isfinite(float(pub.sum())):  # a NaN or inf anywhere makes the sum non-finite
            raise SimulationDiverged(f"NaN in the coupled state at t = {self.time_s:.3f} s")
        q = pub[: self.n_q].tolist()
        if max(max(q), -min(q)) > self.divergence_bound:
            raise SimulationDiverged(
                f"elastic response beyond the bound {self.divergence_bound:g} at t = {self.time_s:.3f} s"
            )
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
        t = np.arange(self.time_s, t_end_s + 1e-9, self.link.dt_s)
        for ch in sorted({s.channel for s in self.inputs}):
            d = sum(np.array([s.value_deg(x) for x in t]) for s in self.inputs if s.channel == ch)
            cmd = self._cmd_trim[ch] + d * units.RAD_PER_DEG / self.command_gain[ch]
            bad = np.flatnonzero(np.abs(cmd) > 1.0 + 1e-9)
            if bad.size:
                lim = self.command_gain[ch] * units.DEG_PER_RAD
                out.append(
                    f"{ch} saturates from t = {t[bad[0]]:.2f} s: the input asks for "
                    f"{np.max(np.abs(d)):.4g} deg about trim, the surface stops at +-{lim:.4g} deg"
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
        itself. Cost (flex737, all modes): ``run()``, 12 bound reads, one 64 x 65 ``np.dot`` into a
        preallocated buffer, a 58-double copy, six writes; on publishing frames also the
        ``aeroelastic/`` writes, and every ``evaluate_every`` frames the published vector (6 more
        reads, one product) for logs and the divergence check; every 120 frames the force location
        follows the CG.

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
        pe = self.publish_every
        ev = max(1, self.evaluate_every)
        write = pe > 0 and fr % pe == 0
        if write or fr % ev == 0:
            ga = self._getters_all
            if self.rigid:
                self._x_raw[self._slots_fast] = [ga[k]() for k in self._slots_fast]
            self._x_raw[self._slots_pub] = [g() for g in self._getters_pub]
            self._evaluate(vec, write)
        if fr % 120 == 0:
            self.link.update_force_location()
        nxt = [fr + ev - fr % ev, fr + 120 - fr % 120]
        if pe > 0:
            nxt.append(fr + pe - fr % pe)
        self._next_check = min(nxt)

    @property
    def time_s(self) -> float:
        """JSBSim's simulation time (s)."""
        return self.link.fdm.get_sim_time()

    def close(self) -> None:
        """Close JSBSim and remove the patched aircraft's temporary folder."""
        self.link.close()
        self.aircraft.cleanup()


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
