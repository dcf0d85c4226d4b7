"""Command-line interface: ``aeroelastic-jsbsim <command> ...``.

Commands (``aeroelastic-jsbsim COMMAND --help`` gives each one's options)::

    demo            p-k and p-transform roots of a built-in example model, as a table
    flutter MODEL   p-k flutter sweep over velocities at one density
    rom MODEL       reduced-order model at one flight condition (--method ptransform|roger|minimum-state)
    freqresp MODEL  ROM frequency response against the direct solution with the full Q(k) (--method)
    import-nastran  build a model file from a Nastran SOL 145 run (BDF + OUTPUT4 QHH + OP2/f06),
                    or, with --dlm, from the deck alone (doublet lattice, rigid surface on springs)
    maneuver DIR    trimmed flexible-aircraft manoeuvre in JSBSim (CSV, PNG rigid vs flexible, batch;
                    --aero ptransform|roger|minimum-state)
    gust-loads DIR  CS-25.341(a) tuned discrete gusts: H sweep up and down on all cores, peak table, PNGs
    linearize DIR   coupled trim-point linearization against the ROM roots (--json, --aero)
    report DIR|MODEL  the paper's Table 1 and Figs. 1-5 (report.md and PNGs in -o DIR)
    run SCRIPT      a JSBSim XML script with the flexible model attached
    build-aircraft  aircraft folder (modal models + TOML) from a spec file (the generator)
    gust MODEL      linear 1-cosine gust response, zoned ROM against the exact solution (no JSBSim)
    new-aircraft    aircraft folder (TOML) on a JSBSim aircraft from the user's own model files
    cluster-certs DIR  a CA and TLS certificates for a Dask cluster (docs/security.md)
    ase DIR         aeroservoelastic loop margins and critical gain (docs/ase.md)

Exit status 0 on success, 2 on bad input (one line on stderr, no traceback: the errors of
``aeroelastic_jsbsim.errors.InputError`` and the files the system refuses, ``OSError``), 3 for
a run that started and failed (diverged), 1 for a batch with failed cases, 130/143 when stopped
by SIGINT/SIGTERM, 141 when standard output's reader went away; a bug shows as one, a
traceback and exit status 1.
Units are the model's own (SI: m/s, kg/m^3; US: ft/s, slug/ft^3).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import __version__
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.flutter import damping_ratio
from aeroelastic_jsbsim.method.methods import AERO_METHODS


class UsageError(InputError):
    """Bad command-line input."""


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _root_entry(lam: complex) -> dict:
    return {
        "eigenvalue": [float(lam.real), float(lam.imag)],
        "frequency_hz": float(abs(lam.imag) / (2 * np.pi)),
        "damping_ratio": damping_ratio(lam),
    }


def _load(path: str):
    from aeroelastic_jsbsim.model.modal import load_model

    return load_model(path)


# --------------------------------------------------------------------------- commands
def cmd_flutter(args) -> int:
    """``flutter MODEL``: p-k flutter sweep at one density (docs/method.md §3, §15).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.method.flutter import pk_sweep

    model = _load(args.model)
    res = pk_sweep(model, args.density, args.velocities, interpolation=args.interpolation)
    if args.json:
        out = {
            "velocities": [float(v) for v in res.velocities],
            "density": float(args.density),
            "modes": [
                {
                    "index": i + 1,
                    "label": model.mode_labels[i],
                    "frequency_hz": [float(x) for x in res.frequency_hz[:, i]],
                    "damping_g": [_finite(x) for x in res.damping_g[:, i]],
                    "damping_ratio": [float(x) for x in res.damping_ratio[:, i]],
                }
                for i in range(model.n_modes)
            ],
            "crossings": [
                {"mode": c.mode, "velocity": c.velocity, "frequency_hz": c.frequency_hz, "kind": c.kind}
                for c in res.crossings
            ],
        }
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(f"p-k flutter solution of {args.model} (Mach {model.mach:g}, density {args.density:g})")
    for i in range(model.n_modes):
        print(f"\nmode {i + 1} ({model.mode_labels[i]})")
        print(f"{'velocity':>12} {'freq_hz':>10} {'damping_g':>11} {'zeta':>9}")
        for a, v in enumerate(res.velocities):
            print(
                f"{v:12.4f} {res.frequency_hz[a, i]:10.4f} {res.damping_g[a, i]:11.5f} "
                f"{res.damping_ratio[a, i]:9.5f}"
            )
    print("\ncrossings:" if res.crossings else "\nno crossing of zero damping in the range")
    for c in res.crossings:
        print(
            f"  mode {c.mode} ({model.mode_labels[c.mode - 1]}): {c.kind} at velocity {c.velocity:.4f}, "
            f"{c.frequency_hz:.4f} Hz"
        )
    first = res.first_flutter()
    if first is None:
        print("\nno flutter crossing in the range")
    else:
        print(
            f"\nfirst flutter speed: {first.velocity:.4f} (mode {first.mode}, "
            f"{model.mode_labels[first.mode - 1]}, {first.frequency_hz:.4f} Hz)"
        )
    return 0


