"""The model checked against the aircraft it flies on, and folders from the user's own model files.

Independent truth: JSBSim's own mass properties read straight from a bare FGFDMExec, the
model's rigid block read straight from the file, and the hand-written flex737 folder (a folder
made by new-aircraft from its model files must fly exactly as it does).
"""

from __future__ import annotations

import dataclasses
import re
import shutil
import tomllib
from pathlib import Path

import jsbsim
import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft import mass_check
from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, load_aircraft_dir
from aeroelastic_jsbsim.aircraft.new_aircraft import control_sign, gust_direction, station_offsets_ft
from aeroelastic_jsbsim.cli import main
from aeroelastic_jsbsim.model.modal import load_model

AC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"
MODELS = sorted(AC.glob("flex737_M*.npz"))
SHORT = ["--duration-s", "1.5", "--input", "elevator-doublet:amplitude_deg=2,start_s=0.2,period_s=1"]


def _jsbsim_mass(name: str) -> float:
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model(name)
    fdm.run_ic()
    return fdm["inertia/mass-slugs"]


def _folder(tmp_path, edit=lambda s: s, name="ac") -> Path:
    d = tmp_path / name
    d.mkdir()
    for p in MODELS:
        (d / p.name).symlink_to(p)
    (d / "flex737.toml").write_text(edit((AC / "flex737.toml").read_text()))
    return d


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.fixture(scope="module")
def model_mass():
    m = load_model(MODELS[0])
    return m.mass[m.mode_labels.index("h"), m.mode_labels.index("h")]


def test_737_models_on_the_747_are_refused_and_the_override_runs(tmp_path, capsys, model_mass):
    d = _folder(tmp_path, lambda s: s.replace('aircraft = "737"', 'aircraft = "B747"'))
    out = ["--jsbsim-output-dir", str(tmp_path)]
    assert main(["maneuver", str(d), *SHORT, "-o", str(tmp_path / "a.csv"), *out]) == 2
    err = _one_line_error(capsys)
    jsb = _jsbsim_mass("B747")
    assert jsb > 5 * model_mass  # the 747 is five times the 737
    assert "B747" in err and f"mass {model_mass:.6g} slug (model) against {jsb:.6g} (JSBSim)" in err
    assert "--allow-mass-mismatch" in err and not (tmp_path / "a.csv").exists()
    assert main(["linearize", str(d), *out]) == 2
    assert "the model is not the aircraft JSBSim flies" in _one_line_error(capsys)
    # the override: it runs, and says so
    argv = ["maneuver", str(d), *SHORT, "-o", str(tmp_path / "a.csv"), "--allow-mass-mismatch", *out]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "allowed by --allow-mass-mismatch" in err and f"{jsb:.6g}" in err
    assert (tmp_path / "a.csv").read_text().count("\n") == 182  # header + t = 0, 1/120, ..., 1.5 s


def test_run_refuses_a_747_script_on_the_737_models(tmp_path, capsys):
    d = _folder(tmp_path, lambda s: s.replace('aircraft = "737"', 'aircraft = "B747"'))
    (tmp_path / "ic.xml").write_text(
        '<?xml version="1.0"?><initialize name="cruise"><ubody unit="FT/SEC">800</ubody>'
        '<latitude unit="DEG">47</latitude><longitude unit="DEG">122</longitude>'
        '<altitude unit="FT">20000</altitude></initialize>'
    )
    script = tmp_path / "b747.xml"
    script.write_text(
        '<?xml version="1.0"?><runscript name="short">'
        f'<use aircraft="B747" initialize="{tmp_path / "ic.xml"}"/>'
        '<run start="0.0" end="0.3" dt="0.0083333"><event name="trim">'
        "<condition>simulation/sim-time-sec ge 0.0</condition>"
        '<set name="propulsion/set-running" value="-1"/><set name="simulation/do_simple_trim" value="1"/>'
        "</event></run></runscript>"
    )
    argv = ["run", str(script), "--aircraft-dir", str(d), "--jsbsim-output-dir", str(tmp_path)]
    assert main(argv) == 2
    assert "B747" in _one_line_error(capsys)
    assert main([*argv, "--allow-mass-mismatch", "--json"]) == 0
    import json

    res = json.loads(capsys.readouterr().out)
    assert res["attached_at_s"] is not None and any("allowed" in w for w in res["warnings"])


