"""Tests of aircraft/flex737 (the committed files) and of its generator (coarse setting)."""

import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import skip_if_built_before_the_conditioned_solve

from aeroelastic_jsbsim import load_model, units
from aeroelastic_jsbsim.jsbsim_io.link import trimmed_mass_properties
from aeroelastic_jsbsim.units import IN_PER_FT

REPO = Path(__file__).resolve().parents[1]
FOLDER = REPO / "aircraft" / "flex737"
S_FT2, CBAR_FT, SPAN_FT = 1171.0, 12.31, 94.7

jsbsim = pytest.importorskip("jsbsim")


@pytest.fixture(scope="module")
def definition():
    return tomllib.loads((FOLDER / "flex737.toml").read_text())


@pytest.fixture(scope="module")
def models(definition):
    return {entry["mach"]: load_model(FOLDER / entry["file"]) for entry in definition["models"]}


@pytest.fixture(scope="module")
def jsbsim_xml():
    path = (
        Path(jsbsim.get_default_root_dir())
        / "aircraft"
        / definition_aircraft()
        / f"{definition_aircraft()}.xml"
    )
    return ET.parse(path).getroot(), path.read_text()


def definition_aircraft():
    return tomllib.loads((FOLDER / "flex737.toml").read_text())["jsbsim"]["aircraft"]


@pytest.fixture(scope="module")
def jsbsim_trim():
    """JSBSim's 737 trimmed at 20,000 ft, 280 KCAS: mass (slug), CG (in), J (paper axes)."""
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model("737")
    mp = trimmed_mass_properties(fdm, altitude_ft=20000.0, kcas=280.0)
    return float(mp.mass), mp.cg, units.inertia_jsbsim_to_paper(mp.inertia)


def idx(model):
    return {lab: model.index_of(lab) for lab in ("f", "g", "h", "phi", "theta", "psi")}


# ------------------------------------------------------------------------------ definition file
def test_definition_file_names_jsbsim_aircraft_models_and_controls(definition, models, jsbsim_xml):
    root, text = jsbsim_xml
    assert definition["jsbsim"]["aircraft"] == "737"
    assert root.get("name") == "737"
    machs = sorted(models)
    for m in (0.3, 0.5, 0.6, 0.7, 0.78):
        assert any(abs(m - x) < 1e-9 for x in machs)
    for mach, model in models.items():
        assert model.mach == pytest.approx(mach)
        assert model.units == "US"
        assert model.ref_length == pytest.approx(definition["reference"]["ref_length_ft"])
        assert model.ref_length == pytest.approx(CBAR_FT / 2)
        assert model.k.size >= 14 and model.k[0] == pytest.approx(0.001) and model.k[-1] == pytest.approx(2.0)
        assert model.control_names == ("elevator", "aileron", "rudder")
        assert model.gust_names == ("vertical", "lateral")
    for name, c in definition["controls"].items():
        assert f"<output>{c['jsbsim_property']}</output>" in text, name
        assert c["sign"] in (1.0, -1.0)
    assert set(definition["stations"]) >= {"pilot", "cg", "left_wing_tip", "right_wing_tip", "fin_tip"}


def test_pilot_station_is_jsbsim_eyepoint_and_cg_is_reference(definition, jsbsim_xml, jsbsim_trim):
    root, _ = jsbsim_xml
    eye = next(loc for loc in root.find("metrics").findall("location") if loc.get("name") == "EYEPOINT")
    eye_in = np.array([float(eye.find(a).text) for a in "xyz"])
    np.testing.assert_allclose(definition["stations"]["pilot"]["position_in"], eye_in, atol=0.01)
    _, cg_in, _ = jsbsim_trim
    np.testing.assert_allclose(np.array(definition["reference"]["point_ft"]) * IN_PER_FT, cg_in, atol=0.01)
    np.testing.assert_allclose(definition["stations"]["cg"]["position_in"], cg_in, atol=0.01)


