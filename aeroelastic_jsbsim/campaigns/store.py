"""A campaign's histories in one columnar file (Parquet, pyarrow: the optional extra 'campaign').

``docs/campaigns.md``. One row per case and frame: the case keys first (``case``, then the
columns of ``keys``, such as ``point_altitude_ft``, ``point_mach``, ``mass_case``,
``gradient_ft``, ``sense``), then every history column of the case CSVs (same names and units). Case names
and text keys are dictionary-encoded; one row group per case. pandas
(``pandas.read_parquet``) and ``dask.dataframe.read_parquet`` read it directly, with
``filters=[("case", "==", name)]`` to pick cases.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

HISTORIES = "histories.parquet"
"""The store's file name in a campaign's output folder."""

ZSTD_LEVEL = 1
"""The store's zstd level: the fastest (the client writes the store while the workers run)."""


def have_pyarrow() -> bool:
    """Whether pyarrow (the optional extra 'campaign') is installed.

    Returns
    -------
    bool
        True when ``import pyarrow`` works.
    """
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


class HistoryWriter:
    """The store written one case at a time (one row group each), as a campaign's results arrive.

    The file is written under a temporary name (locked, :func:`~.outputs.written`) and renamed
    by :meth:`close`; :meth:`abort` removes it. The file's bytes depend only on the cases
    added and their order.

    Parameters
    ----------
    path : path
        The file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> w = HistoryWriter(d / HISTORIES)
    >>> w.add("a", {"gradient_ft": 50.0}, ["time_s", "x_ft"], np.zeros((3, 2)))
    >>> w.close().name
    'histories.parquet'
    """

    def __init__(self, path: str | os.PathLike):
        from aeroelastic_jsbsim.outputs import written

        self.path = Path(path)
        self._cm = written(self.path, "histories.parquet")
        self._tmp = self._cm.__enter__()
        self._writer = None
        self._first: tuple | None = None

    def add(self, name: str, keys: Mapping, columns: list[str], history: np.ndarray) -> None:
        """Append one case (a row group).

        Parameters
        ----------
        name : str
            The case.
        keys : mapping of str to number or str
            Its keys (the same names for every case).
        columns : list of str
            Its history columns (the same for every case).
        history : numpy.ndarray, shape (frames, len(columns))
            The rows.

        Raises
        ------
        ValueError
            When the keys or columns differ from the first case's, or a key is a column name.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        sig = (tuple(keys), tuple(columns))
        if self._first is None:
            clash = sorted(set(keys) & {*columns, "case"})
            if clash:
                raise ValueError(f"case keys {clash} are also history columns: rename them")
            self._first = sig
        elif sig != self._first:
            raise ValueError(f"case {name!r}: its keys or columns differ from the first case's")
        n = history.shape[0]
        arrays = [pa.DictionaryArray.from_arrays(np.zeros(n, np.int32), pa.array([name]))]
        names = ["case"]
        for k, v in keys.items():
            if isinstance(v, str):
                arrays.append(pa.DictionaryArray.from_arrays(np.zeros(n, np.int32), pa.array([v])))
            else:
                arrays.append(pa.array(np.full(n, float(v))))
            names.append(k)
        arrays += [pa.array(np.ascontiguousarray(history[:, j])) for j in range(len(columns))]
        names += list(columns)
        table = pa.Table.from_arrays(arrays, names=names)
        if self._writer is None:
            self._writer = pq.ParquetWriter(
                self._tmp,
                table.schema,
                compression="zstd",
                compression_level=ZSTD_LEVEL,
                use_dictionary=[
                    n for n, a in zip(names, arrays, strict=True) if pa.types.is_dictionary(a.type)
                ],
            )
        self._writer.write_table(table, row_group_size=max(n, 1))

    def close(self) -> Path:
        """Finish the file and give it its name.

        Returns
        -------
        Path
            The file.

        Raises
        ------
        ValueError
            When no case was added (nothing is left behind).
        """
        if self._writer is None:
            self.abort()
            raise ValueError("no cases to store")
        self._writer.close()
        self._cm.__exit__(None, None, None)
        return self.path

    def abort(self) -> None:
        """Remove the unfinished file (a stopped or failed campaign)."""
        if self._writer is not None:
            self._writer.close()
        err = RuntimeError("store aborted")
        self._cm.__exit__(type(err), err, None)