def test_flex737_passes_and_its_differences_are_small(tmp_path):
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    cfg = load_aircraft_dir(AC)
    sim = FlexibleSimulation(cfg, output_dir=tmp_path)
    try:
        sim.trim(20000.0, mach=0.65)
        assert sim.warnings == []
        jsb = mass_check.jsbsim_rigid_properties(sim.link.mass_properties())
        res = mass_check.compare_aircraft(cfg, jsb)
    finally:
        sim.close()
    assert res.messages == () and set(res.differences) == {p.name for p in MODELS} | {"[loading]"}
    big = res.largest()
    assert max(big.values()) < 1e-5, big  # built to JSBSim's loading: agreement to round-off


def test_a_clamped_model_or_nastran_0hz_modes_cannot_fly_even_with_the_override(tmp_path, capsys):
    m = load_model(MODELS[2])
    labels = tuple(
        f"rigid{i + 1}" if lab in ("f", "g", "h", "phi", "theta", "psi") else lab
        for i, lab in enumerate(m.mode_labels)
    )
    d = tmp_path / "ac"
    d.mkdir()
    dataclasses.replace(m, mode_labels=labels).save(d / "m.npz")
    text = (AC / "flex737.toml").read_text()
    one = '[[models]]\nmach = 0.6\nfile = "m.npz"\n\n'
    text = re.sub(r"(\[\[models\]\]\nmach = [0-9.]+\nfile = \"[^\"]+\"\n\n)+", one, text)
    (d / "flex737.toml").write_text(text)
    anything = mass_check.RigidBodyProperties(1.0, np.zeros(3), np.ones(3))
    with pytest.raises(mass_check.NotFreeFlyingError, match="rigid1"):
        mass_check.compare_aircraft(load_aircraft_dir(d), anything)
    argv = ["maneuver", str(d), *SHORT, "--allow-mass-mismatch", "--jsbsim-output-dir", str(tmp_path)]
    assert main(argv) == 2
    err = _one_line_error(capsys)
    assert "rigid1" in err and "unit rigid-body modes" in err


# ---------------------------------------------------------------------- new-aircraft
def test_new_aircraft_from_flex737_files_flies_as_flex737(tmp_path, capsys):
    out = tmp_path / "mine"
    assert main(["new-aircraft", "--jsbsim", "737", "--model", *map(str, MODELS), "-o", str(out)]) == 0
    said = capsys.readouterr().out
    assert "largest difference mass 0.00%" in said and "to fill" not in said
    mine = tomllib.loads((out / "mine.toml").read_text())
    ref = tomllib.loads((AC / "flex737.toml").read_text())
    for s, v in ref["stations"].items():  # station positions recovered from the rigid columns
        np.testing.assert_allclose(mine["stations"][s]["position_in"], v["position_in"], atol=0.006)
    for c, v in ref["controls"].items():
        assert {k: mine["controls"][c][k] for k in ("jsbsim_property", "command_property", "sign")} == {
            k: v[k] for k in ("jsbsim_property", "command_property", "sign")
        }
    assert [g["direction"] for g in mine["gusts"].values()] == [g["direction"] for g in ref["gusts"].values()]
    o = ["--jsbsim-output-dir", str(tmp_path)]
    assert main(["maneuver", str(out), *SHORT, "-o", str(tmp_path / "mine.csv"), *o]) == 0
    assert main(["maneuver", str(AC), *SHORT, "-o", str(tmp_path / "ref.csv"), *o]) == 0
    a, b = (np.loadtxt(tmp_path / f, delimiter=",", skiprows=1) for f in ("mine.csv", "ref.csv"))
    # the same run to round-off: flex737's TOML also names sensors (its frame product has their
    # rows, the new folder's has none), which moves the wrench's last bits (1e-10 lbf ft of 1e3)
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9)
    q = (tmp_path / "mine.csv").read_text().splitlines()[0].split(",").index("q_deg_s")
    assert np.ptp(a[:, q]) > 0.5  # the doublet pitches the aircraft (deg/s)
    assert main(["new-aircraft", "--jsbsim", "737", "--model", str(MODELS[0]), "-o", str(out)]) == 2
    assert "already holds" in _one_line_error(capsys)