# ------------------------------------------------------------------------------ structure
def test_rigid_body_mass_properties_match_jsbsim(models, jsbsim_trim):
    mass, _, J = jsbsim_trim
    for model in models.values():
        i = idx(model)
        mu = model.mass
        for a in ("f", "g", "h"):
            assert mu[i[a], i[a]] == pytest.approx(mass, rel=0.02)
        assert mu[i["phi"], i["phi"]] == pytest.approx(J[0, 0], rel=0.02)
        assert mu[i["theta"], i["theta"]] == pytest.approx(J[1, 1], rel=0.02)
        assert mu[i["psi"], i["psi"]] == pytest.approx(J[2, 2], rel=0.02)
        # about the CG: no translation/rotation coupling; mean axes: no rigid/elastic coupling
        tr = mu[np.ix_([i["f"], i["g"], i["h"]], [i["phi"], i["theta"], i["psi"]])]
        assert np.abs(tr).max() < 1e-6 * mass
        assert np.abs(mu[np.ix_(model.rigid_indices, model.elastic_indices)]).max() == 0.0
        assert np.abs(model.stiffness[np.ix_(model.rigid_indices, model.rigid_indices)]).max() == 0.0


def test_elastic_modes_and_damping(models):
    model = models[0.6]
    f_hz = model.in_vacuo_frequencies()[model.elastic_indices] / (2 * np.pi)
    labels = [model.mode_labels[j] for j in model.elastic_indices]
    assert len(f_hz) >= 20
    assert f_hz.max() >= 15.0
    first_sym_bending = f_hz[[n for n, lab in enumerate(labels) if "sym_wing_bending" in lab][0]]
    assert 2.0 <= first_sym_bending <= 3.0
    assert "sym_wing_bending" in labels[0]
    for kind in ("fuselage_vertical", "wing_torsion", "htail", "fin"):
        assert any(kind in lab for lab in labels), kind
    e = model.elastic_indices
    zeta = np.diag(model.damping)[e] / (2 * np.sqrt(np.diag(model.stiffness)[e] * np.diag(model.mass)[e]))
    np.testing.assert_allclose(zeta, 0.02, rtol=1e-10)
    assert np.abs(model.damping[np.ix_(model.rigid_indices, model.rigid_indices)]).max() == 0.0


def test_station_modes_are_rigid_motions_of_the_station_points(definition, models):
    model = models[0.6]
    ref = np.array(definition["reference"]["point_ft"])
    i = idx(model)
    for s, name in enumerate(model.station_names):
        p = np.array(definition["stations"][name]["position_ft"]) - ref
        sm = model.station_modes[s]
        np.testing.assert_allclose(sm[:, [i["f"], i["g"], i["h"]]], np.eye(3), atol=1e-12)
        for a, lab in enumerate(("phi", "theta", "psi")):
            axis = np.eye(3)[a]
            np.testing.assert_allclose(sm[:, i[lab]], np.cross(axis, p), atol=1e-5)


# ------------------------------------------------------------------------------ aerodynamics
def test_gaf_identities_as_k_goes_to_zero(models):
    """docs/method.md §5 at the smallest k, every Mach (relative to the GAF scale)."""
    for model in models.values():
        i = idx(model)
        Q, k, b = model.gaf[0], model.k[0], model.ref_length
        scale = np.abs(Q[:, i["theta"]]).max()
        assert np.abs(Q[:, i["h"]].real).max() < 1e-5 * scale
        assert np.abs(Q[:, i["theta"]].real + b * Q[:, i["h"]].imag / k).max() < 1e-4 * scale
        assert np.abs(Q[:, i["psi"]].real - b * Q[:, i["g"]].imag / k).max() < 1e-4 * scale


def test_steady_derivatives_have_jsbsim_signs_and_sane_size(models):
    """k -> 0 slopes about the CG, in JSBSim's body-axis signs (rolling and yawing moments
    flip from the paper's axes; beta = +psi). Sizes: README explains the gap to JSBSim."""
    for mach, model in models.items():
        i = idx(model)
        Q = model.gaf[0].real
        Qc = model.control_gaf[0].real
        c = {n: j for j, n in enumerate(model.control_names)}
        cla = Q[i["h"], i["theta"]] / S_FT2
        assert 5.0 < cla < 7.5, (mach, cla)  # rigid wing + tail (DATCOM: about 5.5 to 7)
        assert Q[i["theta"], i["theta"]] < 0  # statically stable about the CG
        assert -Q[i["psi"], i["psi"]] > 0  # Cn_beta > 0
        assert -Q[i["phi"], i["psi"]] < 0  # Cl_beta < 0
        assert Q[i["g"], i["psi"]] < 0  # CY_beta < 0
        assert (
            Qc[i["h"], c["elevator"]] > 0 and Qc[i["theta"], c["elevator"]] < 0
        )  # JSBSim CLde > 0, Cmde < 0
        assert -Qc[i["phi"], c["aileron"]] > 0  # JSBSim Clda > 0 on fcs/left-aileron-pos-rad
        assert -Qc[i["psi"], c["rudder"]] < 0  # JSBSim Cndr < 0
        # a vertical gust angle at k -> 0 is an angle of attack (pitch-rate part of theta is O(k))
        qg = model.gust_gaf[0][:, 0]
        np.testing.assert_allclose(
            qg.real[model.rigid_indices],
            Q[model.rigid_indices, i["theta"]],
            rtol=0.02,
            atol=0.02 * abs(Q[i["h"], i["theta"]]),
        )


