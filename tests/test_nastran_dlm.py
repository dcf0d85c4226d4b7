"""The two-mode plate (tests/data/two_mode_plate, from pyNastran, BSD-3) built from its Nastran
deck with the package's own doublet lattice, against Simcenter Nastran's PKNL flutter tables.

Truth: Simcenter Nastran 2412 (``0012_flutter2.f06``: its REAL EIGENVALUES table, and its
FLUTTER SUMMARY as ``flutter_summary_simcenter.csv``); the plate's mass and inertia from the
data folder's README. Nothing here is computed by the code under test and compared with itself,
except the single-point calls against the sweep (an identity the p-k method must satisfy).
"""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize

pytest.importorskip("panelaero")

from aeroelastic_jsbsim.cli import main  # noqa: E402
from aeroelastic_jsbsim.method import flutter
from aeroelastic_jsbsim.model.modal import load_model  # noqa: E402
from aeroelastic_jsbsim.sources import nastran, nastran_dlm  # noqa: E402

PLATE = Path(__file__).parent / "data" / "two_mode_plate"
DECK = PLATE / "0012_flutter.bdf"
N_POINTS = 93
COALESCENCE = np.arange(54, 58)  # points 55-58 (0-based rows)
COLLAPSE = np.arange(70, 73)  # points 71-73: mode 2 about to split into two real roots


@pytest.fixture(scope="module")
def bulk():
    return nastran.read_bulk(DECK)


@pytest.fixture(scope="module")
def plate(bulk):
    return nastran_dlm.dlm_model(bulk)


@pytest.fixture(scope="module")
def points(bulk):
    return nastran_dlm.flutter_points(bulk)


INTERPOLATION = "smooth"
"""Simcenter's tables follow the doublet-lattice curve between the tabulated k: a cubic spline
through the deck's 24 k reproduces them (as does a finer k table with linear interpolation);
linear interpolation between the deck's k = 0.1 and 0.2 does not, although FLUTTER asks for
IMETH = L (figures in the report of this test's commit)."""


@pytest.fixture(scope="module")
def sweep(plate, points):
    return flutter.pk_sweep(plate, points.density, points.velocity, interpolation=INTERPOLATION)


@pytest.fixture(scope="module")
def simcenter():
    """Simcenter's FLUTTER SUMMARY: (density, velocity) per point and (93, 2) frequency (Hz) and g,
    columns Nastran's modes 1 and 2 (in-vacuo frequency order)."""
    rows = list(csv.DictReader(open(PLATE / "flutter_summary_simcenter.csv")))
    by_mode = {m: [r for r in rows if r["point"] == str(m)] for m in (1, 2)}
    assert all(len(v) == N_POINTS for v in by_mode.values())

    def col(name):
        return np.array([[float(r[name]) for r in by_mode[m]] for m in (1, 2)]).T

    return {
        "density": col("density")[:, 0],
        "velocity": col("velocity")[:, 0],
        "frequency": col("frequency"),
        "g": col("damping"),
    }


def nastran_order(model, result):
    """Our roots as (93, 2) frequency and g in Nastran's mode order (increasing in-vacuo frequency)."""
    order = np.argsort(model.in_vacuo_frequencies())
    return result.frequency_hz[:, order], result.damping_g[:, order]


# ----------------------------------------------------------------------------- the deck
def test_structure_from_the_deck_matches_nastran_eigenvalues(bulk, plate):
    """Lumped shell mass on the RBE2 and the CELAS2 springs give Nastran's two modes."""
    import scipy.linalg

    sup = nastran_dlm.rigid_support(bulk)
    assert sup.grid == 117 and sup.components == (3, 5)
    assert plate.mode_labels == ("plunge", "pitch")
    # README: m = 280 kg, coupling -140 kg m, I = 98.52 kg m^2 about x = 0 (lumped mass)
    np.testing.assert_allclose(plate.mass, [[280.0, -140.0], [-140.0, 98.52]], atol=6e-3)
    np.testing.assert_allclose(plate.stiffness, np.diag([1e5, 1e5]))
    eig = nastran.read_f06_real_eigenvalues(PLATE / "0012_flutter2.f06")
    lam = scipy.linalg.eigh(plate.stiffness, plate.mass, eigvals_only=True)
    np.testing.assert_allclose(lam, eig.eigenvalue, rtol=2e-6)
    assert plate.ref_length == 0.5 and plate.mach == 0.5
    np.testing.assert_allclose(plate.k[[0, -1]], [0.001, 9.0])
    assert plate.k.size == 24


