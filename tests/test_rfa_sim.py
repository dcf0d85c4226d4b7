"""RFA models in the simulation layer (maneuver/linearize --aero, freqresp --method) and the report."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_error as _one_line_error
from cli_helpers import run_cli as _run

ROOT = Path(__file__).resolve().parents[1]
AC = ROOT / "aircraft" / "flex737"


@pytest.fixture(scope="module")
def flap_file(tmp_path_factory):
    from aeroelastic_jsbsim.sources.examples import typical_section

    out = tmp_path_factory.mktemp("rfa_sim") / "flap.npz"
    typical_section(flap=True).save(out)
    return out


@pytest.mark.parametrize("method", ["roger", "minimum-state"])
def test_freqresp_method_rfa_against_the_direct_solution(flap_file, capsys, method):
    """`freqresp --method`: the RFA model's response to the flap against the modal equations with
    the full Theodorsen Q(k) (the direct solution, itself checked against the closed form in
    test_cli), within 5 % of the peak over the band around the two modes."""
    f = np.linspace(0.2, 3.0, 15)
    rc, out, _ = _run(
        [
            "freqresp",
            flap_file,
            "--density",
            "1.225",
            "--velocity",
            "15.7",
            "--input",
            "flap",
            "--outputs",
            "plunge",
            "pitch",
            "--frequencies-hz",
            *f,
            "--method",
            method,
            "--json",
        ],
        capsys,
    )
    assert rc == 0
    res = json.loads(out)
    assert res["method"] == method
    for o in res["outputs"].values():
        rom, direct = (np.array([complex(*z) for z in o[k]]) for k in ("rom", "direct"))
        assert np.max(np.abs(rom - direct)) < 0.05 * np.max(np.abs(direct))


def test_rom_at_rfa_takes_the_nearest_mach_and_keeps_the_trim(tmp_path):
    """flex737 in JSBSim with the Roger model: the RFA is built from the nearest tabulated Mach
    (Mach 0.65 is midway: the lower one), its lag states are dynamic states of the coupler, and
    without any input the trim is kept (the increments vanish at trim, docs/method.md §7)."""
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation

    sim = FlexibleSimulation(load_aircraft_dir(AC), output_dir=tmp_path, aero="roger", evaluate_every=1)
    try:
        sim.trim(20000.0, mach=0.65)
        assert "roger RFA" in sim.notes[0] and "Mach 0.6 (nearest" in sim.notes[0]
        assert abs(sim.model.mach - 0.6) < 1e-9
        lag = [s for s in sim.rom.state_names if s.startswith("lag")]
        assert len(lag) == 4 * 26
        assert set(lag) <= set(sim.coupler.elastic_names)
        sim.step()
        weight_lbf = sim.trim_point.mass_slug * 32.174
        wrench = sim.wrench  # the increment written in the first frame
        assert np.max(np.abs(wrench[:3])) < 1e-6 * weight_lbf
        nz0 = sim.station_nz.copy()
        for _ in range(120):
            sim.step()
        # JSBSim's own trim residual moves the rigid aircraft by 2.5e-5 g in this second; the
        # RFA's increments follow it (measured 1.1e-4 g, p-transform 2.5e-5 g), no divergence
        assert np.max(np.abs(sim.station_nz - nz0)) < 3e-4
        assert np.max(np.abs(sim.q)) < 3e-4  # elastic displacements (ft) stay near trim
    finally:
        sim.close()


def test_aero_options_bad_input_exit_2(flap_file, tmp_path, capsys):
    _one_line_error(*_run(["maneuver", AC, "--lags", "3", "--duration-s", "0.1"], capsys)[::2], "lags")
    _one_line_error(*_run(["linearize", AC, "--lags", "3"], capsys)[::2], "--lags applies to --aero")
    _one_line_error(
        *_run(
            [
                "freqresp",
                flap_file,
                "--density",
                "1.2",
                "--velocity",
                "15",
                "--input",
                "flap",
                "--frequencies-hz",
                "1",
                "--method",
                "roger",
                "--lags",
                "0",
            ],
            capsys,
        )[::2],
        "--lags must be a positive",
    )
    _one_line_error(
        *_run(["report", AC, "--density", "1.0", "-o", tmp_path / "r"], capsys)[::2],
        "--density/--velocity are for a lone model file",
    )
    _one_line_error(
        *_run(["report", flap_file, "-o", tmp_path / "r"], capsys)[::2], "needs --density and --velocity"
    )
    _one_line_error(
        *_run(["report", tmp_path / "nothing", "-o", tmp_path / "r"], capsys)[::2],
        "neither an aircraft folder nor a model file",
    )


def test_report_of_a_lone_model_file(flap_file, tmp_path, capsys):
    """`report MODEL`: report.md names every figure it draws; the p-transform roots equal the
    independent p-k roots, the RFAs' within 1 % / 0.01; the exact reference is converged."""
    pytest.importorskip("matplotlib")
    from aeroelastic_jsbsim.campaigns.report import compute

    out = tmp_path / "rep"
    rc, text, _ = _run(["report", flap_file, "--density", "1.225", "--velocity", "15.7", "-o", out], capsys)
    assert rc == 0 and "report.md" in text
    md = (out / "report.md").read_text()
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert len(pngs) == 4 and not list(out.glob("*.partial*"))  # no Fig. 5 without JSBSim
    for name in pngs:
        assert f"`{name}`" in md and (out / name).stat().st_size > 10_000
    for fig in ("Table 1", "Fig. 1", "Fig. 2", "Fig. 3", "Fig. 4"):
        assert f"## {fig}" in md
    rep = compute(model_path=flap_file, density=1.225, velocity=15.7)
    assert rep.roots["errors"]["ptransform"]["max_freq_error"] < 1e-6
    for m in ("roger", "minimum-state"):
        assert rep.roots["errors"][m]["max_freq_error"] < 0.01
        assert rep.roots["errors"][m]["max_zeta_error"] < 0.01
    for c in rep.linear["convergence"].values():
        assert c["dt_halved"] < 0.01 and c["record_doubled"] < 0.01