def test_new_aircraft_refuses_the_747_for_the_mass(tmp_path, capsys, model_mass):
    out = tmp_path / "on747"
    assert main(["new-aircraft", "--jsbsim", "B747", "--model", *map(str, MODELS), "-o", str(out)]) == 2
    err = _one_line_error(capsys)
    assert f"mass {model_mass:.6g} slug (model) against {_jsbsim_mass('B747'):.6g} (JSBSim)" in err
    assert not out.exists()
    assert (
        main(
            [
                "new-aircraft",
                "--jsbsim",
                "B747",
                "--model",
                str(MODELS[2]),
                "-o",
                str(out),
                "--allow-mass-mismatch",
            ]
        )
        == 0
    )
    assert "allowed by --allow-mass-mismatch" in capsys.readouterr().err
    assert "# WARNING (--allow-mass-mismatch)" in (out / "on747.toml").read_text()
    argv = ["new-aircraft", "--jsbsim", "NoSuchPlane", "--model", str(MODELS[2]), "-o", str(tmp_path / "x")]
    assert main(argv) == 2
    assert "NoSuchPlane" in _one_line_error(capsys)
    # modes about the CG placed 1 ft aft of JSBSim's (8 % of the 12.31 ft chord): refused for the CG
    cg = tomllib.loads((AC / "flex737.toml").read_text())["reference"]["point_ft"]
    shifted = [str(cg[0] + 1.0), str(cg[1]), str(cg[2])]
    argv = [
        "new-aircraft",
        "--jsbsim",
        "737",
        "--model",
        str(MODELS[2]),
        "-o",
        str(tmp_path / "y"),
        "--reference-point-ft",
        *shifted,
    ]
    assert main(argv) == 2
    err = _one_line_error(capsys)
    assert f"cg_x {cg[0] + 1.0:.6g} ft (model) against {cg[0]:.6g} (JSBSim)" in err and "mass 3" not in err


def test_unfilled_entries_are_marked_and_refused(tmp_path, capsys):
    m = load_model(MODELS[2])
    names = tuple("spoiler" if c == "aileron" else c for c in m.control_names)
    st = m.station_modes.copy()
    st[m.station_names.index("fin_tip")] *= 0.0  # no rigid columns for this station
    src = tmp_path / "user.npz"
    dataclasses.replace(m, control_names=names, station_modes=st, gust_names=("up", "side")).save(src)
    out = tmp_path / "todo"
    assert main(["new-aircraft", "--jsbsim", "737", "--model", str(src), "-o", str(out)]) == 0
    said = capsys.readouterr().out
    expected = [
        "controls.spoiler.jsbsim_property",
        "controls.spoiler.command_property",
        "controls.spoiler.sign",
        "stations.fin_tip.position_in",
    ]
    assert "4 entries to fill in" in said and all(e in said for e in expected)
    text = (out / "todo.toml").read_text()
    assert text.count('"TO FILL"  # TO FILL') == 4
    gusts = tomllib.loads(text)["gusts"]
    assert gusts == {"up": {"direction": [0.0, 0.0, 1.0]}, "side": {"direction": [0.0, 1.0, 0.0]}}
    assert main(["maneuver", str(out), *SHORT, "--jsbsim-output-dir", str(tmp_path)]) == 2
    err = _one_line_error(capsys)
    assert "4 entries still 'TO FILL'" in err and "controls.spoiler.jsbsim_property" in err
    filled = (
        text.replace('jsbsim_property = "TO FILL"', 'jsbsim_property = "fcs/left-aileron-pos-rad"')
        .replace('command_property = "TO FILL"', 'command_property = "fcs/aileron-cmd-norm"')
        .replace('sign = "TO FILL"', "sign = 1.0")
        .replace('position_in = "TO FILL"', "position_in = [1275.49, 0.0, 300.0]")
    )
    (out / "todo.toml").write_text(filled)
    assert load_aircraft_dir(out).controls["spoiler"].prop == "fcs/left-aileron-pos-rad"
    with pytest.raises(AircraftConfigError, match="TO FILL"):
        (out / "todo.toml").write_text(text)
        load_aircraft_dir(out)


def test_inference_rules_follow_the_model_data():
    m = load_model(MODELS[2])
    # flipping the elevator's GAF column (the model's positive is then trailing edge up) flips the sign
    j = m.control_names.index("elevator")
    q = m.control_gaf.copy()
    q[:, :, j] *= -1
    assert control_sign(m, "elevator") == 1.0
    assert control_sign(dataclasses.replace(m, control_gaf=q), "elevator") == -1.0
    assert control_sign(m, "rudder") == 1.0 and control_sign(m, "aileron") == 1.0
    # a gust named neither vertical nor lateral: told by which rigid force it drives
    g = dataclasses.replace(m, gust_names=("a", "b"))
    assert gust_direction(g, "a") == (0.0, 0.0, 1.0) and gust_direction(g, "b") == (0.0, 1.0, 0.0)
    # SI: the offsets come out in ft
    ref = np.array(tomllib.loads((AC / "flex737.toml").read_text())["reference"]["point_ft"])
    pilot = station_offsets_ft(m)[m.station_names.index("pilot")] + ref
    np.testing.assert_allclose(pilot, [6.666667, -2.5, 5.833333], atol=1e-5)
    si_modes = m.station_modes.copy()
    rot = [m.mode_labels.index(c) for c in ("phi", "theta", "psi")]
    si_modes[:, :, rot] *= 0.3048  # m per rad
    si = dataclasses.replace(m, station_modes=si_modes, units="SI")
    np.testing.assert_allclose(station_offsets_ft(si), station_offsets_ft(m), rtol=1e-12)


