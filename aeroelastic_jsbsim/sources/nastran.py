"""Import a modal aeroelastic model from an MSC Nastran flutter run (SOL 145).

The model of docs/method.md §1 is assembled from three Nastran outputs:

* the generalized aerodynamic matrices QHH(m, k), written by a DMAP ``OUTPUT4 QHH`` in
  FORMATTED (ASCII) form, one N x N complex matrix per (Mach, reduced frequency) pair;
* the bulk data deck, for the (Mach, k) list of the MKAERO1 cards (which fixes the order of
  the matrices in the OUTPUT4 file), the reference chord of the AERO card and PARAM LMODES;
* the real eigenvalue table (generalized mass and stiffness per mode), from the ``.f06``
  printout or from the LAMA table of the ``.op2`` file.

Everything here is a small, self-contained reader (NumPy only): no pyNastran dependency.

Nastran conventions kept unchanged (they are the :class:`~aeroelastic_jsbsim.model.modal.ModalModel`
conventions): Q(k) is the generalized aerodynamic force per unit dynamic pressure, time factor
exp(+i omega t), k = omega b / U with b = AERO REFC / 2. Nastran's modes are its normal modes
(mass-normalised unless told otherwise), not unit rigid-body motions about the CG, so they are
labelled ``mode1, mode2, ...``; the modes of zero frequency (below ``RIGID_FREQUENCY_RATIO`` of
the largest, the 0 Hz Lanczos modes) are labelled ``rigid1, rigid2, ...`` instead: rigid-body
modes of unknown direction. Giving them the direction labels (f g h phi theta psi) needs a
transformation this module does not make; the flutter solver reports their crossings with kind
``rigid-body``.

Every error raises :class:`NastranError` (a :class:`~aeroelastic_jsbsim.model.modal.ModelError`) whose
message names the file, and, where it applies, the line.
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.model.modal import ModalModel, ModelError

__all__ = [
    "NastranError",
    "Op4Matrix",
    "read_op4_matrices",
    "read_op4",
    "BulkCard",
    "BulkData",
    "read_bulk",
    "mkaero1_pairs",
    "flfact_values",
    "flutter_entries",
    "skipped_notes",
    "modal_damping",
    "RealEigenvalues",
    "read_f06_real_eigenvalues",
    "list_op2_tables",
    "read_op2_real_eigenvalues",
    "import_nastran",
]


class NastranError(ModelError):
    """A Nastran file is missing, unreadable or inconsistent. The message names the file."""


# =============================================================================== OUTPUT4

_OP4_TYPES = {
    1: ("real", "single"),
    2: ("real", "double"),
    3: ("complex", "single"),
    4: ("complex", "double"),
}
_INT_LINE = re.compile(r"^\s*[-+]?\d+(\s+[-+]?\d+)*\s*$")
_HEADER_INTS = re.compile(r"(\s*[-+]?\d+){4}")
_FORMAT = re.compile(r"(\d*)\s*[EDG]\s*(\d+)\s*\.\s*(\d+)", re.IGNORECASE)


def _op4_header(s: str) -> bool:
    """True for a matrix header record: 4I8 then a name."""
    return len(s) > 32 and bool(_HEADER_INTS.fullmatch(s[:32])) and bool(s[32:40].strip())


@dataclass(frozen=True)
class Op4Matrix:
    """One matrix of an OUTPUT4 file.

    Attributes
    ----------
    name : str
        Matrix name (e.g. ``"QHH"``), upper case, blanks stripped.
    form : int
        Nastran matrix form (1 square, 2 rectangular, 3 diagonal, 6 symmetric, ...), as written.
    mtype : int
        Nastran type: 1 real single, 2 real double, 3 complex single, 4 complex double.
    data : ndarray, (nrows, ncols)
        The matrix, float64 or complex128 (whatever precision the file carries: a formatted
        file holds only the digits its FORTRAN format prints).
    line : int
        Line number (1-based) of the matrix's header record, for messages.
    bigmat : bool
        True when the header flags the BIGMAT sparse format (negative row count).
    """

    name: str
    form: int
    mtype: int
    data: np.ndarray
    line: int
    bigmat: bool = False

    @property
    def is_complex(self) -> bool:
        """True for a complex matrix (OUTPUT4 types 3 and 4)."""
        return self.mtype in (3, 4)

    @property
    def precision(self) -> str:
        """``"single"`` or ``"double"``: the precision Nastran held the matrix in."""
        return _OP4_TYPES[self.mtype][1]


def _read_text(path: Path, what: str) -> str:
    if not path.is_file():
        raise NastranError(f"{path}: no such {what} file")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise NastranError(f"{path}: cannot read the {what} file ({exc})") from None
    if b"\0" in raw[:4096]:
        raise NastranError(f"{path}: is a binary file; a FORMATTED (ASCII) {what} file is needed")
    return raw.decode("latin-1")


def _float(text: str) -> float:
    """A FORTRAN real: accepts D exponents and the exponent without E (``1.5-3``)."""
    s = text.strip().upper().replace("D", "E")
    m = re.fullmatch(r"([-+]?(?:\d+\.?\d*|\.\d+))([-+]\d+)", s)
    if m:
        s = f"{m.group(1)}E{m.group(2)}"
    return float(s)


def read_op4_matrices(path: str | Path) -> list[Op4Matrix]:
    """Read every matrix of a FORMATTED (ASCII) Nastran OUTPUT4 file, in file order.

    Supported: real and complex, single and double precision (from the header's type
    word), dense columns (``ICOL IROW NW`` then NW numbers from row IROW), and the sparse
    column formats (``ICOL 0 NW`` followed by strings, each headed by ``IS`` with
    ``L = IS // 65536 - 1``, ``IROW = IS - 65536 (L + 1)``, or, for BIGMAT matrices
    (negative row count in the header), by the two words ``L IROW``). Columns not written
    are null. The record of column NCOL + 1 closes a matrix. The numbers are read in the
    field width of the header's FORTRAN format (e.g. ``1P,5E16.9`` gives 16 characters).

    Parameters
    ----------
    path : str or Path
        The ``.op4`` file.

    Returns
    -------
    list of Op4Matrix
        Every matrix, in file order.

    Raises
    ------
    NastranError
        naming the file and line: missing or binary file, unparsable record, a column that
        does not fit the matrix, or a file that ends inside a matrix.
    """
    path = Path(path)
    lines = _read_text(path, "OUTPUT4").splitlines()
    out: list[Op4Matrix] = []
    i = 0
    n = len(lines)
    while i < n:
        if not lines[i].strip():
            i += 1
            continue
        mat, i = _op4_matrix(path, lines, i, len(out) + 1)
        out.append(mat)
    if not out:
        raise NastranError(f"{path}: holds no matrix (empty OUTPUT4 file)")
    return out


def _op4_matrix(path: Path, lines: list[str], i: int, count: int) -> tuple[Op4Matrix, int]:
    head = lines[i]
    hline = i + 1
    try:
        ncols, nrows, form, mtype = (int(head[j : j + 8]) for j in range(0, 32, 8))
    except ValueError:
        raise NastranError(
            f"{path}, line {hline}: expected a matrix header record (NCOL NROW FORM TYPE NAME FORMAT, "
            f"4I8,A8,...), found {head.strip()[:60]!r}"
        ) from None
    name = head[32:40].strip().upper()
    fmt = head[40:].strip()
    label = f"{path}, line {hline}: matrix {name or '?'} (#{count})"
    if mtype not in _OP4_TYPES:
        raise NastranError(f"{label}: unknown matrix type {mtype} (1 to 4 expected)")
    bigmat = nrows < 0
    nrows = abs(nrows)
    if ncols <= 0 or nrows == 0:
        raise NastranError(f"{label}: bad size {nrows} x {ncols}")
    m = _FORMAT.search(fmt)
    if not m:
        raise NastranError(f"{label}: cannot read the field width from the FORTRAN format {fmt!r}")
    width = int(m.group(2))
    is_complex = mtype in (3, 4)
    double = mtype in (2, 4)
    data = np.zeros((nrows, ncols), complex if is_complex else float)
    n = len(lines)
    i += 1

    def ints(j):
        s = lines[j]
        if _INT_LINE.match(s):
            return [int(t) for t in s.split()]
        return None

    def numbers(j):
        """Read data lines from j up to the next integer record; return values, next j."""
        vals: list[float] = []
        while j < n and lines[j].strip() and ints(j) is None and not _op4_header(lines[j]):
            s = lines[j].rstrip()
            for a in range(0, len(s), width):
                field = s[a : a + width]
                if not field.strip():
                    continue
                try:
                    vals.append(_float(field))
                except ValueError:
                    raise NastranError(
                        f"{path}, line {j + 1}: matrix {name} (#{count}): cannot read a number "
                        f"from {field!r} (field width {width} from format {fmt!r})"
                    ) from None
            j += 1
        return vals, j

    def place(vals, icol, irow, j, end, nw=None):
        where = f"{path}, line {j}: matrix {name} (#{count}), column {icol}"
        eof = " (the file ends there: truncated?)" if end >= n else " (truncated or corrupt file?)"
        if nw is not None and nw not in (len(vals), 2 * len(vals) if double else len(vals)):
            raise NastranError(
                f"{where}: the record announces {nw} words but {len(vals)} numbers follow{eof}"
            )
        if is_complex and len(vals) % 2:
            raise NastranError(f"{where}: odd number of words ({len(vals)}) for a complex matrix{eof}")
        if is_complex:
            v = np.asarray(vals[0::2]) + 1j * np.asarray(vals[1::2])
        else:
            v = np.asarray(vals, float)
        if irow < 1 or irow - 1 + v.size > nrows:
            raise NastranError(
                f"{where}: rows {irow} to {irow + v.size - 1} do not fit a matrix of {nrows} rows"
            )
        data[irow - 1 : irow - 1 + v.size, icol - 1] = v

    while True:
        while i < n and not lines[i].strip():
            i += 1
        if i >= n:
            raise NastranError(
                f"{label}: the file ends before the matrix's closing record (column {ncols + 1}): "
                "truncated file?"
            )
        rec = ints(i)
        if rec is None or len(rec) != 3:
            raise NastranError(
                f"{path}, line {i + 1}: matrix {name} (#{count}): expected a column record "
                f"(ICOL IROW NW), found {lines[i].strip()[:60]!r}"
            )
        icol, irow, nw = rec
        if icol == ncols + 1:  # closing record, followed by one dummy value
            _, i = numbers(i + 1)
            break
        if not 1 <= icol <= ncols:
            raise NastranError(
                f"{path}, line {i + 1}: matrix {name} (#{count}): column {icol} outside 1..{ncols}"
            )
        if irow > 0:  # dense column
            vals, j = numbers(i + 1)
            place(vals, icol, irow, i + 1, j, nw)
            i = j
            continue
        # sparse column: strings, each headed by IS (or L IROW for BIGMAT)
        i += 1
        while i < n:
            hdr = ints(i)
            if hdr is None or len(hdr) == 3:
                break
            if len(hdr) == 2:
                srow = hdr[1]
            elif len(hdr) == 1 and not bigmat:
                ell = hdr[0] // 65536 - 1
                srow = hdr[0] - 65536 * (ell + 1)
            else:
                raise NastranError(
                    f"{path}, line {i + 1}: matrix {name} (#{count}), column {icol}: bad string header "
                    f"{lines[i].strip()!r} ({'L IROW' if bigmat else 'IS'} expected)"
                )
            vals, j = numbers(i + 1)
            place(vals, icol, srow, i + 1, j)
            i = j
    return Op4Matrix(name=name, form=form, mtype=mtype, data=data, line=hline, bigmat=bigmat), i


def read_op4(path: str | Path) -> dict[str, list[np.ndarray]]:
    """Read a FORMATTED OUTPUT4 file into ``{name: [matrix, matrix, ...]}``.

    A name may appear many times (a DMAP ``OUTPUT4 QHH`` in SOL 145 writes one QHH per
    (Mach, k) pair); the list holds those matrices in file order. Each matrix is a dense
    ``(nrows, ncols)`` float64 or complex128 array.

    Parameters
    ----------
    path : str or Path
        The ``.op4`` file.

    Returns
    -------
    dict of str to list of numpy.ndarray
        Per matrix name, its matrices in file order, each (nrows, ncols).

    Raises
    ------
    NastranError
        As :func:`read_op4_matrices`, which lists the formats read.
    """
    out: dict[str, list[np.ndarray]] = {}
    for mat in read_op4_matrices(path):
        out.setdefault(mat.name, []).append(mat.data)
    return out


# =============================================================================== bulk data


@dataclass(frozen=True)
class BulkCard:
    """One bulk data entry.

    Attributes
    ----------
    name : str
        Card name, upper case, without the large-field ``*``.
    fields : tuple of str
        The data fields in Nastran numbering from field 2 (``fields[0]`` is field 2),
        continuations appended (8 fields per continuation; the continuation marker fields
        are dropped), stripped and upper case; blank fields are ``""``.
    file : str
        The file the card starts in.
    line : int
        The line (1-based) it starts on.
    """

    name: str
    fields: tuple[str, ...]
    file: str
    line: int

    @property
    def where(self) -> str:
        """The card's place for error messages: file, line and card name."""
        return f"{self.file}, line {self.line}: {self.name}"

    def field(self, i: int) -> str:
        """Field ``i`` in Nastran numbering.

        Parameters
        ----------
        i : int
            Field number (2 = first data field, 10 = first of the first continuation).

        Returns
        -------
        str
            The field, stripped and upper case; ``""`` when blank or absent.
        """
        j = i - 2
        return self.fields[j] if 0 <= j < len(self.fields) else ""

    def real(self, i: int, default: float | None = None) -> float:
        """Field ``i`` as a real number (Nastran real, e.g. ``1.-3``).

        Parameters
        ----------
        i : int
            Field number (Nastran numbering).
        default : float, optional
            The value of a blank field; without it a blank field is an error.

        Returns
        -------
        float
            The value.

        Raises
        ------
        NastranError
            Naming the file, line, card and field, when blank (no default) or not a number.
        """
        return self._number(i, default, _float, "a real number")

    def integer(self, i: int, default: int | None = None) -> int:
        """Field ``i`` as an integer.

        Parameters
        ----------
        i : int
            Field number (Nastran numbering).
        default : int, optional
            The value of a blank field; without it a blank field is an error.

        Returns
        -------
        int
            The value.

        Raises
        ------
        NastranError
            Naming the file, line, card and field, when blank (no default) or not an integer.
        """
        return self._number(i, default, int, "an integer")

    def _number(self, i: int, default, parse, what: str):
        """Field ``i`` by ``parse``; a blank field is ``default``, NastranError naming ``what``."""
        s = self.field(i)
        if not s:
            if default is None:
                raise NastranError(f"{self.where}: field {i} is blank, {what} is required")
            return default
        try:
            return parse(s)
        except ValueError:
            raise NastranError(f"{self.where}: field {i} = {s!r} is not {what}") from None


