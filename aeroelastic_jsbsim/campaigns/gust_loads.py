"""CS-25 gust loads with the flexible aircraft in JSBSim: discrete gust sweep, turbulence statistics.

The tuned discrete gust sweep of CS-25.341(a) and the statistics of continuous turbulence
(CS-25.341(b)).

``docs/method.md §11``. The design weights come from the aircraft TOML's ``[certification]``
table (:func:`certification_from_config`); U_ds = U_ref F_g (H / 350)^(1/6) in EAS from
:mod:`~.gusts.fields`, turned into TAS at the case altitude (:func:`~.units.eas_to_tas_fps`). Each
case is a manoeuvre with the gust fed from Python (:mod:`~aeroelastic_jsbsim.gusts.feed`: JSBSim at the gust
reference point, every ROM gust input at its own delay), run on all cores or a Dask cluster by
:func:`~.envelope.run_campaign` (one flight condition or an envelope, :func:`envelope_grid`).
The peak increments from the 1 g trim of each output, per gradient H, give the critical H of
each output (:func:`peak_table`).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import AircraftConfig, AircraftConfigError, with_mass_case
from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, ManeuverResult
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.gusts.fields import GustSpec, design_gust_velocity_eas_fps, flight_profile_alleviation

DEFAULT_GRADIENTS_FT = (30.0, 50.0, 75.0, 100.0, 130.0, 170.0, 210.0, 250.0, 300.0, 350.0)
"""Gust gradients H (ft) of the default sweep: 10 values from 30 to 350 ft (CS-25.341(a)(3))."""

GUST_START_S = 0.5
"""Time (s) at which the gust front reaches the gust reference point."""

SETTLE_S = 2.5
"""Time (s) run after the gust has passed the reference point (the short-period response)."""


@dataclass(frozen=True)
class CertificationWeights:
    """The ``[certification]`` table: design weights (lb), Z_mo (ft) and their source."""

    mtow_lb: float
    mlw_lb: float
    mzfw_lb: float
    zmo_ft: float
    source: str = ""
    vc_keas: float | None = None  # design cruising speed V_C, kt EAS (CS-25.335(a))
    mc: float | None = None  # design cruising Mach M_C
    vd_keas: float | None = None  # design dive speed V_D, kt EAS (CS-25.335(b))
    md: float | None = None  # design dive Mach M_D

    def speed_limits(self, at_vd: bool = False) -> tuple[float, float]:
        """(V kt EAS, Mach) bounding the envelope: V_C/M_C, or V_D/M_D for the gusts at V_D.

        Parameters
        ----------
        at_vd : bool
            V_D/M_D (CS-25.335(b)) instead of V_C/M_C (CS-25.335(a)).

        Returns
        -------
        v_keas : float
            The speed limit (kt EAS).
        mach : float
            The Mach limit.

        Raises
        ------
        AircraftConfigError
            When the ``[certification]`` table lacks the speeds (naming the keys).

        Examples
        --------
        >>> w = CertificationWeights(170000.0, 145000.0, 138000.0, 41000.0, vc_keas=340.0, mc=0.82)
        >>> w.speed_limits()
        (340.0, 0.82)
        """
        v, m = (self.vd_keas, self.md) if at_vd else (self.vc_keas, self.mc)
        if v is None or m is None:
            keys = "vd_keas, md" if at_vd else "vc_keas, mc"
            raise AircraftConfigError(
                f"the TOML's [certification] has no {keys}: an envelope campaign is clipped to them"
            )
        return v, m

    def alleviation(self, altitude_ft: float) -> float:
        """F_g at ``altitude_ft`` (:func:`~aeroelastic_jsbsim.gusts.fields.flight_profile_alleviation`).

        Parameters
        ----------
        altitude_ft : float
            Altitude (ft).

        Returns
        -------
        float
            The flight profile alleviation factor F_g, CS-25.341(a)(6).

        Examples
        --------
        >>> w = CertificationWeights(174200.0, 146300.0, 138300.0, 41000.0)
        >>> 0 < w.alleviation(0.0) < w.alleviation(41000.0) == 1.0
        True
        """
        return flight_profile_alleviation(self.mtow_lb, self.mlw_lb, self.mzfw_lb, self.zmo_ft, altitude_ft)


def certification_from_config(config: AircraftConfig) -> CertificationWeights:
    """The aircraft TOML's ``[certification]`` table.

    Keys ``mtow_lb``, ``mlw_lb``, ``mzfw_lb`` (lb), ``zmo_ft`` (ft) and ``source`` (text).

    Parameters
    ----------
    config : AircraftConfig
        The aircraft (:func:`~aeroelastic_jsbsim.aircraft.config.load_aircraft_dir`).

    Returns
    -------
    CertificationWeights
        The design weights, Z_mo and their source.

    Raises
    ------
    AircraftConfigError
        Naming the TOML and the key: the table or a key missing, or a value out of range.
    """
    tab = config.raw.get("certification")
    where = f"{config.folder.name}'s TOML [certification]"
    if not isinstance(tab, dict):
        raise AircraftConfigError(
            f"{config.folder.name}'s TOML has no [certification] table (mtow_lb, mlw_lb, mzfw_lb, zmo_ft): "
            "gust loads need the design weights for F_g"
        )
    vals = {}
    for key in ("mtow_lb", "mlw_lb", "mzfw_lb", "zmo_ft"):
        v = tab.get(key)
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
            raise AircraftConfigError(f"{where}: {key} must be a positive number, got {v!r}")
        vals[key] = float(v)
    for key in ("mlw_lb", "mzfw_lb"):
        if vals[key] > vals["mtow_lb"]:
            raise AircraftConfigError(f"{where}: {key} = {vals[key]:g} exceeds mtow_lb = {vals['mtow_lb']:g}")
    for key in ("vc_keas", "mc", "vd_keas", "md"):
        if key in tab:
            v = tab[key]
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
                raise AircraftConfigError(f"{where}: {key} must be a positive number, got {v!r}")
            vals[key] = float(v)
    for lo, hi in (("vc_keas", "vd_keas"), ("mc", "md")):
        if lo in vals and hi in vals and vals[hi] <= vals[lo]:
            raise AircraftConfigError(f"{where}: {hi} = {vals[hi]:g} must exceed {lo} = {vals[lo]:g}")
    return CertificationWeights(**vals, source=str(tab.get("source", "")))


def equivalent_airspeed_kt(altitude_ft: float, mach: float) -> float:
    """Equivalent airspeed (kt) of Mach ``mach`` at ``altitude_ft`` in the ISA.

    Parameters
    ----------
    altitude_ft : float
        Pressure altitude (ft, ISA).
    mach : float
        Mach number.

    Returns
    -------
    float
        EAS = TAS sqrt(rho / rho_0) (kt).

    Examples
    --------
    >>> round(equivalent_airspeed_kt(0.0, 0.5), 1)  # sea level: EAS = TAS = 0.5 a_0
    330.7
    """
    tas = estimated_tas_fps(altitude_ft, mach, None)
    return tas * math.sqrt(units.isa_density_ratio(altitude_ft)) / units.FPS_PER_KT


@dataclass(frozen=True)
class FlightPoint:
    """One point of an envelope campaign.

    Altitude (ft), Mach and mass case ('' for the aircraft folder's own loading).
    """

    altitude_ft: float
    mach: float
    mass_case: str = ""

    @property
    def name(self) -> str:
        """``h25000_M0.650`` (and ``_<mass case>``): the prefix of its cases' names."""
        tail = f"_{self.mass_case}" if self.mass_case else ""
        return f"h{self.altitude_ft:05.0f}_M{self.mach:.3f}{tail}"


def envelope_limits(weights: CertificationWeights, at_vd: bool = False) -> tuple[float, float, str]:
    """The speeds an envelope is clipped to: (kt EAS, Mach, "C" or "D").

    V_D/M_D when the TOML has them (the gusts between V_C and V_D with the interpolated
    U_ref, :func:`reference_velocity_factor`) or with ``at_vd``; else V_C/M_C.

    Parameters
    ----------
    weights : CertificationWeights
        The ``[certification]`` table (its V_C/M_C and V_D/M_D).
    at_vd : bool
        Clip to V_D/M_D even when the table would otherwise give V_C/M_C (then it must have them).

    Returns
    -------
    v_keas : float
        The speed limit (kt EAS).
    mach : float
        The Mach limit.
    tag : str
        "C" or "D": which limits they are.

    Raises
    ------
    AircraftConfigError
        When the ``[certification]`` table lacks the speeds (naming the keys).

    Examples
    --------
    >>> w = CertificationWeights(170000.0, 145000.0, 138000.0, 41000.0, vc_keas=340.0, mc=0.82)
    >>> envelope_limits(w)
    (340.0, 0.82, 'C')
    """
    to_vd = at_vd or (weights.vd_keas is not None and weights.md is not None)
    v, m = weights.speed_limits(to_vd)
    return v, m, "D" if to_vd else "C"


def envelope_grid(
    weights: CertificationWeights, altitudes_ft, machs, at_vd: bool = False, mass_cases=("",)
) -> tuple[list[FlightPoint], list[tuple[FlightPoint, str]]]:
    """The points of altitudes x Mach numbers (x mass cases) inside the design envelope.

    The envelope reaches V_D/M_D: between V_C and V_D a point's reference gust velocity is
    interpolated (:func:`reference_velocity_factor`, CS-25.341(a)(5)(iii)). A TOML without
    ``vd_keas``/``md`` clips the grid to V_C/M_C (the gust at V_C only).

    Parameters
    ----------
    weights : CertificationWeights
        The ``[certification]`` table (its speed limits, :func:`envelope_limits`).
    altitudes_ft : sequence of float
        Altitudes (ft, ISA).
    machs : sequence of float
        Mach numbers.
    at_vd : bool
        Clip to V_D/M_D (see :func:`envelope_limits`).
    mass_cases : sequence of str
        Mass cases of the aircraft folder ('' for its own loading).

    Returns
    -------
    points : list of FlightPoint
        The points run, altitude-major.
    skipped : list of (FlightPoint, str)
        The points outside, with the reason (EAS or Mach above the limit).

    Raises
    ------
    AircraftConfigError
        When the ``[certification]`` table lacks the speeds (naming the keys).

    Examples
    --------
    >>> w = CertificationWeights(170000.0, 145000.0, 138000.0, 41000.0, vc_keas=340.0, mc=0.82)
    >>> points, skipped = envelope_grid(w, [10000.0, 35000.0], [0.6, 0.85])
    >>> [p.name for p in points]
    ['h10000_M0.600', 'h35000_M0.600']
    >>> skipped[0][1]
    'Mach 0.85 above M_C = 0.82'
    """
    v_lim, m_lim, tag = envelope_limits(weights, at_vd)
    points, skipped = [], []
    for h in altitudes_ft:
        for m in machs:
            for mc in mass_cases:
                p = FlightPoint(float(h), float(m), mc)
                eas = equivalent_airspeed_kt(p.altitude_ft, p.mach)
                if p.mach > m_lim + 1e-9:
                    skipped.append((p, f"Mach {p.mach:g} above M_{tag} = {m_lim:g}"))
                elif eas > v_lim + 1e-9:
                    skipped.append((p, f"{eas:.1f} kt EAS above V_{tag} = {v_lim:g} kt"))
                else:
                    points.append(p)
    return points, skipped


def reference_velocity_factor(
    weights: CertificationWeights,
    altitude_ft: float,
    mach: float | None = None,
    kcas: float | None = None,
    at_vd: bool = False,
) -> float:
    """U_ref at a flight point over U_ref at V_C (CS-25.341(a)(5)(ii)-(iii)).

    1 up to V_C, 0.5 at V_D, linear in the speed between (CS-25.341(a)(5)(iii): "at speeds
    between V_C and V_D the reference gust velocity must be equal to a value obtained by linear
    interpolation"). At ``altitude_ft`` the limits are V_C(h) = min(V_C, M_C) and
    V_D(h) = min(V_D, M_D) in EAS (ISA); EAS is proportional to Mach at one altitude, so the
    interpolation is the same in Mach where the Mach limits apply. Without ``vc_keas``/``mc``
    in the TOML the point is taken at V_C (1).

    Parameters
    ----------
    weights : CertificationWeights
        The ``[certification]`` table (its V_C/M_C and V_D/M_D).
    altitude_ft : float
        Altitude (ft).
    mach, kcas : float, optional
        The point's speed (EAS taken for CAS with ``kcas``); neither: the point is at V_C.
    at_vd : bool
        The V_D set: 0.5 whatever the speed.

    Returns
    -------
    float
        The factor, 0.5 to 1.

    Raises
    ------
    AircraftConfigError
        A point above V_C when the TOML has no ``vd_keas``/``md``.
    InputError
        A point above V_D/M_D.

    Examples
    --------
    >>> w = CertificationWeights(174200.0, 146300.0, 138300.0, 41000.0, vc_keas=340, mc=0.82,
    ...                          vd_keas=400, md=0.89)
    >>> reference_velocity_factor(w, 0.0, kcas=370.0)
    0.75
    """
    if at_vd:
        return 0.5
    if (mach is None and kcas is None) or weights.vc_keas is None or weights.mc is None:
        return 1.0
    sigma = math.sqrt(units.isa_density_ratio(altitude_ft))
    eas = estimated_tas_fps(altitude_ft, mach, kcas) * sigma / units.FPS_PER_KT
    v_c = min(weights.vc_keas, equivalent_airspeed_kt(altitude_ft, weights.mc))
    if eas <= v_c * (1.0 + 1e-9):
        return 1.0
    speed = f"{eas:.1f} kt EAS at {altitude_ft:g} ft"
    if weights.vd_keas is None or weights.md is None:
        raise AircraftConfigError(
            f"{speed} is above V_C(h) = {v_c:.1f} kt: the TOML's [certification] needs vd_keas and md "
            "for the reference gust velocity between V_C and V_D"
        )
    v_d = min(weights.vd_keas, equivalent_airspeed_kt(altitude_ft, weights.md))
    if eas > v_d * (1.0 + 1e-9):
        raise InputError(f"{speed} is above V_D(h) = {v_d:.1f} kt (V_D/M_D): no design gust there")
    return float(1.0 - 0.5 * (eas - v_c) / (v_d - v_c))


def design_gust_tas_fps(
    weights: CertificationWeights,
    gradient_ft: float,
    altitude_ft: float,
    at_vd: bool = False,
    mach: float | None = None,
    kcas: float | None = None,
) -> float:
    """U_ds in TAS (ft/s) at ``altitude_ft`` for gradient H (CS-25.341(a)(5), ISA density).

    Parameters
    ----------
    weights : CertificationWeights
        The design weights (for F_g) and speeds (for U_ref between V_C and V_D).
    gradient_ft : float
        Gust gradient H (ft), 30 to 350.
    altitude_ft : float
        Altitude (ft).
    at_vd : bool
        At V_D (half the reference gust velocity) whatever the speed.
    mach, kcas : float, optional
        The flight point's speed: U_ref interpolated between V_C and V_D
        (:func:`reference_velocity_factor`); neither: the gust at V_C.

    Returns
    -------
    float
        The design gust velocity, true airspeed (ft/s).
    """
    fg = weights.alleviation(altitude_ft)
    eas = design_gust_velocity_eas_fps(gradient_ft, altitude_ft, fg)
    eas *= reference_velocity_factor(weights, altitude_ft, mach, kcas, at_vd)
    return units.eas_to_tas_fps(eas, altitude_ft)


def estimated_tas_fps(altitude_ft: float, mach: float | None, kcas: float | None) -> float:
    """True airspeed (ft/s, ISA) of the trim, for the run length only (EAS taken for CAS).

    Parameters
    ----------
    altitude_ft : float
        Altitude (ft).
    mach : float or None
        Mach number (or None with ``kcas``).
    kcas : float or None
        Calibrated airspeed (kt).

    Returns
    -------
    float
        The estimated true airspeed (ft/s).
    """
    sigma = units.isa_density_ratio(altitude_ft)
    if kcas is not None:
        return kcas * units.FPS_PER_KT / math.sqrt(sigma)
    t_r = 518.67 - 0.00356616 * min(altitude_ft, units.ISA_TROPOPAUSE_FT)
    return float(mach) * math.sqrt(1.4 * 1716.49 * t_r)


def gust_cases(
    config: AircraftConfig,
    out_dir: str | Path,
    altitude_ft: float = 20000.0,
    mach: float | None = None,
    kcas: float | None = None,
    gradients_ft=DEFAULT_GRADIENTS_FT,
    at_vd: bool = False,
    rigid: bool = False,
    prefix: str = "",
    mass_case: str = "default",
) -> list[tuple[str, ManeuverCase]]:
    """The sweep: every H up and down, named ``H030_up``, ``H030_down``, ... (CSV per case).

    ``prefix`` goes before the name: ``h25000_M0.650_H030_up`` in an envelope. ``mass_case``:
    the aircraft folder's mass case the cases fly (its models and JSBSim loading; the design
    gust U_ds does not depend on it: CS-25.341's F_g is of the certification weights).
    ``docs/method.md §11``.

    Parameters
    ----------
    config : AircraftConfig
        The aircraft (its ``[certification]`` table, models and stations).
    out_dir : str or pathlib.Path
        Folder of the cases' CSV files (``<name>.csv``).
    altitude_ft : float
        Altitude of the condition (ft, ISA).
    mach, kcas : float, optional
        The condition's speed, Mach or calibrated airspeed (kt); neither: Mach 0.6.
    gradients_ft : sequence of float
        Gust gradients H (ft), each within 30..350 ft (CS-25.341(a)(3)).
    at_vd : bool
        The gusts at V_D (U_ref halved, CS-25.341(a)(5)(iii)).
    rigid : bool
        Fly the rigid aircraft (no ROM).
    prefix : str
        Put before each case name.
    mass_case : str
        The aircraft folder's mass case the cases fly.

    Returns
    -------
    list of (name, ManeuverCase)
        Vertical 1-cosine gusts of U_ds (TAS) fed from Python, no control input, the front
        at the reference point at :data:`GUST_START_S`, run to :data:`SETTLE_S` after it passed;
        with the section loads (``loads``) when the model has monitor stations (US units).

    Raises
    ------
    InputError
        A gradient outside 30..350 ft, or a speed above V_D(h).
    AircraftConfigError
        A ``[certification]`` table missing or invalid.

    Examples
    --------
    >>> from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    >>> config = load_aircraft_dir("flex737")
    >>> cases = gust_cases(config, "/tmp/g", gradients_ft=[100.0])
    >>> [name for name, _ in cases]
    ['H100_up', 'H100_down']
    """
    if mach is None and kcas is None:
        mach = 0.6
    hs = [float(h) for h in gradients_ft]
    bad = [h for h in hs if not 30.0 <= h <= 350.0]
    if bad or not hs:
        raise InputError(f"gradients_ft must be between 30 and 350 ft (CS-25.341(a)), got {bad or hs}")
    from aeroelastic_jsbsim.model.modal import load_model

    w = certification_from_config(config)
    v = estimated_tas_fps(altitude_ft, mach, kcas)
    m0 = load_model(with_mass_case(config, mass_case).models[0][1])
    loads = bool(m0.n_monitors and config.stations_in and m0.units == "US")
    out = []
    for h in hs:
        u_ds = design_gust_tas_fps(w, h, altitude_ft, at_vd, mach, kcas)
        for sense, sign in (("up", 1.0), ("down", -1.0)):
            name = f"{prefix}H{h:03.0f}_{sense}"
            out.append(
                (
                    name,
                    ManeuverCase(
                        aircraft_dir=str(config.folder),
                        altitude_ft=altitude_ft,
                        mach=None if kcas is not None else mach,
                        kcas=kcas,
                        inputs=[],
                        duration_s=GUST_START_S + 2.0 * h / v + SETTLE_S,
                        rigid=rigid,
                        gust=GustSpec(amplitude_fps=sign * u_ds, gradient_ft=h, start_s=GUST_START_S),
                        csv=str(Path(out_dir) / f"{name}.csv"),
                        loads=loads,
                        # the condition's ROM all case long: the cases of a condition share one
                        # trimmed simulation (reset_to_trim), and a gust case barely moves Mach/qbar
                        frozen_rom=True,
                        mass_case=mass_case,
                    ),
                )
            )
    return out


def load_columns(result_columns, config: AircraftConfig) -> list[str]:
    """The outputs whose peaks are tabulated.

    The n_z of the ``[outputs]`` load-factor stations, the vertical acceleration of every other
    station, the Fz and My increments, and (runs with section loads) the bending moment of every
    monitor station (``<monitor>_bending_lbft``).

    Parameters
    ----------
    result_columns : sequence of str
        The columns of a case's history.
    config : AircraftConfig
        The aircraft (its stations and ``[outputs]``).

    Returns
    -------
    list of str
        The tabulated columns present in ``result_columns``.
    """
    cols = [f"nz_{s}_g" for s in config.load_factor_stations]
    cols += [f"az_{s}_ft_s2" for s in config.stations_in if s not in config.load_factor_stations]
    cols += ["fz_increment_lbf", "my_increment_lbft"]
    cols += [c for c in result_columns if c.endswith("_bending_lbft")]
    return [c for c in cols if c in result_columns]


def gust_peaks(columns, history: np.ndarray, config: AircraftConfig) -> dict[str, float]:
    """The signed extremes ``<col>_max``, ``<col>_min`` of each tabulated output.

    The outputs of :func:`load_columns`, minus their first (trimmed) row.

    Parameters
    ----------
    columns : sequence of str
        The history's column names.
    history : numpy.ndarray, shape (n_t, len(columns))
        A case's history, its first row the 1 g trim.
    config : AircraftConfig
        The aircraft (which outputs are tabulated, :func:`load_columns`).

    Returns
    -------
    dict of str to float
        ``<col>_max`` and ``<col>_min``: the largest and smallest increment from the trim row,
        in the column's units.
    """
    columns = list(columns)
    peaks = {}
    for c in load_columns(columns, config):
        col = history[:, columns.index(c)]
        d = col - col[0]
        peaks[f"{c}_max"] = float(d.max())
        peaks[f"{c}_min"] = float(d.min())
    return peaks


@dataclass(frozen=True)
class PeakTable:
    """Peak |increment| per gradient and output.

    ``peaks[i, j]`` for ``gradients_ft[i]``, ``outputs[j]``: the larger of the up and down
    gusts; ``case[i][j]`` names that case.
    """

    gradients_ft: tuple[float, ...]
    outputs: tuple[str, ...]
    peaks: np.ndarray
    case: tuple[tuple[str, ...], ...]

    def critical(self) -> dict[str, tuple[float, float, str]]:
        """Output -> (critical H (ft), its peak |increment|, the case).

        Returns
        -------
        dict of str to (float, float, str)
            H is nan (and the case '') for an output that never moves (a rigid sweep's increments).
        """
        out = {}
        for j, c in enumerate(self.outputs):
            i = int(np.argmax(self.peaks[:, j]))
            if self.peaks[i, j] == 0.0:
                out[c] = (float("nan"), 0.0, "")
            else:
                out[c] = (self.gradients_ft[i], float(self.peaks[i, j]), self.case[i][j])
        return out

    def write_csv(self, path: str | Path) -> Path:
        """The table (one row per H, then one ``critical_H_ft`` row).

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV to write.

        Returns
        -------
        pathlib.Path
            ``path``.
        """
        p = Path(path)
        with p.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["gradient_ft", *[f"d{c}" for c in self.outputs]])
            for h, row in zip(self.gradients_ft, self.peaks, strict=True):
                w.writerow([f"{h:g}", *[f"{v:.6g}" for v in row]])
            crit = self.critical()
            w.writerow(["critical_H_ft", *[f"{crit[c][0]:g}" for c in self.outputs]])
        return p


