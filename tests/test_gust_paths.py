"""Every gust source through the gust zones' force path (docs/method.md §11).

- The command line's JSBSim-style cosine gust options alone (``--gust-fps``,
  ``--gust-length-ft``, ``--loads``) give the fed 1-cosine field: JSBSim's wind at its
  aerodynamic reference point is the 1-cosine gust of the options (formula written here), the
  short gust's wing-tip acceleration and wing-root bending follow the exact frequency-domain
  solution, and the bending ratio check (peak bending increment / 1 g bending against the
  peak Delta n_z at the CG) holds at H = 50 and 350 ft.
- ``--turbulence N``: von Karman turbulence of the MIL-F-8785C Fig. 7 intensity (the table's
  values interpolated by hand here), its record's periodogram line by line against the von
  Karman PSD from 0.05 to 20 Hz, and the flexible CG n_z variance above 1.5 x the highest
  mode under 2 % (JSBSim's Milspec turbulence put about half of it there).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns.gust_loads import psd_welch
from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, case_gust_fields, run_maneuver
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.gusts.fields import GustInputError, GustSpec, severity_sigma_fps, von_karman_psd
from aeroelastic_jsbsim.gusts.response import GustCase, exact_gust_response

AC = Path(__file__).resolve().parent.parent / "aircraft" / "flex737"
ROOT = "wing_root_right_bending_lbft"


def _read(path):
    with open(path) as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
    cols = rows[0]
    return {c: np.array([float(r[j]) for r in rows[1:]]) for j, c in enumerate(cols)}


@pytest.mark.parametrize("h_ft", [50.0, 350.0])
def test_cli_cosine_gust_options_alone_go_through_the_zones(h_ft, tmp_path, capsys):
    from aeroelastic_jsbsim.cli import main

    out = tmp_path / "g.csv"
    amp, start = 20.0, 1.0
    # --duration-s 2.4: the default elevator doublet (from 2.5 s) does not start
    argv = ["maneuver", str(AC), "--altitude-ft", "20000", "--mach", "0.6", "--gust-fps", str(amp)]
    argv += ["--gust-length-ft", str(h_ft), "--loads", "--duration-s", "2.4", "-o", str(out)]
    assert main(argv) == 0
    assert "gust by the force path" in capsys.readouterr().out
    d = _read(out)
    t, u = d["time_s"], d["vtrue_fps"][0]
    # JSBSim's rigid aircraft meets the field at its aerodynamic reference point, x_rp aft of
    # the nose (the gust reference point): w = (A/2)(1 - cos(pi s / H)), s = U (t - start) - x_rp
    sim = FlexibleSimulation(load_aircraft_dir(AC), output_dir=str(tmp_path))
    try:
        x_rp = sim.link.get("metrics/aero-rp-x-in") / units.IN_PER_FT
    finally:
        sim.close()
    s = u * (t - start) - x_rp
    want = np.where((s >= 0) & (s <= 2 * h_ft), 0.5 * amp * (1 - np.cos(np.pi * s / h_ft)), 0.0)
    assert np.abs(d["gust_up_fps"] - want).max() < 1e-6 * amp
    inc = {c: d[c] - d[c][0] for c in ("nz_cg_g", "az_right_wing_tip_ft_s2", ROOT)}
    ratio = inc[ROOT].max() / d[ROOT][0]
    print(f"H {h_ft:g}: bending ratio {ratio:.4f}, peak Delta n_z {inc['nz_cg_g'].max():.4f}")
    assert ratio == pytest.approx(inc["nz_cg_g"].max(), rel=0.15)
    if h_ft == 50.0:  # the short gust's elastic response against the exact linear solution
        rho = units.ISA_RHO0_SLUGFT3 * units.isa_density_ratio(20000.0)
        from aeroelastic_jsbsim.model.modal import load_model

        m = load_model(AC / "flex737_M060.npz")
        e = exact_gust_response(m, rho, u, GustCase(h_ft, amp, 2.4, 1 / 120, start))
        for col, name in (("az_right_wing_tip_ft_s2", "right_wing_tip_acc_Z"), (ROOT, ROOT)):
            loop, exact = np.abs(inc[col]).max(), np.abs(e.output(name)).max()
            print(f"  {col}: loop {loop:.5g}, exact {exact:.5g} ({loop / exact - 1:+.1%})")
            assert loop == pytest.approx(exact, rel=0.06)


def test_severity_sigma_is_mil_f_8785c_figure_7():
    # Fig. 7's curves at 15,000 and 25,000 ft, linear between (hand interpolation)
    assert severity_sigma_fps(4, 20000.0) == pytest.approx(0.5 * (8.0 + 6.6))
    assert severity_sigma_fps(6, 30000.0) == pytest.approx(0.5 * (20.0 + 16.0))
    assert severity_sigma_fps(3, 50000.0) == 0.0
    with pytest.raises(GustInputError, match="altitude_ft"):
        severity_sigma_fps(4, 1000.0)
    with pytest.raises(GustInputError, match="severity"):
        severity_sigma_fps(8, 20000.0)


def test_severity_turbulence_record_has_the_von_karman_psd(tmp_path):
    case = ManeuverCase(
        str(AC),
        altitude_ft=20000.0,
        mach=0.6,
        inputs=[],
        gust=GustSpec(turbulence_severity=4),
        duration_s=60.0,
    )
    sim = FlexibleSimulation(load_aircraft_dir(AC), output_dir=str(tmp_path))
    try:
        sim.trim(20000.0, mach=0.6)
        fields, notes = case_gust_fields(case, sim)
        u = sim.trim_point.vtrue_fps
    finally:
        sim.close()
    assert list(fields) == ["w"] and "MIL-F-8785C" in notes[0]
    rec = fields["w"]
    n = rec.x_ft.size
    dx = rec.x_ft[1] - rec.x_ft[0]
    # the periodic record's own lines: one-sided PSD per Hz at f = nu U
    spec = np.fft.rfft(rec.velocity) / n
    f = np.fft.rfftfreq(n, dx / u)
    psd = 2.0 * np.abs(spec) ** 2 * (n * dx / u)
    band = (f >= 0.05) & (f <= 20.0)
    ratio = psd[band] / von_karman_psd(f[band], 7.3, u, 2500.0)
    print(f"record PSD / von Karman (sigma 7.3 ft/s), 0.05-20 Hz: {ratio.min():.4f} to {ratio.max():.4f}")
    assert np.abs(ratio - 1.0).max() < 0.05


def test_severity_turbulence_leaves_the_cg_nz_below_the_modes(tmp_path):
    cfg = load_aircraft_dir(AC)
    cut = 1.5 * float(max(cfg.raw["modes"]["elastic_frequency_hz"]))
    case = ManeuverCase(
        str(AC),
        altitude_ft=20000.0,
        mach=0.6,
        inputs=[],
        gust=GustSpec(turbulence_severity=4, seed=7),
        duration_s=62.0,
    )
    res = run_maneuver(case)
    t = res.column("time_s")
    keep = t >= 2.0
    gust = res.column("gust_up_fps")[keep]
    assert gust.std() == pytest.approx(7.3, rel=0.15)  # one 60 s realisation of sigma 7.3 ft/s
    f, g = psd_welch(res.column("nz_cg_g")[keep], float(np.median(np.diff(t))), segment_s=20.0)
    frac = g[f > cut].sum() / g.sum()
    print(f"CG n_z variance above {cut:.2f} Hz: {100 * frac:.3f} %")
    assert frac < 0.02


def _gust_script(path: Path, h_ft: float, amp: float, t_gust: float, vt_fps: float = 750.0) -> None:
    """A JSBSim script on the stock 737 cruise (30,000 ft, 750 ft/s): engines, trim, and a
    vertical 1-cosine gust commanded mid-run through JSBSim's own cosine-gust properties."""
    h_s = h_ft / vt_fps
    path.write_text(
        f"""<?xml version="1.0"?>
<runscript name="737 cruise with a 1-cosine gust at {t_gust} s">
  <use aircraft="737" initialize="cruise_init"/>
  <run start="0" end="{t_gust + 3.0}" dt="0.008333333333333333">
    <event name="engines"><condition> simulation/sim-time-sec le 0.1 </condition>
      <set name="propulsion/engine[0]/set-running" value="1"/>
      <set name="propulsion/engine[1]/set-running" value="1"/></event>
    <event name="trim"><condition> simulation/sim-time-sec gt 0.1 </condition>
      <set name="simulation/do_simple_trim" value="1"/></event>
    <event name="gust"><condition> simulation/sim-time-sec ge {t_gust} </condition>
      <set name="atmosphere/cosine-gust/startup-duration-sec" value="{h_s}"/>
      <set name="atmosphere/cosine-gust/steady-duration-sec" value="0"/>
      <set name="atmosphere/cosine-gust/end-duration-sec" value="{h_s}"/>
      <set name="atmosphere/cosine-gust/magnitude-ft_sec" value="{amp}"/>
      <set name="atmosphere/cosine-gust/frame" value="3"/>
      <set name="atmosphere/cosine-gust/X-velocity-ft_sec" value="0"/>
      <set name="atmosphere/cosine-gust/Y-velocity-ft_sec" value="0"/>
      <set name="atmosphere/cosine-gust/Z-velocity-ft_sec" value="-1"/>
      <set name="atmosphere/cosine-gust/start" value="1"/></event>
  </run>
</runscript>
"""
    )


