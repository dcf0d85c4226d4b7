"""The ROM schedule on the dive of issue 17: scheduled and frozen ROMs against a ROM rebuilt every frame.

    python scripts/schedule_dive.py [--duration-s 40] [--out /tmp/schedule_dive] [--json]

flex737 trimmed level at 25,000 ft, Mach 0.55, then a 2 deg trailing-edge-down elevator step
from 1 s (``--input elevator-step:amplitude_deg=2,start_s=1``): the aircraft dives. Five runs,
logged every frame: rigid (JSBSim alone), frozen (the ROM of the trim point, today's
``rom_at``), scheduled (the default: :mod:`aeroelastic_jsbsim.coupling.schedule`), the same
keeping x_D itself at a switch (``carry='state'``) and the reference, the schedule with
``ScheduleSettings(trigger=0, check_every=1, latency_frames=0, threaded=False,
carry='state')``: a ROM built for the condition of every frame, x_D continuous (the
time-varying system; minutes). Prints the Mach and
qbar ranges; per output (pilot and CG n_z, right wing-tip vertical acceleration) the largest
|run - reference| over the peak |reference - rigid| for the frozen and the scheduled runs; the
largest distance of the ROM in use from the current condition (every frame); the switches;
the roots of ten ROMs used along the path against the p-k condition (every elastic eigenvalue
lambda of the ROM's A is an eigenvalue of the body-axis system matrix A(omega) at its own
omega = Im lambda, docs/method.md §4); and the largest wrench jump at a switch against the
wrench's change over the run. The reference run is cached in ``--out``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir  # noqa: E402
from aeroelastic_jsbsim.coupling.disturbances import InputSignal  # noqa: E402
from aeroelastic_jsbsim.coupling.schedule import ScheduleSettings  # noqa: E402
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation  # noqa: E402

HERE = Path(__file__).resolve().parent.parent
OUTPUTS = ("nz_pilot", "nz_cg", "az_right_wing_tip")
REFERENCE = ScheduleSettings(trigger=0.0, check_every=1, latency_frames=0, threaded=False, carry="state")
RUNS = {
    "rigid": False,
    "frozen": False,
    "scheduled": True,
    "scheduled_state_carry": ScheduleSettings(carry="state"),
    "reference": REFERENCE,
}


def fly(cfg, kind: str, duration_s: float, out: Path, extra=()) -> dict:
    """One run: per frame time, Mach, qbar, ROM Mach/qbar, the outputs and Fz."""
    sched = RUNS[kind]
    sim = FlexibleSimulation(
        cfg, rigid=kind == "rigid", output_dir=out, evaluate_every=1, publish_every=0, rom_schedule=sched
    )
    t0 = time.perf_counter()
    try:
        sim.trim(altitude_ft=25000.0, mach=0.55)
        sim.set_inputs([InputSignal("elevator", "step", amplitude_deg=2.0, start_s=1.0), *extra])
        st = list(cfg.stations_in)
        ip, ic, iw = (st.index(s) for s in ("pilot", "cg", "right_wing_tip"))
        f = sim.link.fdm
        rows = []
        while sim.time_s < duration_s - 1e-9:
            sim.step()
            c = sim.rom_condition
            nz, acc = sim.station_nz, sim.station_accel
            rows.append(
                [
                    sim.time_s,
                    f["velocities/mach"],
                    f["aero/qbar-psf"],
                    c.mach,
                    c.qbar_psf,
                    nz[ip],
                    nz[ic],
                    acc[iw, 2],
                    f["forces/fbz-external-lbs"],
                    f["moments/m-external-lbsft"],
                ]
            )
        res = {"history": np.array(rows), "wall_s": time.perf_counter() - t0}
        sch = sim.schedule
        if sch is not None:
            res["switches"] = sch.switches
            res["builds"] = sch.builds
        return res
    finally:
        sim.close()


def pk_residual(cfg, cond) -> float:
    """Largest relative distance of an elastic eigenvalue of rom.A (above 0.5 Hz) from the
    eigenvalues of the body-axis system matrix at its own frequency (the p-k condition)."""
    from aeroelastic_jsbsim.coupling.schedule import scheduled_rom
    from aeroelastic_jsbsim.method.aero import Aerodynamics
    from aeroelastic_jsbsim.method.body_axes import BodyAxisSystem

    rom, model, _ = scheduled_rom(cfg, cond)  # the ROM the run switched to (deterministic)

    bs = BodyAxisSystem(model, Aerodynamics(model), rom.density, rom.velocity)
    worst = 0.0
    for lam in np.linalg.eigvals(rom.A):
        if lam.imag / (2 * np.pi) < 0.5:
            continue
        ev = np.linalg.eigvals(bs.state_matrices(np.array([lam.imag]))[0])
        worst = max(worst, float(np.min(np.abs(ev - lam)) / abs(lam)))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration-s", type=float, default=40.0)
    ap.add_argument("--out", default="/tmp/schedule_dive")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-reference", action="store_true", help="skip the reference (no error figures)")
    ap.add_argument(
        "--input",
        action="append",
        default=[],
        help="a further input as in maneuver --input (e.g. a doublet late in the dive)",
    )
    args = ap.parse_args()
    from aeroelastic_jsbsim.coupling.disturbances import parse_input

    extra = [parse_input(t) for t in args.input]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = load_aircraft_dir(HERE / "aircraft" / "flex737")
    runs = {k: fly(cfg, k, args.duration_s, out, extra) for k in RUNS if k != "reference"}
    tag = "".join(f"_{hashlib.sha1(t.encode()).hexdigest()[:8]}" for t in args.input)
    cache = out / f"reference_{args.duration_s:g}s{tag}.npy"
    if not args.no_reference:
        if cache.exists():
            runs["reference"] = {"history": np.load(cache)}
        else:
            runs["reference"] = fly(cfg, "reference", args.duration_s, out, extra)
            np.save(cache, runs["reference"]["history"])
    h = runs["scheduled"]["history"]
    rep: dict = {
        "mach_range": [float(h[:, 1].min()), float(h[:, 1].max())],
        "qbar_psf_range": [float(h[:, 2].min()), float(h[:, 2].max())],
        "scheduled_max_mach_distance": float(np.max(np.abs(h[:, 1] - h[:, 3]))),
        "scheduled_max_qbar_distance": float(np.max(np.abs(h[:, 2] / h[:, 4] - 1.0))),
        "switches": len(runs["scheduled"]["switches"]),
        "wall_s": {k: v.get("wall_s") for k, v in runs.items()},
    }
    if "reference" in runs:
        ref, rig = runs["reference"]["history"], runs["rigid"]["history"]
        n = min(len(ref), len(rig), len(h), len(runs["frozen"]["history"]))
        err = {}
        for j, name in enumerate(OUTPUTS, start=5):
            peak = float(np.max(np.abs(ref[:n, j] - rig[:n, j])))
            err[name] = {
                "peak_increment_over_rigid": peak,
                **{
                    k: float(np.max(np.abs(runs[k]["history"][:n, j] - ref[:n, j])) / peak)
                    for k in ("frozen", "scheduled", "scheduled_state_carry")
                },
            }
        rep["error_vs_reference"] = err
        if extra:  # the same from the first further input on, relative to the peak increment there
            t0 = min(s.start_s for s in extra)
            m = ref[:n, 0] >= t0
            win = {}
            for j, name in enumerate(OUTPUTS, start=5):
                peak = float(np.max(np.abs(ref[:n][m, j] - rig[:n][m, j])))
                win[name] = {
                    "peak_increment_over_rigid": peak,
                    **{
                        k: float(np.max(np.abs(runs[k]["history"][:n][m, j] - ref[:n][m, j])) / peak)
                        for k in ("frozen", "scheduled", "scheduled_state_carry")
                    },
                }
            rep["error_vs_reference_from_further_input"] = {"from_s": t0, **win}
        rep["reference_max_mach_distance"] = float(np.max(np.abs(ref[:, 1] - ref[:, 3])))
    sw = runs["scheduled"]["switches"]
    pick = [sw[int(i)] for i in np.linspace(0, len(sw) - 1, min(10, len(sw)))]
    rep["pk_residual_ten_roms"] = [
        {
            "t_s": s.time_s,
            "mach": s.new.mach,
            "qbar_psf": s.new.qbar_psf,
            "residual": pk_residual(cfg, s.new),
        }
        for s in pick
    ]
    jumps = np.array([np.abs(s.wrench_new - s.wrench_old) for s in sw]) if sw else np.zeros((1, 6))
    fz = h[:, 8]
    rep["switch_wrench_jump"] = {
        "max_fz_lbf": float(jumps[:, 2].max()),
        "max_my_lbft": float(jumps[:, 4].max()),
        "fz_range_lbf": float(fz.max() - fz.min()),
        "my_range_lbft": float(h[:, 9].max() - h[:, 9].min()),
    }
    print(json.dumps(rep, indent=1))


if __name__ == "__main__":
    main()