def test_panels_and_flutter_points_from_the_deck(bulk, points, simcenter):
    grid, ids = nastran_dlm.caero1_panels(bulk)
    assert grid.n == 100
    np.testing.assert_array_equal(ids, np.arange(1, 101))
    np.testing.assert_allclose(grid.area.sum(), 10.0)
    np.testing.assert_allclose(grid.normal, np.tile([0.0, 0.0, 1.0], (100, 1)))
    # box 1 at the root leading edge, chordwise first (box 6 starts the second strip)
    np.testing.assert_allclose(grid.corners[0, 0], [0, 0, 0])
    np.testing.assert_allclose(grid.corners[5, 0], [0, 0.5, 0])
    assert points.method == "PKNL" and points.density.size == N_POINTS
    np.testing.assert_allclose(points.density, simcenter["density"], rtol=1e-5)
    # FLFACT gives -152.38 m/s at point 1: the sign only asks for printed eigenvectors
    np.testing.assert_allclose(points.velocity, simcenter["velocity"], rtol=1e-5)
    assert np.all(points.mach == 0.5)


def test_plate_gafs_have_the_physics_of_a_plunging_pitching_plate(plate):
    """k -> 0: a steady plunge makes no force, and Re Q[:, pitch] = -b Im Q[:, plunge] / k (a
    plunge rate w is an angle of attack -w/U; docs/method.md §2); the lift slope of an AR-10
    plate at Mach 0.5 lies below the 2-D Prandtl-Glauert value 2 pi / sqrt(1 - M^2)."""
    Q, k, b = plate.gaf[0], plate.k[0], plate.ref_length
    scale = np.abs(Q).max()
    assert np.abs(Q[:, 0].real).max() < 1e-4 * scale
    np.testing.assert_allclose(Q[:, 1].real, -b * Q[:, 0].imag / k, rtol=1e-3)
    lift_slope = Q[0, 1].real / 10.0  # plunge row: the lift (up) per unit pitch angle, / REFS
    assert 0.7 * 2 * np.pi / np.sqrt(0.75) < lift_slope < 2 * np.pi / np.sqrt(0.75)


# ----------------------------------------------------------------------------- against Simcenter
def _errors(plate, sweep, simcenter):
    """Relative frequency error (0 where both roots are real) and |g - g_Nastran|, (93, 2)."""
    f, g = nastran_order(plate, sweep)
    fr, gr = simcenter["frequency"], simcenter["g"]
    real = fr == 0.0
    assert real[:, 1].sum() == 20 and not real[:, 0].any()  # mode 2 is real from point 74 on
    np.testing.assert_array_equal(f[real], 0.0)
    err_f = np.where(real, 0.0, np.abs(f / np.where(real, 1.0, fr) - 1.0))
    return err_f, np.abs(g - gr)


def test_pknl_roots_match_simcenter(plate, sweep, simcenter):
    """Frequency within 0.5 % and g within 0.01 at every point but 71-73; real roots (frequency
    0) where Nastran prints them. Points 55-58 (the coalescence, where a 0.3 % change of the
    whole GAF table moves point 56 by 0.5 % and 0.03: data README) are held to the same bars."""
    err_f, err_g = _errors(plate, sweep, simcenter)
    rest = np.setdiff1d(np.arange(N_POINTS), COLLAPSE)
    assert err_f[rest].max() < 0.005, err_f[rest].max()
    assert err_g[rest].max() < 0.01, err_g[rest].max()
    assert err_f[COALESCENCE].max() < 0.005 and err_g[COALESCENCE].max() < 0.01


