"""Mass cases (docs/campaigns.md, "Mass cases"): loadings, their models and their loads.

The truths: JSBSim's own mass properties at each loading (the 2 % check), JSBSim's default
loading unchanged by the tank relocation, and the quasi-steady gust response of CS-25's
predecessor formula (Pratt's alleviation factor) for how the CG load factor falls with weight.
"""

from __future__ import annotations

import dataclasses
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import (
    AircraftConfigError,
    load_aircraft_dir,
    mass_case_names,
    with_mass_case,
)
from aeroelastic_jsbsim.aircraft.mass_check import (
    compare_aircraft,
    jsbsim_rigid_properties,
)
from aeroelastic_jsbsim.campaigns.gust_loads import gust_cases
from aeroelastic_jsbsim.campaigns.maneuvers import run_maneuver, simulation_key
from aeroelastic_jsbsim.cli import main
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import (
    JSBSimInputError,
    Loading,
    apply_loading,
    build_augmented_aircraft,
)
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimLink, read_mass_properties

REPO = Path(__file__).resolve().parents[1]
FOLDER = REPO / "aircraft" / "flex737"


@pytest.fixture(scope="module")
def base():
    return load_aircraft_dir(FOLDER)


def _jsbsim_mass(loading):
    aircraft = build_augmented_aircraft("737", loading=loading)
    link = JSBSimLink(aircraft)
    try:
        link.fdm.run_ic()
        return read_mass_properties(link.fdm), link.loading_lbf()
    finally:
        link.close()
        aircraft.cleanup()


def test_flex737_lists_its_mass_cases(base):
    assert mass_case_names(base) == ("default", "heavy", "light")
    heavy = with_mass_case(base, "heavy")
    assert [m for m, _ in heavy.models] == [0.6, 0.7, 0.78]
    assert heavy.loading.tank_contents_lbf == (10200.0, 10200.0, 4000.0)
    assert with_mass_case(base, "default") is base


def test_relocated_tanks_keep_jsbsim_default_loading(base):
    """JSBSim's own mass properties at its default contents, tanks moved to the structure's fuel:
    the same to round-off (the empty aircraft's CG and inertia take up the move)."""
    heavy = with_mass_case(base, "heavy")
    stock, _ = _jsbsim_mass(None)
    moved, (tanks, points) = _jsbsim_mass(
        dataclasses.replace(heavy.loading, tank_contents_lbf=(10000.0, 10000.0, 4000.0), payload=())
    )
    assert tanks == (10000.0, 10000.0, 4000.0) and points == ()
    assert moved.mass == pytest.approx(stock.mass, rel=1e-12)
    np.testing.assert_allclose(moved.cg, stock.cg, atol=1e-9)
    np.testing.assert_allclose(moved.inertia, stock.inertia, rtol=1e-7, atol=1e-3)
    # and a tank's fuel then moves JSBSim's CG as fuel at the structure's location does
    full, _ = _jsbsim_mass(dataclasses.replace(heavy.loading, payload=()))
    dw = 400.0  # lbf more in the wing tanks
    x_wing = heavy.loading.tank_locations_ft[0][0] * units.IN_PER_FT
    w0 = stock.mass * units.G0_FTPS2
    expected = (w0 * stock.cg[0] + dw * x_wing) / (w0 + dw)
    assert full.cg[0] == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("name", ["heavy", "light"])
def test_each_mass_case_model_is_the_aircraft_jsbsim_flies_at_its_loading(base, name):
    """The mass check per case: every model file's rigid-body mass, CG and inertia against
    JSBSim's trimmed mass properties at the case's loading, within 2 %; JSBSim's tank
    contents and point-mass weights are the case's."""
    cfg = with_mass_case(base, name)
    aircraft = build_augmented_aircraft("737", loading=cfg.loading)
    link = JSBSimLink(aircraft)
    try:
        link.set_initial_conditions(25000.0, mach=0.6)
        link.trim("level")
        tanks, points = link.loading_lbf()
        assert tanks == pytest.approx(cfg.loading.tank_contents_lbf)
        assert points == pytest.approx([p.weight_lbf for p in cfg.loading.payload])
        jsb = jsbsim_rigid_properties(link.mass_properties())
        res = compare_aircraft(cfg, jsb, ref_chord_ft=link.get("metrics/cbarw-ft"))
    finally:
        link.close()
        aircraft.cleanup()
    assert not res.messages
    assert set(res.differences) == {p.name for _, p in cfg.models} | {"[loading]"}
    for d in res.differences.values():
        assert max(abs(v) for v in d.values() if np.isfinite(v)) < 0.02
    # the loading differs from the default one: the check is not trivially the default's
    assert abs(jsb.mass_slug / 3325.66 - 1) > 0.03


