"""JSBSim link and augmented aircraft: physical expectations on JSBSim 1.3.3's 737.

Measured figures are printed (``pytest -s``) as well as asserted.
"""

import xml.etree.ElementTree as ET

import jsbsim
import numpy as np
import pytest

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import (
    FORCE_NAME,
    MOMENT_NAME,
    augment_aircraft_tree,
    build_augmented_aircraft,
    script_aircraft_name,
)
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimLink, JSBSimLinkError, TrimError

DT = 1.0 / 120.0
ACC = (
    "accelerations/udot-ft_sec2",
    "accelerations/vdot-ft_sec2",
    "accelerations/wdot-ft_sec2",
    "accelerations/pdot-rad_sec2",
    "accelerations/qdot-rad_sec2",
    "accelerations/rdot-rad_sec2",
)
TRIM_KEYS = ("aero/alpha-rad", "fcs/elevator-pos-rad", "fcs/pitch-trim-cmd-norm", "fcs/throttle-cmd-norm[0]")


@pytest.fixture(scope="module")
def aug():
    a = build_augmented_aircraft("737")
    yield a
    a.cleanup()


def cruise(aug, kcas=280.0, altitude_ft=20000.0, bank_deg=0.0, mode="level", **kw):
    link = JSBSimLink(aug)
    link.set_initial_conditions(altitude_ft=altitude_ft, kcas=kcas, bank_deg=bank_deg, **kw)
    res = link.trim(mode)
    return link, res


# ---------------------------------------------------------------------------------------
# The augmented aircraft
# ---------------------------------------------------------------------------------------

SMALL_XML = """<fdm_config name="toy">
  <mass_balance><location name="CG" unit="FT"><x>1</x><y>0</y><z>-0.5</z></location></mass_balance>
  <external_reactions><force name="hook" frame="BODY"><direction><x>1</x><y>0</y><z>0</z></direction>
  </force></external_reactions>
  <external_reactions><force name="ignored" frame="BODY"/></external_reactions>
  <input port="5137"/>
  <output name="localhost" type="SOCKET" port="5138" rate="10"/>
  <output name="log.csv" type="CSV" rate="10"/>
</fdm_config>"""


def test_augment_tree_merges_and_strips():
    root = ET.fromstring(SMALL_XML)
    removed, notes = augment_aircraft_tree(root)
    assert root.find("input") is None
    assert [o.get("name") for o in root.findall("output")] == ["log.csv"]  # file output kept
    assert len(removed) == 2
    first = root.findall("external_reactions")[0]
    assert [e.get("name") for e in first] == ["hook", FORCE_NAME, MOMENT_NAME]
    assert root.findall("external_reactions")[1].find("force").get("name") == "ignored"
    force = first.find(f"force[@name='{FORCE_NAME}']")
    assert force.get("frame") == "BODY"
    assert first.find(f"moment[@name='{MOMENT_NAME}']").get("frame") == "BODY"
    loc = [float(force.findtext(f"location/{k}")) for k in "xyz"]
    assert loc == [12.0, 0.0, -6.0]  # the CG, converted from ft to inches
    assert any("ignores" in n for n in notes)
    with pytest.raises(JSBSimLinkError, match="already has"):
        augment_aircraft_tree(root)
    with pytest.raises(JSBSimLinkError, match="not a JSBSim aircraft"):
        augment_aircraft_tree(ET.fromstring("<runscript/>"))


def test_augmented_737_files(aug):
    tree = ET.parse(aug.xml_path)
    assert tree.getroot().get("name") == "737" and aug.xml_path.name == "737.xml"
    assert tree.getroot().find("input") is None
    assert len(aug.removed) == 2  # the stock 737's telnet (5137) and QTJSBSIM (5139) inputs
    # everything else of the stock folder is linked, not copied
    linked = (aug.aircraft_path / "737" / "cruise_init.xml").resolve()
    assert linked == aug.source_xml.parent / "cruise_init.xml"
    with pytest.raises(JSBSimLinkError, match="no JSBSim aircraft"):
        build_augmented_aircraft("no-such-plane")
    assert script_aircraft_name(aug.root_dir / "scripts" / "737_cruise.xml") == "737"