@pytest.mark.parametrize("h_ft", [50.0, 350.0])
def test_script_commanded_cosine_gust_equals_the_same_gust_on_the_command_line(h_ft, tmp_path):
    """A cosine gust the script commands during ``run`` (not known in advance) reaches the zones
    from the history seen at the reference point: its peak increments from trim equal those of
    the same gust given as options at the same flight condition (within 5 %)."""
    from aeroelastic_jsbsim.cli import main

    amp, t_gust = 20.0, 4.0
    script = tmp_path / "gust.xml"
    _gust_script(script, h_ft, amp, t_gust)
    out = tmp_path / "script.csv"
    argv = [
        "run",
        str(script),
        "--aircraft-dir",
        str(AC),
        "-o",
        str(out),
        "--jsbsim-output-dir",
        str(tmp_path),
    ]
    assert main(argv) == 0
    d = _read(out)
    i0 = int(np.searchsorted(d["time_s"], t_gust - 0.05))
    assert d["coupled"][i0] == 1.0
    u, alt = d["vtrue_fps"][i0], d["altitude_ft"][i0]
    mach = u / float(np.sqrt(1.4 * 1716.49 * (518.67 - 0.00356616 * alt)))  # ISA troposphere
    cli = run_maneuver(
        ManeuverCase(
            str(AC),
            altitude_ft=alt,
            mach=mach,
            inputs=[],
            duration_s=3.5,
            # the script's gust lasts 2 H / 750 s
            gust=GustSpec(amplitude_fps=amp, gradient_ft=h_ft * u / 750.0, start_s=0.5),
            output_dir=str(tmp_path),
        )
    )
    for col in ("nz_cg_g", "nz_pilot_g", "az_right_wing_tip_ft_s2"):
        ys, yc = d[col][i0:], cli.column(col)
        ps, pc = np.abs(ys - ys[0]).max(), np.abs(yc - yc[0]).max()
        print(f"H {h_ft:g} {col}: script {ps:.5g}, command line {pc:.5g} ({ps / pc - 1:+.1%})")
        assert ps == pytest.approx(pc, rel=0.05)
