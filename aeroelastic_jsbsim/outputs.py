"""Safe output files: written under a temporary name, renamed into place only when complete.

Every file the package writes (CSV time histories, plots, model files, batch summaries)
goes through this module, under four rules written once here:

- **whole, from one run**: the text is written to ``NAME.<pid>-<random>.partial`` beside the
  target (a name unique to the writing process, in the same folder so that the final
  :func:`os.replace` is atomic on POSIX), and only a finished file is renamed to ``NAME``; a
  failed text file keeps its partial name and ends with a ``# FAILED: ...`` line
  (:func:`temp_path`, :func:`partials_of`);
- **one writer at a time**: while a file is written its target is locked (``NAME.lock``
  beside it, an ``fcntl.flock`` held by the writing process; the operating system releases
  it when that process dies). A second run on the same target is refused at once with
  :class:`OutputBusyError`, naming the path and the other run's process id
  (:class:`OutputLock`); a batch locks its whole folder the same way;
- **outputs are not inputs**: :func:`check_distinct` refuses, before anything runs, an output
  that is one of the command's inputs (a file, or an existing file in an input folder) or
  another of its outputs, by real path (symbolic and hard links included);
- only regular files are ever replaced: a directory, a symbolic link, a device (e.g.
  ``/dev/full``), a FIFO or a socket at the target path is refused with
  :class:`OutputPathError`, before anything runs (:func:`check_output_path`) and again at
  the rename.

``-`` names standard output where a command accepts it (no file is made).
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import BinaryIO, TextIO

from aeroelastic_jsbsim.errors import InputError

STDOUT = "-"
PARTIAL_SUFFIX = ".partial"
LOCK_SUFFIX = ".lock"


class OutputPathError(InputError):
    """An output path that cannot be written safely (names the option and the path)."""


class OutputBusyError(OutputPathError):
    """The target is being written by another run (names the path and that run's pid)."""


def temp_path(path: str | os.PathLike) -> Path:
    """A temporary name beside ``path``, unique to this process: ``NAME.<pid>-<random>.partial``.

    Parameters
    ----------
    path : str or path-like
        The target file.

    Returns
    -------
    Path
        In the same folder (so the final rename is atomic); two processes, or two writes of
        one process, never share it.

    Examples
    --------
    >>> t = temp_path("out/run.csv")
    >>> t.parent.as_posix(), t.name.startswith(f"run.csv.{os.getpid()}-"), t.suffix
    ('out', True, '.partial')
    """
    p = Path(path)
    return p.with_name(f"{p.name}.{os.getpid()}-{secrets.token_hex(4)}{PARTIAL_SUFFIX}")


def partials_of(path: str | os.PathLike) -> list[Path]:
    """The partial files of ``path`` left in its folder (:func:`temp_path` names), oldest first.

    Parameters
    ----------
    path : str or path-like
        The target file.

    Returns
    -------
    list of Path
        Regular files named ``NAME.<pid>-<random>.partial`` (or ``NAME.partial``).
    """
    p = Path(path)
    if not p.parent.is_dir():
        return []
    found = [q for q in p.parent.glob(f"{_glob_escape(p.name)}.*{PARTIAL_SUFFIX}") if _is_temp_of(q, p)]
    legacy = p.with_name(p.name + PARTIAL_SUFFIX)
    found += [legacy] if legacy.exists() else []
    found = [q for q in found if q.is_file() and not q.is_symlink()]
    return sorted(found, key=lambda q: q.stat().st_mtime)


def _glob_escape(name: str) -> str:
    return "".join(f"[{c}]" if c in "*?[" else c for c in name)


def _is_temp_of(q: Path, p: Path) -> bool:
    middle = q.name[len(p.name) + 1 : -len(PARTIAL_SUFFIX)]
    pid, _, tag = middle.partition("-")
    return pid.isdigit() and len(tag) == 8 and all(c in "0123456789abcdef" for c in tag)


class OutputLock:
    """An exclusive lock on an output target (or a batch folder), held by this process.

    ``NAME.lock`` beside the target holds the writer's pid under an ``fcntl.flock``; the
    lock is released (and the file removed) by :meth:`release`, and by the operating system
    when the process dies, so a killed run never blocks the next one.

    Parameters
    ----------
    path : str or path-like
        The target file (the lock is ``NAME.lock`` beside it).
    option : str
        The option's name, for the message.
    what : str
        What holds the lock, for the message ("run", "batch").

    Raises
    ------
    OutputBusyError
        Another process holds the lock: the message names the path and its pid.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with OutputLock(d / "a.csv"):
    ...     (d / "a.csv.lock").exists()
    True
    >>> (d / "a.csv.lock").exists()
    False
    """

    def __init__(self, path: str | os.PathLike, option: str = "-o/--output", what: str = "run"):
        import fcntl

        self.path = Path(path)
        self.lock_path = self.path.with_name(self.path.name + LOCK_SUFFIX)
        _refuse_special(self.lock_path, option)
        for _ in range(50):  # retried only while another holder removes its file meanwhile
            try:
                fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
            except OSError as exc:
                raise OutputPathError(
                    f"{option} {self.path}: cannot lock {self.lock_path}: {exc.strerror}"
                ) from exc
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = _read_pid(fd)
                os.close(fd)
                if exc.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                    raise OutputPathError(f"{option} {self.path}: cannot lock: {exc.strerror}") from exc
                who = f" (pid {holder})" if holder else ""
                raise OutputBusyError(
                    f"{option} {self.path}: being written by another {what}{who}; wait for it to "
                    f"finish or choose another {option}"
                ) from None
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.lock_path, follow_symlinks=False))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)  # locked a file its holder removed meanwhile: take the new one
        else:
            raise OutputBusyError(f"{option} {self.path}: the lock {self.lock_path} keeps changing")
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd: int | None = fd

    def release(self) -> None:
        """Remove the lock file and release the lock (idempotent)."""
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            os.unlink(self.lock_path)
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> OutputLock:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode().strip()
    except (OSError, UnicodeDecodeError):
        return None
    return int(text) if text.isdigit() else None


