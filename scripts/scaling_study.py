"""How the cost grows: ROM build, coupled frame and memory against the number of modes, and the
doublet lattice's AIC build against the number of boxes (issue 18 item 10, docs/performance.md).

    OMP_NUM_THREADS=1 python scripts/scaling_study.py [--json] [--quick] [--repeats N]
        [--modes 26,50,100,200] [--boxes 500,800,1250,2000,3150,5000] [--keep DIR] [--skip-aic]
        [--skip-modes] [--max-gb 8] [--sim-max-modes 100] [--compare-tree DIR]

Models of n modes: the generator (``aircraft/generator``) on a copy of flex737's spec in a
temporary folder, with ``[modes] max_frequency_hz = 1`` and ``min_elastic = n - 6`` (6 rigid
modes), one Mach (0.6), its full panel grid (580 boxes) and its k tables extended by
3, 4.5, 7, 10, 15, 25 so that the highest modes' roots (to 345 Hz at 200 modes, k = 22 at
Mach 0.6, 20,000 ft) are inside the table rather than extrapolated. For each: generator wall
time; in a fresh process, the median of ``--repeats`` builds of ``build_rom`` (default options,
so with the static correction), of ``build_rom(static_correction=False)`` and of
``converged_roots`` (the p-k root solve, a stage of the build), the eigenvalues of the ROM's A,
the bytes of the ROM's arrays and the peak RSS growth of one build (VmHWM reset through
``/proc/self/clear_refs``); in another fresh process, the frame: JSBSim trimmed at 20,000 ft,
Mach 0.6, rigid ``run()`` blocks alternated with the flexible ``step()`` (JSBSim + coupler),
with ``Coupler.frame`` on its own (the full affine map, without JSBSim) and the simulation's
reduced product alone.

AIC: flex737's generated geometry (wing, tail, fin; full span, non-planar) with every panel
count of its full grid scaled by a factor, so that the boxes are 500 to 5,000; one Mach (0.6),
one k (0.5); per size in a fresh process: one ``dlm.aic_matrices`` call (its peak RSS growth
and time), then ``--repeats`` timings of its stages: PanelAero's VLM, PanelAero's DLM and the
inverse -inv(A_VLM + A_DLM).

Times are this process's CPU time (``time.process_time``; BLAS single-threaded): on a shared
machine wall time is mostly waiting for a core. Exponents: log-log least squares over the sizes
given in the output (``fit_sizes``: from 50 modes, from 1,000 boxes). Run it with
OMP_NUM_THREADS=1 (set here if unset); the load average is recorded. Slow points are timed
once (a first build over 10 s); the simulation's ROM (force-path inputs: one static input per
mode) is built up to ``--sim-max-modes`` (100). AIC sizes whose peak memory, extrapolated as N^2
from the last size, would pass ``--max-gb`` (8) or half the available memory are skipped and
listed. ``--quick``: 26 and 50 modes with the coarse grid (128 boxes), boxes 300 and 500,
2 repeats: a smoke run of a minute or two. ``--compare-tree DIR``: the simulation's flex737
ROM build with DIR's package against this tree's, alternating fresh processes, and the largest
difference of A, B, C, D.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import multiprocessing
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", os.environ["OMP_NUM_THREADS"])

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent.parent
SPEC = HERE / "aircraft" / "flex737" / "spec.toml"
ALTITUDE_FT = 20000.0
MACH = 0.6
K_AIC = 0.5
EXTRA_K = (3.0, 4.5, 7.0, 10.0, 15.0, 25.0)
FULL_COUNTS = {
    "wing_strips": (2, 9, 5, 1),
    "wing_chord": (8, 2),
    "htail_strips": (1, 7),
    "htail_chord": (7, 3),
    "fin_strips": 8,
    "fin_chord": (7, 3),
}


# ----------------------------------------------------------------------------- measuring
_clock = time.process_time
"""Every figure is this process's CPU time (single-threaded BLAS): on a shared, loaded machine it
moves far less than wall time, which the waiting for a core inflates."""


def _status(key: str) -> int:
    """A /proc/self/status entry in bytes (VmRSS, VmHWM)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise KeyError(key)


def _meminfo(key: str) -> int:
    """A /proc/meminfo entry in bytes (MemAvailable)."""
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise KeyError(key)


