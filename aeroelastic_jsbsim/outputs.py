"""Safe output files: written beside the target, renamed into place only when complete.

Every file the command line writes (CSV time histories, plots, batch summaries) goes
through this module so that

- a run that fails or is interrupted never leaves a file at the target path that looks
  complete: the text is written to ``NAME.partial`` beside the target (same folder, so the
  final :func:`os.replace` is atomic on POSIX), and only a finished file is renamed to
  ``NAME``; a failed one keeps its ``.partial`` name and ends with a ``# FAILED: ...`` line;
- only regular files are ever replaced: a directory, a symbolic link, a device (e.g.
  ``/dev/full``), a FIFO or a socket at the target path (or at its ``.partial`` path) is
  refused with :class:`OutputPathError`, before anything runs (:func:`check_output_path`)
  and again at the rename;
- ``-`` names standard output where a command accepts it (no file is made).
"""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path
from typing import TextIO

from aeroelastic_jsbsim.errors import InputError

STDOUT = "-"
PARTIAL_SUFFIX = ".partial"


class OutputPathError(InputError):
    """An output path that cannot be written safely (names the option and the path)."""


def partial_path(path: str | os.PathLike) -> Path:
    """The temporary name beside ``path``: ``NAME.partial``.

    Parameters
    ----------
    path : str or path-like
        The target file.

    Returns
    -------
    Path
        ``NAME.partial`` in the same folder.

    Examples
    --------
    >>> partial_path("out/run.csv").as_posix()
    'out/run.csv.partial'
    """
    p = Path(path)
    return p.with_name(p.name + PARTIAL_SUFFIX)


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
    except FileNotFoundError:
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
        FIFO or socket at the path or at its ``.partial`` path; a parent that is missing,
        not a folder or not writable.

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
    p = Path(text)
    what = f"{option}"
    _refuse_special(p, what)
    _refuse_special(partial_path(p), what)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists():
        if not make_parents:
            raise OutputPathError(f"{option} {p}: folder {parent} does not exist")
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputPathError(f"{option} {p}: cannot create folder {parent}: {exc.strerror}") from exc
    if not parent.is_dir():
        raise OutputPathError(f"{option} {p}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {p}: folder {parent} is not writable")
    return p


class SafeOutput:
    r"""A text file written to ``NAME.partial`` and renamed to ``NAME`` by :meth:`commit`.

    ``path`` ``-`` (with ``allow_stdout``) writes to standard output instead (commit and
    fail then only flush). :meth:`fail` appends ``# FAILED: message`` and keeps the
    partial file. Usable as a context manager: an exception inside fails the file.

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
            self._f: TextIO = sys.stdout
            return
        self.partial = partial_path(self.path)
        flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0)
        try:
            fd = os.open(self.partial, flags, 0o666)
        except OSError as exc:
            msg = f"{option} {self.path}: cannot write {self.partial}: {exc.strerror}"
            raise OutputPathError(msg) from exc
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # a FIFO or device appeared since the check
            os.close(fd)
            raise OutputPathError(f"{option} {self.path}: {self.partial} is not a regular file")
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
        finally:
            if self.partial is not None:
                self._f.close()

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
            self._f.flush()
            return None
        self._f.close()
        _refuse_special(self.path, self.option)  # nothing special appeared at the target meanwhile
        os.replace(self.partial, self.path)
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


def replace_from(tmp: str | os.PathLike, path: str | os.PathLike, option: str) -> Path:
    """Rename a finished file ``tmp`` (written by a library, e.g. a plot) onto ``path``.

    Parameters
    ----------
    tmp : str or path-like
        The finished file.
    path : str or path-like
        The target; a special file there is refused.
    option : str
        The option's name, for messages.

    Returns
    -------
    Path
        The target path.

    Raises
    ------
    OutputPathError
        When a directory, link, device, FIFO or socket is at ``path``.
    """
    p = Path(path)
    _refuse_special(p, option)
    os.replace(tmp, p)
    return p