def test_case_keys_aero_and_lags():
    """Batch keys `aero` and `lags` (README "Batch files"): validated with the key named."""
    from aeroelastic_jsbsim.campaigns.maneuvers import case_from_values

    c = case_from_values({"aero": "minimum-state", "lags": 6}, str(AC))
    assert (c.aero, c.lags, c.mach_policy) == ("minimum-state", 6, "interpolate")
    assert case_from_values({}, str(AC)).aero == "ptransform"
    with pytest.raises(ValueError, match="aero: must be one of"):
        case_from_values({"aero": "theodorsen"}, str(AC))
    with pytest.raises(ValueError, match="lags: apply to aero roger or minimum-state"):
        case_from_values({"lags": 4}, str(AC))
    with pytest.raises(ValueError, match="lags: .*out of range"):
        case_from_values({"aero": "roger", "lags": 0}, str(AC))


def test_rfa_increments_keep_the_coupled_short_period(tmp_path):
    """docs/method.md §13: with the rigid-driven part of the lags quasi-static, the RFA models'
    increments add to JSBSim's rigid-body dynamics what the p-transform's do (flex737, Mach 0.65,
    20,000 ft): the coupled short period within 0.003 Hz and 0.01 in damping ratio of the
    p-transform's (without the split, lag_split="none", Roger's was 0.025 Hz lower and 0.047
    more damped, minimum-state's 0.002 Hz higher and 0.006 less damped)."""
    from aeroelastic_jsbsim.campaigns.report import coupled_short_period
    from aeroelastic_jsbsim.method.roots import damping_ratio

    sp = coupled_short_period(AC, 0.65, 20000.0, output_dir=tmp_path)
    pt = sp["ptransform"]
    assert abs(pt - sp["JSBSim alone"]) < 0.05 * abs(pt)  # the p-transform's increments are small
    for m in ("roger", "minimum-state"):
        assert abs(sp[m].imag - pt.imag) / (2 * np.pi) < 0.003, (m, sp)
        assert abs(damping_ratio(sp[m]) - damping_ratio(pt)) < 0.01, (m, sp)