def test_external_reaction_properties_and_first_block_only(aug, tmp_path):
    # A second <external_reactions> block is ignored by JSBSim: append one and load.
    tree = ET.parse(aug.xml_path)
    extra = ET.SubElement(tree.getroot(), "external_reactions")
    ET.SubElement(extra, "force", name="second_block_force", frame="BODY")
    other = build_augmented_aircraft("737", scratch_dir=tmp_path)
    tree.write(other.xml_path)
    link = JSBSimLink(other)
    pm = link.fdm.get_property_manager()
    base = f"external_reactions/{FORCE_NAME}"
    for suffix in ("x", "y", "z", "magnitude", "location-x-in", "location-y-in", "location-z-in"):
        assert pm.hasNode(f"{base}/{suffix}"), suffix
    for suffix in ("l", "m", "n", "magnitude-lbsft"):
        assert pm.hasNode(f"external_reactions/{MOMENT_NAME}/{suffix}"), suffix
    assert not pm.hasNode("external_reactions/second_block_force/x")
    assert link.get(f"{base}/magnitude") == 1.0  # set by the link: components are lbf
    link.set_external_force_lbf((5000.0, -3000.0, 8000.0))
    link.set_external_moment_lbft((2e5, -3e5, 1e5))
    link.set_initial_conditions(altitude_ft=20000.0, kcas=280.0)
    link.step()
    assert link.get(f"{base}/x") == 5000.0  # not normalised
    assert [link.get(f"forces/fb{k}-external-lbs") for k in "xyz"] == [5000.0, -3000.0, 8000.0]
    # the force is at the CG (moved there at run_ic): the external moment is the moment alone
    np.testing.assert_allclose(
        [link.get(f"moments/{k}-external-lbsft") for k in "lmn"], [2e5, -3e5, 1e5], rtol=1e-12
    )
    with pytest.raises(JSBSimLinkError, match="unknown JSBSim property"):
        link.get("no/such-property")


# ---------------------------------------------------------------------------------------
# Trim, mass, instances
# ---------------------------------------------------------------------------------------


def test_trim_identical_to_stock_aircraft_and_mass(aug):
    link, res = cruise(aug)
    stock = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    stock.set_debug_level(0)
    stock.set_output_path(str(aug.aircraft_path))
    assert stock.load_model("737")
    stock["ic/h-sl-ft"], stock["ic/vc-kts"], stock["ic/gamma-deg"] = 20000.0, 280.0, 0.0
    stock["ic/phi-deg"], stock["ic/psi-true-deg"], stock["ic/beta-deg"] = 0.0, 0.0, 0.0
    stock.run_ic()
    stock.get_propulsion().init_running(-1)
    stock.do_trim(1)
    diffs = {k: link.get(k) - stock[k] for k in TRIM_KEYS}
    print(
        f"\ntrim alpha {np.degrees(res.alpha_rad):.6f} deg, elevator {res.elevator_rad:.6f} rad, "
        f"pitch trim {res.pitch_trim_norm:.6f}, throttle {res.throttle_norm[0]:.6f}; "
        f"augmented - stock: {diffs}"
    )
    assert all(d == 0.0 for d in diffs.values())
    assert res.alpha_rad == link.get("aero/alpha-rad") and res.kcas == pytest.approx(280.0, abs=1e-6)
    mp = link.mass_properties()
    assert mp.mass == pytest.approx(3325.7, abs=0.05)
    J = mp.inertia
    np.testing.assert_allclose(np.diag(J), [591572.3, 1539552.7, 1986235.4], atol=0.5)
    assert J[0, 2] == pytest.approx(19109.13, abs=0.05) == link.get("inertia/ixz-slugs_ft2")
    np.testing.assert_allclose(mp.cg, [610.813, 0.0, -35.065], atol=1e-3)
    # 60 s hands-off, stock against augmented with a zero reaction: bit-identical
    h0, th0, v0 = link.get("position/h-sl-ft"), link.get("attitude/theta-rad"), link.get("velocities/vc-kts")
    for _ in range(7200):
        link.step()
        stock.run()
    assert link.get("position/h-sl-ft") == stock["position/h-sl-ft"]
    dh, dth = link.get("position/h-sl-ft") - h0, np.degrees(link.get("attitude/theta-rad") - th0)
    dv = link.get("velocities/vc-kts") - v0
    print(f"60 s hands-off drift (fuel burning): {dh:+.2f} ft, {dth:+.4f} deg, {dv:+.3f} kt")
    assert abs(dh) < 100.0 and abs(dth) < 0.2 and abs(dv) < 2.0


