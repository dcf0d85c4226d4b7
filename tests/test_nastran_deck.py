"""Nastran decks read from the deck alone (no OP4, no OP2): structure, modes, splines, flutter.

Truth: MSC Nastran's own printouts. bah_plane (tests/data/bah_plane, pyNastran, BSD-3): its
f06 REAL EIGENVALUES table and FLUTTER SUMMARY (``flutter_summary_f06.csv``); pt145
(tests/data/pt145, pyNastran, BSD-3): its f06 REAL EIGENVALUES table (frequencies and the
generalized masses of its NORM = MAX modes). The reader tests check the deck's own numbers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import BAH_VELOCITIES

from aeroelastic_jsbsim.sources import nastran, nastran_fe

DATA = Path(__file__).parent / "data"
BAH_DECK = DATA / "bah_plane" / "bah_plane_qhh.bdf"
PT145 = DATA / "pt145"


def _f06_table(path: Path, which: str) -> np.ndarray:
    """Rows (mode, order, eigenvalue, radians, cycles, gen. mass, gen. stiffness) of one table."""
    lines = path.read_text(errors="replace").splitlines()
    start = next(i for i, t in enumerate(lines) if which in t)
    rows = []
    for t in lines[start + 3 :]:
        parts = t.split()
        if len(parts) != 7:
            break
        rows.append([float(p) for p in parts])
    return np.array(rows)


# ------------------------------------------------------------------------------ structure
def test_bah_plane_modes_from_the_deck_match_the_f06():
    """CBAR/PBAR/MAT1, CONM2 with inertia, RBE2 and a chain of RBARs, SPC1, massless rotations
    condensed, EIGR LAN ND = 8: the 8 Lanczos modes of the f06 to 1e-5 (measured 2.2e-7)."""
    modes = nastran_fe.structure_modes(nastran.read_bulk(BAH_DECK))
    ref = _f06_table(DATA / "bah_plane" / "bah_plane_qhh.f06", "BEFORE AUGMENTATION")
    assert modes.frequency_hz.size == 8
    np.testing.assert_array_equal(modes.frequency_hz[:2], 0.0)
    np.testing.assert_allclose(modes.frequency_hz[2:], ref[2:8, 4], rtol=1e-5)
    np.testing.assert_allclose(modes.generalized_mass, 1.0, rtol=1e-12)
    assert any("LMODES = 10" in n and "residual vectors" in n for n in modes.notes)


def test_pt145_modes_coupled_mass_and_max_normalisation():
    """CORD2R grids (CP = CD = 1) with PS, CMASS2, PARAM COUPMASS 1, EIGR GIV ND = 6 capped by
    LMODES = 3, NORM = MAX: frequencies and generalized masses of the f06 (1e-5; 1e-4)."""
    modes = nastran_fe.structure_modes(nastran.read_bulk(PT145 / "pt145.bdf"))
    ref = _f06_table(PT145 / "pt145.f06", "BEFORE AUGMENTATION")
    np.testing.assert_allclose(modes.frequency_hz, ref[:3, 4], rtol=1e-5)
    np.testing.assert_allclose(modes.generalized_mass, ref[:3, 5], rtol=1e-4)


def test_unread_structure_is_named(tmp_path):
    deck = tmp_path / "plate.bdf"
    deck.write_text(
        "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,1.,1.,0.\n"
        "CTRIA3,10,1,1,2,3\nPSHELL,1,1,0.01\nMAT1,1,7.e10,,0.3,2700.\nENDDATA\n"
    )
    with pytest.raises(
        nastran.NastranError, match=r"plate.bdf, line 7: CTRIA3: 1 CTRIA3 card\(s\): not read"
    ):
        nastran_fe.structure_modes(nastran.read_bulk(deck))


# ------------------------------------------------------------------------------ reader
def test_free_small_and_large_field_give_the_same_card(tmp_path):
    free = "GRID,7,0,1.126,2.286,0.,,345\n"
    small = "GRID           7       0   1.126   2.286      0.             345\n"
    large = (
        "GRID*                  7               0           1.126           2.286\n"
        "*             0.                             345\n"
    )
    cards = []
    for i, text in enumerate((free, small, large)):
        p = tmp_path / f"g{i}.bdf"
        p.write_text("BEGIN BULK\n" + text + "ENDDATA\n")
        cards.append(nastran.read_bulk(p).named("GRID")[0].fields)
    assert cards[0] == cards[1] == cards[2] == ("7", "0", "1.126", "2.286", "0.", "", "345")


def test_design_and_trim_cards_are_skipped_with_one_note_each(tmp_path):
    """DEQATN (a comma inside its expression is not free field), DESVAR, DRESP1, TRIM: read past,
    one note per card name naming where it is."""
    p = tmp_path / "opt.bdf"
    p.write_text(
        "SOL 200\nCEND\nBEGIN BULK\nDEQATN  5       F(RTIP,RROOT) = RTIP - RROOT\n"
        "DESVAR  10      PBEM101 1.0     0.001   10.0\nDESVAR,11,X,1.,0.,2.\n"
        "DRESP1  1001    TEN110  STRESS  PBEAM           8               101\n"
        "TRIM    1       0.8     1200.   ANGLEA  0.1\nGRID,1,,0.,0.,0.\nENDDATA\n"
    )
    bulk = nastran.read_bulk(p)
    notes = nastran.skipped_notes(bulk, {"GRID"})
    assert len(notes) == 4
    assert notes[0].startswith("DEQATN: 1 card(s) skipped (design optimisation (SOL 200))")
    assert notes[1].startswith("DESVAR: 2 card(s) skipped") and "opt.bdf, line 5" in notes[1]
    assert "static aeroelasticity" in notes[3]


def test_a_bad_field_names_file_line_card_and_field(tmp_path):
    p = tmp_path / "bad.bdf"
    p.write_text("BEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nCONM2,5,2,,abc\nENDDATA\n")
    with pytest.raises(nastran.NastranError, match=r"bad.bdf, line 4: CONM2: field 5 = 'ABC' is not a real"):
        nastran_fe.structure_modes(nastran.read_bulk(p))


def test_op2_tables_of_unknown_layout_are_skipped(tmp_path):
    """A table whose subtable markers this reader does not follow is skipped, not fatal: the
    tables after it are still found (here a LAMA after a broken block)."""
    import struct

    def rec(b):
        return struct.pack("<i", len(b)) + b + struct.pack("<i", len(b))

    def one(i):
        return rec(struct.pack("<i", i))

    def table(name, body):
        out = one(2) + rec(name.ljust(8).encode()) + one(-1) + one(7) + rec(struct.pack("<7i", *range(7)))
        return out + body + one(0)

    sub = one(-2) + one(1) + one(0) + one(2) + rec(b"LAMA    ")
    lama = struct.pack("<2i5f", 1, 1, 4.0, 2.0, 2.0 / (2 * np.pi), 1.0, 4.0)
    sub += one(-3) + one(1) + one(0) + one(146) + rec(b"\0" * 584)
    sub += one(-4) + one(1) + one(0) + one(7) + rec(lama) + one(-5) + one(1) + one(0)
    broken = one(-2) + one(1) + one(0) + one(3) + rec(b"\0" * 12) + one(-7) + one(5) + one(9)
    p = tmp_path / "x.op2"
    p.write_bytes(table("DSCM2", broken) + table("LAMA", sub) + one(0))
    assert nastran.list_op2_tables(p) == ["DSCM2", "LAMA"]
    eig = nastran.read_op2_real_eigenvalues(p)
    np.testing.assert_allclose(eig.radians, [2.0])


# ------------------------------------------------------------------------------ flutter
@pytest.fixture(scope="module")
def bah_deck_sweep():
    pytest.importorskip("panelaero")
    from aeroelastic_jsbsim.method.flutter import pk_sweep
    from aeroelastic_jsbsim.sources import nastran_dlm

    built = nastran_dlm.deck_model(BAH_DECK)
    return built, pk_sweep(built.model, 1.225, BAH_VELOCITIES)


def test_bah_plane_flutter_from_the_deck_alone(bah_deck_sweep, bah_nastran_table):
    """Structure, SPLINE2 (wing; tail on RBARs), CAERO1 in CP = 2/3, AERO ACSID = 2 (x = -X
    basic), SYMXZ = +1 (the image in the lattice), the DLM on the MKAERO k and their midpoints:
    Nastran's PK table at Mach 0.2 for the elastic points 3-8 (frequency 0.5 %, g 0.004;
    measured 0.16 %, 0.0018) and the crossing of point 4 (394.0 m/s, 3.178 Hz; 0.5 %, measured
    -0.04 %, +0.01 %)."""
    built, res = bah_deck_sweep
    assert built.model.n_modes == 8
    assert built.model.mode_labels[:2] == ("rigid1", "rigid2")
    assert built.model.k.size == 29  # 15 MKAERO k at Mach 0.2 and their 14 midpoints
    worst_f = worst_g = 0.0
    for (point, vel), (f_nas, g_nas) in bah_nastran_table.items():
        if not 3 <= point <= 8:
            continue  # rigid-body points 1-2; points 9-10 are Nastran's residual vectors
        iv = int(np.argmin(np.abs(BAH_VELOCITIES - vel)))
        if f_nas > 0:
            worst_f = max(worst_f, abs(res.frequency_hz[iv, point - 1] / f_nas - 1))
        worst_g = max(worst_g, abs(res.damping_g[iv, point - 1] - g_nas))
    print(
        f"bah_plane deck vs Nastran: worst frequency error {worst_f:.4%}, worst |g - g_nastran| {worst_g:.5f}"
    )
    assert worst_f < 0.005
    assert worst_g < 0.004
    flutter = [c for c in res.crossings if c.mode == 4 and c.kind == "flutter"]
    assert len(flutter) == 1
    print(f"bah_plane deck flutter: {flutter[0].velocity:.2f} m/s, {flutter[0].frequency_hz:.4f} Hz")
    assert abs(flutter[0].velocity / 394.0 - 1) < 0.005
    assert abs(flutter[0].frequency_hz / 3.178 - 1) < 0.005


def test_cli_import_nastran_deck_with_units(tmp_path, capsys):
    """import-nastran --dlm on pt145 (a KE deck, in-lbf-s declared US here): the model file,
    its units, notes on stderr; a deck of shells: exit 2 and one line naming the card."""
    pytest.importorskip("panelaero")
    from aeroelastic_jsbsim.cli import main
    from aeroelastic_jsbsim.model.modal import load_model

    out = tmp_path / "pt145.npz"
    assert main(["import-nastran", str(PT145 / "pt145.bdf"), "--dlm", "--units", "US", "-o", str(out)]) == 0
    model = load_model(out)
    assert model.units == "US" and model.n_modes == 3 and model.mach == pytest.approx(0.45)
    captured = capsys.readouterr()
    assert "wrote" in captured.out
    deck = tmp_path / "plate.bdf"
    deck.write_text(
        "SOL 145\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,1.,1.,0.\n"
        "CTRIA3,10,1,1,2,3\nPSHELL,1,1,0.01\nMAT1,1,7.e10,,0.3,2700.\nCONM2,5,1,,1.\nENDDATA\n"
    )
    assert main(["import-nastran", str(deck), "--dlm", "-o", str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert (
        len(err) == 1
        and "line 7: CTRIA3: 1 CTRIA3 card(s): shells are not read as an elastic structure" in err[0]
    )


def test_pt145_ke_deck_solved_by_p_k_flutters_where_nastrans_k_table_crosses():
    """pt145's FLUTTER card is KE; the package solves p-k on the deck's own model. At g = 0 the
    K and p-k methods solve the same equation, so the p-k crossing must be where Nastran's KE
    table of point 2 changes sign (interpolated linearly between its rows: 6004 in/s,
    140.1 Hz; bound 1 %, measured +0.24 %, -0.3 %)."""
    pytest.importorskip("panelaero")
    from aeroelastic_jsbsim.method.flutter import pk_sweep
    from aeroelastic_jsbsim.sources import nastran_dlm

    lines = (PT145 / "pt145.f06").read_text().splitlines()
    start = next(i for i, t in enumerate(lines) if "POINT =    2" in t)
    rows = []
    for t in lines[start + 4 :]:
        parts = t.split()
        if len(parts) != 7:
            break
        rows.append([float(p) for p in parts])
    rows = np.array(rows)  # kfreq, 1/kfreq, velocity, damping, frequency, eigenvalue
    j = int(np.flatnonzero(np.diff(np.sign(rows[:, 3])))[0])
    t = rows[j, 3] / (rows[j, 3] - rows[j + 1, 3])
    v_ref = rows[j, 2] + t * (rows[j + 1, 2] - rows[j, 2])
    f_ref = rows[j, 4] + t * (rows[j + 1, 4] - rows[j, 4])
    built = nastran_dlm.deck_model(PT145 / "pt145.bdf")
    pts = nastran_dlm.flutter_points(nastran.read_bulk(PT145 / "pt145.bdf"))
    assert pts.method == "KE" and pts.reduced_frequency.size == 9
    res = pk_sweep(built.model, float(pts.density[0]), np.linspace(3000.0, 9000.0, 31))
    flutter = [c for c in res.crossings if c.kind == "flutter"]
    assert len(flutter) == 1 and flutter[0].mode == 2
    print(
        f"pt145: p-k {flutter[0].velocity:.1f} in/s {flutter[0].frequency_hz:.2f} Hz; "
        f"KE {v_ref:.1f}, {f_ref:.2f}"
    )
    assert abs(flutter[0].velocity / v_ref - 1) < 0.01
    assert abs(flutter[0].frequency_hz / f_ref - 1) < 0.01
