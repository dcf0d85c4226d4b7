"""Tests of the Nastran importer (aeroelastic_jsbsim.sources.nastran) against MSC Nastran's own numbers.

The reference case is tests/data/bah_plane (MSC Nastran SOL 145, from pyNastran's repository):
QHH written by OUTPUT4 in formatted form, the deck, the f06 and an OP2.
"""

from __future__ import annotations

import shutil
import struct
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim import ModelError, load_model
from aeroelastic_jsbsim.sources import nastran as nx

DATA = Path(__file__).parent / "data" / "bah_plane"
BDF = DATA / "bah_plane_qhh.bdf"
OP4 = DATA / "bah_plane_qhh.op4"
OP2 = DATA / "bah_plane_qhh.op2"
F06 = DATA / "bah_plane_qhh.f06"

K_DECK = [0.001, 0.05, 0.1, 0.2, 0.5, 1.0, 1.2, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 10.0]
# f06 "REAL EIGENVALUES (ACTUAL MODES USED IN THE DYNAMIC ANALYSIS)", generalized stiffness
F06_STIFFNESS = [
    1.065814e-14,
    3.232969e-12,
    2.377467e02,
    5.563491e02,
    2.989911e03,
    3.199282e03,
    8.308048e03,
    1.938500e04,
    6.710659e04,
    1.262809e05,
]


@pytest.fixture(scope="module")
def model():
    return nx.import_nastran(BDF, OP4, 0.2, f06_path=F06)


def _copy_case(tmp_path: Path) -> Path:
    """A writable copy of the bah_plane files; returns the directory."""
    for f in DATA.iterdir():
        shutil.copy(f, tmp_path / f.name)
    for f in tmp_path.iterdir():
        f.chmod(0o644)
    return tmp_path


# ------------------------------------------------------------------------------------ OUTPUT4


def test_op4_reads_all_qhh_matrices_in_file_order():
    mats = nx.read_op4_matrices(OP4)
    assert len(mats) == 30
    assert {m.name for m in mats} == {"QHH"}
    assert all(m.mtype == 4 and m.precision == "double" and m.is_complex for m in mats)
    assert [m.line for m in mats[:3]] == [1, 54, 107]
    q = nx.read_op4(OP4)["QHH"]
    assert len(q) == 30 and q[0].shape == (10, 10) and q[0].dtype == complex
    # first numbers of matrix 1 (line 3): -7.207785778E-04-2.555991306E-05, 3.935060068E-03 8.96...E-06
    assert q[0][0, 0] == complex(-7.207785778e-04, -2.555991306e-05)
    assert q[0][1, 0] == complex(3.935060068e-03, 8.960430340e-06)
    # column 10 starts at line 47 of matrix 1: -4.136005184E-16 1.781653409E-18
    assert q[0][0, 9] == complex(-4.136005184e-16, 1.781653409e-18)
    # matrix 9 (line 425) and matrix 24 (line 1220)
    assert q[8][0, 0] == complex(-7.121706217e-04, -2.601843538e-05)
    assert q[23][0, 0] == complex(3.162442607e-02, -3.217424783e-02)


def _write_op4(path: Path, name: str, a: np.ndarray, sparse: bool = False, bigmat: bool = False) -> None:
    """A formatted OUTPUT4 file in Nastran's layout (1P,5E16.9), dense or sparse columns."""
    nrows, ncols = a.shape
    cplx = np.iscomplexobj(a)
    mtype = 4 if cplx else 2
    lines = [f"{ncols:8d}{-nrows if bigmat else nrows:8d}{2:8d}{mtype:8d}{name:<8s}1P,5E16.9"]

    def numbers(vals):
        words = []
        for v in vals:
            words += [v.real, v.imag] if cplx else [v]
        return ["".join(f"{w:16.9E}" for w in words[i : i + 5]) for i in range(0, len(words), 5)], len(words)

    for j in range(ncols):
        nz = np.flatnonzero(a[:, j])
        if nz.size == 0:
            continue
        if not sparse:
            body, nw = numbers(a[nz[0] : nz[-1] + 1, j])
            lines += [f"{j + 1:8d}{nz[0] + 1:8d}{nw:8d}", *body]
            continue
        # strings of consecutive non-zero rows
        runs = np.split(nz, np.flatnonzero(np.diff(nz) > 1) + 1)
        col = []
        total = 0
        for run in runs:
            body, nw = numbers(a[run, j])
            if bigmat:
                col += [f"{nw + 1:8d}{run[0] + 1:8d}", *body]
                total += nw + 2
            else:
                col += [f"{run[0] + 1 + 65536 * (nw + 1):8d}", *body]
                total += nw + 1
        lines += [f"{j + 1:8d}{0:8d}{total:8d}", *col]
    lines += [f"{ncols + 1:8d}{1:8d}{1:8d}", f"{1.0:16.9E}"]
    with open(path, "a", newline="\r\n") as fh:
        fh.write("\n".join(lines) + "\n")