def _reset_peak() -> int:
    """Reset the peak RSS to the current RSS (Linux clear_refs 5); returns the current RSS (bytes)."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    return _status("VmRSS")


def _median_time(fn, repeats: int) -> tuple[float, list[float]]:
    ts = []
    for _ in range(repeats):
        t0 = _clock()
        fn()
        ts.append(_clock() - t0)
    return float(np.median(ts)), ts


def _array_bytes(obj) -> int:
    return int(sum(v.nbytes for v in vars(obj).values() if isinstance(v, np.ndarray)))


def isa_condition(altitude_ft: float, mach: float) -> tuple[float, float]:
    """ISA density (slug/ft^3) and true airspeed (ft/s) at an altitude and Mach (troposphere)."""
    from aeroelastic_jsbsim import units

    t_rankine = 518.67 - 0.00356616 * altitude_ft
    a_fps = float(np.sqrt(1.4 * 1716.49 * t_rankine))
    return units.ISA_RHO0_SLUGFT3 * units.isa_density_ratio(altitude_ft), mach * a_fps


def fit_exponent(sizes, values) -> float:
    """Slope of log(values) against log(sizes) (least squares)."""
    return float(np.polyfit(np.log(np.asarray(sizes, float)), np.log(np.asarray(values, float)), 1)[0])


def _fresh(fn, *args):
    """Run fn(*args) in a fresh Python process (spawn): clean peak RSS, no shared caches."""
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=ctx) as pool:
        return pool.submit(fn, *args).result()


# ----------------------------------------------------------------------------- models of n modes
def spec_text(n_modes: int) -> str:
    """flex737's spec with n_modes modes (6 rigid), one Mach, the k tables extended."""
    import tomllib

    text = SPEC.read_text()
    raw = tomllib.loads(text)
    k = sorted(set(raw["aero"]["k"]) | set(EXTRA_K))
    gk = sorted(set(raw["aero"]["gust_k"]) | set(EXTRA_K))
    out = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        if line.startswith("max_frequency_hz"):
            line = "max_frequency_hz = 1.0"
        elif line.startswith("min_elastic"):
            line = f"min_elastic = {n_modes - 6}"
        elif key == "k" and line.startswith("k "):
            line = f"k = {k}"
        elif key == "gust_k":
            line = f"gust_k = {gk}"
        out.append(line)
    return "\n".join(out) + "\n"


def generate(n_modes: int, folder: Path, coarse: bool) -> dict:
    """Build the n-mode aircraft folder with the generator (one Mach)."""
    from aeroelastic_jsbsim.aircraft.generator.build import build_aircraft
    from aeroelastic_jsbsim.aircraft.generator.spec import load_spec

    folder.mkdir(parents=True, exist_ok=True)
    text = spec_text(n_modes)
    record = folder / "generated.json"
    if record.exists():  # a --keep folder of an earlier run with the same spec: reused
        old = json.loads(record.read_text())
        if old.get("spec") == text and old.get("coarse") == coarse and Path(old["model"]).exists():
            return {k: v for k, v in old.items() if k != "spec"} | {"reused": True}
    (folder / "spec.toml").write_text(text)
    t0 = _clock()
    res = build_aircraft(load_spec(folder / "spec.toml"), folder / "aircraft", coarse=coarse, machs=(MACH,))
    out = {
        "generator_s": _clock() - t0,
        "boxes": int(res.grid.n),
        "highest_hz": float(res.modes.frequency_hz[-1]),
        "model": str(folder / "aircraft" / res.files[0][1]),
        "aircraft_dir": str(folder / "aircraft"),
        "coarse": coarse,
    }
    record.write_text(json.dumps(out | {"spec": text}))
    return out | {"reused": False}


def _adaptive_time(fn, repeats: int, slow_s: float = 10.0) -> tuple[float, int]:
    """Median of ``repeats`` calls, or the first call alone when it takes more than ``slow_s``."""
    t0 = _clock()
    fn()
    first = _clock() - t0
    if first > slow_s or repeats <= 1:
        return first, 1
    rest = _median_time(fn, repeats - 1)[1]
    return float(np.median([first, *rest])), repeats