@dataclass(frozen=True)
class BulkData:
    """Bulk data of a deck (after BEGIN BULK, up to ENDDATA, INCLUDEs followed).

    Attributes
    ----------
    path : str
        The main deck.
    cards : tuple of BulkCard
        Every bulk entry, in deck order (INCLUDEd files in place).
    case_control : tuple of str
        The case control lines (between CEND and BEGIN BULK), upper case, comments removed.
    """

    path: str
    cards: tuple[BulkCard, ...]
    case_control: tuple[str, ...] = ()

    def named(self, name: str) -> list[BulkCard]:
        """The cards of one name, in deck order.

        Parameters
        ----------
        name : str
            Card name (any case).

        Returns
        -------
        list of BulkCard
            The cards called ``name``.
        """
        name = name.upper()
        return [c for c in self.cards if c.name == name]

    def param(self, name: str) -> BulkCard | None:
        """The last PARAM card of that name (Nastran takes the last), or None.

        PARAMs in the case control (``PARAM,NAME,VALUE``) are included, after the bulk ones.

        Parameters
        ----------
        name : str
            Parameter name (any case), e.g. ``"LMODES"``.

        Returns
        -------
        BulkCard or None
            The card (its field 3 is the value).
        """
        found = None
        for c in self.named("PARAM"):
            if c.field(2) == name.upper():
                found = c
        return found


