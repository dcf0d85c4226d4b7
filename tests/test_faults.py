"""The faults a new user hit (issue 11), each reproduced through the command line: exit 2
with one line naming the option, key or case, no traceback; no output lost, corrupted or
replaced; nothing silently dropped. JSBSim runs here are a few seconds of simulated time."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import jsbsim
import numpy as np
import pytest
from cli_helpers import one_line_error as _one_line_error
from cli_helpers import run_cli as _run

from aeroelastic_jsbsim.campaigns.maneuvers import BATCH_KEYS, CASE_KEYS, load_batch

ROOT = Path(__file__).resolve().parents[1]
AC = ROOT / "aircraft" / "flex737"
SCRIPTS = Path(jsbsim.get_default_root_dir()) / "scripts"
SHORT = ["--duration-s", "0.5"]


def _batch_file(tmp_path, spec) -> Path:
    p = tmp_path / "cases.json"
    p.write_text(spec if isinstance(spec, str) else json.dumps(spec))
    return p


# 1 ------------------------------------------------------------------ duplicate names
def test_defect1_duplicate_case_names_refused_before_running(tmp_path, capsys):
    spec = [{"name": "same", "duration_s": 30}, {"name": "same", "bank_deg": 30, "duration_s": 30}]
    f = _batch_file(tmp_path, spec)
    rc, _, err = _run(["maneuver", AC, "--batch", f, "-o", tmp_path / "out"], capsys)
    _one_line_error(rc, err, "cases 1 and 2 are both named 'same'")
    assert not (tmp_path / "out").exists()  # nothing ran, nothing written


# 2 ------------------------------------------------------------------ output paths
@pytest.mark.parametrize("kind", ["device", "fifo", "symlink", "directory"])
def test_defect2_special_file_at_output_path_refused_untouched(tmp_path, capsys, kind):
    target = tmp_path / "out.csv"
    if kind == "device":
        target = Path("/dev/full")
    elif kind == "fifo":
        os.mkfifo(target)
    elif kind == "symlink":
        (tmp_path / "keep.csv").write_text("keep\n")
        target.symlink_to(tmp_path / "keep.csv")
    else:
        target.mkdir()
    before = os.lstat(target)
    rc, _, err = _run(["maneuver", AC, *SHORT, "-o", target], capsys)
    _one_line_error(rc, err, "-o/--output", "only regular files are written")
    after = os.lstat(target)
    assert (after.st_mode, after.st_ino, after.st_rdev) == (before.st_mode, before.st_ino, before.st_rdev)
    if kind == "symlink":
        assert (tmp_path / "keep.csv").read_text() == "keep\n"


def test_defect2_dash_writes_csv_to_stdout(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, out, err = _run(["maneuver", AC, *SHORT, "-o", "-", "--jsbsim-output-dir", tmp_path], capsys)
    assert rc == 0 and not (tmp_path / "-").exists()
    lines = out.splitlines()
    assert lines[0].startswith("time_s,altitude_ft,") and len(lines) == 1 + 61  # 0.5 s at 120 Hz
    assert "trim (level)" in err  # the report goes to stderr, the data alone to stdout


# 4 ------------------------------------------------------------------ tracebacks
def test_defect4_unknown_batch_key_one_line(tmp_path, capsys):
    rc, _, err = _run(
        ["maneuver", AC, "--batch", _batch_file(tmp_path, [{"bank": 30}]), "-o", tmp_path / "out"], capsys
    )
    _one_line_error(rc, err, "case 1 ('case001')", "unknown key 'bank'", "did you mean 'bank_deg'")


def test_defect4_jsbsim_exception_in_script_one_line(tmp_path, capsys):
    rc, _, err = _run(
        [
            "run",
            SCRIPTS / "737_cruise_steady_turn_simplex.xml",
            "--aircraft-dir",
            AC,
            "--jsbsim-output-dir",
            tmp_path,
        ],
        capsys,
    )
    _one_line_error(
        rc, err, "JSBSim stopped 737_cruise_steady_turn_simplex.xml", "simulation/do_simplex_trim"
    )


# 5 ------------------------------------------------------------------ silent drops
def test_defect5_load_factor_with_bank_refused(capsys):
    rc, _, err = _run(["maneuver", AC, "--load-factor", "1.2", "--bank-deg", "30"], capsys)
    _one_line_error(rc, err, "--load-factor", "--bank-deg", "not both")


def test_defect5_batch_applies_command_line_options(tmp_path, capsys):
    spec = [{"name": "a"}, {"name": "b", "altitude_ft": 15000}]
    f = _batch_file(tmp_path, spec)
    rc, _, err = _run(
        [
            "maneuver",
            AC,
            "--batch",
            f,
            "-o",
            tmp_path / "out",
            "--jobs",
            "1",
            "--altitude-ft",
            "25000",
            "--duration-s",
            "0.25",
            "--rigid",
        ],
        capsys,
    )
    assert rc == 0, err
    rows = {r["case"]: r for r in json.loads((tmp_path / "out" / "summary.json").read_text())["cases"]}
    assert abs(rows["a"]["trim"]["altitude_ft"] - 25000) < 1
    assert abs(rows["b"]["trim"]["altitude_ft"] - 15000) < 1
    for name in "ab":
        h = np.genfromtxt(tmp_path / "out" / f"{name}.csv", delimiter=",", names=True)
        assert h["time_s"][-1] == pytest.approx(0.25, abs=0.01) and not h["coupled"].any()  # rigid
    rc, _, err = _run(["maneuver", AC, "--batch", f, "--plot", tmp_path / "x.png"], capsys)
    _one_line_error(rc, err, "--plot is for one manoeuvre")


# 6 ------------------------------------------------------------------ ground scripts
def test_defect6_runway_script_runs_rigid_on_the_ground(tmp_path, capsys):
    csv = tmp_path / "rw.csv"
    rc, out, err = _run(
        [
            "run",
            SCRIPTS / "B737_Runway.xml",
            "--aircraft-dir",
            AC,
            "-o",
            csv,
            "--jsbsim-output-dir",
            tmp_path,
            "--json",
        ],
        capsys,
    )
    assert rc == 0, err
    res = json.loads(out)  # stdout holds the JSON alone (JSBSim's event messages go to stderr)
    assert res["attached_at_s"] is None and res["couple_above_kcas"] == 100.0
    assert "Start Engines" in err
    h = np.genfromtxt(csv, delimiter=",", names=True)
    assert h["time_s"][-1] > 99.0 and not h["coupled"].any()
    # the take-off roll passes 100 kt on the runway: weight on wheels keeps it rigid
    assert np.max(h["vtrue_fps"]) > 169.0 and np.max(h["altitude_ft"]) < 10.0


# 7 ------------------------------------------------------------------ JSBSim's output and reasons
def test_defect6_runway_script_message_says_coupling_never_attached(tmp_path, capsys):
    rc, out, err = _run(
        [
            "run",
            SCRIPTS / "B737_Runway.xml",
            "--aircraft-dir",
            AC,
            "--jsbsim-output-dir",
            tmp_path,
            "--couple-above-kcas",
            "80",
        ],
        capsys,
    )
    assert rc == 0, err
    assert "coupling never attached (below 80 KCAS or on the ground: rigid)" in out


def test_defect7_missing_jsbsim_output_dir_refused(tmp_path, capsys):
    rc, _, err = _run(
        [
            "run",
            SCRIPTS / "737_cruise.xml",
            "--aircraft-dir",
            AC,
            "--jsbsim-output-dir",
            tmp_path / "missing",
        ],
        capsys,
    )
    _one_line_error(rc, err, "--jsbsim-output-dir", "does not exist")
    rc, _, err = _run(["maneuver", AC, "--jsbsim-output-dir", tmp_path / "missing"], capsys)
    _one_line_error(rc, err, "--jsbsim-output-dir", "does not exist")


def test_defect7_jsbsim_reason_surfaced_for_a_copied_script(tmp_path, capsys):
    shutil.copy(SCRIPTS / "737_cruise.xml", tmp_path / "mine.xml")
    rc, _, err = _run(
        ["run", tmp_path / "mine.xml", "--aircraft-dir", AC, "--jsbsim-output-dir", tmp_path], capsys
    )
    _one_line_error(rc, err, "JSBSim could not load script", "Could not open file: unitconversions.xml")


# 8 ------------------------------------------------------------------ option validation
@pytest.mark.parametrize(
    "argv, needles",
    [
        (["--mach", "-0.5"], ["argument --mach", "-0.5", "> 0"]),
        (["--mach", "nan"], ["argument --mach", "nan"]),
        (["--duration-s", "-1"], ["argument --duration-s", "> 0"]),
        (["--turbulence", "-1"], ["argument --turbulence", ">= 0 and <= 7"]),
        (["--turbulence", "8"], ["argument --turbulence", ">= 0 and <= 7"]),
        (["--gust-length-ft", "0"], ["argument --gust-length-ft", "> 0"]),
        (["--altitude-ft", "inf"], ["argument --altitude-ft"]),
        (["--input", "elevator-sweep:duration_s=-1"], ["duration_s = -1 must be > 0"]),
        (["--input", "elevator-doublet:amplitude_deg="], ["amplitude_deg needs a number, got no value"]),
        (["--mach", "0.6", "--kcas", "250"], ["--mach or --kcas"]),
    ],
)
def test_defect8_every_option_validated_with_its_name(argv, needles, capsys):
    rc, _, err = _run(["maneuver", AC, *argv], capsys)
    _one_line_error(rc, err, *needles)


@pytest.mark.parametrize(
    "spec, needles",
    [
        ([{"input": "elevator-step"}], ["case 1 ('case001')", "'input' must be a list", "not a string"]),
        (
            [{"name": "ok"}, {"name": "b", "input": ["elevator-bogus"]}],
            ["case 2 ('b')", "bad input 'elevator-bogus'"],
        ),
        ({}, ["empty object", "list of cases"]),
        ([], ["the case list is empty"]),
        ({"case": []}, ["unexpected keys ['case']"]),
        (
            [{"duration_s": -1}, {"mach": "0.7"}, {"turbulence": 1.5}],
            [
                "case 1 ('case001'): duration_s",
                "case 2 ('case002'): mach: expected a number",
                "case 3 ('case003'): turbulence: expected an integer",
            ],
        ),
        ([{"mach": 0.6, "kcas": 250}], ["give mach or kcas, not both"]),
        ([{"name": "../x"}], ["name must be letters"]),
        ([{"name": "summary"}], ["'summary' is taken"]),
        ("[{", ["not JSON"]),
    ],
)
def test_defect8_batch_validated_before_running_naming_the_case(tmp_path, capsys, spec, needles):
    f = _batch_file(tmp_path, spec)
    rc, _, err = _run(["maneuver", AC, "--batch", f, "-o", tmp_path / "out"], capsys)
    _one_line_error(rc, err, *needles)
    assert not (tmp_path / "out").exists()


# 9 ------------------------------------------------------------------ trim failures
@pytest.mark.parametrize("argv", [["--bank-deg", "60"], ["--load-factor", "2"]])
def test_defect9_trim_failure_names_jsbsim_failed_axes_and_writes_nothing(tmp_path, capsys, argv):
    out = tmp_path / "OUT.csv"
    rc, _, err = _run(["maneuver", AC, *argv, *SHORT, "-o", out, "--jsbsim-output-dir", tmp_path], capsys)
    line = _one_line_error(rc, err, "JSBSim trim", "failed axes:", "udot", "Throttle at")
    assert "tolerance" in line
    assert not out.exists() and not Path(f"{out}.partial").exists()  # as the README says


# 10 ----------------------------------------------------------------- quiet limits
def test_defect10_saturation_and_alpha_range_warned_on_stderr_and_in_summary(tmp_path, capsys):
    inp = "elevator-step:amplitude_deg=1e6,start_s=0.1"
    rc, _, err = _run(
        ["maneuver", AC, "--input", inp, "--duration-s", "1.5", "--jsbsim-output-dir", tmp_path], capsys
    )
    assert rc == 0
    assert "warning: elevator saturates from t = 0.1" in err and "+-17.19 deg" in err
    f = _batch_file(tmp_path, [{"name": "sat", "input": [inp], "duration_s": 0.5}])
    rc, _, err = _run(["maneuver", AC, "--batch", f, "-o", tmp_path / "out", "--jobs", "1"], capsys)
    assert rc == 0 and "case 'sat': elevator saturates" in err
    row = json.loads((tmp_path / "out" / "summary.json").read_text())["cases"][0]
    assert any("elevator saturates" in w for w in row["warnings"])
    assert "elevator saturates" in (tmp_path / "out" / "summary.csv").read_text()


def test_defect10_mach_outside_table_warned(tmp_path, capsys):
    rc, _, err = _run(
        ["maneuver", AC, "--mach", "0.8", "--duration-s", "0.1", "--jsbsim-output-dir", tmp_path], capsys
    )
    assert rc == 0 and "warning: Mach 0.800 is outside the model table (Mach 0.3 to 0.78)" in err


def test_defect10_bad_plot_path_refused_before_running(tmp_path, capsys):
    rc, _, err = _run(["maneuver", AC, "-o", tmp_path / "a.csv", "--plot", tmp_path / "no" / "p.png"], capsys)
    _one_line_error(rc, err, "--plot", "does not exist")
    assert list(tmp_path.iterdir()) == []  # checked before anything ran


# 11 ----------------------------------------------------------------- documentation and CSV
def test_defect11_all_elastic_logs_every_elastic_coordinate(tmp_path, capsys):
    from aeroelastic_jsbsim.model.modal import load_model

    m = load_model(AC / "flex737_M060.npz")
    labels = [m.mode_labels[i] for i in m.elastic_indices]
    csv = tmp_path / "a.csv"
    rc, _, _ = _run(
        ["maneuver", AC, "--duration-s", "0.1", "--all-elastic", "-o", csv, "--jsbsim-output-dir", tmp_path],
        capsys,
    )
    assert rc == 0
    cols = csv.read_text().splitlines()[0].split(",")
    assert [c for c in cols if c.endswith("_ft") and c[:-3] in labels] == [f"{x}_ft" for x in labels]
    assert len(labels) == 20


def test_defect11_readme_documents_every_batch_key_and_example_files_validate(tmp_path):
    section = (ROOT / "docs" / "reference" / "batch-cases.md").read_text()
    import importlib.util

    spec = importlib.util.spec_from_file_location("cli_help", ROOT / "docs" / "_ext" / "cli_help.py")
    cli_help = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cli_help)  # the docs' command reference, generated from the parser
    text = "\n".join(p.read_text() for p in sorted((ROOT / "docs").glob("*/*.md")))
    text += "\n".join(h for _, h in cli_help.command_helps().values())
    for key in BATCH_KEYS:
        assert f"| `{key}` |" in section, key
    for k in CASE_KEYS.values():
        if k.unit:
            assert f"| `{k.key}` | {k.unit} |" in section, k.key
    for opt in (
        "--jobs",
        "--gust-length-ft",
        "--gust-start-s",
        "--divergence-bound",
        "--jsbsim-output-dir",
        "--scheduler",
        "--resume",
        "--all-elastic",
        "run --json",
    ):
        assert opt in text, opt
    files = sorted((AC / "cases").glob("*.json"))
    assert len(files) >= 3
    for f in files:
        assert load_batch(f, str(AC), tmp_path)


def test_defect11_readme_python_example_runs_in_the_models_units(tmp_path):
    page = ROOT / "docs" / "tutorials" / "first-run.md"
    code = page.read_text().split("## Python API", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    cwd = os.getcwd()
    (tmp_path / "aircraft").symlink_to(ROOT / "aircraft")  # the example's relative paths; its files go here
    os.chdir(tmp_path)
    try:
        ns: dict = {}
        exec(compile(code, str(page), "exec"), ns)
    finally:
        os.chdir(cwd)
    model, rom = ns["model"], ns["rom"]
    assert model.units == "US"
    # the example's flight condition is flex737's (20,000 ft, Mach 0.6: ft/s and slug/ft^3)
    assert 600 < ns["velocity_fps"] < 650 and 1.2e-3 < ns["density_slug_ft3"] < 1.3e-3
    # 48 aeroelastic states and the static correction's filters (elevator, aileron, rudder, 2 gusts)
    assert rom.n_states - rom.filter_states.size == 48 and rom.filter_states.size == 5
    assert (tmp_path / "rom.mat").is_file() and not (ROOT / "rom.mat").exists()


def test_defect8_bad_scheduler_address_named(tmp_path, capsys):
    f = _batch_file(tmp_path, [{"duration_s": 0.2}])
    rc, _, err = _run(["maneuver", AC, "--batch", f, "-o", tmp_path / "out", "--scheduler", "bogus"], capsys)
    _one_line_error(rc, err, "--scheduler bogus: not a scheduler address")
    rc, _, err = _run(
        ["maneuver", AC, "--batch", f, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:1"], capsys
    )
    _one_line_error(rc, err, "--scheduler tcp://127.0.0.1:1: cannot connect")
    rc, _, err = _run(
        ["maneuver", AC, "--batch", f, "--scheduler", "tcp://127.0.0.1:1", "--jobs", "2"], capsys
    )
    _one_line_error(rc, err, "--jobs sizes the local cluster")
    rc, _, err = _run(["maneuver", AC, "--resume"], capsys)
    _one_line_error(rc, err, "--resume is for --batch")
