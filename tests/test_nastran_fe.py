"""A swept clamped beam wing of this file's own, through a Nastran deck and through the API.

The same numbers are written as a deck (grids and masses in a rotated CORD2R, CBAR with an
orientation vector in the grids' CD system, CONM2 offsets and inertia in that system, an
aerodynamic system ACSID with x = -X basic as bah_plane's, CAERO1 in it, SPLINE2 along the
swept axis) and built directly with :mod:`aeroelastic_jsbsim.sources.beam`,
:mod:`~aeroelastic_jsbsim.sources.dlm` and the beam spline of
:mod:`~aeroelastic_jsbsim.sources.nastran_spline` in the paper's axes. Truth: the two must
agree to round-off (they share no frame, DOF or set bookkeeping). Half models: the symmetric
(SYMXZ = +1) and antisymmetric (-1) half decks against the full two-wing deck, whose roots
are the union of both (a physical identity of a mirror-symmetric aircraft).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from aeroelastic_jsbsim.sources import beam, nastran, nastran_fe, nastran_grids

SWEEP = math.radians(20.0)
SPAN, C_ROOT, C_TIP, X_LE0 = 6.0, 2.0, 1.2, -0.6
N_EL = 6
E, G = 70.0e9, 27.0e9
AREA, I_INPLANE, I_VERT, J_TORSION = 0.01, 2.0e-4, 2.0e-5, 4.0e-5
MASS, X_OFF, INERTIA = 60.0, -0.1, (0.5, 5.0, 5.5)
K_LIST = (0.01, 0.05, 0.1, 0.2, 0.5, 0.8, 1.2, 2.0)
MACH, RHO = 0.3, 1.225
S_TIP = SPAN / math.cos(SWEEP)


def _f(x: float) -> str:
    return f"{x:.10g}"


def wing_deck(symxz: int, both: bool = False) -> str:
    """The deck: right wing (grids 101-106 in CORD2R 1), and with ``both`` the left wing
    (grids 201-206 in the mirrored CORD2R 3), root grid 100 clamped."""
    s, c = math.sin(SWEEP), math.cos(SWEEP)
    lines = [
        "SOL 145",
        "CEND",
        "SPC = 1",
        "METHOD = 10",
        "FMETHOD = 20",
        "BEGIN BULK",
        f"CORD2R,1,0,0.,0.,0.,0.,0.,1.,+C1\n+C1,{_f(c)},{_f(s)},0.",
        f"CORD2R,3,0,0.,0.,0.,0.,0.,1.,+C3\n+C3,{_f(-c)},{_f(s)},0.",
        "CORD2R,2,0,0.,0.,0.,0.,0.,-1.,+C2\n+C2,-1.,0.,-1.",
        "GRID,100,0,0.,0.,0.",
        "SPC1,1,123456,100",
        "MAT1,1,7.e10,2.7e10",
        f"PBAR,1,1,{AREA},{I_INPLANE},{I_VERT},{J_TORSION}",
        "EIGRL,10,,,6",
        "AERO,2,,1.6,1.225," + str(symxz),
        "PAERO1,1",
        "MKAERO1," + _f(MACH) + "\n," + ",".join(_f(k) for k in K_LIST),
        "FLFACT,1,1.\nFLFACT,2," + _f(MACH) + "\nFLFACT,3,100.,200.",
        "FLUTTER,20,PK,1,2,3",
    ]
    sides = [(1, 100, 1)] + ([(3, 200, -1)] if both else [])
    for cid, base, side in sides:
        for i in range(1, N_EL + 1):
            lines.append(f"GRID,{base + i},{cid},0.,{_f(S_TIP * i / N_EL)},0.,{cid}")
            ga = 100 if i == 1 else base + i - 1
            lines.append(f"CBAR,{base + i},1,{ga},{base + i},1.,0.,0.")
            x_off = X_OFF if side > 0 else -X_OFF
            lines.append(f"CONM2,{base + 50 + i},{base + i},{cid},{MASS},{_f(x_off)},0.,0.,,+M{base + i}")
            lines.append(f"+M{base + i},{INERTIA[0]},0.,{INERTIA[1]},0.,0.,{INERTIA[2]}")
        lines.append(f"SET1,{base + 90},100,{base + 1},THRU,{base + N_EL}")
        tip_le = X_LE0 + SPAN * math.tan(SWEEP)
        p_root = f"{_f(X_LE0)},0.,0.,{_f(C_ROOT)}"
        p_tip = f"{_f(tip_le + 0.3 * (C_ROOT - C_TIP))},{_f(side * SPAN)},0.,{_f(C_TIP)}"
        p1, p4 = (p_root, p_tip) if side > 0 else (p_tip, p_root)
        eid = 1000 if side > 0 else 2000
        lines.append(f"CAERO1,{eid},1,2,8,4,,,1,+A{eid}\n+A{eid},{p1},{p4}")
        lines.append(
            f"SPLINE2,{eid + 500},{eid},{eid},{eid + 31},{base + 90},0.,1.,{cid},+S{eid}\n+S{eid},0.,0."
        )
    lines.append("ENDDATA")
    return "\n".join(lines) + "\n"


def api_wing():
    """The same wing with the package's API in the paper's axes (x aft, y starboard, z up)."""
    s, c = math.sin(SWEEP), math.cos(SWEEP)
    e1, e2, e3 = np.array([-c, s, 0.0]), np.array([s, c, 0.0]), np.array([0.0, 0.0, -1.0])
    xyz = np.array([e2 * S_TIP * i / N_EL for i in range(N_EL + 1)])
    els = tuple(
        beam.BeamElement(i, i + 1, E * AREA, E * I_VERT, E * I_INPLANE, G * J_TORSION, tuple(e1))
        for i in range(N_EL)
    )
    R = np.column_stack([e1, e2, e3])
    J = R @ np.diag(INERTIA) @ R.T
    masses = tuple(
        beam.LumpedMass(i, MASS, tuple(X_OFF * e1), tuple(map(tuple, J))) for i in range(1, N_EL + 1)
    )
    model = beam.StickModel(xyz, els, masses)
    K, M = beam.stiffness_matrix(model), beam.mass_matrix(model)
    free = np.arange(6, model.n_dof)
    w2, vec = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], subset_by_index=[0, 5])
    phi = np.zeros((model.n_dof, 6))
    phi[free] = vec
    return xyz, np.sqrt(w2) / (2 * np.pi), phi, w2, (e1, e2, e3)


def api_gaf(xyz, phi, axes):
    """GAFs of the API wing: DLM boxes, the beam spline along the swept axis (the deck's SPLINE2)."""
    from aeroelastic_jsbsim.sources import dlm
    from aeroelastic_jsbsim.sources.nastran_spline import beam_spline_matrix

    tip_le = X_LE0 + SPAN * math.tan(SWEEP) + 0.3 * (C_ROOT - C_TIP)
    grid = dlm.surface_panels(
        [X_LE0, 0.0, 0.0], [tip_le, SPAN, 0.0], C_ROOT, C_TIP, np.linspace(0, 1, 9), np.linspace(0, 1, 5), "w"
    )
    _, e2, _ = axes
    ez = np.array([0.0, 0.0, 1.0])
    ey = e2
    ex = np.cross(ey, ez)
    y_g = xyz @ ey
    n_nodes = xyz.shape[0]
    t6 = phi.reshape(n_nodes, 6, -1)
    w_g = np.einsum("c,gcn->gn", ez, t6[:, :3]) + (xyz @ ex)[:, None] * np.einsum("c,gcn->gn", ey, t6[:, 3:])
    s_g = np.einsum("c,gcn->gn", ex, t6[:, 3:])
    th_g = np.einsum("c,gcn->gn", ey, t6[:, 3:])
    out = []
    for pts in (grid.load_point, grid.downwash_point):
        W, WP, TH = beam_spline_matrix(y_g, pts @ ey)
        w = W @ np.vstack([w_g, s_g])
        wp = WP @ np.vstack([w_g, s_g])
        th = TH @ th_g
        surf = w - (pts @ ex)[:, None] * th
        out.append(
            (
                ez[None, :, None] * surf[:, None, :],
                ey[None, :, None] * th[:, None, :] + ex[None, :, None] * wp[:, None, :],
            )
        )
    (tl, _), (tj, rj) = out
    k = np.array(K_LIST)
    qjj = dlm.aic_matrices(grid, MACH, k, 0.8)
    none = np.zeros((grid.n, 3, 0))
    return k, dlm.generalized_aero_forces(
        grid, qjj, k, 0.8, tl, tj, rj, none, none, np.zeros((0, 3)), 0.0
    ).motion


@pytest.fixture(scope="module")
def api():
    return api_wing()


def _bulk(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return nastran.read_bulk(p)


def test_swept_wing_frequencies_deck_equal_api(tmp_path, api):
    """CORD2R grids (CP = CD = 1), CBAR orientation in CD, CONM2 offset and inertia in CID 1,
    clamped root: the deck's 6 modes equal the API's to 1e-10."""
    modes = nastran_fe.structure_modes(_bulk(tmp_path, "wing.bdf", wing_deck(0)))
    _, f_api, _, _, _ = api
    print("swept wing frequencies (Hz):", np.round(f_api, 5).tolist())
    np.testing.assert_allclose(modes.frequency_hz, f_api, rtol=1e-10)


def test_swept_wing_flutter_deck_equal_api(tmp_path, api):
    """The flutter point of the deck route (SPLINE2 with CID 1, CAERO1 in ACSID 2 = x -X) and of
    the API route (paper axes) agree to 1e-8 in speed and frequency."""
    pytest.importorskip("panelaero")
    from aeroelastic_jsbsim.method.flutter import pk_sweep
    from aeroelastic_jsbsim.model.modal import ModalModel
    from aeroelastic_jsbsim.sources import nastran_dlm

    deck = nastran_dlm.deck_model(
        _bulk(tmp_path, "wing.bdf", wing_deck(0)), k=K_LIST
    ).model  # the API's table
    xyz, _, phi, w2, axes = api
    k, gaf = api_gaf(xyz, phi, axes)
    mine = ModalModel(np.eye(6), np.diag(w2), k, gaf, 0.8, MACH, source="API wing")
    np.testing.assert_allclose(np.diag(deck.stiffness), w2, rtol=3e-10)  # omega^2: twice the 1e-10
    v = np.linspace(40.0, 400.0, 19)
    a, b = pk_sweep(deck, RHO, v), pk_sweep(mine, RHO, v)
    fa = [c for c in a.crossings if c.kind == "flutter"]
    fb = [c for c in b.crossings if c.kind == "flutter"]
    assert fa and len(fa) == len(fb)
    print(
        f"swept wing flutter: deck {fa[0].velocity:.6f} m/s {fa[0].frequency_hz:.6f} Hz, "
        f"API {fb[0].velocity:.6f} m/s {fb[0].frequency_hz:.6f} Hz"
    )
    for x, y in zip(fa, fb, strict=True):
        assert abs(x.velocity / y.velocity - 1) < 1e-8
        assert abs(x.frequency_hz / y.frequency_hz - 1) < 1e-8


def test_half_models_against_the_full_model(tmp_path):
    """SYMXZ = +1 and -1 half decks: every converged p-k root of each is an eigenvalue of the
    full two-wing deck's p-k matrix at the same frequency (1e-6 relative)."""
    pytest.importorskip("panelaero")
    from aeroelastic_jsbsim.method.aero import Aerodynamics
    from aeroelastic_jsbsim.method.flutter import mfp_state_matrices, pk_sweep
    from aeroelastic_jsbsim.sources import nastran_dlm

    full = nastran_dlm.deck_model(_bulk(tmp_path, "full.bdf", wing_deck(0, both=True)), n_modes=12).model
    aero_full = Aerodynamics(full)
    worst = 0.0
    for sym in (1, -1):
        half = nastran_dlm.deck_model(_bulk(tmp_path, f"half{sym}.bdf", wing_deck(sym))).model
        res = pk_sweep(half, RHO, [80.0, 160.0])
        for iv, vel in enumerate(res.velocities):
            for p in res.roots[iv]:
                if abs(p.imag) < 1e-9:
                    continue
                lam = np.linalg.eigvals(
                    mfp_state_matrices(full, aero_full, RHO, vel, np.array([abs(p.imag)]))[0]
                )
                worst = max(worst, float(np.min(np.abs(lam - p)) / abs(p)))
    print(f"half models vs full model: worst relative root distance {worst:.2e}")
    assert worst < 1e-6


def _free_beam_deck(extra: str) -> str:
    lines = ["SOL 103", "CEND", "METHOD = 1", "BEGIN BULK", "EIGRL,1,,,10", "MAT1,1,7.e10,2.7e10"]
    lines.append("PBAR,1,1,0.01,2.e-4,2.e-5,4.e-5")
    for i in range(1, 6):
        lines.append(f"GRID,{i},,0.,{1.5 * (i - 1)},0.")
        lines.append(f"CONM2,{100 + i},{i},,50.,0.1,0.,0.,,+M{i}\n+M{i},1.,0.,2.,0.,0.,3.")
    lines += [f"CBAR,{i},1,{i},{i + 1},1.,0.,0." for i in range(1, 5)]
    return "\n".join(lines + [extra, "ENDDATA"]) + "\n"


def test_suport_gives_exact_rigid_modes(tmp_path):
    """A free-free beam with SUPORT on grid 1 (123456): six modes at exactly 0 Hz that store no
    strain energy, the elastic ones as without SUPORT (1e-9)."""
    free = nastran_fe.structure_modes(_bulk(tmp_path, "free.bdf", _free_beam_deck("")))
    sup = nastran_fe.structure_modes(_bulk(tmp_path, "sup.bdf", _free_beam_deck("SUPORT,1,123456")))
    np.testing.assert_array_equal(sup.frequency_hz[:6], 0.0)
    np.testing.assert_allclose(sup.frequency_hz[6:], free.frequency_hz[6:], rtol=1e-9)
    st = nastran_fe.read_structure(_bulk(tmp_path, "sup.bdf", _free_beam_deck("SUPORT,1,123456")))
    phi = sup.shapes.reshape(-1, sup.shapes.shape[-1])  # basic = CD here
    strain = np.einsum("in,ij,jn->n", phi[:, :6], st.stiffness, phi[:, :6])
    assert np.max(np.abs(strain)) < 1e-6 * np.max(np.diag(st.stiffness))
    np.testing.assert_allclose(np.einsum("in,ij,jm->nm", phi, st.mass, phi), np.eye(10), atol=1e-9)


def test_rbe3_reference_is_the_least_squares_rigid_fit(tmp_path):
    """RBE3 on two grids at x = -/+ L/2 (C = 123, equal weights), reference at the middle: its
    plunge is the mean of theirs and its pitch (w1 - w2) / L (by hand: u_i = u_ref + theta x r_i)."""
    text = (
        "BEGIN BULK\nGRID,1,,-1.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,0.,0.\n"
        "RBE3,9,,3,35,1.,123,1,2\nENDDATA\n"
    )
    st = nastran_fe.read_structure(_bulk(tmp_path, "rbe3.bdf", text))
    plunge, pitch = st.dependent[6 * 2 + 2], st.dependent[6 * 2 + 4]
    assert plunge == pytest.approx({2: 0.5, 8: 0.5})
    assert pitch == pytest.approx({2: 0.5, 8: -0.5})  # (w1 - w2) / L with L = 2


def test_coordinate_systems_chain_and_cylindrical_frames(tmp_path):
    """CORD2C on a CORD2R (RID), CORD1R on three grids given in the cylindrical system: grid
    positions and CD frames by hand (a cylindrical grid's direction 1 is radial)."""
    text = (
        "BEGIN BULK\n"
        "CORD2R,5,0,1.,2.,3.,1.,2.,4.,+R\n+R,2.,2.,3.\n"  # translated basic
        "CORD2C,6,5,0.,0.,0.,0.,0.,1.,+C\n+C,1.,0.,0.\n"  # cylindrical about z of CID 5
        "GRID,1,6,2.,90.,1.,6\nGRID,2,6,2.,0.,0.\nGRID,3,6,2.,180.,0.\n"
        "CORD1R,7,2,3,1\nGRID,4,7,1.,0.,0.\nENDDATA\n"
    )
    bulk = _bulk(tmp_path, "cs.bdf", text)
    grids = nastran_grids.read_grids(bulk)
    np.testing.assert_allclose(grids.xyz[0], [1.0, 4.0, 4.0], atol=1e-12)  # r = 2 at 90 deg, z = 1
    np.testing.assert_allclose(grids.frames[0][:, 0], [0.0, 1.0, 0.0], atol=1e-12)  # radial = +y
    np.testing.assert_allclose(grids.frames[0][:, 1], [-1.0, 0.0, 0.0], atol=1e-12)  # theta = -x
    # CORD1R 7: origin grid 2 (3, 2, 3), z toward grid 3 (-1, 2, 3): z = -X; x in the plane of
    # grid 1 (1, 4, 4): (0, 2, 1) / sqrt 5
    np.testing.assert_allclose(grids.xyz[3], [3.0, 2.0 + 2 / 5**0.5, 3.0 + 1 / 5**0.5], atol=1e-12)