def test_no_flutter_below_115_percent_of_dive_speed_at_sea_level(models):
    """A fast spot check of scripts/flex737_report.py's envelope scan: Mach 0.78 at sea-level
    density (the lowest mass ratio) at and below 1.15 x 400 KEAS: every elastic root damped."""
    from aeroelastic_jsbsim.method.flutter import pk_sweep
    from aeroelastic_jsbsim.units import FPS_PER_KT

    model = models[0.78]
    res = pk_sweep(model, 0.0023769, np.arange(150.0, 461.0, 20.0) * FPS_PER_KT)
    assert np.all(res.damping_g[:, model.elastic_indices] < 0)


# ------------------------------------------------------------------------------ generator
@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    pytest.importorskip("panelaero")
    from aeroelastic_jsbsim.aircraft.generator import build_aircraft, load_spec

    spec = load_spec(FOLDER / "spec.toml")
    out = tmp_path_factory.mktemp("flex737_coarse")
    build_aircraft(spec, out, coarse=True)
    return out, spec


def test_coarse_generator_matches_the_committed_structure(coarse, models):
    skip_if_built_before_the_conditioned_solve(FOLDER)
    out, _ = coarse
    definition = tomllib.loads((out / "flex737.toml").read_text())
    m = load_model(out / definition["models"][0]["file"])
    ref = models[m.mach]
    # The structure does not depend on the panel setting: it must equal the committed one. The
    # structural solve is well conditioned (docs/generator.md: frequencies independent of the
    # BLAS thread count to 1e-10), so the match is to round-off.
    big = np.abs(ref.mass).max()
    np.testing.assert_allclose(m.mass[:6, :6], ref.mass[:6, :6], rtol=1e-9, atol=1e-9 * big)
    np.testing.assert_allclose(m.mass, ref.mass, rtol=1e-7, atol=1e-9 * np.abs(ref.mass).max())
    np.testing.assert_allclose(m.stiffness, ref.stiffness, rtol=1e-7, atol=1e-9 * np.abs(ref.stiffness).max())
    assert m.mode_labels == ref.mode_labels
    scale = np.abs(ref.control_mass).max()
    np.testing.assert_allclose(np.abs(m.control_mass), np.abs(ref.control_mass), rtol=2e-3, atol=1e-4 * scale)
    # coarse panels: same aerodynamics to a few per cent at k -> 0
    i = idx(m)
    assert m.gaf[0].real[i["h"], i["theta"]] == pytest.approx(ref.gaf[0].real[i["h"], i["theta"]], rel=0.05)


def test_generator_is_deterministic(coarse, tmp_path):
    from aeroelastic_jsbsim.aircraft.generator import build_aircraft

    out, spec = coarse
    build_aircraft(spec, tmp_path, coarse=True)
    for f in sorted(out.glob("*.npz")):
        a, b = np.load(f), np.load(tmp_path / f.name)
        for key in a.files:
            np.testing.assert_array_equal(a[key], b[key], err_msg=f"{f.name}:{key}")
    assert (out / "flex737.toml").read_text() == (tmp_path / "flex737.toml").read_text()


def test_generator_writes_the_certification_table(coarse):
    out, spec = coarse
    written = tomllib.loads((out / "flex737.toml").read_text())["certification"]
    committed = tomllib.loads((FOLDER / "flex737.toml").read_text())["certification"]
    assert written == committed == spec.certification
    assert committed["mtow_lb"] == 174200.0 and committed["zmo_ft"] == 41000.0
