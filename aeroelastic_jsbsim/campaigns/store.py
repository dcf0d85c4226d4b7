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
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

HISTORIES = "histories.parquet"
"""The store's file name in a campaign's output folder."""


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


def write_histories(
    path: str | os.PathLike,
    cases: Iterable[tuple[str, Mapping, list[str], np.ndarray]],
) -> Path:
    """Write the histories of a campaign's cases into one Parquet file.

    Parameters
    ----------
    path : path
        The file (written to a temporary name and renamed once complete).
    cases : iterable of (name, keys, columns, history)
        Per case: its name, its keys (str -> number or str, the same keys for every case),
        its history columns and the history, shape (frames, len(columns)). Every case has
        the same columns.

    Returns
    -------
    Path
        The file.

    Raises
    ------
    ValueError
        When two cases have different columns or keys (naming the case).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from aeroelastic_jsbsim.outputs import written

    p = Path(path)
    first = None
    with written(p, "histories.parquet") as tmp:
        writer = None
        try:
            for name, keys, columns, history in cases:
                sig = (tuple(keys), tuple(columns))
                if first is None:
                    first = sig
                    clash = sorted(set(keys) & {*columns, "case"})
                    if clash:
                        raise ValueError(f"case keys {clash} are also history columns: rename them")
                elif sig != first:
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
                if writer is None:
                    writer = pq.ParquetWriter(tmp, table.schema, compression="zstd")
                writer.write_table(table, row_group_size=max(n, 1))
            if writer is None:
                raise ValueError("no cases to store")
        finally:
            if writer is not None:
                writer.close()
    return p
