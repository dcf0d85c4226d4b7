"""CS-25 gust loads (gust_loads.py): the [certification] table, U_ds in TAS, the peak table,
the ISA density, and the gust-loads command on a two-case sweep."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import AircraftConfigError, load_aircraft_dir
from aeroelastic_jsbsim.campaigns.batch import CaseResult
from aeroelastic_jsbsim.campaigns.gust_loads import (
    certification_from_config,
    design_gust_tas_fps,
    gust_cases,
    peak_table,
)
from aeroelastic_jsbsim.cli import main

AC = Path(__file__).resolve().parent.parent / "aircraft" / "flex737"


def test_isa_density_ratio_against_the_standard_atmosphere_table():
    # ISA table (U.S. Standard Atmosphere 1976): sigma at 10,000, 20,000, 40,000 ft
    for h, sigma in ((10000.0, 0.73859), (20000.0, 0.53281), (40000.0, 0.24617)):
        assert units.isa_density_ratio(h) == pytest.approx(sigma, rel=2e-4)
    with pytest.raises(ValueError, match="altitude_ft"):
        units.isa_density_ratio(70000.0)


def test_flex737_design_gust_velocities():
    w = certification_from_config(load_aircraft_dir(AC))
    # hand check: R1 = 146300/174200, R2 = 138300/174200, Z_mo = 41000 ft
    r1, r2 = 146300 / 174200, 138300 / 174200
    fg0 = 0.5 * (1 - 41000 / 250000 + math.sqrt(r2 * math.tan(math.pi * r1 / 4)))
    assert w.alleviation(0.0) == pytest.approx(fg0, rel=1e-12)
    assert design_gust_tas_fps(w, 350.0, 0.0) == pytest.approx(56.0 * fg0, rel=1e-12)
    fg20 = fg0 + (1 - fg0) * 20000 / 41000
    uref20 = 44.0 - (44.0 - 20.86) * 5000 / 45000
    eas = uref20 * fg20 * (30 / 350) ** (1 / 6)
    assert design_gust_tas_fps(w, 30.0, 20000.0) == pytest.approx(eas / math.sqrt(0.53281), rel=2e-4)


def test_certification_table_errors(tmp_path):
    d = tmp_path / "ac"
    shutil.copytree(AC, d, ignore=shutil.ignore_patterns("*.npz", "cases"))
    for f in AC.glob("*.npz"):
        (d / f.name).symlink_to(f)
    toml = d / "flex737.toml"
    text = toml.read_text()
    toml.write_text(text.replace("mzfw_lb = 138300.0", "mzfw_lb = 190000.0"))
    with pytest.raises(AircraftConfigError, match=r"\[certification\]: mzfw_lb .* exceeds mtow_lb"):
        certification_from_config(load_aircraft_dir(d))
    start = text.index("[certification]")
    toml.write_text(text[:start] + text[text.index("[[models]]") :])
    with pytest.raises(AircraftConfigError, match="no \\[certification\\] table"):
        certification_from_config(load_aircraft_dir(d))


def test_peak_table_picks_the_larger_sense_and_the_critical_gradient(tmp_path):
    cases = gust_cases(load_aircraft_dir(AC), tmp_path, gradients_ft=(30.0, 100.0, 350.0))
    assert [n for n, _ in cases] == ["H030_up", "H030_down", "H100_up", "H100_down", "H350_up", "H350_down"]
    assert cases[1][1].gust.amplitude_fps == -cases[0][1].gust.amplitude_fps < 0
    peaks = {
        "H030_up": (0.2, -0.1),
        "H030_down": (0.1, -0.25),
        "H100_up": (0.5, -0.2),
        "H100_down": (0.2, -0.45),
        "H350_up": (0.3, -0.1),
        "H350_down": (0.1, -0.35),
    }
    res = [
        CaseResult(
            n,
            "ok",
            peaks={
                "nz_cg_g_max": a,
                "nz_cg_g_min": b,
                "my_increment_lbft_max": 1e3 * (i + 1),
                "my_increment_lbft_min": 0.0,
            },
        )
        for i, (n, (a, b)) in enumerate(peaks.items())
    ]
    table = peak_table(res, cases)
    assert table.outputs == ("nz_cg_g", "my_increment_lbft")
    assert np.allclose(table.peaks[:, 0], [0.25, 0.5, 0.35])
    crit = table.critical()
    assert crit["nz_cg_g"] == (100.0, 0.5, "H100_up")
    assert crit["my_increment_lbft"][0] == 350.0
    zero = peak_table([CaseResult(n, "ok", peaks={"fz_increment_lbf_max": 0.0}) for n, _ in cases], cases)
    assert math.isnan(zero.critical()["fz_increment_lbf"][0])
    with pytest.raises(RuntimeError, match="H030_up"):
        peak_table([CaseResult("H030_up", "failed")] + res[1:], cases)
    with pytest.raises(ValueError, match="between 30 and 350"):
        gust_cases(load_aircraft_dir(AC), tmp_path, gradients_ft=(20.0,))


def test_gust_loads_command_two_cases(tmp_path, capsys):
    out = tmp_path / "gl"
    rc = main(["gust-loads", str(AC), "--gradients-ft", "350", "--jobs", "1", "-o", str(out)])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert (out / "H350_up.csv").is_file() and (out / "H350_down.csv").is_file()
    rows = (out / "peaks.csv").read_text().splitlines()
    assert rows[0].startswith("gradient_ft,dnz_cg_g,dnz_pilot_g") and rows[-1].startswith("critical_H_ft,350")
    assert "U_ds (ft/s TAS): H 350: 51.2" in text
    dnz = float(rows[1].split(",")[1])
    assert 0.3 < dnz < 2.0  # a 51 ft/s gust at 622 ft/s: of the order of the Pratt-Walker estimate
    # the wing-root bending is tabulated (section loads in the loop); a long gust: its peak
    # increment over the 1 g bending (the case CSV's first row) is the CG's peak Delta n_z
    # within 15 % (the physical check)
    head = rows[0].split(",")
    d_bend = float(rows[1].split(",")[head.index("dwing_root_right_bending_lbft")])
    case = (out / "H350_up.csv").read_text().splitlines()
    bend_1g = float(case[1].split(",")[case[0].split(",").index("wing_root_right_bending_lbft")])
    assert d_bend / bend_1g == pytest.approx(dnz, rel=0.15)


def test_gust_loads_bad_input_one_line(tmp_path, capsys):
    rc = main(["gust-loads", str(AC), "--gradients-ft", "20,40", "-o", str(tmp_path / "x")])
    err = capsys.readouterr().err
    assert rc == 2 and "--gradients-ft 20,40: 20 is outside 30-350 ft" in err and err.count("\n") == 1
    rc = main(["gust-loads", str(AC), "--gradients-ft", "a,b"])
    assert rc == 2 and "--gradients-ft" in capsys.readouterr().err


def test_maneuver_von_karman_option(tmp_path, capsys):
    csv = tmp_path / "t.csv"
    rc = main(
        [
            "maneuver",
            str(AC),
            "--von-karman-sigma-fps",
            "3",
            "--seed",
            "5",
            "--duration-s",
            "3",
            "--mach",
            "0.6",
            "--input",
            "elevator-step:amplitude_deg=0",
            "-o",
            str(csv),
        ]
    )
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "nz_cg_g: sigma" in out and "A-bar" in out
    head = csv.read_text().splitlines()[0].split(",")
    assert head[-2:] == ["gust_up_fps", "gust_east_fps"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert 0.5 < data[:, -2].std() < 6.0 and np.abs(data[:, -1]).max() < 1e-9
    rc = main(["maneuver", str(AC), "--von-karman-sigma-fps", "3", "--turbulence", "4", "-o", str(csv)])
    err = capsys.readouterr().err
    assert rc == 2 and "give one" in err
    assert err.count("\n") == 1


def test_reference_gust_velocity_interpolated_between_vc_and_vd():
    """CS-25.341(a)(5): U_ref 56 ft/s EAS at sea level, 44 at 15,000 ft, 20.86 at 60,000 ft at
    V_C; half at V_D; linear in the speed between ((a)(5)(iii))."""
    from aeroelastic_jsbsim.campaigns.gust_loads import CertificationWeights, reference_velocity_factor
    from aeroelastic_jsbsim.errors import InputError

    w = CertificationWeights(
        174200.0, 146300.0, 138300.0, 41000.0, vc_keas=340, mc=0.82, vd_keas=400, md=0.89
    )

    def u_ref(h, **speed):  # U_ref (ft/s EAS) back from U_ds (TAS) at H = 350 ft
        tas = design_gust_tas_fps(w, 350.0, h, **speed)
        return tas * math.sqrt(units.isa_density_ratio(h)) / w.alleviation(h)

    # sea level and 15,000 ft: V_C = 340 kt, V_D = 400 kt EAS (the Mach limits are higher there)
    assert u_ref(0.0, kcas=250.0) == pytest.approx(56.0, rel=1e-12)
    assert u_ref(0.0, kcas=340.0) == pytest.approx(56.0, rel=1e-12)
    assert u_ref(0.0, kcas=370.0) == pytest.approx(42.0, rel=1e-12)
    assert u_ref(0.0, kcas=400.0) == pytest.approx(28.0, rel=1e-12)
    assert u_ref(15000.0, kcas=340.0) == pytest.approx(44.0, rel=1e-12)
    assert u_ref(15000.0, kcas=400.0) == pytest.approx(22.0, rel=1e-12)
    # 60,000 ft: M_C and M_D limit (EAS proportional to Mach at one altitude)
    assert u_ref(60000.0, mach=0.82) == pytest.approx(20.86, rel=1e-9)
    assert u_ref(60000.0, mach=0.855) == pytest.approx(0.75 * 20.86, rel=1e-9)
    assert u_ref(60000.0, mach=0.89) == pytest.approx(10.43, rel=1e-9)
    # the V_D set and the V_C set without a speed are as before
    assert u_ref(0.0, at_vd=True) == pytest.approx(28.0, rel=1e-12)
    assert u_ref(0.0) == pytest.approx(56.0, rel=1e-12)
    with pytest.raises(InputError, match="above V_D"):
        reference_velocity_factor(w, 0.0, kcas=410.0)
    no_vd = CertificationWeights(174200.0, 146300.0, 138300.0, 41000.0, vc_keas=340, mc=0.82)
    with pytest.raises(AircraftConfigError, match="vd_keas and md"):
        reference_velocity_factor(no_vd, 0.0, kcas=370.0)
    assert reference_velocity_factor(no_vd, 0.0, kcas=300.0) == 1.0


def test_gust_cases_between_vc_and_vd_get_the_interpolated_gust():
    cfg = load_aircraft_dir(AC)
    w = certification_from_config(cfg)
    # 10,000 ft, Mach 0.65 (ISA table: a = 1077.4 ft/s, sigma = 0.73859): 356.6 kt EAS, between
    # V_C = 340 and V_D = 400 kt
    (name, case), _ = gust_cases(cfg, "/unused", 10000.0, 0.65, gradients_ft=(100.0,))
    eas = 0.65 * 1077.4 * math.sqrt(0.73859) / 1.68781
    f = 1 - 0.5 * (eas - 340.0) / 60.0
    assert case.gust.amplitude_fps == pytest.approx(f * design_gust_tas_fps(w, 100.0, 10000.0), rel=1e-3)