def _real(path: str | os.PathLike) -> Path:
    return Path(os.path.realpath(os.fspath(path)))


def check_distinct(
    outputs: Mapping[str, str | os.PathLike | None],
    inputs: Mapping[str, str | os.PathLike | None] | None = None,
) -> None:
    """Refuse an output that is an input of the same command, or another of its outputs.

    Paths are compared by real path (symbolic links resolved) and, for existing files, by
    device and inode (hard links). An input folder counts as every existing file in it: an
    output may not replace one (an aircraft folder's TOML or model files).

    Parameters
    ----------
    outputs : mapping of str to path or None
        Option name (``"-o/--output"``, ``"--plot"``) -> the file it writes; None and ``-``
        are skipped.
    inputs : mapping of str to path or None, optional
        What the command reads: a label (``"model"``, ``"aircraft folder"``) -> a file or a
        folder.

    Raises
    ------
    OutputPathError
        Naming both options and the path.

    Examples
    --------
    >>> check_distinct({"-o/--output": "a.csv", "--plot": "a.png"}, {"model": "m.npz"})
    >>> try:
    ...     check_distinct({"-o/--output": "m.npz"}, {"model": "m.npz"})
    ... except OutputPathError as exc:
    ...     print(exc)
    -o/--output m.npz: is the model m.npz; an output never replaces an input
    """
    outs = [(k, v) for k, v in outputs.items() if v is not None and os.fspath(v) not in ("", STDOUT)]
    seen: dict[Path, str] = {}
    for opt, path in outs:
        r = _real(path)
        if r in seen:
            raise OutputPathError(f"{opt} {path}: also written by {seen[r]}; give each output its own file")
        for r2, opt2 in seen.items():
            if _same_file(r, r2):
                raise OutputPathError(f"{opt} {path}: the same file as {opt2}; give each output its own file")
        seen[r] = f"{opt}"
    for label, src in (inputs or {}).items():
        if src is None or os.fspath(src) in ("", STDOUT):
            continue
        s = _real(src)
        for opt, path in outs:
            r = _real(path)
            inside = s.is_dir() and r.parent == s and r.exists()
            if r == s or inside or _same_file(r, s):
                what = f"a file of the {label} {src}" if inside else f"the {label} {src}"
                raise OutputPathError(f"{opt} {path}: is {what}; an output never replaces an input")


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _refuse_special(p: Path, what: str) -> None:
    try:
        st = os.lstat(p)
    except (FileNotFoundError, NotADirectoryError):  # a missing or non-folder parent: named later
        return
    if not stat.S_ISREG(st.st_mode):
        raise OutputPathError(f"{what} {p}: {_kind(st.st_mode)} is there; only regular files are written")


