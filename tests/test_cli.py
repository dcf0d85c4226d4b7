"""The command line: JSON keys, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import BAH

from aeroelastic_jsbsim.cli import main


@pytest.fixture(scope="module")
def bah_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("m") / "bah.npz"
    rc = main(
        [
            "import-nastran",
            str(BAH / "bah_plane_qhh.bdf"),
            "--op4",
            str(BAH / "bah_plane_qhh.op4"),
            "--f06",
            str(BAH / "bah_plane_qhh.f06"),
            "--mach",
            "0.2",
            "-o",
            str(out),
        ]
    )
    assert rc == 0
    return out


def test_flutter_json(bah_file, capsys):
    v = [str(x) for x in np.linspace(30, 450, 30)]
    assert main(["flutter", str(bah_file), "--density", "1.225", "--velocities", *v, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["velocities"]) == 30
    m4 = out["modes"][3]
    assert m4["index"] == 4 and set(m4) >= {"label", "frequency_hz", "damping_g", "damping_ratio"}
    flut = [c for c in out["crossings"] if c["mode"] == 4]
    assert flut and flut[0]["kind"] == "flutter" and abs(flut[0]["velocity"] - 394.0) < 3.94


def test_flutter_text_states_the_first_flutter_speed(bah_file, capsys):
    v = [str(x) for x in np.linspace(30, 450, 30)]
    assert main(["flutter", str(bah_file), "--density", "1.225", "--velocities", *v]) == 0
    lines = capsys.readouterr().out.splitlines()
    first = [ln for ln in lines if ln.startswith("first flutter speed:")]
    assert len(first) == 1 and "(mode 4," in first[0]
    assert abs(float(first[0].split()[3]) - 394.0) < 3.94
    assert any("rigid-body at velocity" in ln for ln in lines)  # the 0 Hz mode near 360 m/s


def test_rom_json_and_output(bah_file, tmp_path, capsys):
    rom_path = tmp_path / "rom.npz"
    args = ["rom", str(bah_file), "--density", "1.225", "--velocity", "300", "--json", "-o", str(rom_path)]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["axes"] == "mfp" and out["n_states"] == 20 and len(out["states"]) == 20
    assert set(out["roots"][0]) == {"eigenvalue", "frequency_hz", "damping_ratio"}
    assert out["max_root_error"] < 1e-8
    assert "max_offdiagonal_coupling" in out
    assert len(out["pk_roots"]) == len(out["roots"])
    with np.load(rom_path) as z:
        assert z["A"].shape == (20, 20)


def test_demo_runs(capsys):
    assert main(["demo"]) == 0
    text = capsys.readouterr().out
    assert "body axes" in text and "p-k roots" in text


@pytest.mark.parametrize(
    "argv, pattern",
    [
        (["flutter", "/nonexistent.npz", "--density", "1", "--velocities", "10"], "no such model file"),
        (["rom", "/nonexistent.npz", "--density", "1", "--velocity", "10"], "no such model file"),
        (["flutter"], "required"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_exit_2_one_line(argv, pattern, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert pattern in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_console_script_bad_model_file(tmp_path):
    bad = tmp_path / "bad.npz"
    np.savez(bad, mass=np.eye(2))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "aeroelastic_jsbsim.cli",
            "rom",
            str(bad),
            "--density",
            "1",
            "--velocity",
            "10",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert "missing required array(s)" in proc.stderr and str(bad) in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("error", ["KeyError('bug')", "ValueError('bug')", "IndexError('bug')"])
def test_a_bug_shows_as_a_bug_not_as_bad_input(tmp_path, error):
    """cli.main maps only the errors that mean bad input (errors.InputError, and the files the
    system refuses) to one line and exit 2: a KeyError or ValueError from the code itself is a
    bug and must show as one, a traceback and exit status 1. The same command on a bad file:
    one line, exit 2 (test_console_script_bad_model_file)."""
    from aeroelastic_jsbsim.sources.examples import typical_section

    good = tmp_path / "flap.npz"
    typical_section(flap=True).save(good)
    code = (
        "import sys\n"
        "import aeroelastic_jsbsim.method.ptransform as p\n"
        "from aeroelastic_jsbsim import cli\n"
        "def broken(*a, **k):\n"
        f"    raise {error}\n"
        "p.build_rom = broken\n"
        f"sys.exit(cli.main(['rom', {str(good)!r}, '--density', '1.225', '--velocity', '15']))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "Traceback (most recent call last)" in proc.stderr and "in broken" in proc.stderr
    assert "aeroelastic-jsbsim: error" not in proc.stderr


def test_bad_input_errors_share_one_base():
    """Every error that means bad input derives from errors.InputError (what cli.main catches)."""
    from aeroelastic_jsbsim.aircraft.config import AircraftConfigError
    from aeroelastic_jsbsim.aircraft.generator.spec import SpecError
    from aeroelastic_jsbsim.cli import UsageError
    from aeroelastic_jsbsim.errors import InputError, InputKeyError
    from aeroelastic_jsbsim.jsbsim_io.link import JSBSimInputError, JSBSimLinkError, TrimError
    from aeroelastic_jsbsim.method.roots import ConvergenceError
    from aeroelastic_jsbsim.method.statespace import RomFileError
    from aeroelastic_jsbsim.model.modal import ModelError
    from aeroelastic_jsbsim.sources.nastran import NastranError

    for cls in (ModelError, NastranError, AircraftConfigError, SpecError, UsageError, RomFileError):
        assert issubclass(cls, InputError), cls
    for cls in (JSBSimInputError, TrimError, ConvergenceError, InputKeyError):
        assert issubclass(cls, InputError), cls
    assert not issubclass(JSBSimLinkError, InputError)  # the link used in the wrong order: a bug
    assert str(InputKeyError("no output named 'x'")) == "no output named 'x'"  # no KeyError quotes


@pytest.fixture(scope="module")
def flap_file(tmp_path_factory):
    from aeroelastic_jsbsim.sources.examples import typical_section

    out = tmp_path_factory.mktemp("f") / "flap.npz"
    typical_section(flap=True).save(out)
    return out


def test_freqresp_json_against_the_direct_solution(flap_file, capsys):
    """`freqresp --json`: the layout of the issue; `direct` is the modal equations with the
    full Q(k) (Theodorsen), here checked against its own closed form at 0.5 Hz."""
    from aeroelastic_jsbsim.sources.examples import HODGES_PIERCE as s
    from aeroelastic_jsbsim.sources.examples import typical_section
    from aeroelastic_jsbsim.sources.theodorsen import section_gaf

    u = 0.5 * s.b * s.omega_theta
    f = [0.5, 1.96, 5.0]
    args = [
        "freqresp",
        str(flap_file),
        "--density",
        str(s.rho),
        "--velocity",
        str(u),
        "--input",
        "flap",
        "--outputs",
        "plunge",
        "pitch",
        "trailing_edge_acc_Z",
        "--frequencies-hz",
        *map(str, f),
        "--interpolation",
        "smooth",
        "--json",
    ]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["frequency_hz"] == f and out["input"] == "flap"
    assert list(out["outputs"]) == ["plunge", "pitch", "trailing_edge_acc_Z"]
    w = 2 * np.pi * 0.5
    q = section_gaf(np.array([w * s.b / u]), s.b, s.a, s.flap_c)[0]
    m = typical_section(flap=True)
    qbar = 0.5 * s.rho * u**2
    z = -(w**2) * m.mass + m.stiffness - qbar * q[:2, :2]
    e = np.linalg.solve(z, qbar * q[:2, 2] + w**2 * m.control_mass[:, 0])
    got = [complex(*out["outputs"][o]["direct"][0]) for o in ("plunge", "pitch")]
    assert np.allclose(got, e, rtol=1e-4)  # table interpolation in k against the closed form
    for o in out["outputs"].values():
        rom, direct = (np.array([complex(*z) for z in o[key]]) for key in ("rom", "direct"))
        assert rom.shape == direct.shape == (3,)
        assert np.max(np.abs(rom - direct)) < 0.05 * np.max(np.abs(direct))


def test_freqresp_plot_and_rom_static_correction(flap_file, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    png = tmp_path / "fr.png"
    args = [
        "freqresp",
        str(flap_file),
        "--density",
        "1.225",
        "--velocity",
        "15.7",
        "--input",
        "gust_vertical",
        "--frequencies-hz",
        "0.1",
        "1",
        "2",
        "5",
        "--plot",
        str(png),
    ]
    assert main(args) == 0
    assert png.stat().st_size > 10_000 and "plunge" in capsys.readouterr().out
    assert (
        main(
            [
                "rom",
                str(flap_file),
                "--density",
                "1.225",
                "--velocity",
                "15.7",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)  # the static correction without a flag
    assert out["filter_states"] == ["flap_static_filter", "gust_vertical_static_filter"]
    assert out["n_states"] == 6 and len(out["roots"]) == 2
    rom = ["rom", str(flap_file), "--density", "1.225", "--velocity", "15.7"]
    assert main([*rom, "--no-static-correction", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)  # the paper's pure form: no filter states
    assert out["filter_states"] == [] and out["n_states"] == 4
    assert main([*rom, "--no-static-correction", "--method", "roger"]) == 2
    assert "--no-static-correction applies to --method ptransform" in capsys.readouterr().err


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--input", "flapx", "--frequencies-hz", "1"], "no input named 'flapx'"),
        (["--input", "flap", "--outputs", "heave", "--frequencies-hz", "1"], "no output named 'heave'"),
        (["--input", "flap", "--frequencies-hz", "0"], "--frequencies-hz must be positive"),
        (["--input", "flap_rate", "--frequencies-hz", "1"], "no input named 'flap_rate'"),
    ],
)
def test_freqresp_bad_input_exits_2(flap_file, capsys, extra, message):
    assert main(["freqresp", str(flap_file), "--density", "1.225", "--velocity", "15.7", *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.fixture(scope="module")
def section_file(flap_file):
    return flap_file


@pytest.mark.parametrize(
    "method, lags, n_lag", [("ptransform", None, 0), ("roger", "4", 8), ("minimum-state", "3", 3)]
)
def test_rom_method_json(section_file, capsys, method, lags, n_lag):
    argv = ["rom", str(section_file), "--density", "1.225", "--velocity", "30", "--method", method, "--json"]
    assert main(argv + (["--lags", lags] if lags else [])) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == method
    assert out["n_lag_states"] == n_lag
    # the p-transform's static correction: one filter state per static input (flap, gust)
    n_filter = len(out["filter_states"])
    assert n_filter == (2 if method == "ptransform" else 0)
    assert out["n_states"] == 4 + n_lag + n_filter == len(out["states"])
    assert sum(s.startswith("lag") for s in out["states"]) == n_lag
    assert (out["fit_error"] is None) == (method == "ptransform")
    if out["fit_error"] is not None:
        assert 0 < out["fit_error"] < 0.05
    assert out["build_time_s"] > 0


def test_rom_method_bad_options(section_file, capsys):
    base = ["rom", str(section_file), "--density", "1.225", "--velocity", "30"]
    assert main(base + ["--method", "roger", "--axes", "body"]) == 2  # a section has no rigid modes
    assert main(base + ["--lags", "3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "rigid-body modes" in err[0] and "--lags" in err[1]
