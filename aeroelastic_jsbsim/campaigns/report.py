"""The paper's validation report for an aircraft folder or a lone model file (``report`` command).

Table 1 and Figs. 1-5 of the paper, regenerated with the p-transform (docs/method.md §4-6),
Roger and minimum-state RFA models (§13) and the exact frequency-domain and IFFT reference
(§14), all at one flight condition and built from the same modal model:

- Table 1: the MFP p-k roots against the body-axis ROM roots of each model (nearest root);
- Figs. 1-2: frequency response of the pilot and CG load factor to the elevator (magnitude,
  phase): every model and the direct solution with the full Q(k);
- Fig. 3: the paper's doublet (+-2 deg, 5 s period, from 2.5 s) in JSBSim, rigid, with the
  p-transform and with the RFA models (same frame loop, §7-8), and the linear models against
  the exact IFFT reference (converged: the step halved, the record doubled);
- Fig. 4: root locations, p-transform against the RFA models and p-k;
- Fig. 5: the ROM's longitudinal roots against the coupled linearization
  (:mod:`~aeroelastic_jsbsim.coupling.checks`) in level flight and in a 30 deg bank.

For an aircraft folder the flight condition is JSBSim's trim at (Mach, altitude), and every
model is built from the table's model nearest that Mach (the RFA models are not interpolated
in Mach, :func:`~aeroelastic_jsbsim.aircraft.config.rom_at`), so that the runs differ by their
aerodynamic model only. A lone model file has no JSBSim runs: Fig. 3 shows the linear models
only and Fig. 5 is left out. The numbers (:class:`Report`) are computed here; the figures are
drawn by :mod:`~aeroelastic_jsbsim.campaigns.plotting`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.method.flutter import damping_ratio
from aeroelastic_jsbsim.method.methods import AERO_METHODS as MODELS
from aeroelastic_jsbsim.method.methods import LABELS
from aeroelastic_jsbsim.model.modal import ModalModel

BANK_DEG = 30.0
ZETA_MAX = 0.1
"""Table 1's error figures cover the p-k roots with damping ratio below this (as scripts/rfa_compare.py)."""


@dataclass
class LinearModels:
    """The three state-space models of one modal model at one flight condition (model units)."""

    model: ModalModel
    density: float
    velocity: float
    axes: str
    roms: dict
    build_s: dict
    fit_error: dict
    n_lags: dict
    n_lag_states: dict


