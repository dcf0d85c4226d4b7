"""The generator's spec file: every fault names the file and the key; the CLI exits 2 in one line."""

import re
from pathlib import Path

import pytest

from aeroelastic_jsbsim.aircraft.generator import SpecError, load_spec
from aeroelastic_jsbsim.cli import main

SPEC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737" / "spec.toml"


def _variant(tmp_path, old, new, count=1):
    text = SPEC.read_text()
    assert old in text, old
    p = tmp_path / "spec.toml"
    p.write_text(text.replace(old, new, count))
    return p


def test_flex737_spec_reads_with_jsbsim_defaults_left_open():
    spec = load_spec(SPEC)
    assert spec.jsbsim_aircraft == "737"
    assert spec.wing.area_ft2 is None and spec.wing.span_ft is None  # from JSBSim's metrics
    assert spec.htail.span_ft == 47.1
    assert [g.name for g in spec.fuselage.mass_groups][:2] == ["fus_shell", "fus_cabin_fwd"]
    assert set(spec.controls) == {"elevator", "aileron", "rudder"}


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("taper = 0.30\nsweep_c4_deg = 25.0", "taper = 0.30\nsweep_deg = 25.0", "wing.sweep_deg"),
        ("ei_root_lbfft2 = 7.0e8", 'ei_root_lbfft2 = "stiff"', "wing.ei_root_lbfft2"),
        ("elements = 12", "elements = 0", "wing.elements"),
        ("hinge = 0.80", "hinge = 0.30", "wing.hinge"),
        ("control_span = [0.70, 0.94]", "control_span = [0.94, 0.70]", "wing.control_span"),
        ('kind = "ring"', 'kind = "tube"', "fuselage.mass_groups[0].kind"),
        ("machs = [0.3, 0.5, 0.6, 0.7, 0.78]", "machs = [0.3, 1.2]", "aero.machs"),
        ("k = [0.001, 0.01,", "k = [0.01, 0.001,", "aero.k"),
        ("wing_strips = [2, 9, 5, 1]", "wing_strips = [2, 9, 5]", "panels.full.wing_strips"),
        ('aircraft = "737"', 'aircraft = "no_such_aircraft"', "jsbsim.aircraft"),
        ("schema_version = 1", "schema_version = 2", "schema_version"),
        ("[masses]\n", "[masses]\nballast_lbf = 3.0\n", "masses.ballast_lbf"),
        ("[masses]\n", "[masses]\ntank_locations_ft = [[1.0, 2.0]]\n", "masses.tank_locations_ft[0]"),
        ("[masses]\n", "[masses]\ntank_locations_ft = []\n", "masses.tank_locations_ft"),
        ("mlw_lb = 146300.0", "mlw_lb = 184300.0", "certification.mlw_lb"),
        ("zmo_ft = 41000.0", "zmo_ft = -1.0", "certification.zmo_ft"),
        ("zmo_ft = 41000.0", "zmo_ft = 41000.0\nvd_kt = 400", "certification.vd_kt"),
    ],
)
def test_bad_spec_is_refused_naming_the_file_and_key(tmp_path, old, new, key, capsys):
    path = _variant(tmp_path, old, new)
    if key == "jsbsim.aircraft":  # known only when JSBSim is asked
        rc = main(["build-aircraft", str(path), "-o", str(tmp_path / "out"), "--coarse", "--quiet"])
        err = capsys.readouterr().err
        assert rc == 2 and str(path) in err and key in err and err.count("\n") == 1
        return
    with pytest.raises(SpecError, match=re.escape(key)) as info:
        load_spec(path)
    assert str(path) in str(info.value)
    rc = main(["build-aircraft", str(path), "-o", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and key in err and err.count("\n") == 1 and "Traceback" not in err


def test_missing_and_malformed_spec_files(tmp_path):
    with pytest.raises(SpecError, match="no such spec file"):
        load_spec(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [")
    with pytest.raises(SpecError, match="not valid TOML"):
        load_spec(bad)
    missing = _variant(tmp_path, "node_spacing_ft = 5.0\n", "")
    with pytest.raises(SpecError, match="fuselage.node_spacing_ft' is missing"):
        load_spec(missing)


SPEC747 = SPEC.parents[1] / "flex747" / "spec.toml"


def test_tank_locations_replace_jsbsim_placeholders_but_not_its_loading(tmp_path):
    """masses.tank_locations_ft moves JSBSim's tanks in the mass layout (one per fuel tank,
    JSBSim's order, JSBSim's contents); the loading calibrated to stays JSBSim's own."""
    import xml.etree.ElementTree as ET

    jsbsim = pytest.importorskip("jsbsim")
    from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import read_jsbsim_aircraft

    spec = load_spec(SPEC747)
    assert spec.tank_locations_ft is not None and len(spec.tank_locations_ft) == 5
    xml = Path(jsbsim.get_default_root_dir()) / "aircraft" / "B747" / "B747.xml"
    tanks = ET.parse(xml).getroot().find("propulsion").findall("tank")
    contents = [float(t.find("contents").text) for t in tanks]
    assert all(float(t.find("location/y").text) == 0.0 for t in tanks)  # the placeholder
    jsb = read_jsbsim_aircraft(spec)
    for (pos, c), loc, c_xml in zip(jsb.tanks, spec.tank_locations_ft, contents, strict=True):
        assert list(pos) == list(loc) and c == c_xml
    text = SPEC747.read_text()
    plain = tmp_path / "plain.toml"
    plain.write_text(re.sub(r"tank_locations_ft = \[.*?\n\]\n", "", text, flags=re.S))
    jsb0 = read_jsbsim_aircraft(load_spec(plain))
    assert all(abs(p[1]) < 1e-9 for p, _ in jsb0.tanks)  # JSBSim's own: all at y = 0
    assert jsb0.mass_slug == jsb.mass_slug
    assert (jsb0.inertia_slugft2 == jsb.inertia_slugft2).all() and (jsb0.cg_ft == jsb.cg_ft).all()
    short = tmp_path / "short.toml"
    short.write_text(text.replace("  [125.0, 60.0, -2.0],\n", "", 1))
    with pytest.raises(SpecError, match=r"masses.tank_locations_ft' has 4 locations; JSBSim's B747 has 5"):
        read_jsbsim_aircraft(load_spec(short))
