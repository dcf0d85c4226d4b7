"""Manoeuvres and JSBSim scripts with the flexible aircraft.

ManeuverCase, run_maneuver, run_script, and the case format shared by the command line and
batch files (CASE_KEYS, case_from_values, load_batch, batch_runner).

Results are dataclasses (:class:`ManeuverResult`, :class:`ScriptResult`) with ``to_json()``.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import jsbsim
import numpy as np

from aeroelastic_jsbsim.aircraft.config import AERO_METHODS, AircraftConfigError, load_aircraft_dir
from aeroelastic_jsbsim.coupling.disturbances import (
    InputSignal,
    parse_input,
    set_turbulence,
    start_cosine_gust,
)
from aeroelastic_jsbsim.coupling.logs import CsvLog, elastic_columns, history_columns
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import script_aircraft_name
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimLinkError, TrimResult

FIG3_INPUT = InputSignal("elevator", "doublet", amplitude_deg=2.0, start_s=2.5, period_s=5.0, ramp_s=0.1)
"""The paper's Fig. 3 input: horizontal-tail doublet +-2 deg, 5 s period, from 2.5 s."""


@dataclass
class ManeuverCase:
    """One manoeuvre run. Speeds: ``mach`` or ``kcas`` (kt); angles deg; gust ft/s, ft.

    Gusts: by default JSBSim's own cosine gust (``gust_fps``) and Milspec turbulence
    (``turbulence_severity``). With ``gust_feed`` (implied by ``von_karman_sigma_fps`` > 0)
    the 1-cosine gust, and the von Karman turbulence synthesised from ``turbulence_seed``,
    are fed from Python (:mod:`~.feed`): to JSBSim at the gust reference point and to each
    ROM gust input at its own delay, with exact rates; Milspec is then refused.
    """

    aircraft_dir: str
    altitude_ft: float = 20000.0
    mach: float | None = 0.65
    kcas: float | None = None
    bank_deg: float = 0.0
    load_factor: float | None = None
    inputs: list[InputSignal] = field(default_factory=lambda: [FIG3_INPUT])
    duration_s: float = 15.0
    rigid: bool = False
    gust_fps: float = 0.0
    gust_length_ft: float = 350.0
    gust_start_s: float = 1.0
    gust_lateral: bool = False
    turbulence_severity: int = 0
    turbulence_seed: int = 1
    gust_feed: bool = False  # the gust from Python (gust_feed.py), not JSBSim's cosine gust
    von_karman_sigma_fps: float = 0.0  # vertical von Karman turbulence fed from Python (0: none)
    von_karman_scale_ft: float = 2500.0
    von_karman_max_hz: float | None = None  # band limit (default: the GAF table's k_max, frame Nyquist)
    csv: str | None = None
    output_dir: str | None = None
    divergence_bound: float = 50.0  # largest |elastic displacement| (model units, ft) before stopping
    all_elastic: bool = False  # log every elastic coordinate (default: the first 4)
    allow_mass_mismatch: bool = False  # run a model whose mass/CG/inertia differ from JSBSim's (warned)
    loads: bool = False  # section loads at the monitor stations in the CSV (loop_loads.py)
    aero: str = "ptransform"  # aerodynamic model: 'ptransform', 'roger', 'minimum-state' (aircraft.rom_at)
    lags: int | None = None  # lag roots of an RFA model (None: its default)
    mach_policy: str = "interpolate"  # the p-transform's Mach table: 'interpolate' or 'nearest'


ALPHA_RANGE_DEG = 10.0
"""|alpha - alpha_trim| (deg) beyond which a run warns that the linear ROM is used outside
the small-perturbation range it was built for."""