def cmd_rom(args) -> int:
    """``rom MODEL``: the ROM at one flight condition, its roots against p-k (docs/method.md §4-§6).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    import time
    from pathlib import Path

    from aeroelastic_jsbsim.method.ptransform import independent_roots, root_distance
    from aeroelastic_jsbsim.method.statespace import ROM_SUFFIXES

    if args.output and Path(args.output).suffix.lower() not in ROM_SUFFIXES:
        raise UsageError(f"rom: -o {args.output}: the ROM file must end in .npz or .mat")
    _check_outputs({"-o/--output": args.output}, {"model": args.model})
    model = _load(args.model)
    t0 = time.perf_counter()
    rom, fit = _rom_by_method(args, model)
    build_time = time.perf_counter() - t0
    n_lag = fit.n_lag_states if fit is not None else 0
    # The self-check: the p-k roots at the same condition by an independent continuation (the
    # flutter sweep's path of speeds, not the build's), compared with the ROM's eigenvalues.
    pk_roots = independent_roots(
        model, args.density, args.velocity, axes=args.axes, interpolation=args.interpolation
    )
    if args.output:
        rom.save(args.output)
    if args.json:
        out = {
            "method": args.method,
            "axes": rom.axes,
            "n_states": rom.n_states,
            "n_lag_states": n_lag,
            "fit_error": None if fit is None else fit.fit_error,
            "build_time_s": build_time,
            "states": list(rom.state_names),
            "inputs": list(rom.input_names),
            "outputs": list(rom.output_names),
            "roots": [_root_entry(complex(r)) for r in rom.roots],
            "pk_roots": [[float(z.real), float(z.imag)] for z in pk_roots],
            "max_root_error": root_distance(rom.eigenvalues(), pk_roots),
            "max_offdiagonal_coupling": rom.max_offdiagonal_coupling,
            "filter_states": [rom.state_names[i] for i in rom.filter_states],
        }
        if fit is not None:
            out["lags"] = [float(b) for b in fit.lags]
            out["fit_error_by_group"] = {g: fit.group_error(g) for g in ("motion", "control", "gust")}
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    n_filter = len(rom.filter_states)
    if fit is None:
        print(
            f"p-transform ROM of {args.model}: {rom.axes} axes, velocity {args.velocity:g}, "
            f"density {args.density:g}, {rom.n_states} states (no aerodynamic lag states"
            + (f"; {n_filter} of them static-correction input filters)" if n_filter else ")")
        )
    else:
        print(
            f"{args.method} RFA model of {args.model}: {rom.axes} axes, velocity {args.velocity:g}, "
            f"density {args.density:g}, {rom.n_states} states ({n_lag} lag states, {fit.n_lags} lag roots), "
            f"fit error {fit.fit_error:.2%} (motion {fit.group_error('motion'):.2%}, control "
            f"{fit.group_error('control'):.2%}, gust {fit.group_error('gust'):.2%})"
        )
    print(f"built in {build_time:.3f} s")
    _print_roots(rom)
    if args.output:
        print(f"wrote {args.output}")
    return 0


def cmd_freqresp(args) -> int:
    """``freqresp MODEL``: ROM frequency response against the direct solution (docs/method.md §14).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.method.freqresp import direct_outputs, input_columns, rom_response

    f = np.asarray(args.frequencies_hz, float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise UsageError("--frequencies-hz must be positive and finite")
    _check_outputs({"--plot": args.plot}, {"model": args.model})
    model = _load(args.model)
    rom, _ = _rom_by_method(args, model)
    input_columns(rom, args.input)  # KeyError naming the inputs
    outputs = list(args.outputs) if args.outputs else list(rom.output_names)
    for o in outputs:
        rom.index(o, "output")
    w = 2 * np.pi * f
    h_rom = rom_response(rom, args.input, w, outputs)
    h_dir = direct_outputs(model, args.density, args.velocity, args.input, w, outputs, args.interpolation)
    if args.plot:
        _plot_freqresp(args.plot, f, outputs, h_rom, h_dir, args.input)
    if args.json:
        out = {
            "method": args.method,
            "frequency_hz": [float(x) for x in f],
            "input": args.input,
            "outputs": {
                o: {
                    "rom": [[float(z.real), float(z.imag)] for z in h_rom[:, j]],
                    "direct": [[float(z.real), float(z.imag)] for z in h_dir[:, j]],
                }
                for j, o in enumerate(outputs)
            },
        }
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(
        f"frequency response ({args.method}) of {args.model} to {args.input}: {rom.axes} axes, "
        f"velocity {args.velocity:g}, "
        f"density {args.density:g}{', static correction' if rom.filter_states.size else ''}"
    )
    for j, o in enumerate(outputs):
        peak = float(np.max(np.abs(h_dir[:, j])))
        print(f"\n{o}")
        print(
            f"{'freq_hz':>10} {'|rom|':>12} {'|direct|':>12} {'|err|/|dir|':>12} {'|err|/peak':>11} "
            f"{'dphase_deg':>10}"
        )
        for i, x in enumerate(f):
            d, r = h_dir[i, j], h_rom[i, j]
            rel = abs(r - d) / abs(d) if abs(d) > 0 else float("inf")
            dph = float(np.degrees(np.angle(r / d))) if abs(d) > 0 and abs(r) > 0 else 0.0
            print(
                f"{x:10.4f} {abs(r):12.5g} {abs(d):12.5g} {rel:12.3%} "
                f"{abs(r - d) / peak if peak > 0 else 0.0:11.3%} {dph:10.2f}"
            )
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def _plot_freqresp(path, f, outputs, h_rom, h_dir, name) -> None:
    try:
        import matplotlib
    except ImportError as exc:
        raise UsageError("--plot needs matplotlib (pip install 'aeroelastic-jsbsim[plot]')") from exc
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    log_f = f.size > 1 and f.max() / f.min() > 20
    for j, o in enumerate(outputs):
        (line,) = ax[0].plot(f, np.abs(h_dir[:, j]), label=f"{o} direct")
        ax[0].plot(f, np.abs(h_rom[:, j]), "--", color=line.get_color(), label=f"{o} ROM")
        ax[1].plot(f, np.degrees(np.angle(h_dir[:, j])), color=line.get_color())
        ax[1].plot(f, np.degrees(np.angle(h_rom[:, j])), "--", color=line.get_color())
    ax[0].set_yscale("log")
    if log_f:
        ax[1].set_xscale("log")
    ax[0].set_ylabel(f"|response| per unit {name}")
    ax[0].set_title("ROM (dashed) against the direct solution with the full Q(k) (solid)")
    ax[1].set_ylabel("phase (deg)")
    ax[1].set_xlabel("frequency (Hz)")
    ax[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    from aeroelastic_jsbsim.outputs import written

    with written(path, "--plot") as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def _print_roots(rom) -> None:
    print(f"{'root':>4} {'freq_hz':>10} {'zeta':>9} {'real':>12} {'imag':>12}  coupling")
    coupling = rom.offdiagonal_coupling
    if coupling is None:  # not a p-transform (an RFA model, an interpolated ROM)
        coupling = np.full(rom.roots.size, np.nan)
    for i, (r, c) in enumerate(zip(rom.roots, coupling, strict=True)):
        e = _root_entry(complex(r))
        print(
            f"{i + 1:4d} {e['frequency_hz']:10.4f} {e['damping_ratio']:9.4f} "
            f"{r.real:12.5f} {r.imag:12.5f}  {c:.2e}"
        )
    print(f"max |eig(A) - root| / |root| = {rom.root_error():.2e}")


def cmd_demo(args) -> int:
    """``demo``: p-k and p-transform roots of the built-in typical section.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.method.flutter import pk_sweep
    from aeroelastic_jsbsim.method.ptransform import build_rom
    from aeroelastic_jsbsim.sources.examples import strip_aircraft

    velocity = args.velocity
    density = args.density
    for name, v in (("--velocity", velocity), ("--density", density)):
        if not (np.isfinite(v) and v > 0):
            raise UsageError(f"demo: {name} must be positive and finite, got {v:g}")
    model = strip_aircraft("symmetric")
    print(f"built-in example: {model.source}, {model.n_modes} modes ({', '.join(model.mode_labels)})")
    res = pk_sweep(model, density, [velocity])
    print(f"\np-k roots in mean-flight-path axes at U = {velocity:g} m/s, rho = {density:g} kg/m^3")
    print(f"{'mode':>12} {'freq_hz':>10} {'zeta':>9} {'damping_g':>10}")
    for i, lab in enumerate(model.mode_labels):
        print(
            f"{lab:>12} {res.frequency_hz[0, i]:10.4f} {res.damping_ratio[0, i]:9.4f} "
            f"{res.damping_g[0, i]:10.5f}"
        )
    for axes in ("mfp", "body"):
        rom = build_rom(model, density, velocity, axes=axes)
        print(f"\np-transform ROM, {axes} axes: {rom.n_states} states {', '.join(rom.state_names)}")
        _print_roots(rom)
    return 0


def cmd_import_nastran(args) -> int:
    """``import-nastran BDF``: a model file from a Nastran SOL 145 run or, with ``--dlm``, its deck.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.outputs import check_output_path
    from aeroelastic_jsbsim.sources.nastran import import_nastran

    if args.dlm and (args.op4 or args.op2 or args.f06):
        raise UsageError("import-nastran --dlm builds everything from the deck: drop --op4/--op2/--f06")
    if not args.dlm:
        if not args.op4:
            raise UsageError("import-nastran needs --op4 (the QHH matrices), or --dlm to compute them")
        if args.mach is None:
            raise UsageError("import-nastran needs --mach (a Mach number on the MKAERO cards)")
        if not args.op2 and not args.f06:
            raise UsageError("import-nastran needs --op2 or --f06 for the generalized mass and stiffness")
    for opt in ("bdf", "op4", "op2", "f06"):
        f = getattr(args, opt)
        if f is not None and not Path(f).is_file():
            what = "not a regular file" if Path(f).exists() else "no such file"
            raise UsageError(f"import-nastran {'' if opt == 'bdf' else '--' + opt + ' '}{f}: {what}")
    check_output_path(args.output)
    _check_outputs(
        {"-o/--output": args.output},
        {"deck": args.bdf, "--op4 file": args.op4, "--op2 file": args.op2, "--f06 file": args.f06},
    )
    if args.dlm:
        from aeroelastic_jsbsim.sources.nastran_dlm import dlm_model

        notes: list[str] = []
        model = dlm_model(args.bdf, args.mach, units=args.units, notes=notes)
        for line in notes:
            print(f"note: {line}", file=sys.stderr)
    else:
        model = import_nastran(
            args.bdf, args.op4, args.mach, op2_path=args.op2, f06_path=args.f06, units=args.units
        )
    model.save(args.output)
    print(
        f"wrote {args.output}: {model.n_modes} modes, {model.k.size} reduced frequencies "
        f"({model.k[0]:g} to {model.k[-1]:g}), Mach {model.mach:g}, b = {model.ref_length:g}"
    )
    return 0


def _check_lags(args, option: str = "aero") -> None:
    """Check ``--lags`` and ``--no-static-correction`` against the method.

    ``--lags`` only with an RFA ``--aero``/``--method``, and positive; ``--no-static-correction``
    only with the p-transform.
    """
    method = getattr(args, option)
    if not args.static_correction and method != "ptransform":
        raise UsageError(
            f"--no-static-correction applies to --{option} ptransform (an RFA has no static correction)"
        )
    if args.lags is not None and method == "ptransform":
        raise UsageError(f"--lags applies to --{option} roger or minimum-state")
    if args.lags is not None and args.lags < 1:
        raise UsageError(f"--lags must be a positive integer, got {args.lags}")


def _rom_by_method(args, model):
    """The ROM of ``rom`` and ``freqresp`` by ``--method``: (rom, RationalFit or None).

    Checks ``--lags`` and ``--no-static-correction`` against the method first.
    """
    from aeroelastic_jsbsim.method.methods import build_by_method

    _check_lags(args, "method")
    return build_by_method(
        model,
        args.density,
        args.velocity,
        args.method,
        axes=args.axes,
        interpolation=args.interpolation,
        n_lags=args.lags,
        static_correction=args.static_correction,
    )


def _add_static_correction_arg(p) -> None:
    p.add_argument(
        "--no-static-correction",
        dest="static_correction",
        action="store_false",
        help="the paper's pure p-transform: no 0 Hz correction (default: the elastic response "
        "exact at 0 Hz, input-filter states and a refitted elastic input force, docs/method.md §10)",
    )


def _add_aero_args(p, option: str = "--aero") -> None:
    p.add_argument(
        option,
        choices=AERO_METHODS,
        default="ptransform",
        help="aerodynamic model: the p-transform (default) or an RFA (Roger, minimum-state)",
    )
    p.add_argument(
        "--lags", type=int, default=None, help="lag roots of an RFA (Roger 4, minimum-state max(4, N/2))"
    )
    _add_static_correction_arg(p)


def _trim_kw(args) -> dict:
    if args.mach is not None and args.kcas is not None:
        raise UsageError("give --mach or --kcas, not both")
    mach = args.mach if args.mach is not None or args.kcas is not None else 0.65
    return {"altitude_ft": args.altitude_ft, "mach": mach, "kcas": args.kcas, "bank_deg": args.bank_deg}


def _check_outputs(outputs: dict, inputs: dict | None = None) -> None:
    """The rule for every command: an output is never an input, nor another output."""
    from aeroelastic_jsbsim.outputs import check_distinct

    check_distinct(outputs, inputs)


def _aircraft_inputs(aircraft_dir) -> dict:
    """What a run reads of an aircraft folder: the folder (so every file in it) and its model files."""
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir

    cfg = load_aircraft_dir(aircraft_dir)
    return {"aircraft folder": cfg.folder, **{f"model file {p.name}": p for _, p in cfg.models}}


def _check_dir(path: str | None, option: str) -> None:
    """A folder option must name an existing folder (JSBSim would lose its output files)."""
    import os

    if path is not None and not os.path.isdir(path):
        what = "is not a folder" if os.path.exists(path) else "does not exist"
        raise UsageError(f"{option} {path}: {what}")


def _case_values(args) -> dict:
    """The command line's case settings as batch keys (``maneuvers.CASE_KEYS``)."""
    if args.mach is not None and args.kcas is not None:
        raise UsageError("give --mach or --kcas, not both")
    if args.load_factor is not None and args.bank_deg != 0.0:
        raise UsageError(
            "give --load-factor (a pull-up) or --bank-deg (a steady turn, load factor 1/cos(bank)), not both"
        )
    vals = {
        "altitude_ft": args.altitude_ft,
        "bank_deg": args.bank_deg,
        "load_factor": args.load_factor,
        "duration_s": args.duration_s,
        "rigid": args.rigid,
        "gust_fps": args.gust_fps,
        "gust_length_ft": args.gust_length_ft,
        "gust_start_s": args.gust_start_s,
        "turbulence": args.turbulence,
        "seed": args.seed,
        "divergence_bound": args.divergence_bound,
        "all_elastic": args.all_elastic,
        "allow_mass_mismatch": args.allow_mass_mismatch,
        "aero": args.aero,
    }
    if args.lags is not None:
        vals["lags"] = args.lags
    if not args.static_correction:  # only when asked: batch files may set it per case
        vals["static_correction"] = False
    if getattr(args, "loop", None):
        vals["loop"] = list(args.loop)
    if getattr(args, "loop_gain", None):
        vals["loop_gain"] = list(args.loop_gain)
    if getattr(args, "loads", False):
        vals["loads"] = True
    if getattr(args, "frozen_rom", False):
        vals["frozen_rom"] = True
    if getattr(args, "von_karman_sigma_fps", 0.0):
        vals["von_karman_sigma_fps"] = args.von_karman_sigma_fps
    for k in ("mach", "kcas"):
        if getattr(args, k) is not None:
            vals[k] = getattr(args, k)
    if args.input:
        vals["input"] = list(args.input)
    return vals


def _case_from_args(args, rigid: bool, csv):
    from aeroelastic_jsbsim.campaigns.maneuvers import case_from_values

    return case_from_values(
        {**_case_values(args), "rigid": rigid}, args.aircraft_dir, csv=csv, output_dir=args.jsbsim_output_dir
    )


def _add_live_args(p) -> None:
    """--realtime, --flightgear, --input-port and their options (docs/realtime.md)."""
    p.add_argument(
        "--realtime",
        action="store_true",
        help="pace the frames to the wall clock (CSV column wall_s; the pacing is reported at the end)",
    )
    p.add_argument(
        "--flightgear",
        metavar="HOST:PORT",
        help="send FlightGear's native FDM packet by UDP to this host only (JSBSim's FLIGHTGEAR output)",
    )
    p.add_argument(
        "--flightgear-rate",
        type=float,
        default=60.0,
        metavar="HZ",
        help="FlightGear packets per second (default 60; a whole divisor of the frame rate)",
    )
    p.add_argument(
        "--input-port",
        type=int,
        metavar="PORT",
        help="pilot input: JSBSim's property protocol (set PROPERTY VALUE) on this TCP port, "
        "127.0.0.1 only (0: a free port, printed)",
    )
    p.add_argument(
        "--input-bind",
        metavar="ADDRESS",
        default="127.0.0.1",
        help="listen for pilot input on this address instead of loopback (warned: anyone who "
        "reaches it can set any property)",
    )
    p.add_argument(
        "--keep-aircraft-outputs",
        action="store_true",
        help="keep the JSBSim aircraft's own network outputs (stripped by default)",
    )


def _live(args):
    """The LiveOptions of the command line, or None when no live option is given."""
    from aeroelastic_jsbsim.coupling.realtime import LiveOptions

    if args.input_bind != "127.0.0.1" and args.input_port is None:
        raise UsageError("--input-bind needs --input-port")
    live = LiveOptions(
        realtime=args.realtime,
        flightgear=args.flightgear,
        flightgear_rate_hz=args.flightgear_rate,
        input_port=args.input_port,
        input_bind=args.input_bind,
        keep_aircraft_outputs=args.keep_aircraft_outputs,
    )
    if live == LiveOptions():
        return None
    live.check()
    return live


def _announce(line: str) -> None:
    print(f"aeroelastic-jsbsim: {line}", file=sys.stderr, flush=True)


def _print_live(pacing, commands, say) -> None:
    if pacing is not None:
        print(pacing.summary(), file=say)
    for c in commands:
        print(f"pilot input: t = {c.time_s:.4f} s (frame {c.frame}): {c.prop} = {c.value!r}", file=say)


def _warn(warnings) -> None:
    for w in warnings:
        print(f"aeroelastic-jsbsim: warning: {w}", file=sys.stderr)


def _run_campaign(args, cases, out, **kw):
    """``run_campaign`` for a command: (run, None), or (None, exit status) when it stopped.

    Ctrl-C/SIGTERM: 130/143 with one line; a lost cluster: 1 with one line; the summaries
    are written either way.
    """
    from aeroelastic_jsbsim.campaigns.batch import BatchInterrupted, BatchLost
    from aeroelastic_jsbsim.campaigns.envelope import run_campaign

    if args.scheduler and args.jobs is not None:
        raise UsageError("--jobs sizes the local cluster; the --scheduler cluster has its own workers")
    if not args.scheduler and (args.tls or args.insecure):
        raise UsageError("--tls and --insecure are for --scheduler; the local cluster is on loopback")

    def failed(r):
        print(f"\naeroelastic-jsbsim: case {r.case!r} failed: {r.error}", file=sys.stderr)

    resume = "--resume runs the rest" if "resume" in kw else "run it again for the rest"
    try:
        run = run_campaign(
            cases,
            out,
            scheduler=args.scheduler,
            n_workers=args.jobs,
            on_failure=failed,
            tls_dir=args.tls,
            insecure=args.insecure,
            **kw,
        )
    except BatchInterrupted as exc:
        r = exc.report
        why = "terminated" if exc.signal_number == 15 else "interrupted"
        print(
            f"aeroelastic-jsbsim: {why}: {r.count('ok')} of {len(r.results)} cases finished, "
            f"{r.count('interrupted')} stopped, {r.count('cancelled')} not started; "
            f"summary.json written; {resume}",
            file=sys.stderr,
        )
        return None, 128 + exc.signal_number
    except BatchLost as exc:
        r = exc.report
        print(
            f"\naeroelastic-jsbsim: error: {exc}; {r.count('ok')} of {len(r.results)} cases finished, "
            f"summary.json written; {resume}",
            file=sys.stderr,
        )
        return None, 1
    return run, None


def _batch(args) -> int:
    from pathlib import Path

    from aeroelastic_jsbsim.campaigns.maneuvers import load_batch

    if args.plot:
        raise UsageError("--plot is for one manoeuvre; a batch writes summary.csv/summary.json (plot those)")
    if args.output == "-":
        raise UsageError("-o/--output -: a batch needs an output folder")
    out = Path(args.output or "maneuvers")
    if out.exists() and (out.is_symlink() or not out.is_dir()):
        raise UsageError(f"-o/--output {out}: not a folder")
    inputs = _aircraft_inputs(args.aircraft_dir)
    if out.resolve() == Path(inputs["aircraft folder"]):
        raise UsageError(f"-o/--output {out}: is the aircraft folder; an output never replaces an input")
    # the aircraft folder is read here, on the client, and its files sent to the workers
    aircraft = str(inputs["aircraft folder"])
    jsb_out = None if args.jsbsim_output_dir is None else str(Path(args.jsbsim_output_dir).resolve())
    # every case validated before anything runs; command-line options are every case's defaults
    cases = load_batch(args.batch, aircraft, out.resolve(), defaults=_case_values(args), output_dir=jsb_out)
    run, status = _run_campaign(args, cases, out, resume=args.resume)
    if run is None:
        return status
    rep = run.report
    for r in rep.results:
        for w in r.warnings:
            print(f"aeroelastic-jsbsim: warning: case {r.case!r}: {w}", file=sys.stderr)
    done = rep.count("ok") + rep.count("skipped")
    skipped = f" ({rep.count('skipped')} complete before, skipped)" if rep.count("skipped") else ""
    print(
        f"{done} of {len(rep.results)} cases written to {out}{skipped} on {rep.n_workers} workers "
        f"in {rep.wall_s:.1f} s; summary.csv, summary.json"
    )
    return 0 if not rep.failed else 1


def cmd_maneuver(args) -> int:
    """``maneuver AIRCRAFT``: a trimmed manoeuvre in JSBSim, rigid and flexible, or a ``--batch``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.campaigns.maneuvers import run_maneuver
    from aeroelastic_jsbsim.outputs import check_output_path

    _check_dir(args.jsbsim_output_dir, "--jsbsim-output-dir")
    if args.batch:
        if _live(args) is not None:
            raise UsageError("--realtime, --flightgear and --input-port are for one run, not --batch")
        if args.mass_case != "default":
            raise UsageError("--mass-case is for one run, not --batch (gust-loads --mass-cases runs several)")
        return _batch(args)
    for opt in ("resume", "scheduler", "jobs", "tls", "insecure"):
        if getattr(args, opt) not in (None, False):
            raise UsageError(f"--{opt} is for --batch")
    live = _live(args)
    if live is not None and args.plot:
        raise UsageError("--plot runs twice; not with --realtime, --flightgear or --input-port")
    case = _case_from_args(args, args.rigid, args.output)  # validated before anything runs
    if args.mass_case != "default":
        import dataclasses

        from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir, with_mass_case

        with_mass_case(load_aircraft_dir(args.aircraft_dir), args.mass_case)  # an unknown name: one line
        case = dataclasses.replace(case, mass_case=args.mass_case)
    if live is not None and live.input_port is not None and not args.input:
        import dataclasses

        case = dataclasses.replace(case, inputs=[])  # the pilot flies: no scripted input
    check_output_path(args.output, "-o/--output", allow_stdout=True)
    to_stdout = args.output == "-"
    say = sys.stderr if to_stdout else sys.stdout
    other_csv = None
    if args.output and not to_stdout and args.plot:
        stem = args.output[:-4] if args.output.endswith(".csv") else args.output
        other_csv = f"{stem}.{'flexible' if args.rigid else 'rigid'}.csv"
    _check_outputs(
        {"-o/--output": args.output, "--plot": args.plot, "-o/--output (the other run of --plot)": other_csv},
        _aircraft_inputs(args.aircraft_dir),
    )
    if args.plot:
        check_output_path(args.plot, "--plot")
        try:
            import matplotlib  # noqa: F401

            from aeroelastic_jsbsim.campaigns.plotting import plot_comparison
        except ImportError as exc:
            raise UsageError(f"--plot needs matplotlib (pip install '.[plot]'): {exc}") from None
        if other_csv:
            check_output_path(other_csv, "-o/--output (the other run of --plot)")
    main = run_maneuver(case, live, _announce)
    _warn(main.warnings)
    tr = main.trim
    print(
        f"trim ({tr.mode}): h {tr.altitude_ft:.0f} ft, Mach {tr.mach:.3f}, {tr.kcas:.1f} KCAS, "
        f"alpha {np.degrees(tr.alpha_rad):.3f} deg, elevator {np.degrees(tr.elevator_rad):.3f} deg, "
        f"throttle {tr.throttle_norm[0]:.4f}; ROM: {'; '.join(main.notes)}",
        file=say,
    )
    if args.plot:
        import dataclasses

        other_case = _case_from_args(args, not args.rigid, other_csv)
        other = run_maneuver(dataclasses.replace(other_case, mass_case=case.mass_case))
        flex, rig = (other, main) if args.rigid else (main, other)
        plot_comparison(flex, rig, args.plot)
        print(f"wrote {args.plot}" + (f" and {other_csv}" if other_csv else ""), file=say)
    if args.output and not to_stdout:
        print(f"wrote {args.output}")
    for c, (lo, hi) in main.summary().items():
        print(f"{c}: min {lo:.4f}, max {hi:.4f}", file=say)
    _print_live(main.pacing, main.pilot_commands, say)
    if case.gust.von_karman_sigma_fps > 0:
        from aeroelastic_jsbsim.campaigns.gust_loads import turbulence_statistics

        for c, st in turbulence_statistics(main, case.gust.von_karman_sigma_fps).items():
            print(f"{c}: sigma {st['sigma']:.5g}, A-bar {st['a_bar']:.5g} per ft/s", file=say)
    return 0


def _mass_cases(cfg, text: str | None) -> tuple[str, ...]:
    """``--mass-case(s)`` as names of the aircraft folder's mass cases (each checked), or ()."""
    if text is None:
        return ()
    from aeroelastic_jsbsim.aircraft.config import with_mass_case

    names = [x.strip() for x in text.split(",") if x.strip()]
    if not names or len(set(names)) != len(names):
        raise UsageError(f"--mass-cases {text!r}: give comma-separated mass case names, each once")
    for n in names:
        with_mass_case(cfg, n)  # an unknown name: the TOML and the known names, one line
    return tuple(names)


def _gradients(text: str) -> list[float]:
    """``--gradients-ft`` as a list: numbers in 30-350 ft, each once, at least one."""
    parts = [x.strip() for x in text.split(",")]
    if not any(parts):
        raise UsageError(f"--gradients-ft {text!r}: give comma-separated gust gradients, 30-350 ft")
    try:
        hs = [float(x) for x in parts if x]
    except ValueError:
        raise UsageError(f"--gradients-ft {text!r}: expected comma-separated numbers (ft)") from None
    bad = [h for h in hs if not (np.isfinite(h) and 30.0 <= h <= 350.0)]
    if bad:
        raise UsageError(f"--gradients-ft {text}: {bad[0]:g} is outside 30-350 ft (CS-25.341(a))")
    twice = sorted({h for h in hs if hs.count(h) > 1})
    if twice:
        raise UsageError(f"--gradients-ft {text}: {twice[0]:g} ft given twice")
    return hs


def _numbers(text: str, option: str) -> list[float]:
    try:
        out = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"{option} {text!r}: expected comma-separated numbers") from None
    if not out:
        raise UsageError(f"{option} {text!r}: no values")
    return out


def _import_plotting() -> None:
    with contextlib.suppress(ImportError):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot  # noqa: F401
        import scipy.spatial  # noqa: F401

        import aeroelastic_jsbsim.campaigns.plotting  # noqa: F401


def cmd_gust_loads(args) -> int:
    """``gust-loads AIRCRAFT``: CS-25.341(a) tuned discrete gusts, one condition or an envelope.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success, 1 if a case failed, 130 when interrupted.
    """
    import json as _json
    import time as _time
    from pathlib import Path

    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    from aeroelastic_jsbsim.campaigns.correlated import CaseHistory, critical_csv_text, critical_loads
    from aeroelastic_jsbsim.campaigns.envelope import cost_breakdown
    from aeroelastic_jsbsim.campaigns.gust_loads import (
        FlightPoint,
        certification_from_config,
        envelope_grid,
        envelope_limits,
        gust_cases,
        gust_peaks,
        peak_table,
    )
    from aeroelastic_jsbsim.campaigns.store import HISTORIES, have_pyarrow
    from aeroelastic_jsbsim.outputs import write_text

    if args.mach is not None and args.kcas is not None:
        raise UsageError("give --mach or --kcas, not both")
    envelope = args.altitudes_ft is not None or args.machs is not None
    if envelope and (args.altitudes_ft is None or args.machs is None):
        raise UsageError("an envelope needs both --altitudes-ft and --machs")
    if envelope and (args.mach is not None or args.kcas is not None or args.altitude_ft is not None):
        raise UsageError(
            "give --altitudes-ft/--machs (an envelope) or --altitude-ft/--mach/--kcas (one point)"
        )
    cfg = load_aircraft_dir(args.aircraft_dir)
    weights = certification_from_config(cfg)
    if args.mass_cases is not None and not envelope:
        raise UsageError(
            "--mass-cases is for an envelope (--altitudes-ft/--machs); one point takes --mass-case"
        )
    if args.mass_case is not None and envelope:
        raise UsageError("an envelope takes --mass-cases NAME,...; --mass-case is for one point")
    mass_cases = _mass_cases(cfg, args.mass_cases if envelope else args.mass_case)
    out = Path(args.output or "gust_loads")
    if out.exists() and (out.is_symlink() or not out.is_dir()):
        raise UsageError(f"-o/--output {out}: not a folder")
    if out.resolve() == cfg.folder:
        raise UsageError(f"-o/--output {out}: is the aircraft folder; an output never replaces an input")
    hs = _gradients(args.gradients_ft) if args.gradients_ft is not None else None
    kw = {"gradients_ft": hs} if hs else {}
    cases, keys = [], {}
    if envelope:
        alts = _numbers(args.altitudes_ft, "--altitudes-ft")
        machs = _numbers(args.machs, "--machs")
        points, skipped = envelope_grid(weights, alts, machs, args.at_vd, mass_cases or ("",))
        v_lim, m_lim, tag = envelope_limits(weights, args.at_vd)
        print(
            f"{cfg.name}: {len(points)} of {len(alts) * len(machs) * len(mass_cases or ('',))} points inside "
            f"V_{tag} = {v_lim:g} kt EAS, M_{tag} = {m_lim:g} (the TOML's [certification])"
        )
        for p, why in skipped:
            print(f"  skipped {p.name}: {why}")
        if not points:
            raise UsageError("no point of the grid is inside the envelope")
        lines = ["point,altitude_ft,mach,mass_case,eas_kt,status,reason"]
        from aeroelastic_jsbsim.campaigns.gust_loads import equivalent_airspeed_kt

        for p, why in [(p, "") for p in points] + skipped:
            eas = equivalent_airspeed_kt(p.altitude_ft, p.mach)
            lines.append(
                f"{p.name},{p.altitude_ft:g},{p.mach:g},{p.mass_case or 'default'},{eas:.2f},"
                f"{'skipped' if why else 'run'},{why}"
            )
        conditions_text = "\n".join(lines) + "\n"
    else:
        h0 = 20000.0 if args.altitude_ft is None else args.altitude_ft
        points = [FlightPoint(h0, args.mach if args.kcas is None else float("nan"), (mass_cases or ("",))[0])]
        conditions_text = None
    for p in points:
        single = not envelope
        pc = gust_cases(
            cfg,
            out.resolve(),
            p.altitude_ft,
            args.mach if single else p.mach,
            args.kcas if single else None,
            at_vd=args.at_vd,
            rigid=args.rigid,
            prefix="" if single else p.name + "_",
            mass_case=p.mass_case or "default",
            **kw,
        )
        for name, c in pc:
            keys[name] = {
                "point_altitude_ft": c.altitude_ft,
                "point_mach": float("nan") if c.mach is None else c.mach,
                "mass_case": p.mass_case or "default",
                "gradient_ft": c.gust.gradient_ft,
                "sense": 1.0 if c.gust.amplitude_fps > 0 else -1.0,
            }
        cases += pc
    if not envelope:
        h0 = points[0].altitude_ft
        uds = ", ".join(
            f"H {c.gust.gradient_ft:g}: {c.gust.amplitude_fps:.3f}" for n, c in cases if n.endswith("_up")
        )
        print(f"{cfg.name}: F_g {weights.alleviation(h0):.4f} at {h0:.0f} ft ({weights.source})")
        print(f"U_ds (ft/s TAS): {uds}")
    if not have_pyarrow():
        print(
            "aeroelastic-jsbsim: warning: no pyarrow (pip install 'aeroelastic-jsbsim[campaign]'): "
            f"{HISTORIES} not written",
            file=sys.stderr,
        )
    import threading

    # what the work after the last case imports (matplotlib, SciPy's hull), imported while the
    # workers run: the client mostly waits then
    threading.Thread(target=_import_plotting, daemon=True).start()
    run, status = _run_campaign(
        args,
        cases,
        out,
        peaks=lambda c, h: gust_peaks(c, h, cfg),
        write_csv=not args.no_case_csv,
        store_keys=keys if have_pyarrow() else None,
    )
    if run is None:
        return status
    rep = run.report
    if rep.failed:
        return 1
    written = ["summary.csv", "peaks.csv"]
    if conditions_text:
        write_text(out / "conditions.csv", conditions_text, option="conditions.csv")
        written.append("conditions.csv")
    table = peak_table(rep.results, cases)
    table.write_csv(out / "peaks.csv")
    width = max(len(c) for c in table.outputs) + 2
    print(
        f"peak |increment| from the 1 g trim ({len(cases)} cases in {run.n_tasks} tasks on {rep.n_workers} "
        f"workers in {rep.wall_s:.1f} s)"
    )
    print("H_ft".rjust(7) + "".join(f"{c:>{width}}" for c in table.outputs))
    for h, row in zip(table.gradients_ft, table.peaks, strict=True):
        print(f"{h:7g}" + "".join(f"{v:>{width}.5g}" for v in row))
    crit = table.critical()
    print("crit_H".rjust(7) + "".join(f"{crit[c][0]:>{width}g}" for c in table.outputs))
    hist = [CaseHistory(n, keys[n], run.outputs[n].columns, run.outputs[n].history) for n, _ in cases]
    if have_pyarrow():
        written.append(HISTORIES)
    rows = critical_loads(hist)
    if rows:
        write_text(out / "critical.csv", critical_csv_text(rows), option="critical.csv")
        written.append("critical.csv")
    t_after, c_after = _time.perf_counter(), _time.process_time()
    timing = {
        "wall_s": rep.wall_s,
        "n_cases": len(cases),
        "n_tasks": run.n_tasks,
        "n_workers": rep.n_workers,
        "csv_write_s": run.write_s,
        "parquet_write_s": run.stages.get("store_write", 0.0),
        "client_s": dict(run.stages),
        "worker_busy_s": sum(o.timings.get("case_s", 0.0) for o in run.outputs.values()),
        "worker_cpu_s": sum(o.timings.get("cpu_s", 0.0) for o in run.outputs.values()),
        "per_case_s": cost_breakdown(run),
    }
    try:
        import matplotlib  # noqa: F401

        from aeroelastic_jsbsim.campaigns.correlated import potato_jobs
        from aeroelastic_jsbsim.campaigns.plotting import (
            draw_in_processes,
            plot_gust_histories,
            plot_gust_peaks,
        )
    except ImportError:
        print("aeroelastic-jsbsim: warning: no matplotlib: PNGs not written", file=sys.stderr)
    else:
        import functools
        import os as _os

        series = {}
        for c, (_, _, case) in crit.items():
            if not case:
                continue
            o = run.outputs[case]
            d = o.history[:, o.columns.index(c)]
            series[c] = (case, o.history[:, o.columns.index("time_s")], d - d[0])
        jobs = [  # the two many-panel figures first: the longest jobs start first
            functools.partial(plot_gust_peaks, table, out / "peaks_vs_H.png"),
            functools.partial(plot_gust_histories, series, out / "critical_histories.png"),
            *potato_jobs(hist, rows, out),
        ]
        written += [Path(p).name for p in draw_in_processes(jobs, processes=_os.cpu_count() or 1)]
    timing["client_s"]["after_s"] = _time.perf_counter() - t_after  # peaks, critical loads, PNGs
    timing["client_s"]["after_cpu_s"] = _time.process_time() - c_after  # the forked PNGs' not included
    write_text(out / "timings.json", _json.dumps(timing, indent=1) + "\n", option="timings.json")
    written.append("timings.json")
    n_csv = "" if args.no_case_csv else "one CSV per case, "
    print(f"wrote {out}/: {n_csv}{', '.join(written)}")
    return 0


def cmd_ase(args) -> int:
    """``ase AIRCRAFT_DIR --loop NAME``: broken-loop analysis of one FCS loop (docs/ase.md).

    Trims the flexible aircraft with the loop open and prints (or writes as JSON, ``--plot``
    as a figure) its margins through the flexible aircraft.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).

    Raises
    ------
    UsageError
        Without python-control, with both ``--mach`` and ``--kcas``, or a ``--loop`` the
        aircraft TOML does not have.
    """
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
    from aeroelastic_jsbsim.outputs import check_output_path

    try:
        import control  # noqa: F401
    except ImportError as exc:
        raise UsageError(f"ase needs python-control (pip install '.[control]'): {exc}") from None
    from aeroelastic_jsbsim.ase.loop import analyse_loop, plot_loop

    if args.mach is not None and args.kcas is not None:
        raise UsageError("give --mach or --kcas, not both")
    if args.plot:
        check_output_path(args.plot, "--plot")
    cfg = load_aircraft_dir(args.aircraft_dir)
    if args.loop not in cfg.loops:
        raise UsageError(
            f"--loop {args.loop!r}: not in the aircraft TOML (loops: {', '.join(cfg.loops) or 'none'})"
        )
    sim = FlexibleSimulation(
        cfg, loops=[args.loop], open_loops=[args.loop], allow_mass_mismatch=args.allow_mass_mismatch
    )
    try:
        sim.trim(altitude_ft=args.altitude_ft, mach=args.mach, kcas=args.kcas)
        res = analyse_loop(sim, args.loop)
    finally:
        sim.close()
    if args.plot:
        from pathlib import Path

        from aeroelastic_jsbsim.outputs import written

        with written(Path(args.plot), "--plot") as tmp:
            plot_loop(res, tmp)
    out = res.to_json()
    if args.json:
        json.dump(out, sys.stdout, indent=1, default=str)
        sys.stdout.write("\n")
        return 0
    t = out["trim"]
    print(
        f"loop {args.loop} ({t['sensor']} -> {t['surface']}) at h {t['altitude_ft']:.0f} ft, "
        f"Mach {t['mach']:.3f}, "
        f"{t['kcas']:.1f} KCAS"
    )
    for kind, m in (("flexible", out), ("rigid", out["rigid"])):
        f_c = m["critical_frequency_hz"]
        print(
            f"{kind:>9}: GM {m['gain_margin_db']:.2f} dB, PM {m['phase_margin_deg']:.1f} deg, critical gain "
            f"factor {m['critical_gain_factor']:.3f}"
            + (f" at {f_c:.3f} Hz ({m['critical_mode']})" if f_c is not None else "")
            + f"; MIL-F-9490D: {'met' if m['meets_criteria'] else 'NOT met'}"
        )
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def cmd_linearize(args) -> int:
    """``linearize AIRCRAFT``: the coupled linearization at the trim against the ROM (Fig. 5).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    from aeroelastic_jsbsim.coupling.checks import integration_fidelity, linearize_coupled
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    _check_dir(args.jsbsim_output_dir, "--jsbsim-output-dir")
    _check_lags(args)
    sim = FlexibleSimulation(
        load_aircraft_dir(args.aircraft_dir),
        output_dir=args.jsbsim_output_dir,
        allow_mass_mismatch=args.allow_mass_mismatch,
        aero=args.aero,
        n_lags=args.lags,
        static_correction=args.static_correction,
    )
    if args.output:
        from aeroelastic_jsbsim.method.statespace import ROM_SUFFIXES
        from aeroelastic_jsbsim.outputs import check_output_path

        if not str(args.output).endswith(ROM_SUFFIXES):
            raise UsageError(f"-o/--output {args.output}: give a .npz or .mat file")
        check_output_path(args.output, "-o/--output")
    try:
        sim.trim(**_trim_kw(args))
        if args.output:
            from aeroelastic_jsbsim.ase.linear_model import coupled_linear_model

            coupled_linear_model(sim).save(args.output)
        out = linearize_coupled(sim).to_json()
        out["integration_fidelity"] = integration_fidelity(sim).to_json()
        out["warnings"] = list(sim.warnings)
    finally:
        sim.close()
    _warn(out["warnings"])
    out["aero"] = args.aero
    out["rom_notes"] = list(sim.notes)
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    t = out["trim"]
    print(
        f"coupled linearization at h {t['altitude_ft']:.0f} ft, Mach {t['mach']:.3f}, "
        f"bank {t['bank_deg']:.1f} deg; ROM ({args.aero}): {'; '.join(sim.notes)}"
    )
    print(f"{'ROM Hz':>9} {'zeta':>8} {'coupled Hz':>11} {'zeta':>8} {'df/f':>9} {'dzeta':>9}")
    for m in out["elastic_matches"]:
        zr, zc = complex(*m["rom"]), complex(*m["coupled"])
        print(
            f"{abs(zr) / 2 / np.pi:9.4f} {-zr.real / abs(zr):8.4f} {abs(zc) / 2 / np.pi:11.4f} "
            f"{-zc.real / abs(zc):8.4f} {m['frequency_error']:9.2e} {m['damping_ratio_error']:9.2e}"
        )
    print(
        f"max frequency error {out['max_frequency_error']:.2e}, max damping ratio error "
        f"{out['max_damping_ratio_error']:.2e}"
    )
    fid = out["integration_fidelity"]
    print(f"integration fidelity at {fid['frame_rate_hz']:.0f} Hz frames ({fid['method']}):")
    print(f"{'ROM Hz':>9} {'zeta':>8} {'sim Hz':>11} {'zeta':>8} {'df/f':>9} {'dzeta':>9}")
    for m in fid["modes"]:
        print(
            f"{m['rom_frequency_hz']:9.4f} {m['rom_damping_ratio']:8.4f} "
            f"{m['simulated_frequency_hz']:11.4f} {m['simulated_damping_ratio']:8.4f} "
            f"{m['frequency_error']:9.2e} {m['damping_ratio_error']:9.2e}"
        )
    print(
        f"max frequency error {fid['max_frequency_error']:.2e}, max damping ratio error "
        f"{fid['max_damping_ratio_error']:.2e}"
    )
    return 0


@contextlib.contextmanager
def _stdout_to_stderr(enabled: bool = True):
    """Send what JSBSim prints (C++ streams and its Python module) to stderr meanwhile."""
    if not enabled:
        yield
        return
    import ctypes
    import os

    sys.stdout.flush()
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        fd = 1
    saved = os.dup(fd)
    try:
        os.dup2(2, fd)
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None).fflush(None)
        os.dup2(saved, fd)
        os.close(saved)


def cmd_run(args) -> int:
    """``run SCRIPT``: a JSBSim script with the flexible model attached once airborne.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.campaigns.maneuvers import run_script
    from aeroelastic_jsbsim.outputs import check_output_path

    _check_dir(args.jsbsim_output_dir, "--jsbsim-output-dir")
    if not Path(args.script).is_file():
        raise UsageError(f"script {args.script}: no such file")
    if args.output == "-":
        raise UsageError("-o/--output -: JSBSim writes the script's event messages to stdout; give a file")
    check_output_path(args.output, "-o/--output")
    from aeroelastic_jsbsim.campaigns.maneuvers import check_script_limits
    from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import script_run

    check_script_limits(args.script)
    jdir = Path(args.jsbsim_output_dir or ".")
    jsb_outputs = {
        f"the script's <output name={n!r}>": jdir / n for n in script_run(args.script).output_files
    }
    for opt, q in jsb_outputs.items():
        if q.is_symlink():
            raise UsageError(f"{opt}: {q} is a symbolic link; JSBSim would write through it (remove it)")
    _check_outputs(
        {"-o/--output": args.output, **jsb_outputs},
        {"script": args.script, **_aircraft_inputs(args.aircraft_dir)},
    )
    from aeroelastic_jsbsim.campaigns.maneuvers import COUPLING_MIN_KCAS

    if args.couple_above_kcas is None:
        args.couple_above_kcas = COUPLING_MIN_KCAS
    live = _live(args)
    with _stdout_to_stderr(args.json):  # --json: stdout holds the JSON alone
        out = run_script(
            args.script,
            args.aircraft_dir,
            rigid=args.rigid,
            csv=args.output,
            output_dir=args.jsbsim_output_dir,
            couple_above_kcas=args.couple_above_kcas,
            all_elastic=args.all_elastic,
            allow_mass_mismatch=args.allow_mass_mismatch,
            static_correction=args.static_correction,
            live=live,
            announce=_announce,
            frozen_rom=args.frozen_rom,
        ).to_json()
    _warn(out["warnings"])
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        say = sys.stderr if args.output == "-" else sys.stdout
        kind = "rigid" if args.rigid else "flexible"
        t_att = out["attached_at_s"]
        if args.rigid:
            when = "rigid: no coupling"
        elif t_att is not None:
            when = f"coupling attached at t = {t_att:.3f} s"
        else:
            when = f"coupling never attached (below {args.couple_above_kcas:g} KCAS or on the ground: rigid)"
        print(
            f"ran {args.script} ({kind}) to t = {out['end_time_s']:.2f} s; {when}; "
            f"h {out['altitude_ft']:.3f} ft, theta {out['theta_deg']:.5f} deg, "
            f"phi {out['phi_deg']:.5f} deg",
            file=say,
        )
        if args.output and args.output != "-":
            print(f"wrote {args.output}")
        sch = out.get("schedule")
        if sch and sch["mach_range"]:
            print(
                f"ROM schedule: {sch['switches']} switches over Mach {sch['mach_range'][0]:.3f}-"
                f"{sch['mach_range'][1]:.3f}, {sch['altitude_ft_range'][0]:.0f}-"
                f"{sch['altitude_ft_range'][1]:.0f} ft coupled",
                file=say,
            )
        if out.get("pacing"):
            from aeroelastic_jsbsim.coupling.realtime import PacingReport

            p = dict(out["pacing"])
            p.pop("late_share")
            print(PacingReport(**p).summary(), file=say)
    return 0


def cmd_report(args) -> int:
    """``report AIRCRAFT | MODEL``: the paper's Table 1 and Figs. 1-5 into ``-o DIR``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    import os

    from aeroelastic_jsbsim.aircraft.config import builtin_aircraft
    from aeroelastic_jsbsim.campaigns.report import compute, write_report

    target = args.target
    is_dir = os.path.isdir(target) or (not os.path.exists(target) and target in builtin_aircraft())
    if not is_dir and not os.path.isfile(target):
        raise UsageError(f"report: {target} is neither an aircraft folder nor a model file")
    if is_dir and (args.density is not None or args.velocity is not None):
        raise UsageError(
            "report: --density/--velocity are for a lone model file; an aircraft folder "
            "takes --mach and --altitude-ft (JSBSim trims there)"
        )
    if not is_dir and (args.density is None or args.velocity is None):
        raise UsageError("report MODEL needs --density and --velocity (model units)")
    if not is_dir and (args.mach is not None or args.altitude_ft is not None):
        raise UsageError("report: --mach/--altitude-ft are for an aircraft folder")
    for opt in ("density", "velocity"):
        v = getattr(args, opt)
        if v is not None and not (np.isfinite(v) and v > 0):
            raise UsageError(f"--{opt} must be positive and finite, got {v}")
    out = Path(args.output)
    if out.exists() and (out.is_symlink() or not out.is_dir()):
        raise UsageError(f"-o/--output {out}: not a folder")
    if out.resolve() == Path(target).resolve():
        raise UsageError(
            f"-o/--output {out}: is the {'aircraft folder' if is_dir else 'model'}; give another folder"
        )
    _check_dir(args.jsbsim_output_dir, "--jsbsim-output-dir")
    try:
        import matplotlib  # noqa: F401
    except ImportError as exc:
        raise UsageError("report needs matplotlib (pip install 'aeroelastic-jsbsim[plot]')") from exc
    if is_dir:
        from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir

        load_aircraft_dir(target)  # a bad folder fails before anything runs
        mach = 0.65 if args.mach is None else args.mach
        alt = 20000.0 if args.altitude_ft is None else args.altitude_ft
        with _stdout_to_stderr():
            rep = compute(aircraft_dir=target, mach=mach, altitude_ft=alt, output_dir=args.jsbsim_output_dir)
    else:
        _load(target)
        rep = compute(model_path=target, density=args.density, velocity=args.velocity)
    paths = write_report(rep, out)
    print(f"wrote {', '.join(str(p) for p in paths)} in {rep.wall_s:.1f} s")
    return 0


def cmd_build_aircraft(args) -> int:
    """``build-aircraft SPEC -o DIR``: the generator (docs/generator.md).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    import time

    from aeroelastic_jsbsim.aircraft.generator import build_aircraft, load_spec

    spec = load_spec(args.spec)
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o {out}: exists and is not a folder")

    def log(line: str) -> None:
        if not args.quiet:
            print(f"[{time.strftime('%H:%M:%S')}] {line}", file=sys.stderr, flush=True)

    before = _listed_models(out)
    if args.mass_cases_only:
        if not spec.mass_cases:
            raise UsageError(f"--mass-cases-only: {args.spec} has no [[mass_cases]]")
        missing = [
            m
            for m in (spec.coarse_machs if args.coarse else spec.machs)
            if not (out / f"{spec.name}_M{round(m * 100):03d}.npz").is_file()
        ]
        if missing:
            raise UsageError(
                f"--mass-cases-only: {out} has no default model file of Mach {missing[0]:g} "
                f"({spec.name}_M{round(missing[0] * 100):03d}.npz): build the folder once without it"
            )
    result = build_aircraft(spec, out, coarse=args.coarse, log=log, mass_cases_only=args.mass_cases_only)
    now = _listed_models(out)
    stale = sorted(before - now)
    for q in stale:  # model files of the folder's previous Mach list: the new TOML does not list them
        q.unlink(missing_ok=True)
    gone = f"; removed {len(stale)} stale model file(s) of the previous build" if stale else ""
    n_files = sum(len(c[-1]) for c in result.mass_cases) + (0 if args.mass_cases_only else len(result.files))
    print(f"wrote {result.toml_path} and {n_files} model file(s){gone}")
    return 0


def _listed_models(folder: Path) -> set[Path]:
    """The model files an aircraft folder's TOML lists inside it (empty if none is readable)."""
    import tomllib

    out: set[Path] = set()
    for t in folder.glob("*.toml") if folder.is_dir() else ():
        if t.name == "spec.toml":
            continue
        try:
            raw = tomllib.loads(t.read_text())
            models = list(raw.get("models", []))
            for case in raw.get("mass_cases", []):  # each mass case's own files
                models += list(case.get("models", [])) if isinstance(case, dict) else []
            out |= {(folder / m["file"]).resolve() for m in models if isinstance(m, dict) and "file" in m}
        except (OSError, ValueError, TypeError, KeyError):
            continue
    return {q for q in out if q.parent == folder.resolve() and q.suffix == ".npz"}


def cmd_new_aircraft(args) -> int:
    """``new-aircraft --jsbsim NAME --model M1.npz [...] -o DIR``: an aircraft folder from your models.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.aircraft.new_aircraft import new_aircraft

    res = new_aircraft(
        args.jsbsim,
        args.model,
        args.output,
        name=args.name,
        reference_point_ft=args.reference_point_ft,
        allow_mass_mismatch=args.allow_mass_mismatch,
    )
    _warn(res.warnings)
    big = res.largest_difference
    print(
        f"wrote {res.toml_path} and {len(res.files)} model file(s) (Mach "
        f"{', '.join(f'{m:g}' for m, _ in res.files)}); rigid-body check against JSBSim's {args.jsbsim}: "
        f"largest difference mass {big['mass']:.2%}, CG "
        f"{max(big['cg_x'], big['cg_y'], big['cg_z']):.2%} of the chord, Ixx {big['Ixx']:.2%}, "
        f"Iyy {big['Iyy']:.2%}, Izz {big['Izz']:.2%}"
    )
    if res.to_fill:
        print(
            f"{len(res.to_fill)} entries to fill in (marked # TO FILL; runs refuse the folder until then): "
            + ", ".join(res.to_fill)
        )
    return 0


def cmd_cluster_certs(args) -> int:
    """``cluster-certs DIR``: a CA and scheduler, worker and client certificates (docs/security.md).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).

    Raises
    ------
    UsageError
        Without the cryptography package.
    """
    try:
        from aeroelastic_jsbsim.campaigns.cluster_certs import make_certificates
    except ImportError as exc:  # pragma: no cover - cryptography comes with the cluster extra
        raise UsageError(
            f"cluster-certs needs the cryptography package (pip install cryptography): {exc}"
        ) from None
    try:
        files = make_certificates(args.folder, days=args.days)
    except ImportError as exc:
        raise UsageError(
            f"cluster-certs needs the cryptography package (pip install cryptography): {exc}"
        ) from None
    print(f"wrote {len(files)} files to {args.folder}: {', '.join(p.name for p in files)}")
    print(
        "start the scheduler with: dask scheduler --host HOST --protocol tls "
        f"--tls-ca-file {args.folder}/ca.pem --tls-cert {args.folder}/scheduler.pem "
        f"--tls-key {args.folder}/scheduler-key.pem"
    )
    print(
        "each worker with: dask worker tls://HOST:8786 "
        f"--tls-ca-file {args.folder}/ca.pem --tls-cert {args.folder}/worker.pem "
        f"--tls-key {args.folder}/worker-key.pem"
    )
    print(f"and batches with: --scheduler tls://HOST:8786 --tls {args.folder}  (docs/security.md)")
    return 0


def _t(key: str):
    from aeroelastic_jsbsim.campaigns.maneuvers import option_type

    return option_type(key)


def cmd_gust(args) -> int:
    """``gust MODEL``: zoned ROM against the exact 1-cosine gust response (docs/method.md §11, §12, §14).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0 on success (bad input raises, and main exits 2).
    """
    from aeroelastic_jsbsim.gusts import response as gr
    from aeroelastic_jsbsim.gusts.loads import load_output_names, trim_loads
    from aeroelastic_jsbsim.units import G0_FTPS2, G0_MPS2

    model = _load(args.model)
    if not model.n_gust_zones:
        raise UsageError(f"gust: {args.model}: the model has no gust zones (array gust_zone_names)")
    for name in ("density", "velocity"):
        v = getattr(args, name)
        if not (np.isfinite(v) and v > 0):
            raise UsageError(f"gust: --{name} must be positive, got {v}")
    try:
        case = gr.GustCase(args.gradient, args.amplitude, args.duration_s, args.dt_s, args.start_s)
    except ValueError as exc:
        raise UsageError(f"gust: {exc}") from None
    sc = {"static_correction": args.static_correction}
    rom = gr.force_input_rom(model, args.density, args.velocity, **sc)
    forces = gr.gust_force_histories(model, args.density, args.velocity, case)
    r = gr.convolution_gust_response(model, rom, forces, args.density, args.velocity)
    e = gr.exact_gust_response(model, args.density, args.velocity, case)
    cmp = gr.compare(r, e)
    load_1g = {}
    if model.n_monitors:
        g = G0_FTPS2 if model.units == "US" else G0_MPS2
        tl = trim_loads(model.fine_model(), args.density, args.velocity, g)
        load_1g = dict(zip(load_output_names(model), map(float, tl.loads.reshape(-1)), strict=True))
    if args.json:
        out = {
            "time_s": r.time.tolist(),
            "outputs": {n: r.output(n).tolist() for n in r.names},
            "exact": {n: e.output(n).tolist() for n in e.names},
            "peak_error": cmp["peak_error"],
            "largest_error": cmp["largest_error"],
            "load_1g": load_1g,
            "method": "convolution",
            "zones": {z: float(x) for z, x in zip(model.gust_zone_names, model.gust_zone_x, strict=True)},
            "energy_above_table": e.energy_above_table,
        }
        json.dump(out, sys.stdout)
        sys.stdout.write("\n")
        return 0
    print(
        f"1-cosine gust H = {args.gradient:g}, W = {args.amplitude:g} (upward) on {args.model}: "
        f"{model.n_gust_zones} zones, ROM (gust forces by convolution) {rom.n_states} states; "
        f"exact: full Q(k), "
        f"input energy above the table {e.energy_above_table:.1e}"
    )
    print(f"{'output':40s} {'peak ROM':>12s} {'peak exact':>12s} {'peak err':>9s} {'largest':>9s}")
    for n in e.names:
        print(
            f"{n:40s} {np.max(np.abs(r.output(n))):12.5g} {np.max(np.abs(e.output(n))):12.5g} "
            f"{cmp['peak_error'][n]:+9.2%} {cmp['largest_error'][n]:9.2%}"
        )
    return 0


def _add_trim_args(p) -> None:
    p.add_argument("aircraft_dir", help="aircraft folder, or a built-in aircraft's name (flex737, flex747)")
    p.add_argument(
        "--altitude-ft", type=_t("altitude_ft"), default=20000.0, help="trim altitude, ft (default 20000)"
    )
    p.add_argument("--mach", type=_t("mach"), default=None, help="trim Mach number (default 0.65)")
    p.add_argument("--kcas", type=_t("kcas"), default=None, help="trim KCAS, kt (instead of --mach)")
    p.add_argument("--bank-deg", type=_t("bank_deg"), default=0.0, help="bank, deg (0: level; else a turn)")
    p.add_argument(
        "--jsbsim-output-dir", default=None, help="JSBSim's output folder, must exist (default: current)"
    )
    _add_mass_arg(p)


_MASS_HELP = (
    "run although the model's rigid-body mass, CG or inertia differ from JSBSim's at the trim "
    "by more than 2 %% (mass and Ixx/Iyy/Izz relative, CG relative to the reference chord); "
    "the mismatch is printed and recorded as a warning"
)


def _add_mass_arg(p) -> None:
    p.add_argument("--allow-mass-mismatch", action="store_true", help=_MASS_HELP)


# --------------------------------------------------------------------------- parser
class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: the program and every command with its options.

    The command reference of the docs is generated from it (docs/reference/commands.rst).

    Returns
    -------
    argparse.ArgumentParser
        Its sub-commands set ``func``, the ``cmd_*`` function that runs them.
    """
    p = _Parser(prog="aeroelastic-jsbsim", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"aeroelastic-jsbsim {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    d = sub.add_parser("demo", help="p-k and p-transform roots of the built-in example")
    d.add_argument("--velocity", type=float, default=60.0, help="true airspeed, m/s (default 60)")
    d.add_argument("--density", type=float, default=1.225, help="air density, kg/m^3 (default 1.225)")
    d.set_defaults(func=cmd_demo)

    f = sub.add_parser("flutter", help="p-k flutter sweep")
    f.add_argument("model", help="model file (.npz)")
    f.add_argument("--density", type=float, required=True, help="air density (model units)")
    f.add_argument("--velocities", type=float, nargs="+", required=True, help="true airspeeds, increasing")
    f.add_argument("--interpolation", choices=("linear", "smooth"), default="linear")
    f.add_argument("--json", action="store_true", help="write one JSON object to stdout")
    f.set_defaults(func=cmd_flutter)

    r = sub.add_parser("rom", help="reduced-order model: p-transform, Roger or minimum-state")
    r.add_argument("model", help="model file (.npz)")
    r.add_argument("--density", type=float, required=True)
    r.add_argument("--velocity", type=float, required=True)
    r.add_argument("--axes", choices=("mfp", "body"), default="mfp")
    r.add_argument("--interpolation", choices=("linear", "smooth"), default="linear")
    _add_aero_args(r, "--method")
    r.add_argument("--json", action="store_true")
    r.add_argument("-o", "--output", help="write the ROM to this file: .npz (every field) or .mat (MATLAB)")
    r.set_defaults(func=cmd_rom)

    fr = sub.add_parser("freqresp", help="ROM frequency response against the direct solution")
    fr.add_argument("model", help="model file (.npz)")
    fr.add_argument("--density", type=float, required=True)
    fr.add_argument("--velocity", type=float, required=True)
    fr.add_argument("--input", required=True, help="static input: a control name or gust_<name>")
    fr.add_argument("--outputs", nargs="+", help="output names as in `rom --json` (default all)")
    fr.add_argument("--frequencies-hz", type=float, nargs="+", required=True)
    fr.add_argument("--axes", choices=("mfp", "body"), default="mfp")
    fr.add_argument("--interpolation", choices=("linear", "smooth"), default="linear")
    fr.add_argument("--json", action="store_true", help="write one JSON object to stdout")
    fr.add_argument("--plot", help="PNG of magnitude and phase, ROM against direct (needs matplotlib)")
    _add_aero_args(fr, "--method")
    fr.set_defaults(func=cmd_freqresp)

    n = sub.add_parser("import-nastran", help="model file from a Nastran SOL 145 run")
    n.add_argument("bdf", help="the input deck (.bdf/.dat), for MKAERO1 and AERO")
    n.add_argument("--op4", help="formatted OUTPUT4 file holding QHH")
    n.add_argument("--op2", help="OP2 results with the real eigenvalue table (LAMA)")
    n.add_argument("--f06", help="f06 with the REAL EIGENVALUES table")
    n.add_argument(
        "--dlm",
        action="store_true",
        help="no Nastran results: the deck's own structure (bars, beams, rods, masses, springs, rigid "
        "elements) and modes, its splines, and GAFs on its CAERO1 boxes with the package's doublet "
        "lattice (PanelAero); a shell deck that is a rigid surface on CELAS2 springs also works",
    )
    n.add_argument(
        "--mach",
        type=float,
        help="Mach number (required without --dlm; with --dlm, default the FLUTTER card's)",
    )
    n.add_argument(
        "--units",
        choices=("SI", "US"),
        default="SI",
        help="the deck's unit system, which a deck cannot say: SI (kg, m, s; default) or US (slug, ft, s)",
    )
    n.add_argument("-o", "--output", required=True, help="model file to write (.npz)")
    n.set_defaults(func=cmd_import_nastran)

    m = sub.add_parser("maneuver", help="flexible-aircraft manoeuvre in JSBSim (default: the paper's Fig. 3)")
    _add_trim_args(m)
    m.add_argument(
        "--mass-case",
        default="default",
        help="the aircraft folder's mass case (its models and JSBSim loading; default: the TOML's [loading])",
    )
    m.add_argument(
        "--load-factor",
        type=_t("load_factor"),
        default=None,
        help="pull-up trim at this load factor, g (not with --bank-deg)",
    )
    m.add_argument(
        "--loop",
        action="append",
        default=[],
        help="engage the FCS loop NAME of the aircraft TOML ([loops.NAME] with a system file; docs/ase.md)",
    )
    m.add_argument(
        "--loop-gain",
        action="append",
        default=[],
        metavar="NAME=FACTOR",
        help="scale loop NAME's nominal gain by FACTOR for the run (engages it; docs/ase.md)",
    )
    m.add_argument(
        "--input",
        action="append",
        default=[],
        help="CHANNEL-KIND[:key=value,...], e.g. elevator-doublet:amplitude_deg=2,start_s=2.5,"
        "period_s=5 (channels elevator aileron rudder; kinds step pulse doublet sweep; "
        "repeatable; "
        "default: the Fig. 3 elevator doublet)",
    )
    m.add_argument("--duration-s", type=_t("duration_s"), default=15.0, help="simulated time, s (default 15)")
    m.add_argument("--rigid", action="store_true", help="JSBSim alone (increments off)")
    m.add_argument(
        "--gust-fps", type=_t("gust_fps"), default=0.0, help="1-cosine gust amplitude, ft/s (upward)"
    )
    m.add_argument(
        "--gust-length-ft",
        type=_t("gust_length_ft"),
        default=350.0,
        help="gust gradient length H, ft (default 350)",
    )
    m.add_argument(
        "--gust-start-s",
        type=_t("gust_start_s"),
        default=1.0,
        help="time the gust front reaches the gust reference point (the nose), s (default 1)",
    )
    m.add_argument(
        "--turbulence",
        type=_t("turbulence"),
        default=0,
        help="von Karman turbulence (L = 2500 ft) of the MIL-F-8785C intensity of this "
        "severity 1-7 at the trim altitude, synthesised from --seed and fed through the gust zones (0 off)",
    )
    m.add_argument("--seed", type=_t("seed"), default=1, help="turbulence random seed")
    m.add_argument(
        "--von-karman-sigma-fps",
        type=_t("von_karman_sigma_fps"),
        default=0.0,
        help="vertical von Karman turbulence (L = 2500 ft) of this RMS, ft/s TAS, synthesised "
        "from --seed and fed through the gust zones (not with --turbulence)",
    )
    m.add_argument(
        "--divergence-bound",
        type=_t("divergence_bound"),
        default=50.0,
        help="stop when an elastic displacement exceeds this (model units, ft; default 50)",
    )
    m.add_argument(
        "--all-elastic",
        action="store_true",
        help="log every elastic coordinate in the CSV (default: the first 4)",
    )
    m.add_argument(
        "--loads",
        action="store_true",
        help="section loads at the model's monitor stations in the CSV (<monitor>_shear_lbf, "
        "_bending_lbft, _torque_lbft: 1 g trim loads plus increments)",
    )
    m.add_argument("-o", "--output", help="CSV time history, '-' for stdout (batch: output folder)")
    m.add_argument("--plot", help="PNG of rigid against flexible (runs both; needs matplotlib)")
    m.add_argument(
        "--batch",
        help="JSON file of cases (docs/reference/batch-cases.md; the options above are each case's defaults)",
    )
    m.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="batch: local Dask cluster size, worker processes (default: all cores)",
    )
    m.add_argument(
        "--scheduler",
        default=None,
        help="batch: address of a running Dask scheduler (tls://host:8786 with --tls; plain tcp:// only "
        "on loopback or with --insecure) instead of a local cluster; its workers get the aircraft "
        "files with the cases and need no shared folder",
    )
    m.add_argument(
        "--tls",
        default=None,
        metavar="DIR",
        help="batch: certificates of `cluster-certs DIR` for a tls:// --scheduler (docs/security.md)",
    )
    m.add_argument(
        "--insecure",
        action="store_true",
        help="batch: allow a plain tcp:// --scheduler on another machine (anyone who can reach it "
        "can run code on the workers; only on a network you trust)",
    )
    m.add_argument(
        "--resume",
        action="store_true",
        help="batch: skip cases whose CSV is the finished one of the same case (checked against its record)",
    )
    m.add_argument(
        "--frozen-rom",
        action="store_true",
        help="keep the ROM of the trim point all run (default: the ROM follows Mach and qbar)",
    )
    _add_live_args(m)
    _add_aero_args(m)
    m.set_defaults(func=cmd_maneuver)

    gl = sub.add_parser(
        "gust-loads", help="CS-25.341(a) tuned discrete gust sweep (H 30-350 ft, up and down)"
    )
    gl.add_argument(
        "aircraft_dir", help="aircraft folder with a [certification] table, or a built-in name (flex737)"
    )
    gl.add_argument(
        "--altitude-ft", type=_t("altitude_ft"), default=None, help="one point: altitude, ft (default 20000)"
    )
    gl.add_argument("--mach", type=_t("mach"), default=None, help="one point: Mach number (default 0.6)")
    gl.add_argument(
        "--altitudes-ft",
        default=None,
        help="an envelope: comma-separated altitudes, ft (with --machs; the grid is clipped to V_C/M_C, "
        "with --at-vd to V_D/M_D, from the TOML's [certification])",
    )
    gl.add_argument("--machs", default=None, help="an envelope: comma-separated Mach numbers")
    gl.add_argument("--kcas", type=_t("kcas"), default=None, help="KCAS, kt (instead of --mach)")
    gl.add_argument(
        "--mass-case", default=None, help="one point: the aircraft folder's mass case (default: default)"
    )
    gl.add_argument(
        "--mass-cases",
        default=None,
        help="an envelope: comma-separated mass cases of the aircraft TOML (default, and its [[mass_cases]])",
    )
    gl.add_argument(
        "--gradients-ft",
        default=None,
        help="comma-separated gust gradients H, 30-350 ft (default 30,50,75,100,130,170,210,250,300,350)",
    )
    gl.add_argument("--at-vd", action="store_true", help="U_ref halved (the gust at V_D)")
    gl.add_argument("--rigid", action="store_true", help="JSBSim alone (no elastic increments)")
    gl.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    gl.add_argument(
        "--scheduler",
        default=None,
        help="address of a running Dask scheduler (tls://host:8786 with --tls; plain tcp:// only on "
        "loopback or with --insecure): its workers need no shared folder",
    )
    gl.add_argument(
        "--tls",
        default=None,
        metavar="DIR",
        help="certificates of `cluster-certs DIR` for a tls:// --scheduler (docs/security.md)",
    )
    gl.add_argument(
        "--insecure",
        action="store_true",
        help="allow a plain tcp:// --scheduler on another machine (only on a network you trust)",
    )
    gl.add_argument(
        "--no-case-csv",
        action="store_true",
        help="no CSV per case (the histories are in histories.parquet)",
    )
    gl.add_argument("-o", "--output", default=None, help="output folder (default gust_loads)")
    gl.set_defaults(func=cmd_gust_loads)

    ase = sub.add_parser("ase", help="broken-loop margins of an FCS loop through the flexible aircraft")
    ase.add_argument("aircraft_dir")
    ase.add_argument("--loop", required=True, help="loop NAME of the aircraft TOML ([loops.NAME])")
    for opt, typ, default, hlp in (
        ("--altitude-ft", float, 20000.0, "trim altitude, ft"),
        ("--mach", float, None, "trim Mach (default 0.65 without --kcas)"),
        ("--kcas", float, None, "trim calibrated airspeed, kt"),
    ):
        ase.add_argument(opt, type=typ, default=default, help=hlp)
    ase.add_argument("--json", action="store_true", help="print the result as JSON")
    ase.add_argument("--plot", default=None, metavar="OUT.png", help="Nichols and Bode plot")
    ase.add_argument("--allow-mass-mismatch", action="store_true")
    ase.set_defaults(func=cmd_ase)

    li = sub.add_parser("linearize", help="coupled trim-point linearization against the ROM")
    _add_trim_args(li)
    li.add_argument("--json", action="store_true")
    li.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="LIN.npz|LIN.mat",
        help="write the coupled linear model (rigid body, elastic states, sensors; docs/ase.md)",
    )
    _add_aero_args(li)
    li.set_defaults(func=cmd_linearize)

    ru = sub.add_parser("run", help="run a JSBSim script with the flexible model attached")
    ru.add_argument("script", help="JSBSim script (.xml)")
    ru.add_argument("--aircraft-dir", default="flex737", help="aircraft folder or built-in name (flex737)")
    ru.add_argument("--rigid", action="store_true")
    ru.add_argument("-o", "--output", help="CSV time history ('-': stdout, not with --json)")
    ru.add_argument("--json", action="store_true", help="write the run's summary as JSON to stdout")
    ru.add_argument(
        "--jsbsim-output-dir", default=None, help="JSBSim's output folder, must exist (default: current)"
    )
    ru.add_argument(
        "--couple-above-kcas",
        type=_t("kcas"),
        default=None,
        help="attach the flexible model only airborne at or above this KCAS (default 100)",
    )
    ru.add_argument("--all-elastic", action="store_true", help="log every elastic coordinate")
    _add_static_correction_arg(ru)
    ru.add_argument(
        "--frozen-rom",
        action="store_true",
        help="keep the ROM of the attach point (default: the ROM follows Mach and qbar)",
    )
    _add_live_args(ru)
    _add_mass_arg(ru)
    ru.set_defaults(func=cmd_run)

    rp = sub.add_parser(
        "report",
        help="the paper's Table 1 and Figs. 1-5: p-transform, Roger, "
        "minimum-state, exact (report.md and PNGs)",
    )
    rp.add_argument("target", help="aircraft folder or built-in name (JSBSim runs), or a model file (.npz)")
    rp.add_argument("--mach", type=_t("mach"), default=None, help="aircraft: trim Mach (default 0.65)")
    rp.add_argument(
        "--altitude-ft",
        type=_t("altitude_ft"),
        default=None,
        help="aircraft: trim altitude, ft (default 20000)",
    )
    rp.add_argument("--density", type=float, default=None, help="model file: air density (model units)")
    rp.add_argument("--velocity", type=float, default=None, help="model file: true airspeed (model units)")
    rp.add_argument("-o", "--output", required=True, help="output folder (report.md and the PNGs)")
    rp.add_argument("--jsbsim-output-dir", default=None, help="JSBSim's output folder, must exist")
    rp.set_defaults(func=cmd_report)

    ba = sub.add_parser("build-aircraft", help="aircraft folder (modal models, TOML) from a spec file")
    ba.add_argument("spec", help="spec TOML (keys: docs/generator.md), e.g. aircraft/flex737/spec.toml")
    ba.add_argument("-o", "--output", required=True, help="aircraft folder to write")
    ba.add_argument("--coarse", action="store_true", help="the spec's coarse panels and Mach list (seconds)")
    ba.add_argument(
        "--mass-cases-only",
        action="store_true",
        help="write only the [[mass_cases]] model files and the TOML (the default loading's files are kept)",
    )
    ba.add_argument("--quiet", action="store_true", help="no progress lines")
    ba.set_defaults(func=cmd_build_aircraft)

    g = sub.add_parser("gust", help="linear 1-cosine gust: zoned ROM against the exact solution (no JSBSim)")
    g.add_argument("model", help="model file (.npz) with gust zones, e.g. aircraft/flex737/flex737_M060.npz")
    g.add_argument("--density", type=float, required=True, help="air density (model units)")
    g.add_argument("--velocity", type=float, required=True, help="true airspeed (model units)")
    g.add_argument("--gradient", type=float, required=True, help="gust gradient H (model length units)")
    g.add_argument("--amplitude", type=float, required=True, help="peak gust velocity, upward (+Z)")
    g.add_argument("--duration-s", type=float, default=3.0, help="time history length, s (default 3)")
    g.add_argument("--dt-s", type=float, default=0.002, help="time step, s (default 0.002)")
    g.add_argument(
        "--start-s",
        type=float,
        default=0.5,
        help="time at which the gust front reaches the gust reference point (default 0.5 s)",
    )
    _add_static_correction_arg(g)
    g.add_argument(
        "--json",
        action="store_true",
        help="write {time_s, outputs, exact, peak_error, largest_error, load_1g, method, zones, "
        "energy_above_table} to stdout",
    )
    g.set_defaults(func=cmd_gust)

    cc = sub.add_parser(
        "cluster-certs", help="a CA and TLS certificates for a Dask cluster (docs/security.md)"
    )
    cc.add_argument("folder", help="new folder for ca.pem and the scheduler, worker and client pairs")
    cc.add_argument("--days", type=int, default=365, help="validity, days (default 365)")
    cc.set_defaults(func=cmd_cluster_certs)

    na = sub.add_parser("new-aircraft", help="aircraft folder on a JSBSim aircraft from your own model files")
    na.add_argument("--jsbsim", required=True, help="the stock JSBSim aircraft it flies on (e.g. 737, B747)")
    na.add_argument("--model", required=True, nargs="+", help="model files (.npz), one per Mach number")
    na.add_argument("-o", "--output", required=True, help="aircraft folder to write (new)")
    na.add_argument("--name", help="aircraft name and TOML file name (default: the folder's name)")
    na.add_argument(
        "--reference-point-ft",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="the point the rigid modes are about, ft, JSBSim's structural frame (x aft, "
        "y right, z up); default JSBSim's CG at its default loading",
    )
    na.add_argument(
        "--allow-mass-mismatch",
        action="store_true",
        help="write the folder although the models' rigid-body mass, CG or inertia differ from "
        "JSBSim's by more than 2 %% (warned, noted in the TOML; runs then need the option too)",
    )
    na.set_defaults(func=cmd_new_aircraft)
    return p