_MAX_INCLUDE_DEPTH = 20


def _logical_lines(path: Path, root: Path, depth: int = 0) -> list[tuple[str, int, str]]:
    """(file, line number, text) of a deck with its INCLUDEs expanded in place."""
    what = "bulk data (INCLUDE)" if depth else "Nastran input deck"
    text = _read_text(path, what)
    lines = text.splitlines()
    out: list[tuple[str, int, str]] = []
    i = 0
    while i < len(lines):
        raw = lines[i]
        code = raw.split("$", 1)[0]
        if code[:7].upper() == "INCLUDE" and (len(code) == 7 or not code[7].isalnum()):
            start = i
            spec = code[7:]
            # a quoted file name may continue on following lines
            while spec.count("'") == 1 and i + 1 < len(lines):
                i += 1
                spec += lines[i].split("$", 1)[0].strip()
            m = re.search(r"'([^']*)'", spec) or re.search(r"(\S+)", spec)
            if not m:
                raise NastranError(f"{path}, line {start + 1}: INCLUDE without a file name")
            name = re.sub(r"\s+", "", m.group(1)) if "'" in spec else m.group(1)
            inc = Path(name)
            candidates = [inc] if inc.is_absolute() else [path.parent / inc, root.parent / inc]
            target = next((c for c in candidates if c.is_file()), None)
            if target is None:
                raise NastranError(
                    f"{path}, line {start + 1}: INCLUDE file {name!r} not found "
                    f"(looked in {', '.join(str(c.parent) for c in candidates)})"
                )
            if depth >= _MAX_INCLUDE_DEPTH:
                raise NastranError(f"{path}, line {start + 1}: INCLUDEs nested too deep (a cycle?)")
            out.extend(_logical_lines(target, root, depth + 1))
        else:
            out.append((str(path), i + 1, raw))
        i += 1
    return out


_FREE_FIELD = re.compile(r"^\s*[A-Za-z+*]?[A-Za-z0-9_+*.-]*\s*,")


def _split_line(text: str, file: str, line: int) -> tuple[str, list[str], bool]:
    """Split one physical bulk line: (first field, data fields, is large field).

    Free-field when a comma follows the first field (``GRID,1,,0.``, ``+CONT,1.``,
    ``,1.``); otherwise small- or large-field columns (a comma further on, as in a DEQATN
    expression, is data).
    """
    code = text.split("$", 1)[0].rstrip()
    if _FREE_FIELD.match(code):
        parts = [p.strip().upper() for p in code.split(",")]
        first = parts[0]
        large = first.endswith("*") or first.startswith("*")
        per = 4 if large else 8
        data = parts[1 : 1 + per]
        if len(parts) > per + 2:
            raise NastranError(
                f"{file}, line {line}: free-field line with {len(parts)} fields "
                f"(at most {per + 2} on one line: name, {per} data fields, continuation)"
            )
        return first, data + [""] * (per - len(data)), large
    code = code.expandtabs(8)
    first = code[:8].strip().upper()
    large = first.endswith("*") or first.startswith("*")
    if large:
        data = [code[a : a + 16].strip().upper() for a in range(8, 72, 16)]
    else:
        data = [code[a : a + 8].strip().upper() for a in range(8, 72, 8)]
    return first, data, large