def test_heavier_aircraft_lower_cg_load_factor_increment(base, tmp_path):
    """The same gust at the same EAS: the CG n_z increment falls with weight as the quasi-steady
    gust formula says, dn = K_g rho_0 U V_e a / (2 W/S) with Pratt's alleviation factor
    K_g = 0.88 mu / (5.3 + mu), mu = 2 (W/S) / (rho c a g): dn_heavy / dn_light =
    (W_light / W_heavy) K_g(heavy) / K_g(light). The formula is for a 1-cosine gust 25 chords
    long (H = 12.5 c = 154 ft) on a rigid aircraft free to plunge only; the simulation's pitch
    response and flexibility move it by a few per cent, hence the 10 % band."""
    h_ft, mach, gradient = 25000.0, 0.6, 154.0
    peaks, weights = {}, {}
    for name in ("heavy", "light"):
        cfg = with_mass_case(base, name)
        (_, up), _ = gust_cases(cfg, tmp_path, h_ft, mach, gradients_ft=[gradient], mass_case=name)
        res = run_maneuver(dataclasses.replace(up, csv=None, loads=False))
        nz = res.column("nz_cg_g")
        peaks[name] = float(np.max(np.abs(nz - nz[0])))
        weights[name] = float(cfg.raw["loading"]["mass_slug"]) * units.G0_FTPS2
    rho = units.isa_density_ratio(h_ft) * 0.0023769
    chord, area, lift_slope = 12.31, 1171.0, 5.5  # JSBSim's 737 metrics; a per rad (Mach 0.6)

    def k_g(w):
        mu = 2 * (w / area) / (rho * chord * lift_slope * units.G0_FTPS2)
        return 0.88 * mu / (5.3 + mu)

    expected = weights["light"] / weights["heavy"] * k_g(weights["heavy"]) / k_g(weights["light"])
    ratio = peaks["heavy"] / peaks["light"]
    assert peaks["heavy"] < peaks["light"]
    assert ratio == pytest.approx(expected, rel=0.10)


def test_simulation_key_includes_the_mass_case(base, tmp_path):
    (_, a), _ = gust_cases(base, tmp_path, 25000.0, 0.6, gradients_ft=[100], mass_case="heavy")
    b = dataclasses.replace(a, mass_case="light")
    assert simulation_key(a) != simulation_key(b)
    assert "heavy" in simulation_key(a)