def test_folder_copy_does_not_need_the_source(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(MODELS[2], src)
    from aeroelastic_jsbsim.aircraft.new_aircraft import new_aircraft

    res = new_aircraft("737", [src / MODELS[2].name], tmp_path / "copy")
    shutil.rmtree(src)
    cfg = load_aircraft_dir(tmp_path / "copy")
    assert res.files == ((0.6, MODELS[2].name),) and cfg.models[0][1].is_file()


def test_nastran_0hz_modes_become_unit_rigid_modes_about_the_cg():
    """The generator's model (unit rigid modes about the CG) mixed into an arbitrary 0 Hz basis,
    as Nastran's Lanczos returns it, and recovered from the eigenvectors at a few grids."""
    from aeroelastic_jsbsim.aircraft.new_aircraft import NewAircraftError, unit_rigid_modes
    from aeroelastic_jsbsim.model.rigid import rigid_body_modes

    m = load_model(MODELS[2])
    cg = np.array(tomllib.loads((AC / "flex737.toml").read_text())["reference"]["point_ft"])
    t0 = np.random.default_rng(3).normal(size=(6, 6))  # Nastran's modes = unit modes @ t0
    n = m.n_modes
    s0 = np.eye(n)
    s0[:6, :6] = t0
    mixed = dataclasses.replace(
        m,
        mass=s0.T @ m.mass @ s0,
        stiffness=s0.T @ m.stiffness @ s0,
        damping=s0.T @ m.damping @ s0,
        gaf=np.einsum("im,kij,jn->kmn", s0, m.gaf, s0),
        control_gaf=np.einsum("im,kic->kmc", s0, m.control_gaf),
        control_mass=s0.T @ m.control_mass,
        gust_gaf=np.einsum("im,kig->kmg", s0, m.gust_gaf),
        station_modes=m.station_modes @ s0,
        mode_labels=tuple(f"rigid{i + 1}" for i in range(6)) + m.mode_labels[6:],
    )
    with pytest.raises(mass_check.NotFreeFlyingError, match="rigid1"):
        mass_check.model_rigid_properties(mixed, cg)
    grids = np.array([[10.0, 0.0, 0.0], [60.0, 40.0, -1.0], [100.0, 0.0, 20.0]])  # ft
    phi0 = rigid_body_modes(grids, cg) @ t0
    back = unit_rigid_modes(mixed, phi0, grids, cg)
    assert back.mode_labels == m.mode_labels
    for name in ("mass", "damping", "gaf", "control_gaf", "control_mass", "gust_gaf", "station_modes"):
        a, b = getattr(back, name), getattr(m, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max(), err_msg=name)
    p = mass_check.model_rigid_properties(back, cg)
    assert p.mass_slug == pytest.approx(3325.6616, rel=1e-6)
    with pytest.raises(NewAircraftError, match="span"):  # a mechanism: only 5 directions
        unit_rigid_modes(dataclasses.replace(mixed), phi0[:, [0, 1, 2, 3, 4, 4]], grids, cg)


def test_new_aircraft_refuses_nastran_0hz_modes_whatever_the_override(bah_model, tmp_path, capsys):
    """bah_plane through import-nastran: its two 0 Hz modes come as rigid1, rigid2."""
    src = tmp_path / "bah.npz"
    bah_model.save(src)
    argv = ["new-aircraft", "--jsbsim", "737", "--model", str(src), "-o", str(tmp_path / "bah")]
    for extra in ([], ["--allow-mass-mismatch"]):
        assert main([*argv, *extra]) == 2
        err = _one_line_error(capsys)
        assert "rigid1, rigid2" in err and "unit rigid-body modes f g h phi theta psi about the CG" in err
    assert not (tmp_path / "bah").exists()