def read_bulk(path: str | Path) -> BulkData:
    """Read the bulk data entries of a Nastran deck.

    Handles INCLUDE (file name in quotes, relative to the including file, else to the main
    deck), free-field (comma separated) lines, small-field (8-character) and large-field
    (name ending in ``*``, 16-character fields, continuation lines starting with ``*``)
    lines, tabs (expanded to 8-column stops), comments (``$`` to end of line), continuation
    lines (first column ``+``, ``*``, blank or ``,``; markers are not matched), upper/lower
    case. Reading starts after BEGIN BULK (the whole file is bulk data if there is none) and
    stops at ENDDATA.

    Parameters
    ----------
    path : str or Path
        The input deck (``.bdf``, ``.dat``, ``.nas``).

    Returns
    -------
    BulkData
        The bulk entries in deck order, and the case control lines.

    Raises
    ------
    NastranError
        for a missing deck or INCLUDE file, or an unreadable line (with its file and line).
    """
    path = Path(path)
    flat = _logical_lines(path, path)
    start = 0
    cend = None
    for j, (_, _, text) in enumerate(flat):
        code = text.split("$", 1)[0].strip().upper()
        if cend is None and code == "CEND":
            cend = j
        if re.match(r"BEGIN\s+BULK\b", code):
            start = j + 1
            break
    case: list[tuple[str, int, str]] = []
    if start and cend is not None:
        for f, ln, t in flat[cend + 1 : start - 1]:
            t = t.split("$", 1)[0].strip().upper()
            if t:
                case.append((f, ln, t))

    cards: list[BulkCard] = []
    cur: tuple[str, list[str], str, int] | None = None

    def flush():
        if cur is not None:
            name, data, f, ln = cur
            while data and not data[-1]:
                data.pop()
            cards.append(BulkCard(name=name, fields=tuple(data), file=f, line=ln))

    for file, line, text in flat[start:]:
        code = text.split("$", 1)[0]
        if not code.strip():
            continue
        if code.strip().upper().startswith("ENDDATA"):
            break
        head = code[0]
        if head.isalpha():
            flush()
            first, data, _ = _split_line(code, file, line)
            name = first.rstrip("*").strip()
            if not re.fullmatch(r"[A-Z][A-Z0-9_]*", name):
                raise NastranError(f"{file}, line {line}: cannot read a card name from {code.strip()[:40]!r}")
            cur = (name, list(data), file, line)
        elif head in "+* ,\t":
            if cur is None:
                raise NastranError(f"{file}, line {line}: continuation line with no card before it")
            _, data, _ = _split_line(code, file, line)
            cur[1].extend(data)
        else:
            raise NastranError(f"{file}, line {line}: cannot read bulk data line {code.strip()[:40]!r}")
    flush()

    # PARAMs given in the case control (PARAM,NAME,VALUE) count too (after the bulk ones).
    for file, line, text in case:
        if re.match(r"PARAM\b", text):
            parts = [p.strip() for p in re.split(r"[,\s]+", text)]
            cards.append(BulkCard(name="PARAM", fields=tuple(parts[1:]), file=file, line=line))
    return BulkData(path=str(path), cards=tuple(cards), case_control=tuple(t for _, _, t in case))


SKIPPED_KINDS = {
    "design optimisation (SOL 200)": (
        "DESVAR", "DVPREL1", "DVPREL2", "DVCREL1", "DVCREL2", "DVMREL1", "DVMREL2", "DVGRID", "DRESP1",
        "DRESP2", "DRESP3", "DCONSTR", "DCONADD", "DOPTPRM", "DEQATN", "DTABLE", "DLINK", "DSCREEN",
        "DESSUB", "DESOBJ", "DVSET", "DVAR",
    ),
    "static aeroelasticity (SOL 144)": (
        "TRIM", "AESTAT", "AESURF", "AESURFS", "AELINK", "AEPARM", "AECOMP", "AECOMPL", "AEDW", "AEFORCE",
        "AEPRESS", "CSSCHD", "DIVERG", "UXVEC", "MONPNT1", "MONPNT2", "MONPNT3", "MONDSP1", "SUPORT1",
        "DMI", "DMIK", "DMIJ", "DMIJI",
    ),
    "dynamic response (SOL 146)": (
        "GUST", "TLOAD1", "TLOAD2", "RLOAD1", "RLOAD2", "FREQ", "FREQ1", "FREQ2", "FREQ3", "FREQ4", "TABLED1",
        "TABLED2", "TABLED3", "TABLED4", "DAREA", "TSTEP", "TSTEPNL", "DLOAD", "RANDPS", "TABRND1",
        "TABRNDG", "ACSRCE", "LSEQ",
    ),
    "output or solution control": ("PARAM", "MDLPRM", "EIGC", "PLOTEL", "PAERO1", "PAERO2", "SET2"),
}  # fmt: skip
"""Cards the model builder skips, by kind (one note per card name)."""


def skipped_notes(bulk: BulkData, read: set[str] | frozenset[str]) -> list[str]:
    """One note per card name in the deck that is not in ``read``.

    Parameters
    ----------
    bulk : BulkData
        The deck.
    read : set of str
        The card names the caller reads.

    Returns
    -------
    list of str
        ``"NAME: n card(s) skipped (kind), first at FILE, line L"``, in deck order.
    """
    kind_of = {name: kind for kind, names in SKIPPED_KINDS.items() for name in names}
    seen: dict[str, list[BulkCard]] = {}
    for c in bulk.cards:
        if c.name not in read:
            seen.setdefault(c.name, []).append(c)
    return [
        f"{name}: {len(cs)} card(s) skipped ({kind_of.get(name, 'not used by the model')}), "
        f"first at {cs[0].file}, line {cs[0].line}"
        for name, cs in seen.items()
    ]


def mkaero1_pairs(bulk: BulkData) -> list[tuple[float, float]]:
    r"""The (Mach, k) pairs of the MKAERO1 and MKAERO2 cards, in the order Nastran writes QHH.

    For each MKAERO1 card, in deck order: each of its Mach numbers (fields 2-9) in turn, and
    for each Mach all of its reduced frequencies (continuation fields), k varying fastest.
    MKAERO2 cards give (Mach, k) pairs directly.

    Parameters
    ----------
    bulk : BulkData
        The deck (:func:`read_bulk`).

    Returns
    -------
    list of (float, float)
        The (Mach, k) pairs, one per matrix of the OUTPUT4 file.

    Raises
    ------
    NastranError
        Naming the card, when an MKAERO1 has no Mach number or no reduced frequency.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> deck = "BEGIN BULK\nMKAERO1 0.2     0.5\n+       0.1     1.0\nENDDATA\n"
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = pathlib.Path(d) / "wing.bdf"
    ...     _ = path.write_text(deck)
    ...     bulk = read_bulk(path)
    >>> mkaero1_pairs(bulk)
    [(0.2, 0.1), (0.2, 1.0), (0.5, 0.1), (0.5, 1.0)]
    """
    pairs: list[tuple[float, float]] = []
    for card in bulk.cards:
        if card.name == "MKAERO1":
            machs = [card.real(i) for i in range(2, 10) if card.field(i)]
            ks = [card.real(i) for i in range(10, 18) if card.field(i)]
            if not machs or not ks:
                raise NastranError(f"{card.where}: needs at least one Mach number and one reduced frequency")
            pairs.extend((m, k) for m in machs for k in ks)
        elif card.name == "MKAERO2":
            vals = [card.field(i) for i in range(2, 2 + len(card.fields))]
            for j in range(0, len(vals) - 1, 2):
                if vals[j] or vals[j + 1]:
                    pairs.append((card.real(2 + j), card.real(3 + j)))
    return pairs