@pytest.mark.parametrize("sparse, bigmat", [(False, False), (True, False), (True, True)])
@pytest.mark.parametrize("cplx", [False, True])
def test_op4_dense_and_sparse_formats(tmp_path, sparse, bigmat, cplx):
    rng = np.random.default_rng(3)
    a = rng.normal(size=(7, 5))
    if cplx:
        a = a + 1j * rng.normal(size=a.shape)
    a[[0, 3, 4], 1] = 0.0  # gaps: several strings in a column
    a[:, 2] = 0.0  # a null column (not written)
    a[6, 4] = 0.0
    b = rng.normal(size=(3, 3))
    path = tmp_path / "m.op4"
    _write_op4(path, "AMAT", a, sparse, bigmat)
    _write_op4(path, "BMAT", b)
    _write_op4(path, "AMAT", 2 * a, sparse, bigmat)
    mats = nx.read_op4_matrices(path)
    assert [m.name for m in mats] == ["AMAT", "BMAT", "AMAT"]
    assert mats[0].bigmat is bigmat
    got = nx.read_op4(path)
    assert len(got["AMAT"]) == 2
    np.testing.assert_allclose(got["AMAT"][0], a, rtol=1e-8, atol=0)
    np.testing.assert_allclose(got["AMAT"][1], 2 * a, rtol=1e-8, atol=0)
    np.testing.assert_allclose(got["BMAT"][0], b, rtol=1e-8, atol=0)
    assert got["AMAT"][0].dtype == (complex if cplx else float)


def test_op4_matches_pynastran():
    op4 = pytest.importorskip("pyNastran.op4.op4")
    theirs = op4.OP4(debug=False).read_op4(str(OP4))["QHH"].data
    mine = nx.read_op4(OP4)["QHH"]
    assert len(theirs) == len(mine) == 30
    for a, b in zip(theirs, mine, strict=True):
        np.testing.assert_array_equal(np.asarray(a), b)


def test_op4_errors(tmp_path):
    with pytest.raises(ModelError, match=r"nope\.op4: no such OUTPUT4 file"):
        nx.read_op4(tmp_path / "nope.op4")
    lines = OP4.read_text().splitlines()
    cut = tmp_path / "cut.op4"
    cut.write_text("\n".join(lines[:100]) + "\n")
    with pytest.raises(
        nx.NastranError, match=r"cut\.op4, line 100: matrix QHH \(#2\), column 10: .*truncated"
    ):
        nx.read_op4(cut)
    bad = tmp_path / "bad.op4"
    bad.write_text("\n".join(lines[:4] + [lines[4][:20] + "x" + lines[4][21:]] + lines[5:]) + "\n")
    with pytest.raises(nx.NastranError, match=r"bad\.op4, line 5: matrix QHH \(#1\): cannot read a number"):
        nx.read_op4(bad)
    short = tmp_path / "short.op4"  # a column with fewer numbers than announced
    short.write_text("\n".join(lines[:3] + lines[4:]) + "\n")
    with pytest.raises(nx.NastranError, match=r"short\.op4, line 2: .*announces 20 words but 15"):
        nx.read_op4(short)
    binary = tmp_path / "bin.op4"
    binary.write_bytes(struct.pack("<i", 24) + b"\0" * 24)
    with pytest.raises(nx.NastranError, match="binary file; a FORMATTED"):
        nx.read_op4(binary)