def _staged(build) -> dict:
    """One call of ``build`` with the p-k root solve and the static correction inside it timed
    (CPU s): {"total", "roots", "static", "iterations"}."""
    from aeroelastic_jsbsim.method import ptransform, static_correction

    spent = {"roots": 0.0, "static": 0.0, "iterations": None}
    orig = ptransform.converged_roots, static_correction.correct_static

    def timed(fn, key):
        def wrapper(*args, **kwargs):
            t0 = _clock()
            res = fn(*args, **kwargs)
            spent[key] += _clock() - t0
            if key == "roots":
                spent["iterations"] = int(sum(r.iterations for r in res[0]))
            return res

        return wrapper

    ptransform.converged_roots = timed(orig[0], "roots")
    static_correction.correct_static = timed(orig[1], "static")
    try:
        t0 = _clock()
        spent["result"] = build()
        spent["total"] = _clock() - t0
    finally:
        ptransform.converged_roots, static_correction.correct_static = orig
    return spent


def _staged_medians(build, repeats: int, slow_s: float = 10.0, first: dict | None = None) -> dict:
    """Medians of the stages over ``repeats`` builds (one build when the first takes over slow_s);
    ``first``: a :func:`_staged` run already made, counted as the first."""
    runs = [first or _staged(build)]
    if runs[0]["total"] <= slow_s:
        runs += [_staged(build) for _ in range(repeats - 1)]
    med = {k: float(np.median([r[k] for r in runs])) for k in ("total", "roots", "static")}
    return med | {"repeats": len(runs), "iterations": runs[0]["iterations"], "result": runs[0]["result"]}