def flfact_values(bulk: BulkData) -> dict[int, np.ndarray]:
    """FLFACT lists ``{sid: values}``.

    ``FLFACT SID F1 F2 ...`` lists values; ``FLFACT SID F1 THRU FNF NF FMID`` gives NF values
    from F1 to FNF, spaced by Nastran's rule
    ``f_i = [F1 (FNF - FMID)(NF - i) + FNF (FMID - F1)(i - 1)] / [(FNF - FMID)(NF - i) + (FMID - F1)(i - 1)]``
    (linear for the default FMID = (F1 + FNF) / 2).

    Parameters
    ----------
    bulk : BulkData
        The deck.

    Returns
    -------
    dict of int to numpy.ndarray
        ``{sid: values}`` (units as on the card).

    Raises
    ------
    NastranError
        Naming the card, for a THRU form with NF < 2 or a field that is not a number.
    """
    out: dict[int, np.ndarray] = {}
    for card in bulk.named("FLFACT"):
        sid = card.integer(2)
        if card.field(4) == "THRU":
            f1, fn = card.real(3), card.real(5)
            nf = card.integer(6)
            if nf < 2:
                raise NastranError(f"{card.where}: THRU form needs NF >= 2, has {nf}")
            fmid = card.real(7, (f1 + fn) / 2.0)
            i = np.arange(1, nf + 1)
            a = (fn - fmid) * (nf - i)
            b = (fmid - f1) * (i - 1)
            out[sid] = (f1 * a + fn * b) / (a + b)
        else:
            out[sid] = np.array([card.real(i) for i in range(3, 2 + len(card.fields)) if card.field(i)])
    return out


def flutter_entries(bulk: BulkData) -> dict[int, dict]:
    """FLUTTER cards ``{sid: {method, density, mach, velocity, imeth, nvalue, eps}}``.

    ``density``, ``mach`` and ``velocity`` are the FLFACT values (density ratios, Mach
    numbers, velocities; for the K method the third list is reduced frequencies).

    Parameters
    ----------
    bulk : BulkData
        The deck.

    Returns
    -------
    dict of int to dict
        ``{sid: {method, density, mach, velocity, imeth, nvalue, eps}}``; the lists are
        numpy arrays in the deck's units.

    Raises
    ------
    NastranError
        Naming the card, when it refers to an FLFACT that is not in the deck.
    """
    facts = flfact_values(bulk)
    out: dict[int, dict] = {}
    for card in bulk.named("FLUTTER"):
        sid = card.integer(2)
        ids = [card.integer(i) for i in (4, 5, 6)]
        missing = [i for i in ids if i not in facts]
        if missing:
            raise NastranError(f"{card.where}: FLFACT {missing[0]} not in the deck")
        out[sid] = {
            "method": card.field(3),
            "density": facts[ids[0]],
            "mach": facts[ids[1]],
            "velocity": facts[ids[2]],
            "imeth": card.field(7) or "L",
            "nvalue": card.integer(8, 0),
            "eps": card.real(9, 1.0e-3),
        }
    return out