EXIT_RUN_FAILED = 3
"""Exit status of a run that started and failed (diverged): not bad input (2)."""

EXIT_BROKEN_PIPE = 141
"""Exit status when standard output's reader went away (``-o - | head``): 128 + SIGPIPE."""


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Python warnings in the command line's one-line style (no source line)."""
    text = str(message).strip().splitlines()
    print(f"aeroelastic-jsbsim: warning: {text[0] if text else category.__name__}", file=sys.stderr)


def _one_line(exc: BaseException) -> str:
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    if isinstance(exc, KeyError):
        msg = str(exc.args[0]) if exc.args else msg
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        msg = f"{exc.filename}: {exc.strerror}"
    return msg


def main(argv=None) -> int:
    """Run the command line: ``aeroelastic-jsbsim COMMAND [options]``.

    Bad input (a missing file, a value out of range, a model or aircraft folder that does not
    load) prints one line on stderr and returns 2, with no traceback.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 on success, 2 on bad input, 130 when interrupted, or the command's own.
    """
    import os
    import warnings

    from aeroelastic_jsbsim.coupling.simulation import SimulationDiverged

    if sys.stdout is None:  # started with stdout closed (`>&-`): what it prints goes nowhere
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the process
    warnings.showwarning = _show_warning
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return args.func(args)
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly, but not as a success
        with contextlib.suppress(OSError, ValueError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except SimulationDiverged as exc:
        print(f"aeroelastic-jsbsim: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_RUN_FAILED
    except UnicodeDecodeError as exc:
        print(f"aeroelastic-jsbsim: error: a file is not UTF-8 text ({exc.reason})", file=sys.stderr)
        return 2
    except (InputError, OSError) as exc:  # bad input (errors.py) or a file the system refused;
        # anything else is a bug and shows as one (a traceback, exit status 1)
        print(f"aeroelastic-jsbsim: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except RecursionError:
        print("aeroelastic-jsbsim: error: an input is nested too deeply to read", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("aeroelastic-jsbsim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