def test_trim_modes_and_failure(aug):
    link, res = cruise(aug, bank_deg=30.0, mode="turn")
    assert np.degrees(res.phi_rad) == pytest.approx(30.0, abs=1e-6)
    # body-z load factor: 1/cos(phi) along the lift, less the alpha and thrust tilt (about 0.5 %)
    assert res.nz_g == pytest.approx(1.0 / np.cos(np.radians(30.0)), rel=1e-2)
    # coordinated turn: psi_dot = g tan(phi) / V
    assert link.get("velocities/psidot-rad_sec") == pytest.approx(
        units.G0_FTPS2 * np.tan(np.radians(30.0)) / res.vtrue_fps, rel=5e-3
    )
    link2, res2 = cruise(aug, mode="pullup", load_factor=1.5)
    assert res2.nz_g == pytest.approx(1.5, rel=1e-2)
    assert res2.q_rad_s == pytest.approx(units.G0_FTPS2 * 0.5 / res2.vtrue_fps, rel=2e-2)
    assert res2.alpha_rad > link.get("aero/alpha-rad") - 1.0  # sanity
    bad = JSBSimLink(aug)
    bad.set_initial_conditions(altitude_ft=40000.0, kcas=90.0)
    with pytest.raises(TrimError, match="trim .* failed"):
        bad.trim("level")
    with pytest.raises(InputError, match="unknown trim mode"):
        bad.trim("barrel-roll")
    with pytest.raises(InputError, match="exactly one"):
        bad.set_initial_conditions(altitude_ft=1000.0, mach=0.5, kcas=200.0)


# ---------------------------------------------------------------------------------------
# Injection: F/m and J^-1 M, signs, timing
# ---------------------------------------------------------------------------------------


def test_injection_changes_body_accelerations_by_f_over_m(aug):
    ref, _ = cruise(aug)
    inj, _ = cruise(aug)  # a second instance in the same process (sockets stripped)
    F = np.array([5000.0, -3000.0, 8000.0])
    M = np.array([2.0e5, -3.0e5, 1.0e5])
    inj.set_external_force_lbf(F)
    inj.set_external_moment_lbft(M)
    ref.step()
    inj.step()
    d = np.array([inj.get(k) - ref.get(k) for k in ACC])
    mp = ref.mass_properties()
    expect = np.r_[F / mp.mass, np.linalg.solve(mp.inertia, M)]
    rel = np.abs(d - expect) / np.abs(expect)
    print(f"\ninjection relative errors (udot vdot wdot pdot qdot rdot): {rel}")
    assert rel.max() < 1e-9
    assert np.all(np.sign(d) == np.sign(expect))  # +x force -> +udot etc.
    # same frame: the state itself has not moved yet (forces act from the next integration)
    assert inj.get("velocities/u-fps") == ref.get("velocities/u-fps")
    assert inj.get("aero/alphadot-rad_sec") == ref.get("aero/alphadot-rad_sec")
    # {u,v,w}idot are not body axes: their change is not F/m
    di = np.array(
        [inj.get(f"accelerations/{k}idot-ft_sec2") - ref.get(f"accelerations/{k}idot-ft_sec2") for k in "uvw"]
    )
    assert np.linalg.norm(di - F / mp.mass) > 0.1 * np.linalg.norm(F / mp.mass)
    ref.step()
    inj.step()
    # AB2 first step on translational rates: du = 1.5 dt F/m; rect Euler on rates: dp = dt J^-1 M
    du = inj.get("velocities/u-fps") - ref.get("velocities/u-fps")
    dp = inj.get("velocities/p-rad_sec") - ref.get("velocities/p-rad_sec")
    assert du == pytest.approx(1.5 * DT * F[0] / mp.mass, rel=1e-3)
    assert dp == pytest.approx(DT * expect[3], rel=1e-3)
    assert inj.get("aero/alphadot-rad_sec") != ref.get("aero/alphadot-rad_sec")  # one frame later


