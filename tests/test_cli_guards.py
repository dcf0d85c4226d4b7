"""What a new user can do wrong, refused before anything runs or written safely: an output is
never an input nor another output, resource limits named up front, bad batch and TOML files
named in one line, a closed standard output, a reader that goes away, stale model files."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import jsbsim
import pytest
from cli_helpers import one_line_error, run_cli

from aeroelastic_jsbsim.cli import main

ROOT = Path(__file__).resolve().parents[1]
AC = ROOT / "aircraft" / "flex737"
CRUISE = Path(jsbsim.get_default_root_dir()) / "scripts" / "737_cruise.xml"
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}


@pytest.fixture
def acw(tmp_path):
    """A writable copy of flex737 (a run that wrongly wrote into it would show)."""
    d = tmp_path / "acw"
    shutil.copytree(AC, d)
    return d


def _snapshot(folder: Path) -> dict:
    return {p.name: (p.stat().st_mtime_ns, p.stat().st_size) for p in folder.iterdir()}


@pytest.mark.parametrize(
    "extra",
    [
        ["-o", "{acw}/flex737_M060.npz"],
        ["-o", "{acw}/flex737.toml"],
        ["--plot", "{acw}/flex737_M070.npz"],
        ["-o", "{acw}/cases/../flex737.toml"],
    ],
)
def test_output_never_replaces_a_file_of_the_aircraft_folder(acw, capsys, extra):
    before = _snapshot(acw)
    rc, _, err = run_cli(["maneuver", acw, *[e.format(acw=acw) for e in extra]], capsys)
    one_line_error(rc, err, "an output never replaces an input")
    assert _snapshot(acw) == before


def test_rom_output_never_its_own_model(tmp_path, capsys):
    m = tmp_path / "self.npz"
    shutil.copy(AC / "flex737_M060.npz", m)
    before = m.read_bytes()
    rc, _, err = run_cli(["rom", m, "--density", "1e-3", "--velocity", "600", "-o", m], capsys)
    one_line_error(rc, err, "is the model")
    assert m.read_bytes() == before


def test_import_nastran_output_never_its_deck(tmp_path, capsys):
    deck = tmp_path / "deck.bdf"
    shutil.copy(ROOT / "tests" / "data" / "bah_plane" / "bah_plane_qhh.bdf", deck)
    before = deck.read_bytes()
    rc, _, err = run_cli(["import-nastran", deck, "--dlm", "--mach", "0.5", "-o", deck], capsys)
    one_line_error(rc, err, "is the deck")
    assert deck.read_bytes() == before
    rc, _, err = run_cli(["import-nastran", "/dev/null", "--dlm", "-o", tmp_path / "m.npz"], capsys)
    one_line_error(rc, err, "/dev/null: not a regular file")


@pytest.mark.parametrize(
    ("plot", "needle"), [("same.csv", "also written by"), ("r.rigid.csv", "also written by")]
)
def test_one_command_never_writes_one_file_twice(tmp_path, capsys, plot, needle):
    out = "same.csv" if plot == "same.csv" else "r.csv"
    rc, _, err = run_cli(["maneuver", AC, "-o", tmp_path / out, "--plot", tmp_path / plot], capsys)
    one_line_error(rc, err, needle)
    assert list(tmp_path.iterdir()) == []


def _edit_toml(acw, old, new):
    t = acw / "flex737.toml"
    text = t.read_text()
    assert old in text
    t.write_text(text.replace(old, new, 1))


@pytest.mark.parametrize(
    ("old", "new", "needle"),
    [
        ("mach = 0.600", "mach = 0.650", "mach = 0.65 but flex737_M060.npz is a model of Mach 0.6"),
        (
            "mass_slug = 3325.6616",
            'mass_slug = "heavy"',
            "[loading] mass_slug: expected a number, got 'heavy'",
        ),
        ("[jsbsim]", "colour = 1\n[jsbsim]", "unknown key(s) colour"),
        (
            "position_in = [80.00, -30.00, 70.00]",
            "position_in = [80.00, -30.00]",
            "[stations.pilot] position_in",
        ),
    ],
)
def test_aircraft_toml_checked_naming_file_and_key(acw, capsys, old, new, needle):
    _edit_toml(acw, old, new)
    rc, _, err = run_cli(["maneuver", acw, "--duration-s", "0.1"], capsys)
    one_line_error(rc, err, "flex737.toml", needle)


def test_empty_aircraft_path_is_not_the_current_folder(capsys):
    rc, _, err = run_cli(["maneuver", ""], capsys)
    one_line_error(rc, err, "aircraft folder ''")


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--dt-s", "1e-9"], "dt_s 1e-09 s is below the limit of 1e-05 s"),
        (["--duration-s", "1e9"], "beyond the limit of 2,000,000"),
    ],
)
def test_gust_resource_limits_named_before_running(capsys, argv, needle):
    base = ["gust", AC / "flex737_M060.npz", "--density", "1.27e-3", "--velocity", "650"]
    rc, _, err = run_cli([*base, "--gradient", "100", "--amplitude", "20", *argv], capsys)
    one_line_error(rc, err, needle)


def test_script_end_time_and_jsbsim_outputs_checked_before_running(tmp_path, capsys, monkeypatch):
    long = tmp_path / "long.xml"
    long.write_text(CRUISE.read_text().replace('end="100"', 'end="1e9"'))
    rc, _, err = run_cli(["run", long, "--aircraft-dir", AC, "-o", tmp_path / "x.csv"], capsys)
    one_line_error(rc, err, "<run end=1e+09> is beyond the limit of 36000 s")
    monkeypatch.chdir(tmp_path)  # JSBSim writes the script's 737_cruise_output.csv here
    rc, _, err = run_cli(["run", CRUISE, "--aircraft-dir", AC, "-o", "737_cruise_output.csv"], capsys)
    one_line_error(rc, err, "737_cruise_output.csv", "also written by")
    (tmp_path / "target.csv").write_text("keep\n")
    (tmp_path / "737_cruise_output.csv").symlink_to(tmp_path / "target.csv")
    rc, _, err = run_cli(["run", CRUISE, "--aircraft-dir", AC, "-o", "mine.csv"], capsys)
    one_line_error(rc, err, "symbolic link")
    assert (tmp_path / "target.csv").read_text() == "keep\n"


def _batch(tmp_path, text: str | bytes) -> Path:
    f = tmp_path / "cases.json"
    f.write_bytes(text if isinstance(text, bytes) else text.encode())
    return f


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("[" * 100000 + "]" * 100000, "nested too deeply"),
        ('[{"name": "a", "mach": 0.6, "mach": 0.7}]', "key 'mach' is given twice"),
        ('[{"name": "a"}]'.encode("utf-16"), "not UTF-8 text (it is UTF-16"),
        ('[{"name": "' + "x" * 300 + '"}]', "300 characters long; at most 100"),
        ('[{"turbulence": 3, "von_karman_sigma_fps": 5}]', "are both turbulence: give one"),
    ],
)
def test_batch_file_problems_named_in_one_line_before_running(tmp_path, capsys, content, needle):
    f = _batch(tmp_path, content)
    rc, _, err = run_cli(["maneuver", AC, "--batch", f, "-o", tmp_path / "out"], capsys)
    one_line_error(rc, err, needle)
    assert not (tmp_path / "out").exists()


def test_missing_batch_file_and_file_as_folder_named(tmp_path, capsys):
    rc, _, err = run_cli(["maneuver", AC, "--batch", tmp_path / "nope.json"], capsys)
    one_line_error(rc, err, "--batch", "nope.json: no such file")
    (tmp_path / "afile").write_text("x")
    rc, _, err = run_cli(["maneuver", AC, "-o", tmp_path / "afile" / "sub.csv"], capsys)
    one_line_error(rc, err, "afile is not a folder")


@pytest.mark.parametrize(
    ("text", "needle"),
    [("", "give comma-separated gust gradients"), ("100,100", "--gradients-ft 100,100: 100 ft given twice")],
)
def test_gust_loads_gradients_named_by_their_option(tmp_path, capsys, text, needle):
    rc, _, err = run_cli(["gust-loads", AC, "--gradients-ft", text, "-o", tmp_path / "g"], capsys)
    one_line_error(rc, err, needle)


def test_demo_refuses_a_negative_velocity_before_printing(capsys):
    rc, out, err = run_cli(["demo", "--velocity", "-5"], capsys)
    one_line_error(rc, err, "--velocity must be positive")
    assert out == ""


def test_input_after_the_end_of_the_run_is_warned(tmp_path, capsys):
    rc, _, err = run_cli(["maneuver", AC, "--duration-s", "0.2", "-o", tmp_path / "a.csv"], capsys)
    assert rc == 0
    assert "warning: input elevator-doublet starts at 2.5 s, at or after the end of the run" in err


def test_rigid_script_run_reports_no_coupling(tmp_path, capsys):
    short = tmp_path / "short.xml"
    short.write_text(CRUISE.read_text().replace('end="100"', 'end="6"'))
    shutil.copy(CRUISE.parent / "unitconversions.xml", tmp_path)  # the script's output definitions
    csv = tmp_path / "r.csv"
    rc, out, _ = run_cli(
        ["run", short, "--aircraft-dir", AC, "--rigid", "-o", csv, "--jsbsim-output-dir", tmp_path], capsys
    )
    assert rc == 0 and "rigid: no coupling" in out and "attached at" not in out
    rows = csv.read_text().splitlines()
    coupled = rows[0].split(",").index("coupled")
    assert {r.split(",")[coupled] for r in rows[1:]} == {"0"}


def test_closed_stdout_still_writes_the_csv(tmp_path):
    out = tmp_path / "a.csv"
    cmd = [
        sys.executable,
        "-m",
        "aeroelastic_jsbsim",
        "maneuver",
        str(AC),
        "--duration-s",
        "0.2",
        "-o",
        str(out),
    ]
    r = subprocess.run(cmd, stdout=None, stderr=subprocess.PIPE, env=ENV, text=True, close_fds=True,
                       preexec_fn=lambda: os.close(1))  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert (
        "Traceback" not in r.stderr and out.read_text().count("\n") == 26
    )  # header + 25 frames (0 to 0.2 s at 120 Hz)


def test_stdout_reader_gone_is_not_a_success(tmp_path):
    cmd = [sys.executable, "-m", "aeroelastic_jsbsim", "maneuver", str(AC), "--duration-s", "2", "-o", "-"]
    head = subprocess.Popen(["head", "-n", "2"], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL)
    r = subprocess.run(cmd, stdout=head.stdin, stderr=subprocess.PIPE, env=ENV, text=True)
    head.stdin.close()
    head.wait()
    assert r.returncode == 141 and "Traceback" not in r.stderr


def test_rebuild_finds_model_files_of_the_previous_mach_list(tmp_path):
    """build-aircraft removes these after a build whose TOML no longer lists them."""
    out = tmp_path / "ac"
    out.mkdir()
    (out / "old.toml").write_text('[[models]]\nmach = 0.9\nfile = "old_M090.npz"\n')
    (out / "old_M090.npz").write_bytes(b"stale")
    (out / "mine.npz").write_bytes(b"not listed: kept")
    from aeroelastic_jsbsim import cli

    assert cli._listed_models(out) == {(out / "old_M090.npz").resolve()}
    (out / "old.toml").unlink()
    assert cli._listed_models(out) == set()


def test_one_line_warning_format(capsys):
    import warnings

    from aeroelastic_jsbsim.cli import _show_warning

    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        warnings.warn("outside the table\nsecond line", UserWarning, stacklevel=1)
    err = capsys.readouterr().err
    assert err == "aeroelastic-jsbsim: warning: outside the table\n"


def test_main_installs_the_one_line_warning_format(capsys, monkeypatch):
    import warnings

    from aeroelastic_jsbsim import cli

    def warn_and_exit(args):
        warnings.warn("extrapolated beyond k_max", UserWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(cli, "cmd_demo", warn_and_exit)
    with warnings.catch_warnings():
        assert main(["demo"]) == 0
    err = capsys.readouterr().err
    assert err == "aeroelastic-jsbsim: warning: extrapolated beyond k_max\n" and "cli.py" not in err


def test_relative_aircraft_folder_resolved_on_the_client_not_the_worker(tmp_path, capsys, monkeypatch):
    from aeroelastic_jsbsim.campaigns import batch, envelope

    seen = {}

    def capture(cases, out, **kw):
        seen["cases"], seen["kw"] = cases, kw
        raise batch.BatchSetupError("captured")

    monkeypatch.setattr(envelope, "run_campaign", capture)
    monkeypatch.chdir(ROOT)
    f = _batch(tmp_path, '[{"name": "a"}, {"name": "b"}]')
    argv = ["maneuver", "aircraft/flex737", "--batch", f, "-o", tmp_path / "o", "--jsbsim-output-dir", "."]
    rc, _, err = run_cli([*argv, "--scheduler", "tcp://127.0.0.1:8786"], capsys)
    one_line_error(rc, err, "captured")
    for _, case in seen["cases"]:
        assert case.aircraft_dir == str(AC) and case.output_dir == str(ROOT)  # absolute, as on the client
    monkeypatch.chdir(tmp_path)  # a folder that does not exist on the client: refused here
    rc, _, err = run_cli(
        [*argv[:1], "nowhere/flex737", *argv[2:6], "--scheduler", "tcp://127.0.0.1:8786"], capsys
    )
    one_line_error(rc, err, "aircraft folder nowhere/flex737 does not exist")


@pytest.mark.parametrize("gain", ["bad", "pitch_sas=", "=1.1", "pitch_sas=nan"])
def test_bad_loop_gain_is_one_line_before_running(capsys, gain):
    rc, _, err = run_cli(["maneuver", str(AC), "--loop-gain", gain, "-o", "-"], capsys)
    one_line_error(rc, err, f"loop gain {gain!r}: expected NAME=FACTOR")
