"""Physical expectations of the coupled flex737 simulation (bad input and failure).

- An upward 1-cosine gust raises the load factor at the CG (positive increment), and the
  flexible-minus-rigid difference rings at the first symmetric wing-bending frequency
  (the ROM's 2.84 Hz root at 20000 ft, Mach 0.65).
- Seeded Milspec turbulence: the same seed gives the same time history, another differs.
- A run that diverges (here forced by a tiny elastic bound) stops with a one-line error,
  exit status 3, keeps OUT.csv.PID-RANDOM.partial ending with a '# FAILED' line and writes no OUT.csv.
- Unknown JSBSim property in the control mapping, or a folder whose stations are not in the
  model: one-line errors, exit status 2.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, load_aircraft_dir
from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, run_maneuver
from aeroelastic_jsbsim.cli import main
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import GustSpec

AC = Path(__file__).resolve().parent.parent / "aircraft" / "flex737"


def _case(tmp_path, **kw):
    return ManeuverCase(aircraft_dir=str(AC), inputs=[], output_dir=str(tmp_path), **kw)


def test_upward_gust_load_factor_and_wing_bending_ring(tmp_path):
    kw = dict(duration_s=4.0, gust=GustSpec(amplitude_fps=20.0, gradient_ft=200.0, start_s=0.5))
    flex = run_maneuver(_case(tmp_path, **kw))
    rig = run_maneuver(_case(tmp_path, rigid=True, **kw))
    cols = flex.columns
    js = json.loads(json.dumps(flex.to_json()))  # plain JSON
    assert js["frames"] == len(flex.history)
    assert js["summary"]["nz_cg_g"]["max"] == flex.column("nz_cg_g").max()
    assert js["trim"]["mode"] == "level" and flex.load_factor_columns == ["nz_cg_g", "nz_pilot_g"]
    t = flex.history[:, cols.index("time_s")]
    nz_f = flex.history[:, cols.index("nz_cg_g")]
    nz_r = rig.history[:, cols.index("nz_cg_g")]
    assert abs(nz_f[0] - 1.0) < 0.01 and nz_f[0] == pytest.approx(nz_r[0], abs=1e-9)  # same trim
    dn_f, dn_r = nz_f - nz_f[0], nz_r - nz_r[0]
    assert dn_r.max() > 0.05 and dn_f.max() > 0.05  # upward gust: positive load-factor increment
    assert -dn_r.min() < dn_r.max() and -dn_f.min() < dn_f.max()  # mainly positive
    # flexible - rigid difference at the wing tip after the gust: its dominant frequency
    az = cols.index("az_right_wing_tip_ft_s2")
    d = flex.history[:, az] - rig.history[:, az]
    gust_end = 0.5 + 2 * 200.0 / flex.trim.vtrue_fps
    sel = t > gust_end + 0.1
    x = d[sel] - d[sel].mean()
    x = x * np.hanning(len(x))
    nfft = 1 << 16
    f = np.fft.rfftfreq(nfft, t[1] - t[0])
    peak = f[np.argmax(np.abs(np.fft.rfft(x, nfft)) * (f > 1.0))]
    print(f"\ngust: dnz_cg flexible {dn_f.max():.3f} rigid {dn_r.max():.3f}; ring {peak:.2f} Hz")
    assert peak == pytest.approx(2.84, rel=0.1)


def test_turbulence_seeded(tmp_path):
    a = run_maneuver(_case(tmp_path, duration_s=1.5, gust=GustSpec(turbulence_severity=4, seed=7))).history
    b = run_maneuver(_case(tmp_path, duration_s=1.5, gust=GustSpec(turbulence_severity=4, seed=7))).history
    c = run_maneuver(_case(tmp_path, duration_s=1.5, gust=GustSpec(turbulence_severity=4, seed=8))).history
    np.testing.assert_array_equal(a, b)
    assert np.abs(a[:, 3] - c[:, 3]).max() > 1e-4  # alpha_deg differs with another seed
    assert np.abs(a[:, 3] - a[0, 3]).max() > 1e-3  # and the turbulence does act


def test_divergence_stops_with_partial_csv(tmp_path, capsys):
    out = tmp_path / "OUT.csv"
    argv = [
        "maneuver",
        str(AC),
        "--duration-s",
        "3",
        "--input",
        "elevator-step:amplitude_deg=2,start_s=0.2",
        "--divergence-bound",
        "1e-6",
        "-o",
        str(out),
        "--jsbsim-output-dir",
        str(tmp_path),
    ]
    rc = main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 3 and len(err.splitlines()) == 1 and "beyond the bound" in err  # a failed run, not bad input
    assert not out.exists()
    (partial,) = tmp_path.glob("OUT.csv.*.partial")
    lines = partial.read_text().splitlines()
    assert lines[0].startswith("time_s,") and len(lines) > 2 and lines[-1].startswith("# FAILED")


def _copy_folder(tmp_path, edit):
    d = tmp_path / "ac"
    d.mkdir()
    for p in AC.glob("*.npz"):
        (d / p.name).symlink_to(p)
    (d / "flex737.toml").write_text(edit((AC / "flex737.toml").read_text()))
    return d


def test_unknown_control_property_one_line(tmp_path, capsys):
    d = _copy_folder(tmp_path, lambda s: s.replace('"fcs/rudder-pos-rad"', '"fcs/no-such-surface-rad"'))
    with pytest.raises(AircraftConfigError, match="no-such-surface"):
        FlexibleSimulation(load_aircraft_dir(d), output_dir=tmp_path)
    assert main(["maneuver", str(d), "--duration-s", "1", "--jsbsim-output-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "fcs/no-such-surface-rad" in err


def test_inconsistent_folder_one_line(tmp_path, capsys):
    d = _copy_folder(
        tmp_path,
        lambda s: re.sub(r"\[stations\.pilot\]", "[stations.nowhere]", s).replace(
            'load_factor_stations = ["cg", "pilot"]', 'load_factor_stations = ["cg", "nowhere"]'
        ),
    )
    assert main(["maneuver", str(d), "--duration-s", "1", "--jsbsim-output-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nowhere" in err
    assert main(["maneuver", str(tmp_path / "missing")]) == 2
    assert "does not exist" in capsys.readouterr().err
    # [outputs] naming a station the folder does not define, an input channel it has no command for
    d2 = tmp_path / "ac2"
    d2.mkdir()
    for p in AC.glob("*.npz"):
        (d2 / p.name).symlink_to(p)
    (d2 / "flex737.toml").write_text(
        (AC / "flex737.toml")
        .read_text()
        .replace('acceleration_stations = ["right_wing_tip"]', 'acceleration_stations = ["wingtip"]')
    )
    assert main(["maneuver", str(d2), "--duration-s", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "[outputs]" in err and "wingtip" in err
    argv = ["maneuver", str(AC), "--duration-s", "1", "--input", "canard-step"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "canard" in err and "command_property" in err


def test_stock_737_cruise_script_flexible_and_rigid(tmp_path, capsys):
    """JSBSim's own scripts/737_cruise.xml runs with the flexible model attached to its
    aircraft: the coupling attaches when the script's trim completes, the hands-off cruise
    stays with the rigid run (the increments vanish at trim), and both CSVs are complete."""
    import jsbsim

    script = Path(jsbsim.get_default_root_dir()) / "scripts" / "737_cruise.xml"
    out = {}
    for kind in ("flexible", "rigid"):
        csv = tmp_path / f"{kind}.csv"
        argv = [
            "run",
            str(script),
            "--aircraft-dir",
            str(AC),
            "-o",
            str(csv),
            "--jsbsim-output-dir",
            str(tmp_path),
        ]
        assert main(argv + (["--rigid"] if kind == "rigid" else [])) == 0
        assert csv.is_file() and not list(tmp_path.glob(f"{kind}.csv.*.partial"))
        out[kind] = np.genfromtxt(csv, delimiter=",", names=True, comments="#")
    text = capsys.readouterr().out
    assert "coupling attached at" in text
    a, b = out["flexible"], out["rigid"]
    assert a.size == b.size and a["time_s"][-1] > 90.0
    assert np.max(np.abs(a["altitude_ft"] - b["altitude_ft"])) < 1.0
    assert np.max(np.abs(a["theta_deg"] - b["theta_deg"])) < 0.01


def test_batch_runs_every_case(tmp_path, capsys):
    """maneuver --batch: one complete CSV per case, a failing case reported without stopping the others."""
    import json

    cases = [
        {
            "name": "doublet",
            "input": ["elevator-doublet:amplitude_deg=1,period_s=2,start_s=0.5"],
            "duration_s": 2,
        },
        {"name": "gust", "gust_fps": 10, "duration_s": 2},
        {"name": "bad", "bank_deg": 60, "duration_s": 2},  # valid, but JSBSim cannot trim it
    ]
    spec = tmp_path / "cases.json"
    spec.write_text(json.dumps({"cases": cases}))
    rc = main(["maneuver", str(AC), "--batch", str(spec), "-o", str(tmp_path / "out"), "--jobs", "2"])
    err = capsys.readouterr().err
    assert rc == 1  # one case failed
    assert (tmp_path / "out" / "doublet.csv").is_file() and (tmp_path / "out" / "gust.csv").is_file()
    assert not (tmp_path / "out" / "bad.csv").is_file()
    assert "case 'bad' failed" in err and "failed axes" in err and "3/3" in err