def test_bound_nodes_and_publish(aug):
    """Bound nodes read what fdm[name] reads; published properties are created on first use.
    (Their speed is measured by ``scripts/bench_coupling.py --properties``.)"""
    link, _ = cruise(aug)
    assert link.node("velocities/u-fps").get_double_value() == link.fdm["velocities/u-fps"]
    assert link.node("velocities/u-fps") is link.node("velocities/u-fps")  # cached
    link.publish("eta-1", 3.25)
    link.publish("pilot/nz", -1.5)
    assert link.fdm["aeroelastic/eta-1"] == 3.25 and link.fdm["aeroelastic/pilot/nz"] == -1.5
    # created after loading: readable, but unknown to outputs loaded before (see next test)
    assert "aeroelastic/eta-1" not in link.fdm.query_property_catalog("aeroelastic/")
    pub = link.publisher(["a", "b"])
    pub([1.0, 2.0])
    assert link.fdm["aeroelastic/b"] == 2.0


def test_declared_properties_reach_jsbsim_outputs(tmp_path):
    aug = build_augmented_aircraft("737", scratch_dir=tmp_path / "scratch", published_properties=["eta-1"])
    link = JSBSimLink(aug, output_dir=tmp_path)
    assert link.get("aeroelastic/eta-1") == 0.0  # declared by the aircraft file
    link.declare(["pilot/nz"])
    out = tmp_path / "out.xml"
    out.write_text(
        f'<output name="{tmp_path / "o.csv"}" type="CSV" rate="120">'
        "<property>aeroelastic/eta-1</property><property>aeroelastic/pilot/nz</property></output>"
    )
    assert link.fdm.set_output_directive(str(out))
    link.set_initial_conditions(altitude_ft=20000.0, kcas=280.0)
    for i in range(3):
        link.publish("eta-1", i + 1.0)
        link.publish("pilot/nz", -(i + 1.0))
        link.step()
    link.close()
    lines = (tmp_path / "o.csv").read_text().splitlines()
    assert lines[0].endswith("aeroelastic/eta-1,/fdm/jsbsim/aeroelastic/pilot/nz")
    assert [float(v) for v in lines[-1].split(",")[1:]] == [3.0, -3.0]


def test_script_runs_with_augmented_aircraft(aug, tmp_path):
    link = JSBSimLink(aug, load_model=False, output_dir=tmp_path)
    link.load_script(aug.root_dir / "scripts" / "737_cruise.xml")
    link.fdm.run_ic()
    assert link.fdm.get_property_manager().hasNode(f"external_reactions/{FORCE_NAME}/x")
    while link.sim_time_s < 6.0:
        assert link.step()
    assert link.get("velocities/vt-fps") == pytest.approx(750.0, abs=1.0)  # trimmed by the script at 5 s
    assert (tmp_path / "737_cruise_output.csv").exists()  # JSBSim outputs go to output_dir