# ------------------------------------------------------------------------------------ bulk data


def test_bulk_reader_on_the_bah_deck():
    bulk = nx.read_bulk(BDF)
    names = {c.name for c in bulk.cards}
    assert {"GRID", "CBAR", "CAERO1", "AERO", "MKAERO1", "FLUTTER", "FLFACT", "PARAM", "TABDMP1"} <= names
    assert len(bulk.named("GRID")) == 20  # from INCLUDE 'structure_bah.inc'
    aero = bulk.named("AERO")[0]
    assert aero.real(4) == 4.0 and aero.real(5) == 1.225
    assert aero.file.endswith("aero_bah.inc")
    assert bulk.param("LMODES").integer(3) == 10
    assert "FMETHOD = 502" in bulk.case_control
    pairs = nx.mkaero1_pairs(bulk)
    assert len(pairs) == 30
    assert pairs[:9] == [(0.0, k) for k in K_DECK[:8]] + [(0.2, 0.001)]
    assert pairs[16] == (0.0, 2.0) and pairs[-1] == (0.2, 10.0)
    fl = nx.flutter_entries(bulk)
    assert fl[502]["method"] == "PK" and fl[502]["mach"].tolist() == [0.2]
    v = fl[502]["velocity"]  # FLFACT,6,30., THRU, 450., 30
    np.testing.assert_allclose(v, np.linspace(30.0, 450.0, 30), rtol=1e-12)
    v501 = fl[501]["velocity"]  # small field with tabs, two continuations, 22 values
    assert len(v501) == 22 and v501[0] == 4774.30 and v501[-1] == -5542.34 and v501[15] == 5358.96


def _large(first: str, fields: list[str], cont: str) -> str:
    return f"{first:<8s}" + "".join(f"{f:>16s}" for f in fields).ljust(64) + f"{cont}\n"


def test_bulk_formats(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "inner.inc").write_text("aero, 0, , 3.5 $ free field, lower case\n")
    (tmp_path / "sub" / "mid.inc").write_text("INCLUDE 'inner.inc'\nPARAM   LMODES  4\n")
    deck = tmp_path / "deck.bdf"
    deck.write_text(
        "SOL 145\nCEND\nSDAMP = 5\nPARAM,LFREQ,0.5\n"
        "BEGIN BULK\n"
        "$ a comment line\n"
        "include 'sub/mid.inc'\n"
        # large field (16-character fields), continued with '*' lines
        + _large("MKAERO1*", ["0.0", "0.3", "", ""], "*A")
        + _large("*A", ["", "", "", ""], "*B")
        + _large("*B", ["1.-3", "0.1", "1.0", ""], "*C")
        + _large("*C", ["4."], "")
        # small field with a tab, blank-column continuation
        + "MKAERO1 0.5\t\t\t\t\t\t\t\n"
        "        .2      2.0\n"
        "FLFACT,1,1.,THRU,3.,5,1.5\n"
        "FLFACT  2       .1      .2      .3\n"
        "ENDDATA\n"
        "GARBAGE after enddata is never read ,,,,,,,,,,,,,,,,\n"
    )
    bulk = nx.read_bulk(deck)
    assert bulk.named("AERO")[0].real(4) == 3.5
    assert bulk.named("AERO")[0].file.endswith("inner.inc")
    assert bulk.param("LMODES").integer(3) == 4
    assert bulk.param("LFREQ").real(3) == 0.5  # case-control PARAM
    assert "SDAMP = 5" in bulk.case_control
    assert nx.mkaero1_pairs(bulk) == [
        (0.0, 0.001),
        (0.0, 0.1),
        (0.0, 1.0),
        (0.0, 4.0),
        (0.3, 0.001),
        (0.3, 0.1),
        (0.3, 1.0),
        (0.3, 4.0),
        (0.5, 0.2),
        (0.5, 2.0),
    ]
    f = nx.flfact_values(bulk)
    # FMID = 1.5: f_i = [F1 (FNF-FMID)(NF-i) + FNF (FMID-F1)(i-1)] / [(FNF-FMID)(NF-i) + (FMID-F1)(i-1)]
    i = np.arange(1, 6)
    expect = (1.0 * 1.5 * (5 - i) + 3.0 * 0.5 * (i - 1)) / (1.5 * (5 - i) + 0.5 * (i - 1))
    np.testing.assert_allclose(f[1], expect)
    assert f[1][0] == 1.0 and f[1][-1] == 3.0 and f[1][2] == 1.5
    np.testing.assert_allclose(f[2], [0.1, 0.2, 0.3])


