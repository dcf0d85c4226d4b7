"""The built-in test models: physics they must satisfy (docs/method.md §1, §2, §5)."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from aeroelastic_jsbsim.model.modal import RIGID_LABELS, ModalModel, load_model
from aeroelastic_jsbsim.sources.examples import (
    HODGES_PIERCE,
    HP_FLUTTER_FREQUENCY_RATIO,
    HP_FLUTTER_SPEED_INDEX,
    STATIONS,
    StripAircraftParams,
    _assemble,
    _rigid_shapes,
    strip_aircraft,
    strip_aircraft_layout,
    typical_section,
)
from aeroelastic_jsbsim.sources.theodorsen import sears_function

P = StripAircraftParams()


@pytest.fixture(scope="module")
def aircraft():
    return {s: strip_aircraft(s) for s in ("symmetric", "antisymmetric", "full")}


@pytest.fixture(scope="module")
def layout():
    return strip_aircraft_layout(P)


def _col(m, lab):
    return m.index_of(lab)


# ----------------------------------------------------------------------------- helpers
def _pk_march(model, speeds, rho):
    """Plain p-k (docs/method.md §2-§3) continued in speed; returns roots (nU, n_elastic)."""
    spl = CubicSpline(model.k, model.gaf, axis=0)
    b, n = model.ref_length, model.n_modes
    minv = np.linalg.inv(model.mass)
    guess = 1j * model.in_vacuo_frequencies()[model.elastic_indices]
    out = []
    for u in speeds:
        qbar = 0.5 * rho * u * u
        roots = []
        for p in guess:
            for _ in range(100):
                w = abs(p.imag)
                q = spl(w * b / u)
                a = np.block(
                    [
                        [
                            -minv @ (model.damping - qbar * q.imag / w),
                            -minv @ (model.stiffness - qbar * q.real),
                        ],
                        [np.eye(n), np.zeros((n, n))],
                    ]
                )
                lam = np.linalg.eigvals(a)
                lam = lam[lam.imag > 0]
                new = lam[np.argmin(np.abs(lam - p))]
                done = abs(new - p) < 1e-11 * abs(p)
                p = new
                if done:
                    break
            roots.append(p)
        guess = np.array(roots)
        out.append(guess)
    return np.array(out)


# ----------------------------------------------------------------------------- typical section
def test_typical_section_structure():
    s = HODGES_PIERCE
    m = typical_section()
    assert isinstance(m, ModalModel)
    assert m.mode_labels == ("plunge", "pitch")
    assert m.real_root_k == m.k[0] > 0 and m.k[-1] >= 3.0 and m.k.size >= 50
    # Hodges & Pierce's non-dimensional data
    mm = m.mass / (s.m * np.array([[1, s.b], [s.b, s.b**2]]))
    np.testing.assert_allclose(mm, [[1, 0.1], [0.1, 6 / 25]], rtol=1e-12)
    assert abs(s.m / (np.pi * s.rho * s.b**2) - 20) < 1e-12
    w = np.sqrt(np.diag(m.stiffness) / np.diag(m.mass))
    np.testing.assert_allclose(w / s.omega_theta, [0.4, 1.0], rtol=1e-12)
    assert s.speed_index(2.0 * s.b * s.omega_theta) == pytest.approx(2.0)


def test_typical_section_quasi_steady_limits():
    s = HODGES_PIERCE
    m = typical_section()
    q, k, b = m.gaf[0], m.k[0], m.ref_length
    # steady lift 2 pi per radian on chord 2b; plunge (h down) gives no steady force
    assert abs(-q[0, 1].real / (2 * b) - 2 * np.pi) < 0.01 * 2 * np.pi
    assert abs(q[1, 1].real / (-q[0, 1].real) - b * (s.a + 0.5)) < 1e-3
    assert np.all(np.abs(q[:, 0].real) < 1e-3 * np.abs(q[:, 1].real))
    # pitching while sinking at U theta (h down) changes no angle of attack
    resid = q[:, 1].real - b * q[:, 0].imag / k
    assert np.all(np.abs(resid) < 1e-3 * np.abs(q[:, 1].real))
    # an upward gust wg is a plunge-down rate wg
    # (real parts: Sears' own k ln k phase and the leading-edge phase reference exp(-i k) stay in Im)
    np.testing.assert_allclose(m.gust_gaf[0, :, 0].real, b * q[:, 0].imag / k, rtol=1e-3)


def test_typical_section_flutter_hodges_pierce():
    """Quick p-k on the tabulated (spline-interpolated) GAF: U_F/(b w_theta) = 2.184, w/w_theta = 0.649."""
    s = HODGES_PIERCE
    m = typical_section()
    v = np.arange(0.5, 2.4001, 0.02)
    roots = _pk_march(m, v * s.b * s.omega_theta, s.rho)
    sigma = roots.real.max(axis=1)
    i = int(np.argmax(sigma > 0))
    assert i > 0 and np.all(sigma[:i] < 0)
    vf = np.interp(0.0, sigma[i - 1 : i + 1], v[i - 1 : i + 1])
    j = np.argmax(roots[i].real)
    wf = np.interp(vf, v[i - 1 : i + 1], np.abs(roots[i - 1 : i + 1, j].imag)) / s.omega_theta
    assert abs(vf - HP_FLUTTER_SPEED_INDEX) < 2e-3
    assert abs(wf - HP_FLUTTER_FREQUENCY_RATIO) < 2e-3


def test_typical_section_flap():
    s = HODGES_PIERCE
    m = typical_section(flap=True)
    assert m.control_names == ("flap",)
    c, b = s.flap_c, s.b
    lift_slope = -m.control_gaf[0, 0, 0].real / (2 * b)
    assert abs(lift_slope - 2 * (np.sqrt(1 - c * c) + np.arccos(c))) < 0.01 * lift_slope
    mf = 0.02 * s.m
    s_beta = mf * (0.8 - 0.6) * b
    i_beta = mf * b**2 * (0.1**2 + 0.2**2)
    np.testing.assert_allclose(m.control_mass[:, 0], [s_beta, i_beta + b * (0.6 + 0.2) * s_beta], rtol=1e-12)
    # motion GAF unchanged by adding the flap
    np.testing.assert_allclose(m.gaf, typical_section().gaf, rtol=1e-12)


def test_typical_section_stations():
    s = HODGES_PIERCE
    m = typical_section()
    te = m.station_modes[m.station_names.index("trailing_edge")]
    np.testing.assert_allclose(te[2], [-1.0, -(1 - s.a) * s.b])  # Z up: plunge is down, nose up drops the TE
    np.testing.assert_allclose(te[:2], 0.0)
    ea = m.station_modes[m.station_names.index("elastic_axis")]
    np.testing.assert_allclose(ea[2], [-1.0, 0.0])


def test_save_load_roundtrip(tmp_path):
    m = typical_section(flap=True)
    m.save(tmp_path / "ts.npz")
    a = strip_aircraft("full", n_k=8)
    a.save(tmp_path / "ac.npz")
    for orig, back in ((m, load_model(tmp_path / "ts.npz")), (a, load_model(tmp_path / "ac.npz"))):
        for name in ("mass", "stiffness", "damping", "k", "gaf", "control_gaf", "control_mass", "gust_gaf"):
            np.testing.assert_array_equal(getattr(back, name), getattr(orig, name))
        np.testing.assert_array_equal(back.station_modes, orig.station_modes)
        for name in (
            "mode_labels",
            "control_names",
            "gust_names",
            "station_names",
            "real_root_k",
            "ref_length",
        ):
            assert getattr(back, name) == getattr(orig, name)


# ----------------------------------------------------------------------------- strip aircraft
@pytest.mark.parametrize(
    ("rigid_set", "rigid", "controls", "gusts"),
    [
        ("symmetric", ("f", "h", "theta"), ("elevator",), ("vertical",)),
        ("antisymmetric", ("phi", "g", "psi"), ("aileron", "rudder"), ("lateral",)),
        (
            "full",
            ("f", "g", "h", "phi", "theta", "psi"),
            ("elevator", "aileron", "rudder"),
            ("vertical", "lateral"),
        ),
    ],
)
def test_aircraft_structure(aircraft, rigid_set, rigid, controls, gusts):
    m = aircraft[rigid_set]
    nr = len(rigid)
    ne = 4 if rigid_set != "full" else 8
    assert m.mode_labels[:nr] == rigid
    assert len(m.mode_labels) == nr + ne
    assert not set(m.mode_labels[nr:]) & set(RIGID_LABELS)
    assert m.control_names == controls and m.gust_names == gusts
    assert m.station_names == STATIONS
    assert m.real_root_k == m.k[0] > 0 and m.mach == 0.0 and m.units == "SI"
    assert m.ref_length == pytest.approx(P.wing_chord / 2)
    # stiffness: zero on rigid rows/columns, elastic frequencies positive and increasing
    np.testing.assert_array_equal(m.stiffness[:nr], 0.0)
    w = m.in_vacuo_frequencies()[nr:]
    assert np.all(w > 2 * np.pi * 1.0) and np.all(np.diff(w) > 0)
    # elastic modes mass-orthogonal to the rigid ones (mean axes) and to each other
    scale = np.abs(m.mass).max()
    assert np.abs(m.mass[:nr, nr:]).max() < 1e-10 * scale
    off = m.mass[nr:, nr:] - np.diag(np.diag(m.mass[nr:, nr:]))
    assert np.abs(off).max() < 1e-10 * scale
    np.testing.assert_allclose(np.diag(m.damping)[nr:], 2 * 0.02 * w * np.diag(m.mass)[nr:], rtol=1e-8)


def test_aircraft_rigid_mass_properties(aircraft, layout):
    total = (
        sum(P.fus_mass)
        + 2 * len(P.wing_node_y) * P.wing_node_mass
        + 2 * P.engine_mass
        + 2 * len(P.aileron_nodes) * P.aileron_mass
        + 2 * len(P.htail_strip_y) * P.htail_strip_mass
        + len(P.fin_strip_z) * P.fin_strip_mass
    )
    m = aircraft["full"]
    rb = m.mass[:6, :6]
    np.testing.assert_allclose(np.diag(rb)[:3], total, rtol=1e-12)
    j = layout.inertia_about_cg()
    order = [3, 4, 5]  # phi, theta, psi about X, Y, Z
    np.testing.assert_allclose(rb[np.ix_(order, order)], j, rtol=1e-10, atol=1e-8 * j.max())
    assert np.abs(rb[:3, 3:]).max() < 1e-9 * total  # reference point is the CG
    assert abs(j[0, 2]) > 0  # the fin above the CG couples roll and yaw
    # pitch inertia against a direct point-mass sum (no FE matrix)
    iyy = sum(
        mp.mass * ((layout.position(mp.node, mp.offset)[[0, 2]]) ** 2).sum() + mp.inertia[1, 1]
        for mp in layout.masses
    )
    assert rb[4, 4] == pytest.approx(iyy, rel=1e-12)


def test_aircraft_beam_rigid_null_space(layout):
    kk, mm = _assemble(layout)
    rig = _rigid_shapes(layout, RIGID_LABELS)
    assert np.abs(kk @ rig).max() < 1e-9 * np.abs(kk).max()


def test_aircraft_symmetry_decoupling(aircraft):
    full = aircraft["full"]
    sym = [i for i, s in enumerate(full.mode_labels) if s in ("f", "h", "theta") or s.startswith("sym")]
    anti = [i for i, s in enumerate(full.mode_labels) if s in ("phi", "g", "psi") or s.startswith("anti")]
    for arr in (full.mass, full.gaf[5], full.gaf[40]):
        assert np.abs(arr[np.ix_(sym, anti)]).max() < 1e-9 * np.abs(arr).max()
    # the symmetric sub-model is the symmetric block of the full one
    s = aircraft["symmetric"]
    idx = [full.mode_labels.index(lab) for lab in s.mode_labels]
    np.testing.assert_allclose(full.gaf[:, idx][:, :, idx], s.gaf, rtol=1e-9, atol=1e-9 * np.abs(s.gaf).max())
    np.testing.assert_allclose(full.mass[np.ix_(idx, idx)], s.mass, rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("rigid_set", ["symmetric", "antisymmetric", "full"])
def test_aircraft_kinematic_identities(aircraft, rigid_set):
    """docs/method.md §5: as k -> 0 translations give no force, h_dot = w + U theta, g_dot = v - U psi."""
    m = aircraft[rigid_set]
    q, k, b = m.gaf[0], m.k[0], m.ref_length
    f = _col(m, "f")
    if f is not None:
        np.testing.assert_array_equal(m.gaf[:, :, f], 0.0)
        np.testing.assert_array_equal(m.gaf[:, f, :], 0.0)
    pairs = []
    if _col(m, "h") is not None:
        pairs.append((_col(m, "theta"), _col(m, "h"), +1.0))
    if _col(m, "g") is not None:
        pairs.append((_col(m, "psi"), _col(m, "g"), -1.0))
    for rot, tr, sign in pairs:
        scale = np.abs(q[:, rot].real).max()
        assert scale > 1.0
        assert np.abs(q[:, tr].real).max() < 1e-4 * scale
        resid = q[:, rot].real + sign * b * q[:, tr].imag / k
        assert np.abs(resid).max() < 1e-4 * scale
        # the wrong kinematic sign would leave twice the force
        assert np.abs(q[:, rot].real - sign * b * q[:, tr].imag / k).max() > 1.0 * scale
    if _col(m, "phi") is not None:
        ph = _col(m, "phi")
        assert np.abs(q[:, ph].real).max() < 1e-4 * np.abs(q[:, ph].imag / k).max()


def test_aircraft_lift_slope_and_static_stability(aircraft, layout):
    m = aircraft["symmetric"]
    q = m.gaf[0].real
    h, th = _col(m, "h"), _col(m, "theta")
    s_wing = 2 * (P.wing_semispan - P.wing_strip_root_y) * P.wing_chord
    s_tail = 2 * len(P.htail_strip_y) * P.htail_strip_width * P.htail_chord
    assert q[h, th] == pytest.approx(2 * np.pi * (s_wing + s_tail), rel=5e-3)
    # neutral point: area-weighted quarter chords (no downwash in strip theory)
    x_qc = (s_wing * (P.wing_le_x + P.wing_chord / 4) + s_tail * (P.htail_le_x + P.htail_chord / 4)) / (
        s_wing + s_tail
    )
    x_np = -q[th, th] / q[h, th]
    assert x_np == pytest.approx(x_qc - layout.cg[0], abs=2e-3)
    assert q[th, th] < 0 and x_np > 0.1 * P.wing_chord  # CG ahead of the neutral point: stable


def test_aircraft_lateral_derivatives(aircraft, layout):
    m = aircraft["antisymmetric"]
    q, k, b = m.gaf[0], m.k[0], m.ref_length
    g, ps, ph = _col(m, "g"), _col(m, "psi"), _col(m, "phi")
    s_fin = len(P.fin_strip_z) * P.fin_strip_width * P.fin_chord
    x_fin = P.fin_le_x + P.fin_chord / 4 - layout.cg[0]
    # psi > 0 (nose to port) puts the fin at -psi incidence: side force to port, restoring yaw moment
    assert q[g, ps].real == pytest.approx(-2 * np.pi * s_fin, rel=5e-3)
    assert q[ps, ps].real == pytest.approx(-2 * np.pi * s_fin * x_fin, rel=5e-3)
    # roll damping: strip theory -(b/k) Im Q_phi,phi -> 2 pi sum S_s d_s^2
    edges = np.r_[
        P.wing_strip_root_y, 0.5 * (np.array(P.wing_node_y[:-1]) + P.wing_node_y[1:]), P.wing_semispan
    ]
    d2 = 2 * P.wing_chord * np.sum(np.diff(edges) * np.array(P.wing_node_y) ** 2)
    d2 += 2 * P.htail_chord * P.htail_strip_width * np.sum(np.array(P.htail_strip_y) ** 2)
    d2 += P.fin_chord * P.fin_strip_width * np.sum((np.array(P.fin_strip_z) - layout.cg[2]) ** 2)
    assert q[ph, ph].imag < 0
    assert -b * q[ph, ph].imag / k == pytest.approx(2 * np.pi * d2, rel=5e-3)


def test_aircraft_controls(aircraft, layout):
    c = P.aileron_c
    sym, anti = aircraft["symmetric"], aircraft["antisymmetric"]
    qe = sym.control_gaf[0, :, 0].real
    s_tail = 2 * len(P.htail_strip_y) * P.htail_strip_width * P.htail_chord
    x_tail = P.htail_le_x + P.htail_chord / 4 - layout.cg[0]
    assert qe[_col(sym, "h")] == pytest.approx(2 * np.pi * s_tail, rel=5e-3)  # TE down: tail lift up
    assert qe[_col(sym, "theta")] == pytest.approx(-2 * np.pi * s_tail * x_tail, rel=5e-3)  # nose down
    # aileron: right TE down, left up; roll moment from Theodorsen's steady flap lift 2 T10
    qa = anti.control_gaf[0, :, 0].real
    ys = np.array(P.wing_node_y)[list(P.aileron_nodes)]
    # both wings, 1 m strips
    moment = 2 * (np.sqrt(1 - c * c) + np.arccos(c)) * 2 * P.wing_chord * 1.0 * ys.sum()
    assert qa[_col(anti, "phi")] == pytest.approx(moment, rel=5e-3)  # right wing up = +phi
    assert abs(qa[_col(anti, "g")]) < 1e-9 * abs(moment)
    # rudder: TE to port pushes the fin to starboard, nose to port (+psi)
    qr = anti.control_gaf[0, :, 1].real
    s_fin = len(P.fin_strip_z) * P.fin_strip_width * P.fin_chord
    x_fin = P.fin_le_x + P.fin_chord / 4 - layout.cg[0]
    assert qr[_col(anti, "g")] == pytest.approx(2 * np.pi * s_fin, rel=5e-3)
    assert qr[_col(anti, "psi")] == pytest.approx(2 * np.pi * s_fin * x_fin, rel=5e-3)
    # inertial coupling: surface masses at 60 % chord of all-moving surfaces hinged at 25 %
    me = sym.control_mass[:, 0]
    n_t = 2 * len(P.htail_strip_y)
    assert me[_col(sym, "h")] == pytest.approx(-n_t * P.htail_strip_mass * 0.35 * P.htail_chord, rel=1e-10)
    assert me[_col(sym, "f")] == pytest.approx(0.0, abs=1e-9)
    mr = anti.control_mass[:, 1]
    assert mr[_col(anti, "g")] == pytest.approx(
        -len(P.fin_strip_z) * P.fin_strip_mass * 0.35 * P.fin_chord, rel=1e-10
    )
    ma = anti.control_mass[:, 0]
    arm = 0.5 * (1 - c) * P.wing_chord / 2  # flap mid-chord behind the hinge
    assert ma[_col(anti, "phi")] == pytest.approx(-2 * P.aileron_mass * arm * ys.sum(), rel=1e-10)


def test_aircraft_gusts(aircraft):
    for name, qcol, sign in (("symmetric", "theta", 1.0), ("antisymmetric", "psi", -1.0)):
        m = aircraft[name]
        # quasi-steady: a uniform gust angle is an incidence; phase and Sears -> 1 as k -> 0
        np.testing.assert_allclose(
            m.gust_gaf[0, :, 0].real,
            sign * m.gaf[0, :, _col(m, qcol)].real,
            atol=1e-3 * np.abs(m.gaf[0]).max(),
        )
    # penetration: the lift of a vertical gust lags by the travel time from the nose; its phase lies
    # between the wing's and the tail's (Sears phase plus exp(-i k (x_mid - x_nose)/b))
    m = aircraft["symmetric"]
    i = 35
    k, b = m.k[i], m.ref_length
    lag_w = np.angle(sears_function(k)) - k * (P.wing_le_x + P.wing_chord / 2 - P.fus_x[0]) / b
    kt = k * P.htail_chord / P.wing_chord
    lag_t = np.angle(sears_function(kt)) - k * (P.htail_le_x + P.htail_chord / 2 - P.fus_x[0]) / b
    assert lag_t < -1.0 and lag_t - lag_w < -0.5
    assert lag_t < np.angle(m.gust_gaf[i, _col(m, "h"), 0]) < lag_w


def test_aircraft_stations(aircraft, layout):
    m = aircraft["full"]
    sm = m.station_modes
    ix = {s: i for i, s in enumerate(m.station_names)}
    c = {lab: m.index_of(lab) for lab in RIGID_LABELS}
    x_pilot = P.pilot_x - layout.cg[0]
    np.testing.assert_allclose(sm[:, :, c["h"]], np.tile([0, 0, 1.0], (len(STATIONS), 1)), atol=1e-12)
    assert sm[ix["pilot"], 2, c["theta"]] == pytest.approx(-x_pilot)  # nose up raises the pilot
    assert sm[ix["pilot"], 2, c["theta"]] > 0
    assert sm[ix["tail"], 1, c["psi"]] > 0  # nose to port swings the tail to starboard
    assert sm[ix["wing_tip_right"], 2, c["phi"]] == pytest.approx(P.wing_semispan)
    assert sm[ix["wing_tip_left"], 2, c["phi"]] == pytest.approx(-P.wing_semispan)
    np.testing.assert_allclose(sm[ix["cg"], :, [c["phi"], c["theta"], c["psi"]]], 0.0, atol=1e-12)
    for i, lab in enumerate(m.mode_labels):
        zr, zl = sm[ix["wing_tip_right"], 2, i], sm[ix["wing_tip_left"], 2, i]
        if lab.startswith("sym"):
            assert zr == pytest.approx(zl, abs=1e-9)
        elif lab.startswith("anti"):
            assert zr == pytest.approx(-zl, abs=1e-9)
    # the first symmetric mode is wing bending: tips move most
    s1 = m.index_of("sym1")
    assert abs(sm[ix["wing_tip_right"], 2, s1]) > 3 * abs(sm[ix["cg"], 2, s1])


def test_aircraft_bad_set():
    with pytest.raises(ValueError, match="rigid_set"):
        strip_aircraft("lateral")