def rom_point(model_path: str, repeats: int, sim_build: bool) -> dict:
    """ROM build cost, stages and memory of one model (run in a fresh process)."""
    import warnings

    from aeroelastic_jsbsim.gusts.response import force_input_model
    from aeroelastic_jsbsim.method.ptransform import build_rom
    from aeroelastic_jsbsim.model.modal import load_model
    from aeroelastic_jsbsim.sources.examples import typical_section

    build_rom(typical_section(), 1.225, 50.0)  # imports and first-call set-up, outside the figures
    model = load_model(model_path)
    rho, vel = isa_condition(ALTITUDE_FT, MACH)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rss0 = _reset_peak()
        first = _staged(lambda: build_rom(model, rho, vel))
        peak = _status("VmHWM") - rss0
        rom = first["result"]
    out = {
        "n_modes": int(model.n_modes),
        "n_states": int(rom.n_states),
        "n_k": int(len(model.k)),
        "density_slugft3": rho,
        "velocity_fps": vel,
        "rom_array_bytes": _array_bytes(rom),
        "model_array_bytes": _array_bytes(model),
        "build_peak_rss_growth_bytes": int(peak),
        "extrapolation_warnings": len(caught),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        st = _staged_medians(lambda: build_rom(model, rho, vel), repeats, first=first)
        t_eig, _ = _adaptive_time(lambda: np.linalg.eigvals(rom.A), repeats)
        out.update(
            build_rom_s=st["total"],
            build_repeats=st["repeats"],
            roots_s=st["roots"],
            static_correction_s=st["static"],
            assembly_s=st["total"] - st["roots"] - st["static"],
            eig_A_s=t_eig,
            root_iterations=st["iterations"],
        )
        if sim_build:
            # the ROM as the coupled simulation builds it (config.rom_at, schedule.scheduled_rom):
            # body axes, the gust as one generalized-force input per mode (the zones' force path)
            fm = force_input_model(model)
            ss = _staged_medians(lambda: build_rom(fm, rho, vel, axes="body"), repeats)
            sim_rom = ss["result"]
            out.update(
                sim_build_s=ss["total"],
                sim_roots_s=ss["roots"],
                sim_static_correction_s=ss["static"],
                sim_repeats=ss["repeats"],
                sim_n_states=int(sim_rom.n_states),
                sim_n_inputs=int(len(sim_rom.input_names)),
                sim_rom_array_bytes=_array_bytes(sim_rom),
            )
    return out


def frame_point(aircraft_dir: str, seconds: float, blocks: int, static_correction: bool) -> dict:
    """Frame cost with and without JSBSim (run in a fresh process)."""
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    cfg = load_aircraft_dir(aircraft_dir)
    with tempfile.TemporaryDirectory() as out:
        rigid = FlexibleSimulation(cfg, rigid=True, publish_every=0, output_dir=out)
        rigid.trim(altitude_ft=ALTITUDE_FT, mach=MACH)
        flex = FlexibleSimulation(cfg, publish_every=0, output_dir=out, static_correction=static_correction)
        t0 = _clock()
        flex.trim(altitude_ft=ALTITUDE_FT, mach=MACH)
        trim_attach_s = _clock() - t0
        fc = flex.coupler
        raw = fc.vec[fc.raw_offset : fc.raw_offset + fc.n_raw].copy()
        frame = fc.frame
        dot, x_in, out_v = flex._F.dot, flex._x_in, flex._out
        n = max(1, int(seconds * 120 / blocks))
        n_alone = 10 * n
        t_r, t_f, t_c, t_p = [], [], [], []
        run, step = rigid.link.fdm.run, flex.step
        for _ in range(blocks):
            t0 = _clock()
            for _ in range(n):
                run()
            t1 = _clock()
            for _ in range(n):
                step()
            t2 = _clock()
            for _ in range(n_alone):
                frame(raw)
            t3 = _clock()
            for _ in range(n_alone):
                dot(x_in, out_v)
            t4 = _clock()
            t_r.append((t1 - t0) / n)
            t_f.append((t2 - t1) / n)
            t_c.append((t3 - t2) / n_alone)
            t_p.append((t4 - t3) / n_alone)
        res = {
            "rigid_run_us": 1e6 * float(np.median(t_r)),
            "step_us": 1e6 * float(np.median(t_f)),
            "coupling_us": 1e6 * float(np.median(np.array(t_f) - np.array(t_r))),
            "coupler_frame_us": 1e6 * float(np.median(t_c)),
            "product_us": 1e6 * float(np.median(t_p)),
            "coupler_F_shape": list(fc.F.shape),
            "product_shape": list(flex._F.shape),
            "trim_attach_s": trim_attach_s,
            "frame_static_correction": static_correction,
            "frame_n_states": int(flex.rom.n_states),
            "frames_per_block": n,
            "blocks": blocks,
        }
        rigid.close()
        flex.close()
    return res


# ----------------------------------------------------------------------------- AIC against boxes
def _scaled_panels(factor: float):
    from aeroelastic_jsbsim.aircraft.generator.spec import PanelSpec

    def sc(v):
        return (
            max(1, round(v * factor)) if isinstance(v, int) else tuple(max(1, round(x * factor)) for x in v)
        )

    return PanelSpec(**{k: sc(v) for k, v in FULL_COUNTS.items()})


def aic_grid(factor: float):
    """flex737's panel grid with every count scaled by ``factor``; and b (ft)."""
    from aeroelastic_jsbsim.aircraft.generator.geometry import build_geometry
    from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import read_jsbsim_aircraft
    from aeroelastic_jsbsim.aircraft.generator.panels import build_panels
    from aeroelastic_jsbsim.aircraft.generator.spec import load_spec

    spec = load_spec(SPEC)
    jsb = read_jsbsim_aircraft(spec)
    return build_panels(build_geometry(spec, jsb), _scaled_panels(factor)), jsb.chord_ft / 2


def factor_for(n_boxes: int) -> float:
    """The panel-count factor whose grid has the box count nearest ``n_boxes``."""

    def count(f):
        p = _scaled_panels(f)
        wing = sum(p.wing_strips) * sum(p.wing_chord)
        ht = sum(p.htail_strips) * sum(p.htail_chord)
        return 2 * wing + 2 * ht + p.fin_strips * sum(p.fin_chord)

    fs = np.linspace(0.3, 4.0, 741)
    return float(fs[np.argmin([abs(count(f) - n_boxes) for f in fs])])


def aic_point(factor: float, repeats: int) -> dict:
    """AIC build at one grid size: one aic_matrices call (time, peak RSS growth), then its stages."""
    import copy

    from panelaero import DLM, VLM

    from aeroelastic_jsbsim.sources import dlm

    small, b = aic_grid(0.3)
    dlm.aic_matrices(small, MACH, [K_AIC], b)  # imports and first-call set-up
    grid, b = aic_grid(factor)
    rss0 = _reset_peak()
    t0 = _clock()
    q = dlm.aic_matrices(grid, MACH, [K_AIC], b)
    direct = _clock() - t0
    peak = _status("VmHWM") - rss0
    q_bytes = int(q.nbytes)
    del q
    base = grid.to_panelaero()
    t_vlm, t_dlm, t_inv = [], [], []
    stage_peak = {}
    for _ in range(repeats):
        rss = _reset_peak()
        t0 = _clock()
        a_vlm, _ = VLM.calc_Ajj(aerogrid=copy.deepcopy(base), Ma=MACH)
        t1 = _clock()
        stage_peak.setdefault("vlm_peak_rss_growth_bytes", _status("VmHWM") - rss)
        rss = _reset_peak()
        t1 = _clock()
        a_dlm = DLM.calc_Ajj(aerogrid=copy.deepcopy(base), Ma=MACH, k=K_AIC / b, method="parabolic")
        t2 = _clock()
        stage_peak.setdefault("dlm_peak_rss_growth_bytes", _status("VmHWM") - rss)
        rss = _reset_peak()
        t2 = _clock()
        q = -np.linalg.inv(a_vlm + a_dlm)
        t3 = _clock()
        stage_peak.setdefault("inverse_peak_rss_growth_bytes", _status("VmHWM") - rss)
        del a_vlm, a_dlm, q
        t_vlm.append(t1 - t0)
        t_dlm.append(t2 - t1)
        t_inv.append(t3 - t2)
    tot = np.array(t_vlm) + np.array(t_dlm) + np.array(t_inv)
    return {
        "boxes": int(grid.n),
        "factor": factor,
        "aic_direct_s": direct,
        "aic_s": float(np.median(tot)),
        "aic_all_s": tot.tolist(),
        "vlm_s": float(np.median(t_vlm)),
        "dlm_s": float(np.median(t_dlm)),
        "inverse_s": float(np.median(t_inv)),
        "qjj_bytes": q_bytes,
        "peak_rss_growth_bytes": int(peak),
        **{k: int(v) for k, v in stage_peak.items()},
    }


# ----------------------------------------------------------------------------- two trees side by side
_AB_WORKER = """
import json, sys, time, warnings
import numpy as np
warnings.simplefilter("ignore")
from aeroelastic_jsbsim.gusts.response import force_input_model
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.model.modal import load_model
path, rho, vel, reps, out = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
import aeroelastic_jsbsim
print(aeroelastic_jsbsim.__file__)
m = force_input_model(load_model(path))
build_rom(m, rho, vel, axes="body")
ts = []
for _ in range(reps):
    t0 = time.process_time()
    rom = build_rom(m, rho, vel, axes="body")
    ts.append(time.process_time() - t0)
np.savez(out, A=rom.A, B=rom.B, C=rom.C, D=rom.D)
print(json.dumps(ts))
"""


def compare_trees(other: str, model_path: str, rounds: int, reps: int, log) -> dict:
    """The simulation's ROM build (body axes, force-path gust inputs) of one model with the package
    of ``other`` (a checkout, e.g. main) and of this tree, in alternating fresh processes: the
    medians, their ratio and the largest difference of A, B, C, D (relative to each one's largest
    entry)."""
    import subprocess

    rho, vel = isa_condition(ALTITUDE_FT, MACH)
    trees = {"other": str(Path(other).resolve()), "this": str(HERE)}
    times = {k: [] for k in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(rounds):
            for key, tree in trees.items():
                env = dict(os.environ, PYTHONPATH=tree)
                out = Path(tmp) / f"{key}.npz"
                cmd = [
                    sys.executable,
                    "-c",
                    _AB_WORKER,
                    model_path,
                    repr(rho),
                    repr(vel),
                    str(reps),
                    str(out),
                ]
                res = subprocess.run(cmd, env=env, cwd=tmp, capture_output=True, text=True, check=True)
                lines = res.stdout.strip().splitlines()
                if not lines[0].startswith(tree):
                    raise RuntimeError(f"the worker imported {lines[0]}, not the package of {tree}")
                times[key] += json.loads(lines[-1])
        a, b = np.load(Path(tmp) / "other.npz"), np.load(Path(tmp) / "this.npz")
        diff = {k: float(np.max(np.abs(a[k] - b[k])) / max(np.max(np.abs(a[k])), 1e-300)) for k in a.files}
    med = {k: float(np.median(v)) for k, v in times.items()}
    log(f"  {other}: {med['other']:.3f} s, this tree: {med['this']:.3f} s, relative differences {diff}")
    return {
        "model": model_path,
        "trees": trees,
        "median_s": med,
        "ratio_this_over_other": med["this"] / med["other"],
        "times_s": times,
        "max_relative_difference": diff,
        "load_average": list(os.getloadavg()),
    }


# ----------------------------------------------------------------------------- the study
MODE_FIT_KEYS = (
    "build_rom_s",
    "roots_s",
    "static_correction_s",
    "sim_build_s",
    "sim_static_correction_s",
    "eig_A_s",
    "coupling_us",
    "coupler_frame_us",
    "product_us",
    "rom_array_bytes",
    "build_peak_rss_growth_bytes",
)
AIC_FIT_KEYS = ("aic_s", "vlm_s", "dlm_s", "inverse_s", "peak_rss_growth_bytes", "dlm_peak_rss_growth_bytes")
MODES_FIT_FROM = 50
"""Smallest model in the fits (26 modes: constant costs still show, e.g. JSBSim's run() in the frame)."""
AIC_FIT_FROM = 900
"""Smallest grid in the fits (boxes)."""


def _fits(rows, size_key, keys, fit_from):
    """Log-log slope of each quantity over the rows from ``fit_from`` that have it."""
    out = {}
    for key in keys:
        pts = [r for r in rows if r[size_key] >= fit_from and r.get(key) is not None and r[key] > 0]
        if len(pts) >= 2:
            sizes = [r[size_key] for r in pts]
            out[key] = {"exponent": fit_exponent(sizes, [r[key] for r in pts]), "fit_sizes": sizes}
    return out


def merge(results) -> dict:
    """Several runs' results as one (rows by size; fits over all of them)."""
    res = dict(results[0])
    for part, size_key, keys, fit_from in (
        ("modes", "n_modes", MODE_FIT_KEYS, MODES_FIT_FROM),
        ("aic", "boxes", AIC_FIT_KEYS, AIC_FIT_FROM),
    ):
        rows = sorted((r for x in results for r in x.get(part, [])), key=lambda r: r[size_key])
        if rows:
            res[part] = rows
            res[f"{part}_fits"] = _fits(rows, size_key, keys, fit_from)
    res["aic_skipped"] = [s for x in results for s in x.get("aic_skipped", [])]
    res["load_average_start"] = [x.get("load_average_start") for x in results]
    res["load_average_end"] = [x.get("load_average_end") for x in results]
    return res


def study(modes, boxes, repeats, quick, keep, skip_modes, skip_aic, max_gb, sim_max_modes, log) -> dict:
    res = {
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
        "load_average_start": list(os.getloadavg()),
        "cpu_count": os.cpu_count(),
        "machine": platform.processor() or platform.machine(),
        "numpy": np.__version__,
        "condition": {"altitude_ft": ALTITUDE_FT, "mach": MACH},
        "repeats": repeats,
        "clock": "process CPU time (time.process_time), s",
    }
    root = Path(keep) if keep else Path(tempfile.mkdtemp(prefix="scaling_"))
    if not skip_modes:
        rows = []
        for n in modes:
            log(f"{n} modes: generating")
            g = _fresh(generate, n, root / f"modes{n}", quick)
            log(
                f"  generator {g['generator_s']:.1f} s, {g['boxes']} boxes, "
                f"highest mode {g['highest_hz']:.1f} Hz"
            )
            sim = n <= sim_max_modes
            r = _fresh(rom_point, g["model"], repeats, sim)
            if sim:
                log(f"  simulation's build (body axes, force-path gust inputs) {r['sim_build_s']:.3f} s")
            log(
                f"  build_rom {r['build_rom_s']:.3f} s (roots {r['roots_s']:.3f}, static correction "
                f"{r['static_correction_s']:.3f}), ROM arrays {r['rom_array_bytes'] / 1e6:.2f} MB, peak RSS "
                f"+{r['build_peak_rss_growth_bytes'] / 1e6:.1f} MB"
            )
            f = _fresh(frame_point, g["aircraft_dir"], 2.0 if quick else 10.0, 4 if quick else 10, sim)
            log(
                f"  frame: step {f['step_us']:.1f} us (rigid run {f['rigid_run_us']:.1f}), Coupler.frame "
                f"{f['coupler_frame_us']:.1f} us, product {f['product_us']:.1f} us"
            )
            rows.append({**g, **r, **f})
            if keep:  # partial results survive an interrupted run
                (root / f"partial_{'_'.join(map(str, modes))}.json").write_text(
                    json.dumps(res | {"modes": rows}, indent=1)
                )
        res["modes"] = rows
        res["modes_fits"] = _fits(rows, "n_modes", MODE_FIT_KEYS, MODES_FIT_FROM if len(modes) > 2 else 0)
    if not skip_aic:
        rows, skipped = [], []
        for nb in boxes:
            fac = factor_for(nb)
            if rows:  # PanelAero's DLM holds some 60 (n, n) arrays at once: ~N^2 memory
                last = rows[-1]
                need = last["peak_rss_growth_bytes"] * (nb / last["boxes"]) ** 2
                avail = _meminfo("MemAvailable")
                if need > max_gb * 1e9 or need > 0.5 * avail:
                    log(
                        f"~{nb} boxes skipped: about {need / 1e9:.1f} GB needed (limit {max_gb:g} GB, "
                        f"half the available {avail / 1e9:.1f} GB)"
                    )
                    skipped.append(
                        {"boxes": nb, "estimated_peak_bytes": int(need), "available_bytes": int(avail)}
                    )
                    continue
            log(f"~{nb} boxes (panel factor {fac:.3f})")
            r = _fresh(aic_point, fac, repeats)
            log(
                f"  {r['boxes']} boxes: AIC {r['aic_s']:.2f} s (VLM {r['vlm_s']:.2f}, DLM {r['dlm_s']:.2f}, "
                f"inverse {r['inverse_s']:.2f}), peak RSS +{r['peak_rss_growth_bytes'] / 1e9:.2f} GB"
            )
            rows.append(r)
        res["aic"] = rows
        res["aic_skipped"] = skipped
        res["aic_fits"] = _fits(rows, "boxes", AIC_FIT_KEYS, AIC_FIT_FROM if len(boxes) > 2 else 0)
    res["load_average_end"] = list(os.getloadavg())
    res["folder"] = str(root)
    return res


MODE_COLUMNS = (
    ("n_modes", "modes", "{:d}"),
    ("n_states", "states", "{:d}"),
    ("generator_s", "gen s", "{:.1f}"),
    ("build_rom_s", "build_rom s", "{:.3f}"),
    ("roots_s", "roots s", "{:.3f}"),
    ("static_correction_s", "static s", "{:.3f}"),
    ("sim_build_s", "sim build s", "{:.3f}"),
    ("sim_static_correction_s", "sim static s", "{:.3f}"),
    ("eig_A_s", "eig(A) s", "{:.4f}"),
    ("rom_array_bytes", "ROM B", "{:d}"),
    ("build_peak_rss_growth_bytes", "peak B", "{:d}"),
    ("step_us", "step us", "{:.1f}"),
    ("coupling_us", "coupling us", "{:.1f}"),
    ("coupler_frame_us", "frame us", "{:.1f}"),
    ("product_us", "product us", "{:.2f}"),
)
AIC_COLUMNS = (
    ("boxes", "boxes", "{:d}"),
    ("aic_s", "AIC s", "{:.2f}"),
    ("vlm_s", "VLM s", "{:.2f}"),
    ("dlm_s", "DLM s", "{:.2f}"),
    ("inverse_s", "inverse s", "{:.2f}"),
    ("peak_rss_growth_bytes", "peak B", "{:d}"),
    ("dlm_peak_rss_growth_bytes", "DLM peak B", "{:d}"),
)


def _table(rows, columns) -> list[str]:
    head = " | ".join(h for _, h, _ in columns)
    lines = [head]
    for r in rows:
        lines.append(" | ".join(f.format(r[k]) if r.get(k) is not None else "-" for k, _, f in columns))
    return lines


def text_report(res: dict) -> str:
    """The tables, the fitted exponents and the load, as text."""
    lines = []
    for part, columns in (("modes", MODE_COLUMNS), ("aic", AIC_COLUMNS)):
        if part not in res:
            continue
        lines += _table(res[part], columns)
        for k, v in res[f"{part}_fits"].items():
            lines.append(f"  exponent of {k}: {v['exponent']:.2f} (fitted over {v['fit_sizes']})")
    for s in res.get("aic_skipped", []):
        lines.append(f"  skipped {s['boxes']} boxes: about {s['estimated_peak_bytes'] / 1e9:.1f} GB")
    lines.append(
        f"load average {res['load_average_start']} -> {res['load_average_end']}, "
        f"OMP_NUM_THREADS={res['omp_num_threads']}"
    )
    return "\n".join(lines)


def markdown_report(res: dict) -> str:
    """The tables as Markdown (docs/performance.md): times in ms or s, memory in MB."""
    out = []
    if "modes" in res:
        out += [
            "| modes | states | build_rom (s) | p-k roots (s) | static corr. (s) | eig(A) (ms) | "
            "sim. build (s) | ROM arrays (MB) | peak RSS (MB) | frame, no JSBSim (us) | "
            "product (us) | frame with JSBSim (us) | rigid run() (us) |",
            "|---:" * 13 + "|",
        ]
        for r in res["modes"]:
            sim = f"{r['sim_build_s']:.2f}" if r.get("sim_build_s") is not None else "-"
            out.append(
                f"| {r['n_modes']} | {r['n_states']} | {r['build_rom_s']:.3f} | {r['roots_s']:.3f} | "
                f"{r['static_correction_s']:.3f} | {1e3 * r['eig_A_s']:.2f} | {sim} | "
                f"{r['rom_array_bytes'] / 1e6:.2f} | {r['build_peak_rss_growth_bytes'] / 1e6:.0f} | "
                f"{r['coupler_frame_us']:.1f} | {r['product_us']:.1f} | {r['step_us']:.1f} | "
                f"{r['rigid_run_us']:.1f} |"
            )
    if "aic" in res:
        out += [
            "",
            "| boxes | AIC (s) | VLM (s) | DLM (s) | inverse (s) | peak RSS (MB) | DLM peak (MB) | "
            "Qjj (MB) |",
            "|---:" * 8 + "|",
        ]
        for r in res["aic"]:
            out.append(
                f"| {r['boxes']} | {r['aic_s']:.2f} | {r['vlm_s']:.2f} | {r['dlm_s']:.2f} | "
                f"{r['inverse_s']:.2f} | {r['peak_rss_growth_bytes'] / 1e6:.0f} | "
                f"{r['dlm_peak_rss_growth_bytes'] / 1e6:.0f} | {r['qjj_bytes'] / 1e6:.0f} |"
            )
    fits = {**res.get("modes_fits", {}), **res.get("aic_fits", {})}
    if fits:
        out += ["", "| quantity | fitted exponent | sizes fitted |", "|---|---:|---|"]
        out += [f"| {k} | {v['exponent']:.2f} | {v['fit_sizes']} |" for k, v in fits.items()]
    return "\n".join(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true", help="print the results as one JSON object")
    p.add_argument(
        "--markdown",
        nargs="+",
        default=None,
        help="print the tables of earlier --json outputs (merged) as Markdown",
    )
    p.add_argument("--merge", nargs="+", default=None, help="print earlier --json outputs merged, as JSON")
    p.add_argument("--quick", action="store_true", help="smoke run: 26, 50 modes, coarse grid, small AICs")
    p.add_argument("--repeats", type=int, default=None, help="timings per point (median; default 5, quick 2)")
    p.add_argument("--modes", default=None, help="model sizes (default 26,50,100,200)")
    p.add_argument("--boxes", default=None, help="AIC box counts (default 500,800,1250,2000,3150,5000)")
    p.add_argument("--keep", default=None, help="folder for the generated aircraft (default a temporary one)")
    p.add_argument(
        "--max-gb",
        type=float,
        default=8.0,
        help="skip AIC sizes whose estimated peak memory exceeds this (GB)",
    )
    p.add_argument(
        "--compare-tree",
        default=None,
        help="only time flex737's simulation ROM build with this checkout's package against this tree's",
    )
    p.add_argument(
        "--sim-max-modes",
        type=int,
        default=100,
        help="largest model whose simulation ROM (body axes, force-path gust inputs, static correction) "
        "is built and timed, and coupled with the static correction (default 100: minutes beyond)",
    )
    p.add_argument(
        "--compare-model", default=None, help="the model file of --compare-tree (default flex737's Mach 0.6)"
    )
    p.add_argument("--skip-modes", action="store_true")
    p.add_argument("--skip-aic", action="store_true")
    a = p.parse_args(argv)
    modes = [int(x) for x in (a.modes or ("26,50" if a.quick else "26,50,100,200")).split(",")]
    boxes = [
        int(x) for x in (a.boxes or ("300,500" if a.quick else "500,800,1250,2000,3150,5000")).split(",")
    ]
    repeats = a.repeats or (2 if a.quick else 5)

    def log(s):
        print(s, file=sys.stderr, flush=True)

    if a.markdown or a.merge:
        res = merge([json.loads(Path(f).read_text()) for f in (a.markdown or a.merge)])
        print(markdown_report(res) if a.markdown else json.dumps(res, indent=1))
        return
    if a.compare_tree:
        model = a.compare_model or str(HERE / "aircraft" / "flex737" / "flex737_M060.npz")
        res = compare_trees(a.compare_tree, model, rounds=repeats, reps=3, log=log)
        print(json.dumps(res, indent=1))
        return
    res = study(
        modes, boxes, repeats, a.quick, a.keep, a.skip_modes, a.skip_aic, a.max_gb, a.sim_max_modes, log
    )
    if a.json:
        print(json.dumps(res, indent=1))
        return
    print(text_report(res))


if __name__ == "__main__":
    main()