def test_bulk_errors(tmp_path):
    deck = tmp_path / "d.bdf"
    deck.write_text("BEGIN BULK\nINCLUDE 'missing.inc'\nENDDATA\n")
    with pytest.raises(nx.NastranError, match=r"d\.bdf, line 2: INCLUDE file 'missing.inc' not found"):
        nx.read_bulk(deck)
    deck.write_text("BEGIN BULK\n$\nMKAERO1,0.,abc\n+,0.1\nENDDATA\n")
    with pytest.raises(nx.NastranError, match=r"d\.bdf, line 3: MKAERO1: field 3 = 'ABC' is not a real"):
        nx.mkaero1_pairs(nx.read_bulk(deck))
    deck.write_text("BEGIN BULK\n+,0.1\n")
    with pytest.raises(nx.NastranError, match=r"d\.bdf, line 2: continuation line with no card"):
        nx.read_bulk(deck)
    with pytest.raises(nx.NastranError, match="no such Nastran input deck"):
        nx.read_bulk(tmp_path / "none.bdf")


# ------------------------------------------------------------------------------------ eigenvalues


def test_f06_eigenvalue_table():
    eig = nx.read_f06_real_eigenvalues(F06)
    assert "ACTUAL MODES USED" in eig.source and eig.modes_used
    assert eig.mode.tolist() == list(range(1, 11))
    np.testing.assert_array_equal(eig.stiffness, F06_STIFFNESS)
    np.testing.assert_array_equal(eig.eigenvalue, F06_STIFFNESS)
    np.testing.assert_array_equal(eig.mass, np.ones(10))
    assert eig.cycles[3] == 3.753996 and eig.radians[2] == 1.541904e01


def test_f06_table_choice_and_page_breaks(tmp_path):
    lines = F06.read_text().splitlines()
    # without the ACTUAL MODES USED tables: the AFTER AUGMENTATION one (12 modes; mode 7 = 8.308048E+03,
    # the BEFORE table has 8.308047E+03)
    keep = []
    skip = False
    for s in lines:
        if "R E A L   E I G E N V A L U E S" in s:
            skip = False
        if "ACTUAL MODES USED" in s:
            skip = True
            keep.pop()  # its title line
        if not skip:
            keep.append(s)
    f = tmp_path / "a.f06"
    f.write_text("\n".join(keep))
    eig = nx.read_f06_real_eigenvalues(f)
    assert "AFTER AUGMENTATION" in eig.source and not eig.modes_used
    assert len(eig) == 12 and eig.stiffness[6] == 8.308048e03
    # a table split by a page break (title, subtitle, label, headings repeated) is followed
    start = next(i for i, s in enumerate(keep) if "AFTER AUGMENTATION" in s)
    row6 = next(i for i in range(start, len(keep)) if keep[i].split()[:2] == ["6", "6"])
    page = [
        "1    BAH WING                                            PAGE    15",
        "      FLUTTER ANALYSIS",
        "0     PK METHOD                                          SUBCASE 1",
        " ",
        *keep[start - 1 : start + 3],
    ]
    split = keep[: row6 + 1] + page + keep[row6 + 1 :]
    f.write_text("\n".join(split))
    eig2 = nx.read_f06_real_eigenvalues(f)
    assert len(eig2) == 12
    np.testing.assert_array_equal(eig2.stiffness, eig.stiffness)
    f.write_text("nothing here\n")
    with pytest.raises(nx.NastranError, match=r"a\.f06: no REAL EIGENVALUES table"):
        nx.read_f06_real_eigenvalues(f)