@dataclass
class ManeuverResult:
    """One manoeuvre's time history.

    ``history`` (frames, columns) with ``columns`` (units in the names, see
    :func:`~.history_columns`); ``csv`` the written file (or None); ``notes`` what the ROM
    build said; ``elastic_columns``, ``load_factor_columns``, ``acceleration_columns``: the
    columns of the elastic coordinates and of the aircraft folder's ``[outputs]`` stations
    (n_z, vertical acceleration); ``warnings`` the limits reached (surface saturation, Mach
    outside the model table, alpha beyond :data:`ALPHA_RANGE_DEG` of trim).
    """

    trim: TrimResult
    columns: list[str]
    history: np.ndarray
    csv: Path | None
    notes: list[str]
    elastic_columns: list[str]
    load_factor_columns: list[str]
    acceleration_columns: list[str]
    warnings: list[str] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        """One column of the history.

        Parameters
        ----------
        name : str
            The column (``nz_pilot_g``, ``q_deg_s``, ...; ``columns``).

        Returns
        -------
        numpy.ndarray, shape (frames,)
            Its values, in the unit its name carries.
        """
        return self.history[:, self.columns.index(name)]

    def summary(self) -> dict[str, tuple[float, float]]:
        """(min, max) of the load factors of the ``[outputs]`` stations and of the pitch rate.

        Returns
        -------
        dict of str to (float, float)
            Column -> (min, max).
        """
        cols = [c for c in [*self.load_factor_columns, "q_deg_s"] if c in self.columns]
        return {c: (float(self.column(c).min()), float(self.column(c).max())) for c in cols}

    def to_json(self) -> dict:
        """Trim, file, notes, warnings, columns, frame count and :meth:`summary` (not the history).

        Returns
        -------
        dict
            JSON-ready.
        """
        trim = dataclasses.asdict(self.trim)
        trim["throttle_norm"] = list(trim["throttle_norm"])
        return {
            "trim": trim,
            "csv": None if self.csv is None else str(self.csv),
            "notes": list(self.notes),
            "warnings": list(self.warnings),
            "columns": list(self.columns),
            "frames": int(self.history.shape[0]),
            "summary": {c: {"min": lo, "max": hi} for c, (lo, hi) in self.summary().items()},
        }