def build_models(
    model: ModalModel, density: float, velocity: float, roger_lags: int = 4, ms_lags: int | None = None
) -> LinearModels:
    """Every method's ROM (body axes when the model has rigid modes) at one flight condition.

    The p-transform (docs/method.md §4-5), Roger and minimum-state RFA models (§13), each built
    by :func:`~aeroelastic_jsbsim.method.methods.build_by_method` from the same modal model,
    with the wall time of each build.

    Parameters
    ----------
    model : ModalModel
        The modal model (SI or US units); body axes when it has rigid-body modes, else the
        mean-flight-path (MFP) system.
    density : float
        Air density (kg/m^3 or slug/ft^3, the model's units).
    velocity : float
        True airspeed (m/s or ft/s, the model's units), > 0.
    roger_lags : int
        Number of Roger lag terms.
    ms_lags : int, optional
        Number of minimum-state lag states; default max(4, ceil(n_modes / 2)).

    Returns
    -------
    LinearModels
        ``roms`` by method name (:data:`~aeroelastic_jsbsim.method.methods.AERO_METHODS`),
        ``build_s`` (s), ``fit_error`` (None for the p-transform), ``n_lags`` and
        ``n_lag_states`` by method, and the condition and axes used.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> lm = build_models(typical_section(flap=True), 1.225, 30.0)
    >>> lm.axes, sorted(lm.roms), lm.n_lags["roger"]
    ('mfp', ['minimum-state', 'ptransform', 'roger'], 4)
    """
    from aeroelastic_jsbsim.method.methods import build_by_method

    axes = "body" if model.rigid_indices.size else "mfp"
    ms_lags = max(4, -(-model.n_modes // 2)) if ms_lags is None else ms_lags
    lags = {"ptransform": None, "roger": roger_lags, "minimum-state": ms_lags}
    roms, build_s, err, nl, nls = {}, {}, {}, {}, {}
    for name in MODELS:
        t0 = time.perf_counter()
        roms[name], f = build_by_method(model, density, velocity, name, axes=axes, n_lags=lags[name])
        build_s[name] = time.perf_counter() - t0
        err[name], nl[name], nls[name] = (
            (None, 0, 0) if f is None else (f.fit_error, f.n_lags, f.n_lag_states)
        )
    return LinearModels(model, density, velocity, axes, roms, build_s, err, nl, nls)


# ------------------------------------------------------------------------------ Table 1, Fig. 4
def _nearest(lam: complex, roots: np.ndarray) -> complex:
    return complex(roots[int(np.argmin(np.abs(roots - lam)))])


def _freq_hz(z: complex) -> float:
    return abs(z.imag) / (2 * math.pi)


def root_table(lm: LinearModels) -> dict:
    """p-k roots (MFP, oscillatory) and each model's nearest eigenvalue, with error figures.

    Errors over the p-k roots with damping ratio < ZETA_MAX, frequency error relative (|Im| in Hz),
    damping-ratio error absolute.

    Parameters
    ----------
    lm : LinearModels
        From :func:`build_models`.

    Returns
    -------
    dict
        ``{"pk": [...], "<model>": [...], "errors": {model: {max_freq_error, max_zeta_error,
        n_roots}}}``.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> t = root_table(build_models(typical_section(flap=True), 1.225, 30.0))
    >>> sorted(t), len(t["pk"]) == len(t["roger"]) == t["errors"]["roger"]["n_roots"]
    (['errors', 'minimum-state', 'pk', 'ptransform', 'roger'], True)
    """
    from aeroelastic_jsbsim.method.ptransform import independent_roots

    pk = independent_roots(lm.model, lm.density, lm.velocity, axes="mfp")
    pk = pk[pk.imag > 2 * math.pi * 0.05]  # oscillatory (the rigid zero roots and the slow
    # phugoid-like roots of the MFP system have no body-axis counterpart root for root)
    out: dict = {"pk": [complex(z) for z in pk], "errors": {}}
    for name, rom in lm.roms.items():
        eig = np.linalg.eigvals(rom.A)
        eig = eig[eig.imag >= 0]
        near = [_nearest(z, eig) for z in pk]
        out[name] = near
        keep = [i for i, z in enumerate(pk) if damping_ratio(z) < ZETA_MAX]
        fe = [abs(_freq_hz(near[i]) - _freq_hz(pk[i])) / _freq_hz(pk[i]) for i in keep]
        ze = [abs(damping_ratio(near[i]) - damping_ratio(pk[i])) for i in keep]
        out["errors"][name] = {
            "max_freq_error": max(fe, default=0.0),
            "max_zeta_error": max(ze, default=0.0),
            "n_roots": len(keep),
        }
    return out


# ------------------------------------------------------------------------------ Figs. 1-2
def load_factor_stations(model: ModalModel, preferred=("pilot", "cg")) -> list[str]:
    """The stations of Figs. 1-2: pilot and CG when the model has them, else its first two.

    Parameters
    ----------
    model : ModalModel
        The model (its stations).
    preferred : sequence of str
        The stations wanted.

    Returns
    -------
    list of str
        Station names.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import strip_aircraft, typical_section
    >>> load_factor_stations(strip_aircraft("symmetric", n_elastic=2, n_k=20))
    ['pilot', 'cg']
    >>> load_factor_stations(typical_section(flap=True))
    ['leading_edge', 'elastic_axis']
    """
    names = list(model.station_names)
    st = [s for s in preferred if s in names]
    return st or names[:2]


def g0(units_name: str) -> float:
    """Standard gravity in the model's units (ft/s^2 or m/s^2).

    Parameters
    ----------
    units_name : {"US", "SI"}
        The model's units.

    Returns
    -------
    float
        32.174 ft/s^2 or 9.80665 m/s^2.

    Examples
    --------
    >>> g0("US"), g0("SI")
    (32.174, 9.80665)
    """
    from aeroelastic_jsbsim.units import G0_FTPS2, G0_MPS2

    return G0_FTPS2 if units_name.upper() == "US" else G0_MPS2


def frequency_responses(lm: LinearModels, control: str, stations, f_hz: np.ndarray) -> dict:
    """n_z per degree of ``control`` (paper Z up: +1 g is an upward acceleration of one g).

    Parameters
    ----------
    lm : LinearModels
        From :func:`build_models`.
    control : str
        The control input.
    stations : sequence of str
        The stations (:func:`load_factor_stations`).
    f_hz : numpy.ndarray, shape (nf,)
        Frequencies (Hz).

    Returns
    -------
    dict
        ``{"f_hz", "direct": (nf, ns), model: (nf, ns), "errors": {model: {station:
        max |H - H_direct| / max |H_direct|}}}``.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> lm = build_models(typical_section(flap=True), 1.225, 30.0)
    >>> r = frequency_responses(lm, "flap", ["elastic_axis"], np.linspace(0.1, 10.0, 50))
    >>> r["direct"].shape, r["ptransform"].shape, sorted(r["errors"]["roger"])
    ((50, 1), (50, 1), ['elastic_axis'])
    """
    from aeroelastic_jsbsim.method.freqresp import direct_outputs, rom_response

    outs = [f"{s}_acc_Z" for s in stations]
    w = 2 * np.pi * np.asarray(f_hz, float)
    scale = math.radians(1.0) / g0(lm.model.units)
    res: dict = {"f_hz": np.asarray(f_hz, float), "stations": list(stations), "errors": {}}
    res["direct"] = scale * direct_outputs(lm.model, lm.density, lm.velocity, control, w, outs)
    for name, rom in lm.roms.items():
        h = scale * rom_response(rom, control, w, outs)
        res[name] = h
        d = res["direct"]
        res["errors"][name] = {
            s: float(np.max(np.abs(h[:, j] - d[:, j])) / np.max(np.abs(d[:, j])))
            for j, s in enumerate(stations)
        }
    return res


# ------------------------------------------------------------------------------ Fig. 3
def linear_time_responses(
    lm: LinearModels,
    control: str,
    stations,
    t_end_s: float = 15.0,
    dt_s: float = 0.005,
    record_s: float = 160.0,
) -> dict:
    """The doublet's n_z by every linear model against the exact IFFT reference (docs/method.md §14).

    The doublet is the product's, :data:`~aeroelastic_jsbsim.campaigns.maneuvers.FIG3_INPUT`
    (the JSBSim runs' input, one shape:
    :class:`~aeroelastic_jsbsim.coupling.disturbances.InputSignal`). The reference is checked by
    halving the step and doubling the record (``convergence``);
    ``errors[model][station]`` is the largest |n_z - n_z,exact| over the window relative to
    the peak |n_z,exact| (the increment over 1 g of the linear models).

    Parameters
    ----------
    lm : LinearModels
        From :func:`build_models`.
    control : str
        The control the doublet drives (one of the model's ``control_names``).
    stations : sequence of str, length ns
        The stations whose vertical load factor is computed (:func:`load_factor_stations`).
    t_end_s : float
        End of the window (s).
    dt_s : float
        Time step (s) of the input and the responses.
    record_s : float
        Padded record length (s) of the IFFT reference, long enough for the response to decay.

    Returns
    -------
    dict
        ``{"t": (nt,) s, "u_deg": (nt,), "stations", "dt_s", "record_s", "exact": (nt, ns),
        model: (nt, ns), "convergence": {station: {"dt_halved", "record_doubled"}},
        "errors": {model: {station: peak error}}}``; the load factors are the increments
        over 1 g (g, paper Z up).

    Examples
    --------
    Three exact references and three ROM responses (a second or so):

    >>> from aeroelastic_jsbsim.sources.examples import strip_aircraft
    >>> m = strip_aircraft("symmetric", n_elastic=2, n_k=20)
    >>> lm = build_models(m, 1.0, 180.0)  # doctest: +SKIP
    >>> r = linear_time_responses(lm, "elevator", ["pilot", "cg"], 5.0, 0.01, 40.0)  # doctest: +SKIP
    >>> r["exact"].shape, sorted(r["errors"])  # doctest: +SKIP
    ((500, 2), ['minimum-state', 'ptransform', 'roger'])
    """
    from aeroelastic_jsbsim.campaigns.maneuvers import FIG3_INPUT
    from aeroelastic_jsbsim.method.exact import peak_error, rom_time_response, time_response

    outs = [f"{s}_acc_Z" for s in stations]
    gg = g0(lm.model.units)

    def ref_at(dt, rec):
        t = np.arange(0.0, t_end_s, dt)
        u = np.radians(FIG3_INPUT.values_deg(t))
        return t, u, time_response(lm.model, lm.density, lm.velocity, control, u, dt, rec, stations=stations)

    t, u, ref = ref_at(dt_s, record_s)
    _, _, fine = ref_at(dt_s / 2, record_s)
    _, _, long = ref_at(dt_s, 2 * record_s)
    res: dict = {
        "t": t,
        "u_deg": np.degrees(u),
        "stations": list(stations),
        "dt_s": dt_s,
        "record_s": record_s,
    }
    res["exact"] = np.column_stack([ref.output(o) for o in outs]) / gg
    res["convergence"] = {
        s: {
            "dt_halved": peak_error(ref.output(o), fine.output(o)[::2]),
            "record_doubled": peak_error(ref.output(o), long.output(o)),
        }
        for s, o in zip(stations, outs, strict=True)
    }
    res["errors"] = {}
    for name, rom in lm.roms.items():
        y = rom_time_response(rom, control, u, dt_s, record_s, outputs=outs)
        res[name] = np.column_stack([y.output(o) for o in outs]) / gg
        res["errors"][name] = {
            s: peak_error(ref.output(o), y.output(o)) for s, o in zip(stations, outs, strict=True)
        }
    return res


def jsbsim_doublets(aircraft_dir, mach: float, altitude_ft: float, output_dir=None) -> dict:
    """The Fig. 3 doublet in JSBSim: rigid, p-transform and both RFA models.

    Each run is :func:`~aeroelastic_jsbsim.campaigns.maneuvers.run_maneuver` with
    :data:`~aeroelastic_jsbsim.campaigns.maneuvers.FIG3_INPUT` (docs/method.md §7-8).

    Every flexible run uses the table's model nearest ``mach`` (``mach_policy='nearest'``), so the
    runs differ by their aerodynamic model only. ``errors[model][station]``: largest
    |n_z - n_z,p-transform| relative to the p-transform's largest |n_z - n_z,rigid| (the peak
    increment over rigid), as the paper's Fig. 3.

    Parameters
    ----------
    aircraft_dir : str or path-like
        The aircraft folder or built-in name.
    mach : float
        Trim Mach number.
    altitude_ft : float
        Trim altitude (ft).
    output_dir : str or path-like, optional
        Folder for JSBSim's own output files.

    Returns
    -------
    dict
        ``runs`` (each run's :class:`~.ManeuverResult`), ``wall_s``, ``columns``, ``increment``
        (the p-transform's peak over rigid) and ``errors``.

    Examples
    --------
    Four coupled JSBSim runs of the 15 s doublet (slow):

    >>> d = jsbsim_doublets("flex737", 0.65, 20000.0)  # doctest: +SKIP
    >>> sorted(d["runs"])  # doctest: +SKIP
    ['minimum-state', 'ptransform', 'rigid', 'roger']
    """
    from aeroelastic_jsbsim.campaigns.maneuvers import FIG3_INPUT, ManeuverCase, run_maneuver

    runs, wall = {}, {}
    base = dict(
        altitude_ft=altitude_ft,
        mach=mach,
        inputs=[FIG3_INPUT],
        duration_s=15.0,
        output_dir=None if output_dir is None else str(output_dir),
    )
    for name, kw in (
        ("rigid", {"rigid": True}),
        *((m, {"aero": m, "mach_policy": "nearest"}) for m in MODELS),
    ):
        t0 = time.perf_counter()
        runs[name] = run_maneuver(ManeuverCase(str(aircraft_dir), **base, **kw))
        wall[name] = time.perf_counter() - t0
    cols = runs["ptransform"].load_factor_columns
    res: dict = {"runs": runs, "wall_s": wall, "columns": cols, "errors": {}, "increment": {}}
    pt = runs["ptransform"]
    for c in cols:
        res["increment"][c] = float(np.max(np.abs(pt.column(c) - runs["rigid"].column(c))))
    for m in MODELS[1:]:  # the RFA models against the p-transform
        res["errors"][m] = {
            c: float(np.max(np.abs(runs[m].column(c) - pt.column(c))) / res["increment"][c]) for c in cols
        }
    return res


def coupled_short_period(aircraft_dir, mach: float, altitude_ft: float, output_dir=None) -> dict:
    """The coupled linearization's short-period root (level flight) with each model's increments.

    The oscillatory rigid-body root of JSBSim's finite-difference Jacobian plus each model's
    Delta_G_A (:func:`~aeroelastic_jsbsim.coupling.checks.linearize_coupled`, docs/method.md §8)
    nearest JSBSim's own short period. It shows what the
    increments of each model add to JSBSim's rigid-body dynamics, which is where the JSBSim runs
    of Fig. 3 differ.

    Parameters
    ----------
    aircraft_dir : str or path-like
        The aircraft folder or built-in name.
    mach : float
        Trim Mach number.
    altitude_ft : float
        Trim altitude (ft).
    output_dir : str or path-like, optional
        Folder for JSBSim's own output files.

    Returns
    -------
    dict
        ``{"JSBSim alone": root, "<model>": root}`` (1/s).

    Examples
    --------
    >>> roots = coupled_short_period("flex737", 0.65, 20000.0)  # doctest: +SKIP
    >>> sorted(roots)  # doctest: +SKIP
    ['JSBSim alone', 'minimum-state', 'ptransform', 'roger']
    """
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    from aeroelastic_jsbsim.coupling.checks import jsbsim_fd_rigid, linearize_coupled
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    cfg = load_aircraft_dir(aircraft_dir)
    out: dict = {}
    for m in MODELS:
        sim = FlexibleSimulation(cfg, output_dir=output_dir, mach_policy="nearest", aero=m)
        try:
            sim.trim(altitude_ft, mach=mach)
            lin = linearize_coupled(sim)
            a8 = jsbsim_fd_rigid(sim)  # u v w p q r phi theta
        finally:
            sim.close()
        eig, vec = np.linalg.eig(a8)
        w = np.abs(vec) ** 2
        lon = w[[0, 2, 4, 7]].sum(axis=0) > 0.5 * w.sum(axis=0)
        osc = [i for i in range(eig.size) if lon[i] and eig[i].imag > 0]
        sp = complex(eig[max(osc, key=lambda i: abs(eig[i]))])  # the faster longitudinal pair
        out.setdefault("JSBSim alone", sp)
        cpl = np.asarray(lin.coupled_roots)
        out[m] = _nearest(sp, cpl[cpl.imag > 0])
    return out


# ------------------------------------------------------------------------------ Fig. 5
def longitudinal(rom, vectors: np.ndarray) -> np.ndarray:
    """Per eigenvector (columns): True when most of its weight is on longitudinal states.

    Longitudinal: u, w, q, theta and the elastic coordinates (and rates) whose labels do not say
    'anti'; the lag states are left out of the measure.

    Parameters
    ----------
    rom : ReducedOrderModel
        The model (its state names).
    vectors : numpy.ndarray, shape (n_states, n)
        Eigenvectors.

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
        Which are longitudinal.

    Examples
    --------
    A unit vector on a state is longitudinal when that state is:

    >>> from aeroelastic_jsbsim.sources.examples import strip_aircraft
    >>> lm = build_models(strip_aircraft("symmetric", n_elastic=2, n_k=20), 1.0, 180.0)  # doctest: +SKIP
    >>> rom = lm.roms["ptransform"]  # doctest: +SKIP
    >>> longitudinal(rom, np.eye(rom.n_states)).all()  # doctest: +SKIP
    True
    """
    lat = {"v", "p", "r", "phi"}
    lon_rows, all_rows = [], []
    for i, s in enumerate(rom.state_names):
        if s.startswith("lag"):
            continue
        all_rows.append(i)
        if s not in lat and "anti" not in s:
            lon_rows.append(i)
    v = np.abs(vectors) ** 2
    return v[lon_rows].sum(axis=0) > 0.5 * v[all_rows].sum(axis=0)


def coupled_linearizations(aircraft_dir, mach: float, altitude_ft: float, output_dir=None) -> dict:
    """The ROM (p-transform, nearest Mach) against the coupled linearization, level and 30 deg bank.

    Parameters
    ----------
    aircraft_dir : str or path-like
        The aircraft folder or built-in name.
    mach : float
        Trim Mach number.
    altitude_ft : float
        Trim altitude (ft).
    output_dir : str or path-like, optional
        Folder for JSBSim's own output files.

    Returns
    -------
    dict
        Per case (level, 30 deg bank): the linearization, the ROM's longitudinal roots, the
        coupled roots, the matches and their largest errors.

    Examples
    --------
    >>> lin = coupled_linearizations("flex737", 0.65, 20000.0)  # doctest: +SKIP
    >>> len(lin)  # doctest: +SKIP
    2
    """
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    from aeroelastic_jsbsim.coupling.checks import linearize_coupled
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    cfg = load_aircraft_dir(aircraft_dir)
    out: dict = {}
    for case, bank in (("level", 0.0), ("bank", BANK_DEG)):
        sim = FlexibleSimulation(cfg, output_dir=output_dir, mach_policy="nearest")
        try:
            sim.trim(altitude_ft, mach=mach, bank_deg=bank)
            lin = linearize_coupled(sim)
            eig, vec = np.linalg.eig(sim.rom.A)
            lon = longitudinal(sim.rom, vec) & (eig.imag >= 0)
            rom_lon = eig[lon]
            cpl = lin.coupled_roots
            matches = [m for m in lin.elastic_matches if np.any(np.isclose(rom_lon, m.rom))]
            out[case] = {
                "lin": lin,
                "rom_longitudinal": rom_lon,
                "coupled": cpl,
                "matches": matches,
                "max_freq_error": max((m.frequency_error for m in matches), default=0.0),
                "max_zeta_error": max((m.damping_ratio_error for m in matches), default=0.0),
                "density": sim.rom.density,
                "velocity": sim.rom.velocity,
                "model": sim.model,
                "note": "; ".join(sim.notes),
            }
        finally:
            sim.close()
    return out


# ------------------------------------------------------------------------------ the report
@dataclass
class Report:
    """Everything the report writes (numbers; the figures are drawn from them)."""

    title: str
    condition: str
    lm: LinearModels
    control: str
    stations: list
    roots: dict
    freq: dict
    linear: dict
    jsbsim: dict | None = None
    lin: dict | None = None
    notes: list = field(default_factory=list)
    wall_s: float = 0.0


def compute(
    aircraft_dir=None,
    model_path=None,
    mach: float = 0.65,
    altitude_ft: float = 20000.0,
    density: float | None = None,
    velocity: float | None = None,
    output_dir=None,
) -> Report:
    """All the report's numbers, for an aircraft folder (JSBSim trim) or a lone model file.

    Parameters
    ----------
    aircraft_dir : str or path-like, optional
        An aircraft folder or built-in name (JSBSim runs included).
    model_path : str or path-like, optional
        A lone model file (linear parts only), with ``density`` and ``velocity``.
    mach : float
        Trim Mach number (aircraft).
    altitude_ft : float
        Trim altitude (ft, aircraft).
    density : float, optional
        Air density (model units; model file).
    velocity : float, optional
        True airspeed (model units; model file).
    output_dir : str or path-like, optional
        Folder for JSBSim's own output files.

    Returns
    -------
    Report
        Table 1 and the data of Figs. 1-5, with notes and the time taken.

    Examples
    --------
    The linear parts for a lone model file (slow: the three ROMs of the full model, its
    frequency responses and the converged exact reference; an aircraft folder adds the JSBSim
    runs):

    >>> model = "aircraft/flex737/flex737_M060.npz"
    >>> rep = compute(model_path=model, density=1.267e-3, velocity=622.0)  # doctest: +SKIP
    >>> sorted(rep.roots)  # doctest: +SKIP
    ['errors', 'minimum-state', 'pk', 'ptransform', 'roger']
    >>> rep.jsbsim is None  # doctest: +SKIP
    True
    """
    from aeroelastic_jsbsim.model.modal import load_model

    t0 = time.perf_counter()
    notes = []
    jsb = lin = None
    if aircraft_dir is not None:
        lin = coupled_linearizations(aircraft_dir, mach, altitude_ft, output_dir)
        lv = lin["level"]
        model, rho, v = lv["model"], lv["density"], lv["velocity"]
        title = f"{Path(aircraft_dir).name}"
        condition = (
            f"Mach {mach:g}, {altitude_ft:,.0f} ft (JSBSim trim: density {rho:.6g}, true airspeed "
            f"{v:.5g}, model units {model.units}); {lv['note']}"
        )
    else:
        model = load_model(model_path)
        rho, v = float(density), float(velocity)
        title = Path(model_path).name
        condition = f"density {rho:g}, velocity {v:g} (model units {model.units})"
        notes.append("a lone model file: no JSBSim runs (Fig. 3 shows the linear models only; no Fig. 5)")
    lm = build_models(model, rho, v)
    control = "elevator" if "elevator" in model.control_names else model.control_names[0]
    stations = load_factor_stations(model)
    roots = root_table(lm)
    kmax_hz = model.k[-1] * v / model.ref_length / (2 * math.pi)
    f_hz = np.geomspace(0.05, min(20.0, 0.9 * kmax_hz), 300)
    freq = frequency_responses(lm, control, stations, f_hz)
    linear = linear_time_responses(lm, control, stations)
    if aircraft_dir is not None:
        jsb = jsbsim_doublets(aircraft_dir, mach, altitude_ft, output_dir)
        jsb["short_period"] = coupled_short_period(aircraft_dir, mach, altitude_ft, output_dir)
    return Report(
        title,
        condition,
        lm,
        control,
        stations,
        roots,
        freq,
        linear,
        jsb,
        lin,
        notes,
        time.perf_counter() - t0,
    )


def _pct(x: float) -> str:
    return f"{100 * x:.2f} %"


def markdown(rep: Report, figures: dict) -> str:
    """report.md: the tables, each figure by file name with what it shows and its error figures.

    Parameters
    ----------
    rep : Report
        From :func:`compute`.
    figures : dict
        What :func:`~aeroelastic_jsbsim.campaigns.plotting.report_figures` returns: figure ->
        file name.

    Returns
    -------
    str
        The Markdown text.

    Examples
    --------
    >>> from aeroelastic_jsbsim.campaigns.plotting import report_figures
    >>> figures, pngs = report_figures(rep, "out")  # doctest: +SKIP
    >>> markdown(rep, figures).startswith("# ")  # doctest: +SKIP
    True
    """
    lm = rep.lm
    L = [f"# Validation report: {rep.title}", "", f"Flight condition: {rep.condition}.", ""]
    L += [
        f"Every model is built from the same modal model ({lm.model.source}, Mach {lm.model.mach:g}) "
        f"in {lm.axes} axes. Report computed in {rep.wall_s:.1f} s.",
        "",
    ]
    L += [f"- {n}" for n in rep.notes]
    L += [
        "",
        "## Models",
        "",
        "| model | states | lag roots | lag states | build s | fit error |",
        "|---|---|---|---|---|---|",
    ]
    for m in MODELS:
        fe = lm.fit_error[m]
        L.append(
            f"| {LABELS[m]} | {lm.roms[m].n_states} | {lm.n_lags[m]} | {lm.n_lag_states[m]} | "
            f"{lm.build_s[m]:.3f} | {'-' if fe is None else _pct(fe)} |"
        )
    L += [
        "",
        "Fit error: the largest error of the fitted Q over the table, relative to max |Q| of each "
        "column (motion, control and gust columns; rfa.RationalFit.fit_error).",
        "",
    ]
    # Table 1
    L += [
        "## Table 1: p-k roots against the ROM roots",
        "",
        "MFP p-k roots (independent continuation, oscillatory above 0.05 Hz) and the nearest "
        f"eigenvalue of each {lm.axes}-axis model. Frequency = Im/2 pi (Hz).",
        "",
        "| # | p-k Hz | p-k zeta | " + " | ".join(f"{LABELS[m]} Hz | zeta" for m in MODELS) + " |",
        "|---|---|---|" + "---|---|" * len(MODELS),
    ]
    for i, z in enumerate(rep.roots["pk"]):
        row = f"| {i + 1} | {_freq_hz(z):.4f} | {damping_ratio(z):.4f} | "
        row += " | ".join(
            f"{_freq_hz(rep.roots[m][i]):.4f} | {damping_ratio(rep.roots[m][i]):.4f}" for m in MODELS
        )
        L.append(row + " |")
    L += [
        "",
        f"Errors over the {rep.roots['errors']['ptransform']['n_roots']} p-k roots with damping ratio "
        f"under {ZETA_MAX}:",
        "",
    ]
    for m in MODELS:
        e = rep.roots["errors"][m]
        L.append(
            f"- {LABELS[m]}: largest frequency error {_pct(e['max_freq_error'])}, largest "
            f"damping-ratio error {e['max_zeta_error']:.4f}"
        )
    # Figs. 1-2
    fr = rep.freq
    for k, s in enumerate(rep.stations):
        L += [
            "",
            f"## Fig. {k + 1}: {s} load factor per degree of {rep.control}",
            "",
            f"![Fig. {k + 1}]({figures[f'fig{k + 1}']})",
            "",
            f"`{figures[f'fig{k + 1}']}`: magnitude (g/deg) and phase (deg) of the {s} n_z response to "
            f"{rep.control} from {fr['f_hz'][0]:.2f} to {fr['f_hz'][-1]:.1f} Hz: p-transform, Roger, "
            "minimum-state and the direct solution with the full Q(k) (freqresp.py). Largest "
            "|H - H_direct| over the band relative to max |H_direct|:",
            "",
        ]
        for m in MODELS:
            L.append(f"- {LABELS[m]}: {_pct(fr['errors'][m][s])}")
    # Fig. 3
    from aeroelastic_jsbsim.campaigns.maneuvers import FIG3_INPUT as d

    li = rep.linear
    L += [
        "",
        f"## Fig. 3: the {rep.control} doublet",
        "",
        f"![Fig. 3]({figures['fig3']})",
        "",
        f"`{figures['fig3']}`: the paper's doublet (+-{d.amplitude_deg:g} deg, "
        f"{d.period_s:g} s period, from {d.start_s:g} s, "
        f"{d.ramp_s:g} s C2 ramps), the same input in JSBSim and in the linear models.",
    ]
    if rep.jsbsim is not None:
        js = rep.jsbsim
        L += [
            "Top row: in JSBSim (the same frame loop, 120 Hz), the rigid aircraft and the flexible one "
            "with the p-transform and with each RFA model; pilot and CG n_z. Largest difference from "
            "the p-transform run, relative to the p-transform's peak increment over rigid:",
            "",
        ]
        for c in js["columns"]:
            L.append(
                f"- {c}: peak increment over rigid {js['increment'][c]:.4f} g; Roger "
                f"{_pct(js['errors']['roger'][c])}, minimum-state {_pct(js['errors']['minimum-state'][c])}"
            )
        L += [
            "",
            "JSBSim wall time per 15 s run: "
            + ", ".join(f"{k} {v:.2f} s" for k, v in js["wall_s"].items())
            + " (RFA runs include their fit).",
            "",
            "Where the JSBSim runs differ: the short-period root (frequency Hz, damping ratio) of the "
            "coupled linearization in level flight, JSBSim alone and with each model's increments "
            "(the RFA's lag states are dynamic states; their part driven by the rigid-body motion "
            "is quasi-static, as JSBSim's own aerodynamics holds it, docs/method.md §13): "
            + ", ".join(
                f"{LABELS.get(k, k)} ({_freq_hz(z):.3f}, {damping_ratio(z):.3f})"
                for k, z in js["short_period"].items()
            )
            + ".",
            "",
        ]
        L.append("Bottom row: the linear models")
    else:
        L.append("The linear models")
    L += [
        f"(lsim of each state-space model) against the exact IFFT reference "
        f"(dt {li['dt_s']:g} s, record {li['record_s']:g} s; converged: halving the step changes the "
        "reference by "
        + ", ".join(f"{s} {_pct(c['dt_halved'])}" for s, c in li["convergence"].items())
        + "; doubling the record by "
        + ", ".join(f"{s} {_pct(c['record_doubled'])}" for s, c in li["convergence"].items())
        + " of the peak). Largest error relative to the peak of the exact n_z increment:",
        "",
    ]
    for m in MODELS:
        L.append(f"- {LABELS[m]}: " + ", ".join(f"{s} {_pct(li['errors'][m][s])}" for s in rep.stations))
    # Fig. 4
    L += [
        "",
        "## Fig. 4: root locations",
        "",
        f"![Fig. 4]({figures['fig4']})",
        "",
        f"`{figures['fig4']}`: eigenvalues of the p-transform, Roger and minimum-state models and the "
        "p-k roots (real part against frequency Im/2 pi); the RFA models' real lag roots lie further "
        f"left ({figures.get('fig4_lags_out', 0)} roots left of the window). Errors as Table 1.",
    ]
    # Fig. 5
    if rep.lin is not None:
        L += [
            "",
            "## Fig. 5: ROM against the coupled linearization",
            "",
            f"![Fig. 5]({figures['fig5']})",
            "",
            f"`{figures['fig5']}`: the longitudinal eigenvalues of the body-axis p-transform ROM "
            "(eigenvector weight mostly on u, w, q, theta and the symmetric elastic coordinates) and "
            "the roots of the coupled linearization (JSBSim's finite-difference rigid-body Jacobian "
            "plus Delta_G_A, "
            f"checks.linearize_coupled), in level flight and in a {BANK_DEG:g} deg bank. Left: the "
            "rigid-body region (the coupled rigid-body roots are JSBSim's aerodynamics, not the "
            "model's); right: the elastic roots. Elastic longitudinal roots matched to the nearest "
            "coupled root:",
            "",
        ]
        for case in ("level", "bank"):
            c = rep.lin[case]
            L.append(
                f"- {case}: {len(c['matches'])} roots; largest frequency error {c['max_freq_error']:.2e}, "
                f"largest damping-ratio error {c['max_zeta_error']:.2e}"
            )
        L += [
            "",
            "Rigid-body region (frequency Hz, damping ratio): ROM longitudinal roots against the "
            "coupled roots below 0.8 Hz:",
            "",
        ]
        for case in ("level", "bank"):
            c = rep.lin[case]
            rr = [z for z in c["rom_longitudinal"] if abs(z) < 2 * math.pi * 0.8]
            cr = [z for z in c["coupled"] if z.imag >= 0 and abs(z) < 2 * math.pi * 0.8]
            fmt = ", ".join
            L.append(
                f"- {case}: ROM "
                + fmt(f"({_freq_hz(z):.3f}, {damping_ratio(z):.3f})" for z in rr)
                + "; coupled "
                + fmt(f"({_freq_hz(z):.3f}, {damping_ratio(z):.3f})" for z in cr)
            )
    L.append("")
    return "\n".join(L)


def write_report(rep: Report, out_dir) -> list[Path]:
    """DIR/report.md and its PNGs (each written to a partial file and renamed when complete).

    Parameters
    ----------
    rep : Report
        From :func:`compute`.
    out_dir : str or path-like
        The folder to write.

    Returns
    -------
    list of pathlib.Path
        The PNGs, then report.md.

    Examples
    --------
    >>> paths = write_report(rep, "out")  # doctest: +SKIP
    >>> paths[-1].name  # doctest: +SKIP
    'report.md'
    """
    from aeroelastic_jsbsim.campaigns.plotting import report_figures
    from aeroelastic_jsbsim.outputs import write_text

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures, paths = report_figures(rep, out)
    md = markdown(rep, figures)
    write_text(out / "report.md", md, option="-o/--output")
    return [*paths, out / "report.md"]