def check_output_path(
    path: str | os.PathLike | None,
    option: str = "-o/--output",
    allow_stdout: bool = False,
    make_parents: bool = False,
) -> Path | None:
    """Check before running that ``path`` can be written as a regular file.

    Parameters
    ----------
    path : str or path-like or None
        The target. None: nothing to check (returns None).
    option : str
        The option's name, for the message (e.g. ``"--plot"``).
    allow_stdout : bool
        Accept ``-`` (standard output); returns None for it.
    make_parents : bool
        Create a missing parent folder (batch output folders); otherwise it must exist.

    Returns
    -------
    Path or None
        The target path, or None for no file (None or ``-``).

    Raises
    ------
    OutputPathError
        ``-`` where standard output is not accepted; a directory, symbolic link, device,
        FIFO or socket at the path; a parent that is missing, not a folder or not writable.

    Examples
    --------
    >>> check_output_path("-", allow_stdout=True) is None
    True
    """
    if path is None:
        return None
    text = os.fspath(path)
    if text == STDOUT:
        if allow_stdout:
            return None
        raise OutputPathError(f"{option} -: standard output is not accepted here; give a file name")
    if text == "" or text.endswith(os.sep):
        raise OutputPathError(f"{option} {text!r}: not a file name")
    if len(os.fsencode(os.path.basename(text))) > 200:  # room for the temporary suffix (NAME_MAX 255)
        raise OutputPathError(f"{option} {text[:40]}...: the file name is longer than 200 bytes")
    p = Path(text)
    what = f"{option}"
    _refuse_special(p, what)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists() and not _first_non_folder(parent).exists():
        if not make_parents:
            raise OutputPathError(f"{option} {p}: folder {parent} does not exist")
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputPathError(f"{option} {p}: cannot create folder {parent}: {exc.strerror}") from exc
    if not parent.is_dir():
        raise OutputPathError(f"{option} {p}: {_first_non_folder(parent)} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {p}: folder {parent} is not writable")
    return p


def _first_non_folder(folder: Path) -> Path:
    """The first ancestor of ``folder`` that exists and is not a folder, or ``folder``."""
    for q in reversed([folder, *folder.parents]):
        if q.exists() and not q.is_dir():
            return q
    return folder


class SafeOutput:
    r"""A text file written to a temporary name and renamed to ``NAME`` by :meth:`commit`.

    The target is locked meanwhile (:class:`OutputLock`: a second writer is refused), and
    the text goes to :func:`temp_path` (``NAME.<pid>-<random>.partial``). ``path`` ``-``
    (with ``allow_stdout``) writes to standard output instead (commit and fail then only
    flush). :meth:`fail` appends ``# FAILED: message`` and keeps the partial file. Usable as
    a context manager: an exception inside fails the file.

    Parameters
    ----------
    path : str or path-like
        The target file, or ``-`` for standard output (with ``allow_stdout``).
    option : str
        The option's name, for messages.
    allow_stdout : bool
        Accept ``-``.
    make_parents : bool
        Create a missing parent folder.

    Raises
    ------
    OutputPathError
        As :func:`check_output_path`, or when the partial file cannot be opened.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with SafeOutput(d / "a.csv") as out:
    ...     _ = out.write("x\\n")
    >>> (d / "a.csv").read_text()
    'x\\n'
    """

    def __init__(
        self,
        path: str | os.PathLike,
        option: str = "-o/--output",
        allow_stdout: bool = False,
        make_parents: bool = True,
    ):
        self.option = option
        self.path = check_output_path(path, option, allow_stdout=allow_stdout, make_parents=make_parents)
        self.closed = False
        if self.path is None:
            self.partial = None
            if sys.stdout is None:
                raise OutputPathError(f"{option} -: standard output is closed")
            self._f: TextIO = sys.stdout
            return
        self._lock = OutputLock(self.path, option)
        self.partial = temp_path(self.path)
        try:
            fd = _open_new(self.partial, self.path, option)
        except BaseException:
            self._lock.release()
            raise
        self._f = os.fdopen(fd, "w", newline="")

    def write(self, text: str) -> int:
        """Write text to the partial file (or standard output).

        Parameters
        ----------
        text : str
            The text.

        Returns
        -------
        int
            The number of characters written.
        """
        return self._f.write(text)

    def flush(self) -> None:
        """Flush what was written so far (the file keeps its partial name)."""
        self._f.flush()

    def fail(self, message: str) -> None:
        """Mark the output failed: ``# FAILED: message`` ends the partial file, which stays.

        Parameters
        ----------
        message : str
            Why it failed (its first line is written).
        """
        if self.closed:
            return
        self.closed = True
        line = message.strip().splitlines()[0] if message.strip() else "failed"
        try:
            self._f.write(f"# FAILED: {line}\n")
            self._f.flush()
        except (OSError, ValueError, AttributeError):  # a closed or missing standard output
            pass
        finally:
            if self.partial is not None:
                self._f.close()
                self._lock.release()

    def commit(self) -> Path | None:
        """Close and rename the finished file into place.

        Returns
        -------
        Path or None
            The target path (None for standard output).

        Raises
        ------
        OutputPathError
            When already closed, or a special file appeared at the target.
        """
        if self.closed:
            raise OutputPathError(f"{self.option} {self.path}: already closed")
        self.closed = True
        if self.partial is None:
            if self._f is not None:  # None: standard output closed (`>&-`)
                self._f.flush()
            return None
        try:
            self._f.close()
            _refuse_special(self.path, self.option)  # nothing special appeared at the target meanwhile
            os.replace(self.partial, self.path)
        finally:
            self._lock.release()
        return self.path

    def __enter__(self) -> SafeOutput:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self.closed:
            return
        if exc_type is None:
            self.commit()
        else:
            self.fail("interrupted" if exc_type is KeyboardInterrupt else (str(exc) or exc_type.__name__))