def run_maneuver(case: ManeuverCase) -> ManeuverResult:
    """Trim, run ``duration_s`` with the inputs and disturbances, log every frame.

    Parameters
    ----------
    case : ManeuverCase
        ``case.csv`` is written to ``.partial`` as it goes and renamed at the end; a failing
        run leaves the partial file ending in ``# FAILED: ...`` and raises.

    Returns
    -------
    ManeuverResult

    Examples
    --------
    >>> res = run_maneuver(ManeuverCase("aircraft/flex737", duration_s=5.0))  # doctest: +SKIP
    >>> res.summary()["nz_cg_g"]  # doctest: +SKIP
    """
    cfg = load_aircraft_dir(case.aircraft_dir)
    unknown = sorted({s.channel for s in case.inputs} - {k for k, c in cfg.controls.items() if c.command})
    if unknown:
        raise AircraftConfigError(
            f"input channel(s) {unknown} are not controls with a command_property in {cfg.folder.name}'s TOML"
        )
    feed = case.gust_feed or case.von_karman_sigma_fps > 0.0
    if feed and case.turbulence_severity:
        raise ValueError(
            "turbulence (JSBSim's Milspec) and the Python-fed gust (gust_feed, von_karman_sigma_fps) "
            "would count the turbulence twice: give one"
        )
    sim = FlexibleSimulation(
        cfg,
        rigid=case.rigid,
        output_dir=case.output_dir,
        evaluate_every=1,
        publish_every=0,
        divergence_bound=case.divergence_bound,
        allow_mass_mismatch=case.allow_mass_mismatch,
        gust_feed=feed,
        gust_path="columns" if case.gust_lateral else "auto",  # the force path is vertical only
        aero=case.aero,
        n_lags=case.lags,
        mach_policy=case.mach_policy,
        loads=case.loads,
    )
    log = None
    try:
        res = sim.trim(
            case.altitude_ft,
            mach=case.mach if case.kcas is None else None,
            kcas=case.kcas,
            bank_deg=case.bank_deg,
            load_factor=case.load_factor,
        )
        sim.set_inputs(case.inputs)
        warnings = list(sim.warnings) + sim.input_saturation(case.duration_s)
        if case.turbulence_severity:
            set_turbulence(sim.link, case.turbulence_severity, seed=case.turbulence_seed)
        if feed:
            sim.set_gust_field(_fed_fields(case, sim))
        cols, row = history_columns(sim, None if case.all_elastic else 4)
        log = CsvLog(case.csv, cols) if case.csv else None
        rows = [row()]
        if log:
            log.row(rows[0])
        gust_done = case.gust_fps == 0.0 or feed
        while sim.time_s < case.duration_s - 1e-9:
            if not gust_done and sim.time_s >= case.gust_start_s:
                start_cosine_gust(
                    sim.link,
                    case.gust_fps,
                    case.gust_length_ft,
                    sim.trim_point.vtrue_fps,
                    vertical=not case.gust_lateral,
                )
                gust_done = True
            sim.step()
            r = row()
            rows.append(r)
            if log:
                log.row(r)
        path = log.finish() if log else None
        hist = np.array(rows)
        da = hist[:, cols.index("alpha_deg")] - np.degrees(res.alpha_rad)
        k = int(np.argmax(np.abs(da)))
        if abs(da[k]) > ALPHA_RANGE_DEG:
            warnings.append(
                f"alpha reaches {hist[k, cols.index('alpha_deg')]:.1f} deg at t = {hist[k, 0]:.2f} s, "
                f"{da[k]:+.1f} deg from trim: the linear ROM is outside its small-perturbation range"
            )
        return ManeuverResult(
            trim=res,
            columns=cols,
            history=hist,
            csv=path,
            notes=list(sim.notes),
            elastic_columns=[c for c in elastic_columns(sim.elastic_labels) if c in cols],
            load_factor_columns=[f"nz_{s}_g" for s in cfg.load_factor_stations],
            acceleration_columns=[f"az_{s}_ft_s2" for s in cfg.acceleration_stations],
            warnings=warnings,
        )
    except Exception as exc:
        if log:
            log.fail(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        raise
    finally:
        sim.close()


def turbulence_band_limit_hz(sim: FlexibleSimulation) -> float:
    """Default band limit of fed turbulence (Hz).

    The lower of the frame's Nyquist frequency and the top of the model's GAF table,
    f = k_max U / (2 pi b). Above k_max the ROM's gust forces are extrapolated, and its lag-free
    gust columns pass the gust-rate spectrum (rising as f^(1/3) for von Karman) straight to the
    station accelerations; the turbulence above it carries under 1 % of the gust variance
    (flex737).

    Parameters
    ----------
    sim : FlexibleSimulation
        Attached (its ROM, frame interval and true airspeed).

    Returns
    -------
    float
        The band limit (Hz).
    """
    lv = 1.0 if sim.config.units == "US" else 0.3048
    u_model = sim.trim_point.vtrue_fps * lv
    f_table = float(np.max(sim.model.k)) * u_model / (2.0 * np.pi * float(sim.model.ref_length))
    return min(0.5 / sim.link.dt_s, f_table)


def _fed_fields(case: ManeuverCase, sim: FlexibleSimulation) -> dict:
    """The Python-fed gust fields of a case (:mod:`~.feed`), field x = 0 at the reference point now.

    The 1-cosine gust's front reaches it at ``gust_start_s``; the von Karman record covers the run
    and the distance to the rearmost gust input.
    """
    from aeroelastic_jsbsim.gusts.feed import OneMinusCosineField, SampledField, SumField
    from aeroelastic_jsbsim.gusts.fields import synthesize_von_karman

    u = sim.trim_point.vtrue_fps
    fields: dict[str, list] = {}
    if case.gust_fps != 0.0:
        front = u * max(case.gust_start_s - sim.time_s, 0.0)
        axis = "v" if case.gust_lateral else "w"
        fields.setdefault(axis, []).append(OneMinusCosineField(case.gust_length_ft, case.gust_fps, front))
    if case.von_karman_sigma_fps > 0.0:
        dx = u * sim.link.dt_s / 4.0
        length = u * (case.duration_s + 2.0) + 4.0 * case.von_karman_scale_ft
        rec = synthesize_von_karman(
            length, dx, case.von_karman_sigma_fps, case.turbulence_seed, case.von_karman_scale_ft
        )
        f_max = case.von_karman_max_hz or turbulence_band_limit_hz(sim)
        fields.setdefault("w", []).append(SampledField.from_frozen(rec, f_max / u))
    return {k: v[0] if len(v) == 1 else SumField(tuple(v)) for k, v in fields.items()}


COUPLING_MIN_KCAS = 100.0
"""Calibrated airspeed (kt) below which :func:`run_script` keeps the aircraft rigid: the
ROMs are built for flight (the lowest Mach of flex737's table is 0.3); on the ground or at
taxi speeds the p-transform at V ~ 0 is meaningless (docs/howto/jsbsim-script.md)."""


@dataclass(frozen=True)
class ScriptResult:
    """A JSBSim script run.

    When the coupling attached (s, or None), start and end times (s), the final state (ft, deg,
    ft/s), the CSV written (or None), the airspeed above which the coupling may attach (kt) and the
    warnings.
    """

    script: str
    rigid: bool
    attached_at_s: float | None
    end_time_s: float
    start_time_s: float
    altitude_ft: float
    theta_deg: float
    phi_deg: float
    psi_deg: float
    vtrue_fps: float
    latitude_deg: float
    longitude_deg: float
    csv: str | None
    notes: tuple[str, ...]
    couple_above_kcas: float = 100.0
    warnings: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """Every field, JSON-ready (``run --json``).

        Returns
        -------
        dict
            The fields by name.
        """
        out = dataclasses.asdict(self)
        out["notes"] = list(self.notes)
        out["warnings"] = list(self.warnings)
        return out


def run_script(
    script: str | os.PathLike,
    aircraft_dir: str | os.PathLike,
    rigid: bool = False,
    csv: str | os.PathLike | None = None,
    output_dir: str | os.PathLike | None = None,
    progress: Callable[[float], None] | None = None,
    couple_above_kcas: float = COUPLING_MIN_KCAS,
    all_elastic: bool = False,
    allow_mass_mismatch: bool = False,
) -> ScriptResult:
    """Run a JSBSim script with the flexible model attached to its aircraft.

    Events, ``<output>`` directives and conditions run as in JSBSim (the ``aeroelastic/``
    properties are declared in the augmented aircraft, so outputs can log them). The coupling is
    attached at the first frame where (1) the script's trim has completed
    (``simulation/trim-completed``; scripts trim in an event; a script without
    ``do_simple_trim`` needs no trim), (2) no gear carries weight (``gear/wow`` 0) and (3) the
    calibrated airspeed is at least ``couple_above_kcas``. Before that the aircraft is rigid
    (ground phases, take-off roll); once attached the coupling stays on. At the attach the
    model's rigid-body properties are checked against JSBSim's (:func:`~.check_mass`).

    Parameters
    ----------
    script : str or path-like
        The JSBSim script (.xml).
    aircraft_dir : str or path-like
        The aircraft folder, or a built-in aircraft's name; its JSBSim aircraft must be the
        script's.
    rigid : bool
        Never attach the coupling.
    csv : str or path-like, optional
        The CSV time history to write (``-``: stdout).
    output_dir : str or path-like, optional
        Folder for JSBSim's own ``<output>`` files.
    progress : callable, optional
        ``progress(t_s)`` is called every 1200 frames.
    couple_above_kcas : float
        Calibrated airspeed (kt) from which the coupling may attach (default
        :data:`COUPLING_MIN_KCAS`).
    all_elastic : bool
        Log every elastic coordinate (default the first 4).
    allow_mass_mismatch : bool
        Make a rigid-body mismatch with JSBSim a warning instead of an error.

    Returns
    -------
    ScriptResult
        When the coupling attached (``attached_at_s``, None: never), the final state, the CSV.

    Examples
    --------
    >>> out = run_script("737_cruise.xml", "flex737")  # doctest: +SKIP
    >>> out.attached_at_s  # doctest: +SKIP
    """
    cfg = load_aircraft_dir(aircraft_dir)
    name = script_aircraft_name(script)
    if name != cfg.jsbsim_aircraft:
        raise AircraftConfigError(
            f"script {Path(script).name} uses aircraft {name!r}; "
            f"{cfg.folder.name} is built on {cfg.jsbsim_aircraft!r}"
        )
    trims = "do_simple_trim" in Path(script).read_text()
    sim = FlexibleSimulation(
        cfg,
        rigid=rigid,
        script=script,
        output_dir=output_dir,
        publish_every=1,
        evaluate_every=1,
        allow_mass_mismatch=allow_mass_mismatch,
    )
    f = sim.link.fdm
    done = sim.link.node("simulation/trim-completed").get_double_value
    wow = sim.link.node("gear/wow").get_double_value
    vc = sim.link.node("velocities/vc-kts").get_double_value
    log = None
    attached_at = None
    try:
        cols, row = history_columns(sim, None if all_elastic else 4)
        log = CsvLog(csv, cols) if csv else None
        end = f.get_property_value("simulation/sim-time-sec")
        while True:
            try:
                going = sim.step()
            except jsbsim.BaseError as exc:  # JSBSim's own exceptions (e.g. LogExceptionError)
                msg = f"JSBSim stopped {Path(script).name} at t = {sim.time_s:.3f} s: {exc}"
                raise JSBSimLinkError(msg) from None
            if not going:
                break
            if not sim.coupled and (done() > 0.5 or not trims) and wow() < 0.5 and vc() >= couple_above_kcas:
                sim.attach()
                attached_at = sim.time_s
                sim.notes.append(f"coupling attached at t = {attached_at:.3f} s, {vc():.1f} KCAS")
            if log:
                log.row(row())
            if progress and sim.frame_count % 1200 == 0:
                progress(sim.time_s)
        path = log.finish() if log else None
    except Exception as exc:
        if log:
            log.fail(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        sim.close()
        raise
    out = ScriptResult(
        script=str(script),
        rigid=rigid,
        attached_at_s=attached_at,
        end_time_s=sim.time_s,
        start_time_s=end,
        altitude_ft=f["position/h-sl-ft"],
        theta_deg=f["attitude/theta-deg"],
        phi_deg=f["attitude/phi-deg"],
        psi_deg=f["attitude/psi-deg"],
        vtrue_fps=f["velocities/vt-fps"],
        latitude_deg=f["position/lat-geod-deg"],
        longitude_deg=f["position/long-gc-deg"],
        csv=str(path) if path else None,
        notes=tuple(sim.notes),
        couple_above_kcas=couple_above_kcas,
        warnings=tuple(sim.warnings),
    )
    sim.close()
    return out


# ---------------------------------------------------------------------------------------
# The case format: one table of keys, limits and units for the command line and batches
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CaseKey:
    """One manoeuvre setting: its batch key and the :class:`ManeuverCase` field it sets.

    The key is the command-line option without ``--``, with ``_``; with its type, limits, unit and
    default.
    """

    key: str
    field: str
    kind: type
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""
    help: str = ""

    def describe_range(self) -> str:
        """The accepted range in words (``"> 0 and <= 5"``, ``"true or false"``).

        Returns
        -------
        str
            The range.
        """
        if self.kind is bool:
            return "true or false"
        lo = "" if self.lo is None else f"{'>' if self.lo_open else '>='} {self.lo:g}"
        hi = "" if self.hi is None else f"{'<' if self.hi_open else '<='} {self.hi:g}"
        return " and ".join(x for x in (lo, hi) if x) or "finite"

    def check(self, value):
        """The value converted to ``kind``.

        Parameters
        ----------
        value : object
            The value from a batch file or the command line.

        Returns
        -------
        object
            The value, converted (an integer-valued float to int for an int key).

        Raises
        ------
        ValueError
            The type or the range is wrong (without the key: the caller names it).
        """
        if self.kind is bool:
            if not isinstance(value, bool):
                raise ValueError(f"expected true or false, got {value!r}")
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"expected a number, got {value!r}")
        if self.kind is int and not float(value).is_integer():
            raise ValueError(f"expected an integer, got {value!r}")
        v = self.kind(value) if math.isfinite(value) else float(value)
        bad = not math.isfinite(v)
        if self.lo is not None:
            bad |= v <= self.lo if self.lo_open else v < self.lo
        if self.hi is not None:
            bad |= v >= self.hi if self.hi_open else v > self.hi
        if bad:
            raise ValueError(f"{value!r} is out of range: must be {self.describe_range()}")
        return v


_K = CaseKey
CASE_KEYS: dict[str, CaseKey] = {
    k.key: k
    for k in (
        _K(
            "altitude_ft",
            "altitude_ft",
            float,
            -1000.0,
            100000.0,
            unit="ft",
            help="trim altitude above sea level",
        ),
        _K("mach", "mach", float, 0.0, 5.0, lo_open=True, help="trim Mach number (or kcas)"),
        _K("kcas", "kcas", float, 0.0, 1000.0, lo_open=True, unit="kt", help="trim calibrated airspeed"),
        _K("bank_deg", "bank_deg", float, -80.0, 80.0, unit="deg", help="bank of a steady turn (0: level)"),
        _K(
            "load_factor",
            "load_factor",
            float,
            0.0,
            9.0,
            lo_open=True,
            unit="g",
            help="pull-up trim at this load factor (not with bank_deg)",
        ),
        _K("duration_s", "duration_s", float, 0.0, 36000.0, lo_open=True, unit="s", help="simulated time"),
        _K("rigid", "rigid", bool, help="JSBSim alone (no elastic increments)"),
        _K(
            "gust_fps",
            "gust_fps",
            float,
            -300.0,
            300.0,
            unit="ft/s",
            help="1-cosine gust amplitude, upward (0: none)",
        ),
        _K(
            "gust_length_ft",
            "gust_length_ft",
            float,
            0.0,
            10000.0,
            lo_open=True,
            unit="ft",
            help="gust gradient length H",
        ),
        _K("gust_start_s", "gust_start_s", float, 0.0, unit="s", help="gust start time"),
        _K("gust_lateral", "gust_lateral", bool, help="the gust is lateral (else vertical)"),
        _K("turbulence", "turbulence_severity", int, 0, 7, help="Milspec turbulence severity (0: off)"),
        _K("seed", "turbulence_seed", int, 0, 2**31 - 1, help="turbulence random seed"),
        _K(
            "gust_feed",
            "gust_feed",
            bool,
            help="feed the 1-cosine gust from Python to JSBSim and to every ROM gust input at its delay",
        ),
        _K(
            "von_karman_sigma_fps",
            "von_karman_sigma_fps",
            float,
            0.0,
            300.0,
            unit="ft/s",
            help="RMS of vertical von Karman turbulence (L = 2500 ft) fed from Python, from seed (0: none)",
        ),
        _K(
            "von_karman_max_hz",
            "von_karman_max_hz",
            float,
            0.0,
            lo_open=True,
            unit="Hz",
            help="band limit of the fed turbulence (default: the GAF table's k_max, at most the Nyquist)",
        ),
        _K(
            "divergence_bound",
            "divergence_bound",
            float,
            0.0,
            lo_open=True,
            unit="ft",
            help="stop when an elastic displacement exceeds this",
        ),
        _K("all_elastic", "all_elastic", bool, help="log every elastic coordinate (else the first 4)"),
        _K("loads", "loads", bool, help="log the section loads at the model's monitor stations"),
        _K(
            "allow_mass_mismatch",
            "allow_mass_mismatch",
            bool,
            help="run although the model's mass, CG or inertia differ from JSBSim's by > 2 % (warned)",
        ),
        _K("lags", "lags", int, 1, 64, help="lag roots of an RFA aero model (default: the method's)"),
    )
}
"""Batch keys (also the command-line options, ``--altitude-ft`` for ``altitude_ft``) and
their limits; ``name``, ``input`` (a list of input specs) and ``aero`` (one of
:data:`~.AERO_METHODS`) are the other batch keys."""

BATCH_KEYS = ("name", "input", "aero", *CASE_KEYS)


def option_type(key: str) -> Callable[[str], float]:
    """An argparse ``type`` that checks the option against :data:`CASE_KEYS`.

    Parameters
    ----------
    key : str
        The case key (``altitude_ft``).

    Returns
    -------
    callable
        str -> the checked value; raises ``argparse.ArgumentTypeError`` naming the range.
    """
    import argparse

    spec = CASE_KEYS[key]

    def parse(text: str):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        try:
            return spec.check(int(v) if spec.kind is int and v.is_integer() else v)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = spec.kind.__name__
    return parse


def _parse_inputs(value) -> list[InputSignal]:
    if isinstance(value, str):
        raise ValueError(f"'input' must be a list of input specs, e.g. [{value!r}], not a string")
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"'input' must be a list of input spec strings, got {value!r}")
    return [parse_input(v) for v in value]