def test_op2_bah_plane_has_no_lama():
    names = nx.list_op2_tables(OP2)
    assert names == [
        "PVT0", "CSTM", "GPL", "GPDT", "EPT", "MPT", "GEOM2",
        "GEOM4", "GEOM1", "BGPDT", "DITS", "DYNAMICS", "CASECC", "CLAMA",
    ]  # fmt: skip
    with pytest.raises(nx.NastranError) as err:
        nx.read_op2_real_eigenvalues(OP2)
    msg = str(err.value)
    assert str(OP2) in msg and "no real eigenvalue table (LAMA)" in msg and "CLAMA" in msg and "--f06" in msg
    with pytest.raises(ModelError, match="LAMA"):
        nx.import_nastran(BDF, OP4, 0.2, op2_path=OP2)


def _op2_bytes(tables, header: bool) -> bytes:
    """A 32-bit little-endian OP2 file holding ``tables`` [(name, [subtable bytes])]."""
    out = []

    def rec(b: bytes):
        out.append(struct.pack("<i", len(b)) + b + struct.pack("<i", len(b)))

    def mark(v: int):
        rec(struct.pack("<i", v))

    def record(b: bytes):
        mark(len(b) // 4)
        rec(b)

    if header:
        mark(3)
        rec(struct.pack("<3i", 5, 22, 19))
        mark(7)
        rec(b"NASTRAN FORT TAPE ID CODE - ")
        mark(2)
        rec(b"XXXXXXXX")
        mark(-1)
        mark(0)
    for name, subs in tables:
        nm = f"{name:<8s}".encode()
        record(nm)
        mark(-1)
        record(struct.pack("<7i", 101, 0, 0, 0, 0, 0, 0))
        for v in (-2, 1, 0):
            mark(v)
        record(nm)
        isub = -3
        for s in subs:
            for v in (isub, 1, 0):
                mark(v)
            record(s)
            isub -= 1
        for v in (isub, 1, 0):
            mark(v)
        mark(0)
    mark(0)
    return b"".join(out)


@pytest.mark.parametrize("header", [False, True])
def test_op2_lama_table(tmp_path, header):
    w = np.sqrt(np.array([*F06_STIFFNESS, 5.739918e05, 1.283584e06]))
    lama = b"".join(
        struct.pack("<2i5f", i + 1, i + 1, w[i] ** 2, w[i], w[i] / (2 * np.pi), 1.0, w[i] ** 2)
        for i in range(12)
    )
    ident = struct.pack("<146i", *([21] + [0] * 145))
    f = tmp_path / "m.op2"
    f.write_bytes(
        _op2_bytes([("PVT0", [b"LMODES  " + struct.pack("<2i", 1, 10)]), ("LAMA", [ident, lama])], header)
    )
    assert nx.list_op2_tables(f) == ["PVT0", "LAMA"]
    eig = nx.read_op2_real_eigenvalues(f)
    assert len(eig) == 12 and eig.mode.tolist() == list(range(1, 13))
    np.testing.assert_allclose(eig.stiffness[:10], F06_STIFFNESS, rtol=1e-7)
    m = nx.import_nastran(BDF, OP4, 0.2, op2_path=f, f06_path=F06)  # both given: must agree
    np.testing.assert_allclose(np.diag(m.stiffness), F06_STIFFNESS, rtol=1e-7)
    f.write_bytes(f.read_bytes()[:-10])
    with pytest.raises(nx.NastranError, match=r"m\.op2: truncated OP2 file"):
        nx.list_op2_tables(f)


# ------------------------------------------------------------------------------------ import


def test_import_matches_nastran(model):
    assert model.n_modes == 10
    np.testing.assert_array_equal(model.k, K_DECK)
    assert model.gaf.shape == (15, 10, 10)
    q = nx.read_op4(OP4)["QHH"]
    pairs = nx.mkaero1_pairs(nx.read_bulk(BDF))
    for j, k in enumerate(K_DECK):
        np.testing.assert_array_equal(model.gaf[j], q[pairs.index((0.2, k))])
    np.testing.assert_array_equal(model.gaf[8], q[23])  # k = 2.0 from the second MKAERO1 card
    np.testing.assert_array_equal(model.mass, np.eye(10))
    np.testing.assert_array_equal(np.diag(model.stiffness), F06_STIFFNESS)
    assert model.stiffness[2, 2] == 2.377467e02
    assert np.count_nonzero(model.stiffness - np.diag(np.diag(model.stiffness))) == 0
    np.testing.assert_array_equal(model.damping, np.zeros((10, 10)))
    assert model.ref_length == 2.0 and model.mach == 0.2 and model.units == "SI"
    # the two 0 Hz Lanczos modes are rigid-body modes of unknown direction
    assert model.mode_labels == ("rigid1", "rigid2") + tuple(f"mode{i}" for i in range(3, 11))
    assert model.rigid_indices.size == 0
    # Mach 0 gives the other half of the matrices
    m0 = nx.import_nastran(BDF, OP4, 0.0, f06_path=F06, units="US")
    np.testing.assert_array_equal(m0.gaf[0], q[0])
    assert m0.mach == 0.0 and m0.units == "US"


def test_import_round_trips_through_npz(model, tmp_path):
    path = tmp_path / "bah.npz"
    model.save(path)
    again = load_model(path)
    np.testing.assert_array_equal(again.gaf, model.gaf)
    np.testing.assert_array_equal(again.k, model.k)
    assert again.ref_length == 2.0


def test_gaf_physics(model):
    """The QHH order is right if the data behave like doublet-lattice forces as k -> 0."""
    k, q = model.k, model.gaf
    # Im Q(k) / k tends to a finite limit: smooth over the first three k (0.001, 0.05, 0.1)
    ratio = q.imag / k[:, None, None]
    scale = np.abs(ratio[0]).max()
    assert np.abs(ratio[1] - ratio[0]).max() < 0.15 * scale
    assert np.abs(ratio[2] - ratio[1]).max() < 0.15 * scale
    assert np.abs(q[0].imag).max() < 2e-3 * np.abs(q[5].imag).max()  # k = 0.001 against k = 1
    # The two rigid-body modes (0 Hz) span plunge and pitch: at k -> 0 their Re Q columns are
    # parallel (only pitch makes a steady force); the plunge combination's Re Q vanishes like k^2.
    _, s, vt = np.linalg.svd(q[0].real[:, :2])
    assert s[1] < 1e-4 * s[0]
    plunge = vt[1]
    re = np.array([np.linalg.norm(q[j].real[:, :2] @ plunge) for j in range(4)])
    np.testing.assert_allclose(re[2] / re[1], (k[2] / k[1]) ** 2, rtol=0.05)
    np.testing.assert_allclose(re[1] / re[0], (k[1] / k[0]) ** 2, rtol=0.2)
    # Mach 0 and 0.2 differ by a few per cent (compressibility), not more
    m0 = nx.import_nastran(BDF, OP4, 0.0, f06_path=F06)
    rel = np.linalg.norm(m0.gaf[:8] - q[:8], axis=(1, 2)) / np.linalg.norm(q[:8], axis=(1, 2))
    assert np.all(rel < 0.06) and np.all(rel > 1e-3)


def test_import_errors(tmp_path):
    with pytest.raises(ModelError, match=r"Mach 0.5 is not on the MKAERO cards; available: 0, 0.2"):
        nx.import_nastran(BDF, OP4, 0.5, f06_path=F06)
    with pytest.raises(ModelError, match=r"missing\.op4: no such OUTPUT4 file"):
        nx.import_nastran(BDF, tmp_path / "missing.op4", 0.2, f06_path=F06)
    with pytest.raises(ModelError, match=r"no matrix KHH in this OUTPUT4 file \(it holds: QHH\)"):
        nx.import_nastran(BDF, OP4, 0.2, f06_path=F06, matrix="KHH")
    with pytest.raises(ModelError, match="give the f06"):
        nx.import_nastran(BDF, OP4, 0.2)
    d = _copy_case(tmp_path)
    lines = OP4.read_text().splitlines()
    (d / "short.op4").write_text("\n".join(lines[: 29 * 53]) + "\n")  # 29 whole matrices
    with pytest.raises(
        ModelError, match=r"short\.op4: holds 29 QHH matrices but the MKAERO cards .* give 30"
    ):
        nx.import_nastran(BDF, d / "short.op4", 0.2, f06_path=F06)
    (d / "trunc.op4").write_text("\n".join(lines[:-3]) + "\n")
    with pytest.raises(
        ModelError, match=r"trunc\.op4, line 1584: matrix QHH \(#30\), column 10: .*truncated"
    ):
        nx.import_nastran(BDF, d / "trunc.op4", 0.2, f06_path=F06)
    deck = (d / BDF.name).read_text()
    (d / "lm8.bdf").write_text(deck.replace("PARAM,LMODES,10", "PARAM,LMODES,8"))
    with pytest.raises(ModelError, match=r"10 x 10 but PARAM LMODES = 8 in .*lm8\.bdf"):
        nx.import_nastran(d / "lm8.bdf", OP4, 0.2, f06_path=F06)
    (d / "damp.bdf").write_text(deck.replace("SUBCASE 2\n", "SUBCASE 2\n  SDAMP = 2001\n"))
    # SDAMP = 2001 selects TABDMP1 2001 (g = 0.01 at 0 Hz, 0.005 at 100 Hz): b_i = g(f_i) m_i omega_i
    damped = nx.import_nastran(d / "damp.bdf", OP4, 0.2, f06_path=F06)
    f = nx.read_f06_real_eigenvalues(F06).cycles[:10]
    np.testing.assert_allclose(
        np.diag(damped.damping), (0.01 - 5e-5 * f) * 2 * np.pi * f, rtol=1e-6, atol=1e-12
    )
    (d / "noaero.bdf").write_text(deck.replace("INCLUDE 'aero_bah.inc'", ""))
    with pytest.raises(ModelError, match=r"noaero\.bdf: no AERO card"):
        nx.import_nastran(d / "noaero.bdf", OP4, 0.2, f06_path=F06)
    # an f06 with only the 8 Lanczos modes (no LMODES in the deck): too few modes for 10 x 10 QHH
    f06 = F06.read_text().splitlines()
    i = next(j for j, s in enumerate(f06) if "BEFORE AUGMENTATION" in s)
    (d / "eight.f06").write_text("\n".join(f06[i - 1 : i + 12]) + "\n")
    (d / "nolm.bdf").write_text(deck.replace("PARAM,LMODES,10", ""))
    with pytest.raises(ModelError, match=r"eight\.f06, line 1: REAL EIGENVALUES.* lists 8 modes .* 10 x 10"):
        nx.import_nastran(d / "nolm.bdf", OP4, 0.2, f06_path=d / "eight.f06")


def test_imported_model_reproduces_nastran_flutter_crossing(model):
    """End to end: p-k (docs/method.md §2-§3, QHH linear in k as Nastran's IMETH = L) on the imported
    model puts the 3.75 Hz mode's damping through zero between Nastran's 392.07 and 406.55 m/s, at
    Nastran's 3.178 Hz (README of tests/data/bah_plane). A wrong b, k order or matrix order moves it."""
    b, rho, n = model.ref_length, 1.225, model.n_modes
    flat = model.gaf.reshape(len(model.k), -1)

    def root(v):
        w = np.sqrt(model.stiffness[3, 3])
        for _ in range(100):
            k = w * b / v
            qk = np.array(
                [np.interp(k, model.k, c.real) + 1j * np.interp(k, model.k, c.imag) for c in flat.T]
            )
            qk = qk.reshape(n, n)
            q = 0.5 * rho * v**2
            a = np.block([[q * qk.imag / w, q * qk.real - model.stiffness], [np.eye(n), np.zeros((n, n))]])
            lam = np.linalg.eigvals(a)  # mass = I
            lam = lam[lam.imag > 1.0]
            lam = lam[np.argmin(abs(lam.imag - w))]
            if abs(lam.imag - w) < 1e-10 * w:
                break
            w = lam.imag
        return lam

    below, above = root(392.07), root(406.55)
    assert below.real < 0 < above.real
    v_cross = 392.07 + (406.55 - 392.07) * -below.real / (above.real - below.real)
    assert abs(v_cross - 394.0) < 0.01 * 394.0
    assert abs(below.imag / (2 * np.pi) - 3.178) < 0.01 * 3.178