def test_pknl_roots_where_mode_2_collapses_onto_the_real_axis(plate, sweep, simcenter):
    """Points 71-73, just before mode 2 splits into two real roots (point 74): there a 0.3 %
    change of the whole GAF table moves frequency / g by about 0.9 % / 0.05, 1.7 % / 0.1 and
    7 % / 0.65 (measured as the data README measures points 55-58). Bounds well inside that."""
    err_f, err_g = _errors(plate, sweep, simcenter)
    for i, bf, bg in ((70, 0.005, 0.025), (71, 0.005, 0.025), (72, 0.04, 0.3)):
        assert err_f[i].max() < bf and err_g[i].max() < bg, (i + 1, err_f[i], err_g[i])


def test_flutter_point_matches_simcenter(sweep, simcenter):
    """g = 0 interpolated linearly along the PKNL path: Simcenter's table gives 148.75 m/s and
    5.81 Hz between points 56 and 57 (data README); ours within 0.5 % and 2 %."""
    gr, fr, vr = simcenter["g"][:, 0], simcenter["frequency"][:, 0], simcenter["velocity"]
    a = int(np.flatnonzero((gr[:-1] < 0) & (gr[1:] > 0))[0])
    t = -gr[a] / (gr[a + 1] - gr[a])
    v_ref, f_ref = vr[a] + t * (vr[a + 1] - vr[a]), fr[a] + t * (fr[a + 1] - fr[a])
    assert a == 55  # between points 56 and 57
    assert abs(v_ref - 148.75) < 0.01 and abs(f_ref - 5.81) < 0.005
    (cross,) = [c for c in sweep.crossings if c.kind == "flutter"]
    assert abs(cross.velocity / v_ref - 1) < 0.005, cross
    assert abs(cross.frequency_hz / f_ref - 1) < 0.02, cross


# ----------------------------------------------------------------------------- single points
def _single_point_difference(plate, points, sweep, idx, oscillatory_only=False):
    """Largest relative distance between a one-velocity call's roots and the sweep's, as sets.

    After the coalescence the two routes (the PKNL path, and speed from 0 at the point's own
    density) may give the modes' labels the other way round: the roots are matched as sets.
    """
    worst = 0.0
    for i in idx:
        one = flutter.pk_sweep(plate, points.density[i], [points.velocity[i]], interpolation=INTERPOLATION)
        a, b = one.roots[0], sweep.roots[i]
        if oscillatory_only:
            a, b = a[np.abs(a.imag) > 1e-9], b[np.abs(b.imag) > 1e-9]
            assert a.size == b.size, f"point {i + 1}: {a} against {b}"
        d = np.abs(a[:, None] - b[None, :]) / np.abs(b)[None, :]
        r, c = scipy.optimize.linear_sum_assignment(d)
        worst = max(worst, float(d[r, c].max()))
    return worst


def test_single_points_give_the_sweep_roots(plate, points, sweep):
    """One velocity per call, no sweep: the same roots (as sets) at points 1-73 and 79-93."""
    idx = [i for i in range(N_POINTS) if not 73 <= i <= 77]
    assert _single_point_difference(plate, points, sweep, idx) < 1e-8


def test_single_points_where_the_real_pair_is_ambiguous(plate, points, sweep):
    """Points 74-78: mode 2 has just split into two real roots (at 74, where the real root is
    ill-conditioned, to 5e-8); a one-velocity call may land on the other real root of the pair
    than the path does. The flutter root is the same."""
    assert _single_point_difference(plate, points, sweep, range(73, 78), oscillatory_only=True) < 1e-8
    for i in range(73, 78):
        one = flutter.pk_sweep(plate, points.density[i], [points.velocity[i]], interpolation=INTERPOLATION)
        real = one.roots[0][np.abs(one.roots[0].imag) <= 1e-9]
        assert real.size == 1 and real[0].real < 0


# ----------------------------------------------------------------------------- CLI and errors
def test_cli_import_nastran_dlm(tmp_path, plate, capsys):
    out = tmp_path / "plate.npz"
    assert main(["import-nastran", str(DECK), "--dlm", "-o", str(out)]) == 0
    assert "2 modes, 24 reduced frequencies" in capsys.readouterr().out
    m = load_model(out)
    np.testing.assert_allclose(m.gaf, plate.gaf)
    np.testing.assert_allclose(m.mass, plate.mass)
    assert m.mode_labels == plate.mode_labels
    assert main(["import-nastran", str(DECK), "--dlm", "--op4", "x.op4", "-o", str(out)]) == 2
    assert "drop --op4" in capsys.readouterr().err
    assert main(["import-nastran", str(DECK), "-o", str(out)]) == 2
    assert "--op4" in capsys.readouterr().err