def case_from_values(
    values: dict, aircraft_dir: str, csv: str | None = None, output_dir: str | None = None
) -> ManeuverCase:
    """A validated :class:`ManeuverCase` from batch keys.

    Parameters
    ----------
    values : dict
        Batch keys -> values (``input`` a list of specs or of :class:`~.InputSignal`).
    aircraft_dir : str
        The aircraft folder or built-in name.
    csv : str, optional
        The case's CSV.
    output_dir : str, optional
        Folder for JSBSim's own output files.

    Returns
    -------
    ManeuverCase
        The case.

    Raises
    ------
    ValueError
        A key unknown, of the wrong type or out of range (the message names it).
    """
    kw: dict = {}
    for key, v in values.items():
        if key in ("name",):
            continue
        if key == "input":
            if v is None:
                continue
            kw["inputs"] = v if v and isinstance(v[0], InputSignal) else _parse_inputs(v)
            continue
        if key == "aero":
            if v not in AERO_METHODS:
                raise ValueError(f"aero: must be one of {', '.join(AERO_METHODS)}, got {v!r}")
            kw["aero"] = v
            continue
        spec = CASE_KEYS.get(key)
        if spec is None:
            near = difflib.get_close_matches(key, BATCH_KEYS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise ValueError(f"unknown key {key!r}{hint}; expected one of {', '.join(BATCH_KEYS)}")
        if v is None and key in ("mach", "kcas", "load_factor", "lags"):
            kw[spec.field] = None
            continue
        try:
            kw[spec.field] = spec.check(v)
        except ValueError as exc:
            raise ValueError(f"{key}: {exc}") from None
    if kw.get("mach") is not None and kw.get("kcas") is not None:
        raise ValueError("give mach or kcas, not both")
    if kw.get("kcas") is not None:
        kw["mach"] = None
    if kw.get("lags") is not None and kw.get("aero", "ptransform") == "ptransform":
        raise ValueError("lags: apply to aero roger or minimum-state, not the p-transform")
    if kw.get("load_factor") is not None and kw.get("bank_deg", 0.0) != 0.0:
        raise ValueError(
            "give load_factor (a pull-up) or bank_deg (a steady turn, load factor 1/cos(bank)), not both"
        )
    return ManeuverCase(aircraft_dir=str(aircraft_dir), csv=csv, output_dir=output_dir, **kw)


_NAME_OK = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*\Z")


def load_batch(
    path: str | os.PathLike,
    aircraft_dir: str,
    out_dir: str | os.PathLike,
    defaults: dict | None = None,
    output_dir: str | None = None,
) -> list[tuple[str, ManeuverCase]]:
    """Read and validate a batch file before anything runs.

    Parameters
    ----------
    path : path
        JSON: a list of case objects, or ``{"defaults": {...}, "cases": [...]}``. Keys
        ``BATCH_KEYS`` (docs/reference/batch-cases.md); ``name`` defaults to ``case001``, ...
    aircraft_dir : str
        The aircraft folder (the same for every case).
    out_dir : path
        Output folder: case ``NAME`` writes ``out_dir/NAME.csv``.
    defaults : dict, optional
        Batch keys applied to every case under the file's own ``defaults`` and the case's
        keys (the command-line options).
    output_dir : str, optional
        JSBSim's output folder for every case.

    Returns
    -------
    list of (name, ManeuverCase)

    Raises
    ------
    ValueError
        Every problem found, in one line: the file, then each case by index (from 1) and
        name with what is wrong (unknown keys, types, ranges, input specs, duplicate names).
    """
    p = Path(path)
    try:
        spec = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{p}: not JSON: {exc}") from None
    file_defaults: dict = {}
    if isinstance(spec, dict):
        if not spec:
            raise ValueError(f'{p}: empty object; expected a list of cases or {{"cases": [...]}}')
        extra = sorted(set(spec) - {"cases", "defaults"})
        if extra or "cases" not in spec:
            raise ValueError(
                f"{p}: an object needs a 'cases' list (and optional 'defaults'); unexpected keys {extra}"
                if extra
                else f"{p}: no 'cases' list"
            )
        file_defaults = spec.get("defaults", {})
        if not isinstance(file_defaults, dict):
            raise ValueError(f"{p}: 'defaults' must be an object of case keys")
        spec = spec["cases"]
    if not isinstance(spec, list):
        raise ValueError(f"{p}: expected a list of case objects, got {type(spec).__name__}")
    if not spec:
        raise ValueError(f"{p}: the case list is empty")
    base = {**(defaults or {}), **file_defaults}
    if "name" in file_defaults:
        raise ValueError(f"{p}: 'defaults' cannot set 'name'")
    errors: list[str] = []
    out: list[tuple[str, ManeuverCase]] = []
    seen: dict[str, int] = {}
    for i, c in enumerate(spec, 1):
        if not isinstance(c, dict):
            errors.append(f"case {i}: expected an object, got {json.dumps(c)[:40]}")
            continue
        name = c.get("name", f"case{i:03d}")
        label = f"case {i} ({name!r})"
        if name in ("summary",):
            errors.append(f"{label}: the name 'summary' is taken by the batch's summary.csv/summary.json")
            continue
        if not isinstance(name, str) or not _NAME_OK.match(name):
            errors.append(
                f"{label}: name must be letters, digits, '.', '_' or '-' (a file name), got {name!r}"
            )
            continue
        if name in seen:
            errors.append(f"cases {seen[name]} and {i} are both named {name!r} (each case writes NAME.csv)")
            continue
        seen[name] = i
        vals = dict(base)
        if any(k in c for k in ("mach", "kcas")):  # a case's speed replaces the default speed
            vals.pop("mach", None)
            vals.pop("kcas", None)
        vals.update(c)
        try:
            case = case_from_values(vals, aircraft_dir, str(Path(out_dir) / f"{name}.csv"), output_dir)
        except ValueError as exc:
            errors.append(f"{label}: {exc}")
            continue
        out.append((name, case))
    if errors:
        more = f" (and {len(errors) - 3} more)" if len(errors) > 3 else ""
        raise ValueError(f"{p}: " + "; ".join(errors[:3]) + more)
    return out


def batch_runner(case: ManeuverCase) -> dict:
    """One batch case on a worker (:func:`~.run_batch`): run it and write its CSV.

    Parameters
    ----------
    case : ManeuverCase
        The case (its ``csv`` set).

    Returns
    -------
    dict
        ``trim`` (the trim values), ``peaks`` (the peak |value| of each output column) and
        ``warnings``.
    """
    out = run_maneuver(case)
    tr = out.trim
    trim = {
        "mode": tr.mode,
        "altitude_ft": tr.altitude_ft,
        "mach": tr.mach,
        "kcas": tr.kcas,
        "alpha_deg": math.degrees(tr.alpha_rad),
        "theta_deg": math.degrees(tr.theta_rad),
        "phi_deg": math.degrees(tr.phi_rad),
        "elevator_deg": math.degrees(tr.elevator_rad),
        "throttle_norm": tr.throttle_norm[0],
    }
    h = out.history
    peaks = {c: float(np.max(np.abs(h[:, j]))) for j, c in enumerate(out.columns) if c != "time_s"}
    return {"trim": trim, "peaks": peaks, "warnings": list(out.warnings)}