def modal_damping(bulk: BulkData, frequency_hz: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """Viscous modal damping (N, N) of the TABDMP1 table that SDAMP selects (zero without).

    b_i = g(f_i) m_i omega_i for TYPE G (Nastran's PK equivalent viscous damping at each
    mode's natural frequency), 2 zeta m omega for CRIT, m omega / Q for Q; the table is
    interpolated linearly in f and held constant beyond its ends.

    Parameters
    ----------
    bulk : BulkData
        The deck.
    frequency_hz, mass : numpy.ndarray, shape (N,)
        Natural frequencies and generalized masses of the modes.

    Returns
    -------
    numpy.ndarray, shape (N, N)
        Diagonal damping matrix (the deck's units).

    Raises
    ------
    NastranError
        SDAMP naming a table that is not a TABDMP1 of the deck, a TYPE not G/CRIT/Q.
    """
    n = len(frequency_hz)
    sid = None
    for text in bulk.case_control:
        m = re.match(r"SDAMP(?:ING)?\s*(\([^)]*\))?\s*=\s*(\d+)", text)
        if m:
            sid = int(m.group(2))
    if sid is None:
        return np.zeros((n, n))
    tabs = [t for t in bulk.named("TABDMP1") if t.integer(2) == sid]
    if not tabs:
        raise NastranError(f"{bulk.path}: SDAMP = {sid} but no TABDMP1 {sid} in the deck")
    t = tabs[-1]
    kind = t.field(3) or "G"
    vals = []
    for i in range(10, 2 + len(t.fields)):
        if t.field(i) == "ENDT":
            break
        if t.field(i):
            vals.append(t.real(i))
    f, g = np.array(vals[0::2]), np.array(vals[1::2])
    if f.size == 0 or f.size != g.size:
        raise NastranError(f"{t.where}: the table needs (frequency, damping) pairs ending in ENDT")
    val = np.interp(frequency_hz, f, g)
    w = 2 * np.pi * np.asarray(frequency_hz, float)
    m = np.asarray(mass, float)
    if kind == "G":
        b = val * m * w
    elif kind == "CRIT":
        b = 2 * val * m * w
    elif kind == "Q":
        b = np.where(val > 0, m * w / np.where(val > 0, val, 1.0), 0.0)
    else:
        raise NastranError(f"{t.where}: TYPE (field 3) = {kind!r}: G, CRIT or Q")
    return np.diag(b)


# =============================================================================== eigenvalues


@dataclass(frozen=True)
class RealEigenvalues:
    """A Nastran real eigenvalue table (f06 "REAL EIGENVALUES" or OP2 LAMA).

    Attributes
    ----------
    mode, order : (n,) int
        Mode number and extraction order.
    eigenvalue : (n,) float
        omega^2 (rad^2/s^2).
    radians, cycles : (n,) float
        omega (rad/s) and omega / (2 pi) (Hz).
    mass, stiffness : (n,) float
        Generalized mass and stiffness of each mode (model units).
    source : str
        The file, and which table (``"... (AFTER AUGMENTATION OF RESIDUAL VECTORS)"``).
    modes_used : bool
        True when the table is Nastran's "ACTUAL MODES USED IN THE DYNAMIC ANALYSIS" (the
        LMODES/LFREQ/HFREQ selection already made).
    """

    mode: np.ndarray
    order: np.ndarray
    eigenvalue: np.ndarray
    radians: np.ndarray
    cycles: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    source: str
    modes_used: bool = False

    def __len__(self) -> int:
        return len(self.mode)

    def take(self, idx) -> RealEigenvalues:
        """Select rows of the table.

        Parameters
        ----------
        idx : array_like of int
            Indices into the table.

        Returns
        -------
        RealEigenvalues
            A new table of those rows, same source.
        """
        idx = np.asarray(idx, int)
        names = ("mode", "order", "eigenvalue", "radians", "cycles", "mass", "stiffness")
        return RealEigenvalues(
            *(getattr(self, f)[idx] for f in names),
            source=self.source,
            modes_used=self.modes_used,
        )


def _eig_row(line: str) -> tuple | None:
    t = line.split()
    if len(t) != 7:
        return None
    try:
        return (int(t[0]), int(t[1]), *(_float(x) for x in t[2:]))
    except ValueError:
        return None


_TABLE_RANK = ("ACTUAL MODES USED", "AFTER AUGMENTATION", "", "BEFORE AUGMENTATION")


def read_f06_real_eigenvalues(path: str | Path) -> RealEigenvalues:
    """The real eigenvalue table of a Nastran ``.f06`` printout.

    Of the tables titled ``R E A L   E I G E N V A L U E S`` the first one of the best kind is
    taken: "(ACTUAL MODES USED IN THE DYNAMIC ANALYSIS)" (the modes the flutter analysis used),
    else "(AFTER AUGMENTATION OF RESIDUAL VECTORS)", else the table without a qualifier, else
    "(BEFORE AUGMENTATION ...)". A table continued over page breaks is followed.

    Parameters
    ----------
    path : str or Path
        The ``.f06`` file.

    Returns
    -------
    RealEigenvalues
        Per mode: eigenvalue (rad^2/s^2), radians (rad/s), cycles (Hz), generalized mass and
        stiffness, in the order printed.

    Raises
    ------
    NastranError
        When the file is missing or holds no such table.
    """
    path = Path(path)
    lines = _read_text(path, "f06").splitlines()
    tables: list[tuple[str, int, list[tuple]]] = []
    i = 0
    n = len(lines)
    while i < n:
        if "R E A L   E I G E N V A L U E S" not in lines[i].upper():
            i += 1
            continue
        start = i
        qual = ""
        j = i + 1
        while j < n and j < i + 6 and _eig_row(lines[j]) is None:
            s = lines[j].strip().upper()
            if s.startswith("("):
                qual = s.strip("()").strip()
            j += 1
        rows: list[tuple] = []
        while j < n:
            row = _eig_row(lines[j])
            if row is not None:
                rows.append(row)
                j += 1
                continue
            if not lines[j].strip():
                j += 1
                continue
            if lines[j][:1] == "1" and rows:  # page break: title, subtitle, label, headings
                k = j + 3
                while k < n and k < j + 12 and _eig_row(lines[k]) is None:
                    s = lines[k].strip().upper()
                    if s and not ("E I G E N V A L U E S" in s or s.startswith(("(", "MODE", "NO."))):
                        break
                    k += 1
                row = _eig_row(lines[k]) if k < n else None
                if row is not None and row[0] > rows[-1][0]:
                    j = k
                    continue
            break
        if rows:
            tables.append((qual, start + 1, rows))
        i = max(j, i + 1)
    if not tables:
        raise NastranError(f"{path}: no REAL EIGENVALUES table found (is this the f06 of a modal run?)")

    def rank(qual: str) -> int:
        for r, key in enumerate(_TABLE_RANK):
            if key and key in qual:
                return r
        return 2

    qual, line, rows = min(tables, key=lambda t: (rank(t[0]), t[1]))
    a = np.array([r[2:] for r in rows], float)
    what = f" ({qual})" if qual else ""
    return RealEigenvalues(
        mode=np.array([r[0] for r in rows], int),
        order=np.array([r[1] for r in rows], int),
        eigenvalue=a[:, 0],
        radians=a[:, 1],
        cycles=a[:, 2],
        mass=a[:, 3],
        stiffness=a[:, 4],
        source=f"{path}, line {line}: REAL EIGENVALUES{what}",
        modes_used="ACTUAL MODES USED" in qual,
    )


# =============================================================================== OP2


def _op2_records(path: Path) -> tuple[list[bytes], str]:
    """The FORTRAN unformatted records of an OP2 file (4-byte record markers) and the endian."""
    if not path.is_file():
        raise NastranError(f"{path}: no such OP2 file")
    data = path.read_bytes()
    if len(data) < 12:
        raise NastranError(f"{path}: too short to be an OP2 file ({len(data)} bytes)")
    endian = None
    for e in "<>":
        (m,) = struct.unpack(e + "i", data[:4])
        if m in (4, 8):
            endian = e
            break
    if endian is None:
        raise NastranError(f"{path}: not a Nastran OP2 file (first record marker {data[:4]!r})")
    if struct.unpack(endian + "i", data[:4])[0] == 8 and struct.unpack(endian + "q", data[4:12])[0] in (2, 3):
        raise NastranError(f"{path}: a 64-bit OP2 file; only 32-bit OP2 files are read")
    recs: list[bytes] = []
    pos = 0
    while pos < len(data):
        if pos + 4 > len(data):
            raise NastranError(f"{path}: truncated OP2 file (at byte {pos})")
        (nb,) = struct.unpack(endian + "i", data[pos : pos + 4])
        end = pos + 4 + nb
        if nb < 0 or end + 4 > len(data) or struct.unpack(endian + "i", data[end : end + 4])[0] != nb:
            raise NastranError(f"{path}: corrupt or truncated OP2 file (bad record marker at byte {pos})")
        recs.append(data[pos + 4 : end])
        pos = end + 4
    return recs, endian


def _op2_tables(path: Path) -> tuple[list[tuple[str, list[bytes]]], str]:
    """The data blocks of an OP2 file: ([(name, [subtable records])] in file order, endian).

    Layout (32-bit, as Nastran writes with PARAM POST -1 or -2): an optional file header
    ``[3] date [7] 'NASTRAN FORT TAPE ID CODE - ' [2] label [-1] [0]``; then per table
    ``[2] name [-1] [7] header(7 words) [-2] [1] [0] record [-3] [1] [0] record [-4] [1] [0] ...
    [0]``, where ``[n]`` is a one-word record and each ``record`` is ``[nw] block`` (nw words),
    repeated while the next marker is positive; the file ends with a ``[0]``.
    """
    recs, e = _op2_records(path)

    def marker(j):
        if j >= len(recs) or len(recs[j]) != 4:
            raise NastranError(f"{path}: unexpected OP2 layout at record {j} (a one-word marker expected)")
        return struct.unpack(e + "i", recs[j])[0]

    def record(j):
        """A logical record starting at marker j: (bytes, next j)."""
        parts = []
        while j < len(recs) and len(recs[j]) == 4 and marker(j) > 0:
            nw = marker(j)
            if j + 1 >= len(recs) or len(recs[j + 1]) != 4 * nw:
                raise NastranError(f"{path}: OP2 record {j + 1} does not hold the {nw} words announced")
            parts.append(recs[j + 1])
            j += 2
        return b"".join(parts), j

    j = 0
    if marker(0) == 3:  # file header (PARAM POST -1)
        j = 0
        while j < len(recs) and not (len(recs[j]) == 4 and marker(j) == 0):
            j += 1
        j += 1
    tables = []
    while j < len(recs):
        if marker(j) == 0:  # end of file
            break
        name_bytes, j = record(j)
        name = name_bytes[:8].decode("latin-1").strip()
        if marker(j) != -1:
            raise NastranError(f"{path}: table {name}: expected the [-1] marker at record {j}")
        _, j = record(j + 1)  # 7-word header
        subtables: list[bytes] | None = []
        isub = -2
        while True:
            m = marker(j)
            if m == 0:
                j += 1
                break
            if m != isub or marker(j + 1) != 1 or marker(j + 2) != 0:
                # a layout this reader does not follow (matrix blocks, some result tables):
                # skip to the next table header instead of stopping (docs/nastran.md)
                subtables, j = None, _next_table(recs, e, j)
                break
            j += 3
            if marker(j) == 0:
                j += 1
                break
            rec, j = record(j)
            subtables.append(rec)
            isub -= 1
        tables.append((name, None if subtables is None else subtables[1:]))  # [0] repeats the name
    return tables, e


def _next_table(recs: list[bytes], e: str, j: int) -> int:
    """The record of the next table header ``[2] name [-1] [7]`` after j (or the end marker)."""

    def one(i):
        return struct.unpack(e + "i", recs[i])[0] if i < len(recs) and len(recs[i]) == 4 else None

    while j < len(recs):
        header = j + 3 < len(recs) and len(recs[j + 1]) == 8
        if one(j) == 2 and header and one(j + 2) == -1 and one(j + 3) == 7:
            return j
        if one(j) == 0 and j + 1 == len(recs):
            return j
        j += 1
    return len(recs)


def list_op2_tables(path: str | Path) -> list[str]:
    """The names of the data blocks (tables) in a 32-bit OP2 file, in file order.

    Parameters
    ----------
    path : str or Path
        The ``.op2`` file.

    Returns
    -------
    list of str
        The table names (e.g. ``"LAMA"``).

    Raises
    ------
    NastranError
        When the file is missing or not a readable OP2 file.
    """
    return [name for name, _ in _op2_tables(Path(path))[0]]


def read_op2_real_eigenvalues(path: str | Path) -> RealEigenvalues:
    """The real eigenvalue table (LAMA) of a 32-bit OP2 file.

    LAMA holds a 146-word identification record, then 7 words per mode: mode number and
    extraction order (integers), eigenvalue (rad^2/s^2), radians, cycles, generalized mass,
    generalized stiffness (single precision reals).

    Parameters
    ----------
    path : str or Path
        The ``.op2`` file.

    Returns
    -------
    RealEigenvalues
        Per mode, as :func:`read_f06_real_eigenvalues`.

    Raises
    ------
    NastranError
        Naming the file and listing the tables it holds when there is no LAMA (for instance an
        OP2 from a flutter run that kept only the CLAMA complex eigenvalues): use the f06.
    """
    path = Path(path)
    tables, e = _op2_tables(path)
    for name, subs in tables:
        if name not in ("LAMA", "LAMAS"):
            continue
        if subs is None:
            raise NastranError(f"{path}: table {name}: a layout this reader does not follow")
        if len(subs) < 2:
            raise NastranError(f"{path}: table {name} has no data record")
        data = subs[1]
        if len(data) % 28:
            raise NastranError(f"{path}: table {name}: data record of {len(data)} bytes, not 7 words a mode")
        rows = [struct.unpack(e + "2i5f", data[a : a + 28]) for a in range(0, len(data), 28)]
        a = np.array([r[2:] for r in rows], float)
        return RealEigenvalues(
            mode=np.array([r[0] for r in rows], int),
            order=np.array([r[1] for r in rows], int),
            eigenvalue=a[:, 0],
            radians=a[:, 1],
            cycles=a[:, 2],
            mass=a[:, 3],
            stiffness=a[:, 4],
            source=f"{path}: table {name}",
        )
    names = ", ".join(name for name, _ in tables) or "none"
    raise NastranError(
        f"{path}: no real eigenvalue table (LAMA) in this OP2 file; it holds: {names}. "
        "Give the f06 printout instead (--f06)"
    )


# =============================================================================== import


def import_nastran(
    bdf_path: str | Path,
    op4_path: str | Path,
    mach: float,
    op2_path: str | Path | None = None,
    f06_path: str | Path | None = None,
    matrix: str = "QHH",
    units: str = "SI",
) -> ModalModel:
    """Build a :class:`~aeroelastic_jsbsim.model.modal.ModalModel` from a Nastran SOL 145 run.

    Parameters
    ----------
    bdf_path : str or Path
        The input deck: MKAERO1/MKAERO2 (the (Mach, k) list), AERO (REFC), PARAM LMODES.
    op4_path : str or Path
        FORMATTED OUTPUT4 file of the generalized aerodynamic matrices (one N x N complex
        matrix per MKAERO (Mach, k) pair, in the order of :func:`mkaero1_pairs`).
    mach : float
        Mach number to import; must be on the MKAERO cards (to 1e-6).
    op2_path, f06_path : str or Path, optional
        Where the generalized mass and stiffness come from: the OP2 LAMA table or the f06
        REAL EIGENVALUES table (see :func:`read_f06_real_eigenvalues`). When both are given
        the OP2 is used and the f06 must agree with it. One of them is required.
    matrix : str
        Name of the matrix in the OUTPUT4 file (default ``"QHH"``).
    units : str
        ``"SI"`` (kg, m, s) or ``"US"`` (slug, ft, s): the unit system of the deck, which this
        function cannot tell from the files.

    Returns
    -------
    ModalModel
        ``mass`` = diag(generalized mass), ``stiffness`` = diag(generalized stiffness) of the
        modes used (the first LMODES modes; all N when there is no LMODES and no LFREQ/HFREQ;
        the f06 "ACTUAL MODES USED" table when printed), ``k`` the reduced frequencies at that
        Mach in increasing order with ``gaf`` Q(k) (per unit dynamic pressure, exp(+i omega t)),
        ``ref_length`` = AERO REFC / 2 (the semi-chord b of k = omega b / U), ``damping`` from the
        TABDMP1 table the case control's SDAMP selects (:func:`modal_damping`; zero without),
        labels ``mode<i>`` (i = 1..N, the mode's position)
        for elastic modes and ``rigid<j>`` (j = 1, 2, ... in order) for zero-frequency ones.

    Raises
    ------
    NastranError
        naming the file and what is wrong: a missing or unreadable file, no ``matrix`` in the
        OUTPUT4 file, a count of matrices that does not match the MKAERO (Mach, k) pairs, a
        Mach not on the MKAERO cards (the available ones are listed), matrix sizes that differ
        from LMODES or from the eigenvalue table, no AERO card, no LAMA in the OP2.
    """
    bdf_path, op4_path = Path(bdf_path), Path(op4_path)
    matrix = matrix.upper()
    bulk = read_bulk(bdf_path)

    pairs = mkaero1_pairs(bulk)
    if not pairs:
        raise NastranError(f"{bdf_path}: no MKAERO1 or MKAERO2 card (the Mach, k list of the matrices)")
    machs = sorted({m for m, _ in pairs})
    sel = [j for j, (m, _) in enumerate(pairs) if abs(m - mach) <= 1e-6]
    if not sel:
        raise NastranError(
            f"{bdf_path}: Mach {mach:g} is not on the MKAERO cards; "
            f"available: {', '.join(f'{m:g}' for m in machs)}"
        )

    aero = bulk.named("AERO")
    if not aero:
        raise NastranError(f"{bdf_path}: no AERO card (its REFC gives the reference chord)")
    refc = aero[-1].real(4)
    if not refc > 0:
        raise NastranError(f"{aero[-1].where}: REFC (field 4) must be positive, is {refc}")

    mats = read_op4(op4_path).get(matrix)
    if not mats:
        found = ", ".join(sorted(read_op4(op4_path))) or "none"
        raise NastranError(f"{op4_path}: no matrix {matrix} in this OUTPUT4 file (it holds: {found})")
    if len(mats) != len(pairs):
        raise NastranError(
            f"{op4_path}: holds {len(mats)} {matrix} matrices but the MKAERO cards of {bdf_path} give "
            f"{len(pairs)} (Mach, k) pairs: the files do not belong together (or the OUTPUT4 is truncated)"
        )
    shapes = {a.shape for a in mats}
    if len(shapes) != 1:
        raise NastranError(f"{op4_path}: the {matrix} matrices differ in size: {sorted(shapes)}")
    (nr, nc) = shapes.pop()
    if nr != nc:
        raise NastranError(f"{op4_path}: {matrix} is {nr} x {nc}, a square (modes x modes) matrix is needed")
    n = nr

    ks = np.array([pairs[j][1] for j in sel])
    order = np.argsort(ks, kind="stable")
    k = ks[order]
    if np.any(np.diff(k) <= 0):
        dup = k[np.argmax(np.diff(k) <= 0)]
        raise NastranError(f"{bdf_path}: the MKAERO cards give k = {dup:g} twice at Mach {mach:g}")
    gaf = np.array([mats[sel[j]] for j in order], complex)

    eig = _eigenvalues(bulk, bdf_path, n, op2_path, f06_path, op4_path)
    return ModalModel(
        mass=np.diag(eig.mass),
        stiffness=np.diag(eig.stiffness),
        k=k,
        gaf=gaf,
        ref_length=refc / 2.0,
        mach=float(pairs[sel[0]][0]),
        damping=modal_damping(bulk, eig.cycles, eig.mass),
        mode_labels=_mode_labels(eig.mass, eig.stiffness),
        units=units,
        source=f"{bdf_path} + {op4_path}",
    )


def _eigenvalues(bulk, bdf_path, n, op2_path, f06_path, op4_path) -> RealEigenvalues:
    """The eigenvalue rows of the n modes used (LMODES, else LFREQ/HFREQ, else the first n)."""
    if op2_path is None and f06_path is None:
        raise NastranError(
            f"{bdf_path}: the generalized mass and stiffness are needed: give the f06 (--f06) or an OP2 "
            "with the LAMA table (--op2)"
        )
    lm = bulk.param("LMODES")
    lmodes = lm.integer(3) if lm is not None else 0
    if lmodes and lmodes != n:
        raise NastranError(
            f"{op4_path}: the aerodynamic matrices are {n} x {n} but PARAM LMODES = {lmodes} in {bdf_path}"
        )
    lf, hf = bulk.param("LFREQ"), bulk.param("HFREQ")

    def select(eig: RealEigenvalues) -> RealEigenvalues:
        if eig.modes_used or lmodes or (lf is None and hf is None):
            if len(eig) < n:
                raise NastranError(
                    f"{eig.source} lists {len(eig)} modes but the aerodynamic matrices in {op4_path} "
                    f"are {n} x {n}"
                )
            if eig.modes_used and len(eig) != n:
                raise NastranError(
                    f"{eig.source} lists {len(eig)} modes used but the aerodynamic matrices in {op4_path} "
                    f"are {n} x {n}"
                )
            return eig.take(range(n))
        lo = lf.real(3) if lf is not None else 0.0
        hi = hf.real(3) if hf is not None else math.inf
        idx = np.flatnonzero((eig.cycles >= lo) & (eig.cycles <= hi))
        if idx.size != n:
            raise NastranError(
                f"{eig.source}: {idx.size} modes lie in LFREQ..HFREQ = {lo:g}..{hi:g} Hz but the aerodynamic "
                f"matrices in {op4_path} are {n} x {n}"
            )
        return eig.take(idx)

    eig = None
    if op2_path is not None:
        eig = select(read_op2_real_eigenvalues(op2_path))
    if f06_path is not None:
        e06 = select(read_f06_real_eigenvalues(f06_path))
        if eig is not None:
            for name in ("mass", "stiffness"):
                a, b = getattr(eig, name), getattr(e06, name)
                if not np.allclose(a, b, rtol=1e-5, atol=1e-6 * max(np.max(np.abs(a)), 1e-30)):
                    raise NastranError(f"{op2_path} and {f06_path}: the generalized {name} disagrees")
        else:
            eig = e06
    if not np.all(eig.mass > 0):
        raise NastranError(f"{eig.source}: a generalized mass is not positive ({eig.mass})")
    return eig


RIGID_FREQUENCY_RATIO = 1e-4
"""A mode whose frequency is below this fraction of the largest is a rigid-body mode (the same
ratio as flutter.ZERO_FREQUENCY_RATIO)."""


def _mode_labels(mass: np.ndarray, stiffness: np.ndarray) -> tuple[str, ...]:
    """``rigid1, rigid2, ...`` for zero-frequency modes, ``mode<i>`` for the others."""
    w = np.sqrt(np.clip(np.asarray(stiffness, float), 0.0, None) / np.asarray(mass, float))
    wmax = max(float(np.max(w)), np.finfo(float).tiny) if w.size else 1.0
    labels, j = [], 0
    for i, wi in enumerate(w):
        if wi <= RIGID_FREQUENCY_RATIO * wmax:
            j += 1
            labels.append(f"rigid{j}")
        else:
            labels.append(f"mode{i + 1}")
    return tuple(labels)