def peak_table(results, cases) -> PeakTable:
    """The :class:`PeakTable` of a finished sweep.

    Parameters
    ----------
    results : sequence of CaseResult
        ``batch.BatchReport.results``.
    cases : sequence of (str, ManeuverCase)
        The cases of :func:`gust_cases`.

    Returns
    -------
    PeakTable
        Per H and output, the larger peak of the up and down gusts.

    Raises
    ------
    RuntimeError
        A case did not finish (naming it).
    """
    by_name = {r.case: r for r in results}
    failed = [r.case for r in results if r.status not in ("ok", "skipped")]
    if failed:
        raise RuntimeError(f"gust cases {failed} did not finish: no peak table")
    hs = sorted({c.gust.gradient_ft for _, c in cases})
    outputs = sorted(
        {k[:-4] for r in results for k in r.peaks if k.endswith("_max")},
        key=lambda c: (not c.startswith("nz_"), not c.startswith("az_"), c),
    )
    peaks = np.zeros((len(hs), len(outputs)))
    names = [["" for _ in outputs] for _ in hs]
    for name, c in cases:
        i = hs.index(c.gust.gradient_ft)
        pk = by_name[name].peaks
        for j, o in enumerate(outputs):
            v = max(abs(pk.get(f"{o}_max", 0.0)), abs(pk.get(f"{o}_min", 0.0)))
            if v > peaks[i, j]:
                peaks[i, j], names[i][j] = v, name
    return PeakTable(tuple(hs), tuple(outputs), peaks, tuple(tuple(n) for n in names))