def _deck_with(tmp_path, name, old, new):
    for f in [*PLATE.glob("*.inc"), DECK]:
        shutil.copy(f, tmp_path / f.name)
    p = tmp_path / name
    text = p.read_text()
    assert old in text
    p.write_text(text.replace(old, new))
    return tmp_path / DECK.name


@pytest.mark.parametrize(
    "name, old, new, message",
    [
        ("aero_cards.inc", "AERO,0,1.,1.,1.", "AERO,0,1.,1.,1.,0,1", "AERO: SYMXY (field 7) = 1"),
        ("rigid_modes.inc", "CELAS2,101,100000.,117,5", "$", "component 5 of the support grid 117 is free"),
        ("rigid_modes.inc", "SPC1,10,1246,117", "SPC1,10,1236,117", "CELAS2: spring on component 3"),
        ("rigid_modes.inc", "RBE2           1     117  123456", "RBE2           1     117     123",
         "CM (field 4) must be 123456"),
        ("aero_cards.inc", ",0.,0.,0.,1., 0.,10.,0.,1.", ",0.,0.,0.,0., 0.,10.,0.,1.",
         "edge chords X12 = 0"),
        ("geom.inc", "PSHELL   1       1      .01", "PSHELL   1       7      .01",
         "MAT1 7 is not in the deck"),
    ],
)  # fmt: skip
def test_deck_errors_name_the_card(tmp_path, name, old, new, message):
    deck = _deck_with(tmp_path, name, old, new)
    with pytest.raises(nastran.NastranError, match=message.replace("(", r"\(").replace(")", r"\)")):
        nastran_dlm.dlm_model(deck, k=[0.1, 0.2])


def test_pk_sweep_density_path(plate):
    """A path of one repeated density is the one-density sweep; a path's density list must
    match the velocities."""
    v = np.array([100.0, 120.0, 140.0, 150.0])
    one = flutter.pk_sweep(plate, 0.4, v)
    path = flutter.pk_sweep(plate, np.full(4, 0.4), v)
    np.testing.assert_allclose(path.roots, one.roots, rtol=1e-12)
    np.testing.assert_array_equal(path.density, np.full(4, 0.4))
    assert one.density == 0.4
    with pytest.raises(ValueError, match="one per velocity"):
        flutter.pk_sweep(plate, [0.4, 0.5], v)
    with pytest.raises(ValueError, match="strictly increasing"):
        flutter.pk_sweep(plate, 0.4, v[::-1])
    # a path may run down in speed (started below the coalescence: a start above it is issue 12's)
    low = np.array([60.0, 80.0, 100.0, 120.0])
    back = flutter.pk_sweep(plate, np.full(4, 0.4), low[::-1])
    np.testing.assert_allclose(back.roots[::-1], flutter.pk_sweep(plate, 0.4, low).roots, rtol=1e-8)


def test_flutter_points_pk_grid_and_pknl_lists(tmp_path):
    """PK: every (Mach, density, velocity) combination; PKNL lists must pair up."""

    def points(method, facts):
        deck = _deck_with(tmp_path, "aero_cards.inc", "FLUTTER       50    PKNL      51      52      53",
                          f"FLUTTER,50,{method},61,62,63")  # fmt: skip
        with open(tmp_path / "flutter_cards.inc", "a") as fh:
            fh.write(facts)
        return nastran_dlm.flutter_points(nastran.read_bulk(deck))

    pts = points("PK", "FLFACT,61,0.5,1.0\nFLFACT,62,0.5\nFLFACT,63,100.,-200.,300.\n")
    assert pts.method == "PK"
    np.testing.assert_array_equal(pts.density, [0.5, 0.5, 0.5, 1.0, 1.0, 1.0])
    np.testing.assert_array_equal(pts.velocity, [100.0, 200.0, 300.0] * 2)
    with pytest.raises(nastran.NastranError, match="2 densities, 2 Mach numbers and 3 velocities"):
        points("PKNL", "FLFACT,61,0.5,1.0\nFLFACT,62,0.5,0.5\nFLFACT,63,100.,200.,300.\n")