def test_an_unknown_mass_case_is_one_line_naming_the_toml_and_the_known_names(base, capsys, tmp_path):
    with pytest.raises(
        AircraftConfigError,
        match=r"flex737\.toml: no mass case 'bogus'; known mass cases: "
        r"default, heavy, light",
    ):
        with_mass_case(base, "bogus")
    for argv in (
        [
            "gust-loads",
            str(FOLDER),
            "--altitudes-ft",
            "25000",
            "--machs",
            "0.6",
            "--mass-cases",
            "heavy,bogus",
        ],
        ["gust-loads", str(FOLDER), "--mass-case", "bogus"],
        ["maneuver", str(FOLDER), "--mass-case", "bogus", "-o", str(tmp_path / "x.csv")],
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1, err
        assert "no mass case 'bogus'" in err and "default, heavy, light" in err and "flex737.toml" in err
    assert not (tmp_path / "x.csv").exists()


def test_bad_loadings_are_refused_with_one_line(base, tmp_path):
    root = ET.fromstring(
        '<fdm_config><mass_balance><emptywt unit="LBS">1000</emptywt></mass_balance><propulsion>'
        '<tank type="FUEL"><capacity unit="LBS">100</capacity><contents unit="LBS">10</contents></tank>'
        "</propulsion></fdm_config>"
    )
    with pytest.raises(JSBSimInputError, match=r"tank 0 contents 150 lbf outside 0 \.\. its capacity 100"):
        apply_loading(root, Loading("over", (150.0,)), "x.toml")
    with pytest.raises(JSBSimInputError, match="gives 2 tank contents; JSBSim's aircraft has 1 tanks"):
        apply_loading(root, Loading("two", (1.0, 2.0)), "x.toml")
    # the aircraft TOML: a case over JSBSim's capacity is refused naming the TOML and the case
    folder = tmp_path / "flex737"
    shutil.copytree(FOLDER, folder, ignore=shutil.ignore_patterns("cases"))
    toml = folder / "flex737.toml"
    text = toml.read_text()
    old = "tank_contents_lbf = [10200.0, 10200.0, 4000.0]"
    assert old in text
    toml.write_text(text.replace(old, "tank_contents_lbf = [12000.0, 10200.0, 4000.0]"))
    cfg = load_aircraft_dir(folder)
    with pytest.raises(
        AircraftConfigError,
        match=r"flex737\.toml: mass case 'heavy': tank 0 contents 12000 lbf "
        r"outside 0 \.\. its capacity 10200 lbf",
    ):
        with_mass_case(cfg, "heavy")


def test_spec_mass_cases_are_checked(tmp_path):
    from aeroelastic_jsbsim.aircraft.generator import load_spec
    from aeroelastic_jsbsim.aircraft.generator.spec import SpecError

    text = (FOLDER / "spec.toml").read_text()
    for old, new, msg in (
        ('name = "light"', 'name = "Light!"', r"mass_cases\[1\]\.name' must be lower-case"),
        ('name = "light"', 'name = "default"', r"mass_cases\[1\]\.name' must be lower-case"),
        (
            "tank_contents_lbf = [2500.0, 2500.0, 0.0]",
            "tank_contents_lbf = [-1.0, 2500.0, 0.0]",
            "must be >= 0",
        ),
        ("weight_lbf = 15000.0", "weight_lbf = 0.0", r"payload\[0\]\.weight_lbf' must be positive"),
        (
            'machs = [0.6, 0.7, 0.78]\n\n[[mass_cases.payload]]\nname = "cabin"\nweight_lbf = 15000.0',
            'machs = [0.6, 0.7, 1.2]\n\n[[mass_cases.payload]]\nname = "cabin"\nweight_lbf = 15000.0',
            "must be subsonic",
        ),
    ):
        assert old in text, old
        p = tmp_path / "spec.toml"
        p.write_text(text.replace(old, new))
        with pytest.raises(SpecError, match=msg):
            load_spec(p)


def test_the_committed_mass_case_structures_are_the_generators(flex737_coarse):
    """The coarse build (same structure, coarse panels) of each mass case: its mass and stiffness
    equal the committed files' to round-off; the modes follow the fuel (lower wing bending with
    full wing tanks)."""
    from aeroelastic_jsbsim.model.modal import load_model

    res, _ = flex737_coarse
    by_name = {c.name: (ms, files) for c, _jsb, _st, ms, files in res.mass_cases}
    assert set(by_name) == {"heavy", "light"}
    for name in by_name:
        built = load_model(res.toml_path.parent / f"flex737_{name}_M060.npz")
        ref = load_model(FOLDER / f"flex737_{name}_M060.npz")
        np.testing.assert_allclose(built.mass, ref.mass, rtol=1e-7, atol=1e-9 * np.abs(ref.mass).max())
        np.testing.assert_allclose(
            built.stiffness, ref.stiffness, rtol=1e-7, atol=1e-9 * np.abs(ref.stiffness).max()
        )
    f_heavy, f_light = by_name["heavy"][0].frequency_hz[0], by_name["light"][0].frequency_hz[0]
    assert f_heavy < res.modes.frequency_hz[0] < f_light  # first wing bending: 20,400 / 20,000 / 5,000 lbf