def write_text(path: str | os.PathLike, text: str, option: str = "-o/--output", allow_stdout: bool = False):
    """Write a whole text file safely (see :class:`SafeOutput`).

    Parameters
    ----------
    path : str or path-like
        The target file, or ``-`` (with ``allow_stdout``).
    text : str
        The whole content.
    option : str
        The option's name, for messages.
    allow_stdout : bool
        Accept ``-`` for standard output.

    Returns
    -------
    Path or None
        The path written (None for standard output).

    Raises
    ------
    OutputPathError
        As :class:`SafeOutput`.
    """
    with SafeOutput(path, option, allow_stdout=allow_stdout) as out:
        out.write(text)
    return out.path


def _open_new(tmp: Path, path: Path, option: str) -> int:
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    try:
        fd = os.open(tmp, flags, 0o666)
    except OSError as exc:
        raise OutputPathError(f"{option} {path}: cannot write {tmp.name}: {exc.strerror}") from exc
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise OutputPathError(f"{option} {path}: {tmp} is not a regular file")
    return fd


@contextlib.contextmanager
def written(path: str | os.PathLike, option: str = "-o/--output") -> Iterator[Path]:
    """A file written whole by a library (``np.savez``, ``savefig``): yields a temporary path.

    The target is locked (:class:`OutputLock`) and checked (:func:`check_output_path`);
    the caller writes the yielded path (same folder, suffix kept, so libraries that pick a
    format by suffix still do); on success it is renamed onto ``path``, on an exception
    removed.

    Parameters
    ----------
    path : str or path-like
        The target file.
    option : str
        The option's name, for messages.

    Yields
    ------
    Path
        The temporary file to write (``NAME.<pid>-<random>.partial<suffix>``, created empty).

    Raises
    ------
    OutputPathError
        As :func:`check_output_path`; OutputBusyError when another run writes the target.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with written(d / "a.bin") as tmp:
    ...     _ = tmp.write_bytes(b"x")
    >>> (d / "a.bin").read_bytes(), sorted(q.name for q in d.iterdir())
    (b'x', ['a.bin'])
    """
    p = check_output_path(path, option, make_parents=False)
    with OutputLock(p, option):
        t = temp_path(p)
        tmp = t.with_name(t.name + p.suffix)
        os.close(_open_new(tmp, p, option))
        try:
            yield tmp
            _refuse_special(p, option)
            os.replace(tmp, p)
        except BaseException:
            with contextlib.suppress(OSError):
                tmp.unlink()
            raise


def open_written(path: str | os.PathLike, option: str = "-o/--output") -> contextlib.AbstractContextManager:
    """:func:`written` with the temporary file opened for binary writing (yields the handle).

    Parameters
    ----------
    path : str or path-like
        The target file.
    option : str
        The option's name, for messages.

    Returns
    -------
    context manager
        Yields a binary file object.
    """

    @contextlib.contextmanager
    def cm() -> Iterator[BinaryIO]:
        with written(path, option) as tmp, open(tmp, "wb") as fh:
            yield fh

    return cm()
