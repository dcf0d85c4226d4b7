"""Tests of aircraft/flex747 (the committed files) against JSBSim's B747, and of its generator
(coarse setting only: the full build takes minutes)."""

import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import skip_if_built_before_the_conditioned_solve

from aeroelastic_jsbsim import load_model, units
from aeroelastic_jsbsim.jsbsim_io.link import trimmed_mass_properties
from aeroelastic_jsbsim.units import FPS_PER_KT, IN_PER_FT

REPO = Path(__file__).resolve().parents[1]
FOLDER = REPO / "aircraft" / "flex747"
RHO0_SLUGFT3 = units.ISA_RHO0_SLUGFT3
DIVE_KEAS = 445.0  # README: the upper end of the V_D usually quoted for the 747-400

jsbsim = pytest.importorskip("jsbsim")


def isa_density(altitude_ft):
    """ISA density (slug/ft^3)."""
    return units.ISA_RHO0_SLUGFT3 * units.isa_density_ratio(altitude_ft)


@pytest.fixture(scope="module")
def definition():
    return tomllib.loads((FOLDER / "flex747.toml").read_text())


@pytest.fixture(scope="module")
def models(definition):
    return {entry["mach"]: load_model(FOLDER / entry["file"]) for entry in definition["models"]}


@pytest.fixture(scope="module")
def jsbsim_trim():
    """JSBSim's B747 trimmed at the spec's condition (30,000 ft, 280 KCAS), default loading:
    mass (slug), CG (in, structural frame), inertia tensor (paper axes)."""
    spec = tomllib.loads((FOLDER / "spec.toml").read_text())
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model("B747")
    mp = trimmed_mass_properties(fdm, altitude_ft=spec["trim"]["altitude_ft"], kcas=spec["trim"]["kcas"])
    return float(mp.mass), np.asarray(mp.cg), units.inertia_jsbsim_to_paper(mp.inertia)


def idx(model):
    return {lab: model.index_of(lab) for lab in ("f", "g", "h", "phi", "theta", "psi")}


def test_committed_files_name_b747_and_its_mach_table(definition, models):
    assert definition["jsbsim"]["aircraft"] == "B747"
    assert sorted(models) == pytest.approx([0.3, 0.5, 0.7, 0.8, 0.86])
    for mach, model in models.items():
        assert model.mach == pytest.approx(mach) and model.units == "US"
        assert model.ref_length == pytest.approx(27.31 / 2)  # half JSBSim's B747 chord
        assert model.control_names == ("elevator", "aileron", "rudder")
        assert model.gust_names == ("vertical", "lateral")
        assert model.k[0] == pytest.approx(0.001) and model.k[-1] == pytest.approx(2.0)
    assert set(definition["stations"]) >= {"pilot", "cg", "left_wing_tip", "right_wing_tip", "fin_tip"}


def test_rigid_body_mass_cg_and_inertia_match_jsbsim(definition, models, jsbsim_trim):
    mass, cg_in, j = jsbsim_trim
    np.testing.assert_allclose(np.array(definition["reference"]["point_ft"]) * IN_PER_FT, cg_in, atol=0.01)
    for model in models.values():
        i = idx(model)
        mu = model.mass
        for a in ("f", "g", "h"):
            assert mu[i[a], i[a]] == pytest.approx(mass, rel=0.02)
        assert mu[i["phi"], i["phi"]] == pytest.approx(j[0, 0], rel=0.02)
        assert mu[i["theta"], i["theta"]] == pytest.approx(j[1, 1], rel=0.02)
        assert mu[i["psi"], i["psi"]] == pytest.approx(j[2, 2], rel=0.02)
        # rigid modes about the CG (no translation/rotation coupling), mean axes
        tr = mu[np.ix_([i["f"], i["g"], i["h"]], [i["phi"], i["theta"], i["psi"]])]
        assert np.abs(tr).max() < 1e-6 * mass
        assert np.abs(mu[np.ix_(model.rigid_indices, model.elastic_indices)]).max() == 0.0


def test_elastic_modes_of_a_747_class_airplane(models):
    model = models[0.8]
    f_hz = model.in_vacuo_frequencies()[model.elastic_indices] / (2 * np.pi)
    labels = [model.mode_labels[j] for j in model.elastic_indices]
    assert len(f_hz) >= 20
    assert "sym_wing_bending" in labels[0]
    assert 1.0 <= f_hz[0] <= 1.5  # first wing bending of a 747 class airplane
    assert 6.0 <= f_hz.max() <= 12.0
    for kind in (
        "anti_wing_bending",
        "fuselage_vertical",
        "fuselage_lateral",
        "wing_torsion",
        "htail",
        "fin",
    ):
        assert any(kind in lab for lab in labels), kind
    e = model.elastic_indices
    zeta = np.diag(model.damping)[e] / (2 * np.sqrt(np.diag(model.stiffness)[e] * np.diag(model.mass)[e]))
    np.testing.assert_allclose(zeta, 0.02, rtol=1e-10)


@pytest.mark.parametrize(("mach", "altitude_ft"), [(0.5, 0.0), (0.86, 20000.0), (0.86, 35000.0)])
def test_no_flutter_below_115_percent_of_dive_speed(models, mach, altitude_ft):
    """Spot checks of scripts/flex747_report.py's envelope scan: every elastic root damped up to
    1.15 V_D (KEAS) at the lowest mass ratio (sea level) and at altitude, highest Mach."""
    from aeroelastic_jsbsim.method.flutter import pk_sweep

    model = models[mach]
    rho = isa_density(altitude_ft)
    keas = np.arange(200.0, 1.15 * DIVE_KEAS + 1.0, 25.0)
    res = pk_sweep(model, rho, keas * FPS_PER_KT * np.sqrt(RHO0_SLUGFT3 / rho))
    assert np.all(res.damping_g[:, model.elastic_indices] < 0)


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    pytest.importorskip("panelaero")
    from aeroelastic_jsbsim.aircraft.generator import build_aircraft, load_spec

    out = tmp_path_factory.mktemp("flex747_coarse")
    build_aircraft(load_spec(FOLDER / "spec.toml"), out, coarse=True)
    return out


def test_coarse_generator_matches_the_committed_structure(coarse, models):
    """The structure does not depend on the panels: the coarse build's must equal the
    committed one to round-off: the structural solve is well conditioned (docs/generator.md)."""
    skip_if_built_before_the_conditioned_solve(FOLDER)
    definition = tomllib.loads((coarse / "flex747.toml").read_text())
    m = load_model(coarse / definition["models"][0]["file"])
    ref = models[m.mach]
    big = np.abs(ref.mass).max()
    np.testing.assert_allclose(m.mass[:6, :6], ref.mass[:6, :6], rtol=1e-9, atol=1e-9 * big)
    np.testing.assert_allclose(m.mass, ref.mass, rtol=1e-7, atol=1e-9 * big)
    np.testing.assert_allclose(m.stiffness, ref.stiffness, rtol=1e-7, atol=1e-9 * np.abs(ref.stiffness).max())
    assert m.mode_labels == ref.mode_labels
    scale = np.abs(ref.control_mass).max()
    np.testing.assert_allclose(np.abs(m.control_mass), np.abs(ref.control_mass), rtol=2e-3, atol=1e-4 * scale)
    i = idx(m)
    assert m.gaf[0].real[i["h"], i["theta"]] == pytest.approx(ref.gaf[0].real[i["h"], i["theta"]], rel=0.05)