def psd_welch(x: np.ndarray, dt_s: float, segment_s: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD per Hz of a record (Welch, Hann window, half overlap, mean removed).

    Parameters
    ----------
    x : numpy.ndarray, shape (n,)
        The record.
    dt_s : float
        Sample interval (s).
    segment_s : float
        Segment length (s), at most the record.

    Returns
    -------
    f_hz : numpy.ndarray
        Frequencies (Hz).
    G : numpy.ndarray
        PSD (unit of x squared per Hz), sum(G) df = var(x) (to the window's leakage).
    """
    from scipy.signal import welch

    x = np.asarray(x, float)
    n = min(x.size, max(16, int(round(segment_s / dt_s))))
    return welch(x - x.mean(), fs=1.0 / dt_s, nperseg=n, detrend="constant")


def turbulence_statistics(result: ManeuverResult, sigma_w_fps: float, skip_s: float = 2.0) -> dict:
    """Standard deviation and A-bar = sigma_out / sigma_w of each output of a turbulence run.

    Parameters
    ----------
    result : ManeuverResult
        The run.
    sigma_w_fps : float
        RMS of the turbulence fed (ft/s).
    skip_s : float
        The first seconds left out (s).

    Returns
    -------
    dict
        Output (the n_z, a_z and increment columns) -> its standard deviation and A-bar (per
        ft/s of gust RMS).
    """
    t = result.column("time_s")
    keep = t >= t[0] + skip_s
    cols = [
        c
        for c in result.columns
        if c.startswith(("nz_", "az_")) or c.endswith("_increment_lbf") or c.endswith("_increment_lbft")
    ]
    out = {}
    for c in cols:
        s = float(np.std(result.column(c)[keep]))
        out[c] = {"sigma": s, "a_bar": s / float(sigma_w_fps)}
    return out
