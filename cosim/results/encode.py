"""Parquet files of result tables made with pyarrow alone: no pandas in the process.

The bytes are those that ``pq.write_table(pa.Table.from_pandas(df, preserve_index=False))``
writes for the DataFrame the pandas path builds (pyarrow's ``pandas`` schema metadata
included), so that ``pd.read_parquet`` reads back the same frame, dtypes of empty tables
included. A column is given as ``(kind, values)``, the kind naming what pandas would hold:

- a numpy dtype name (``float64``, ``bool``, ``int32``, ``float32``...): an array or a
  list of that type (``None`` is NaN for floats; NaN is stored as null, as pandas does)
- :data:`OBJECT`: a Series of dtype object (``str`` values: a string column; all missing
  or none at all: a column of nulls)
- :data:`STR`: object values pandas infers a dtype for (a DataFrame built from records or
  from an object array): its string dtype from pandas 3 on (large strings), else as OBJECT
- :data:`INT_NA`: pandas' nullable ``Int64`` (ints or ``None``)

Values of another shape (e.g. an object column of mixed types) raise :class:`Unencodable`:
the caller then builds the DataFrame and lets pandas decide.
"""

from __future__ import annotations

import functools
import json
from typing import Any

import numpy as np

OBJECT, STR, INT_NA = "object", "str", "Int64"

#: a table to encode: column name -> (kind, values), in column order
Table = dict[str, tuple[str, Any]]


class Unencodable(ValueError):
    """The values are not of a shape this module mirrors pandas for."""


@functools.cache
def pandas_version() -> str:
    """The installed pandas' version (as pyarrow records it), without importing pandas."""
    import sys

    if "pandas" in sys.modules:
        return str(sys.modules["pandas"].__version__)
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("pandas")
    except PackageNotFoundError:
        return ""


def _infers_strings() -> bool:
    """pandas 3 gives object values that are all strings its string dtype."""
    head = pandas_version().split(".", 1)[0]
    return head.isdigit() and int(head) >= 3


def _column(kind: str, values: Any) -> tuple[Any, str, str]:
    """(arrow array, pandas_type, numpy_type) of one column."""
    import pyarrow as pa

    if kind == STR and (not _infers_strings() or len(values) == 0):
        kind = OBJECT
    if kind == STR:
        if not all(isinstance(v, str) for v in values):
            raise Unencodable("a str column holds other values")
        return _strings(values, pa.large_string(), np.int64), "object", "str"
    if kind == OBJECT:
        if all(v is None for v in values):
            return pa.nulls(len(values)), "empty", "object"
        if not all(isinstance(v, str) for v in values):
            raise Unencodable("an object column holds values other than str")
        return _strings(values, pa.string(), np.int32), "unicode", "object"
    if kind == INT_NA:
        if not all(v is None or (isinstance(v, int) and not isinstance(v, bool)) for v in values):
            raise Unencodable("an Int64 column holds values other than int")
        valid = np.array([v is not None for v in values], dtype=bool)
        data = np.array([0 if v is None else v for v in values], dtype=np.int64)
        return _numbers(pa.int64(), data, valid), "int64", "Int64"
    dtype = np.dtype(kind)
    if dtype.kind not in "biuf":
        raise Unencodable(f"dtype {kind}")
    try:
        arr = np.ascontiguousarray(np.asarray(values, dtype=dtype))
    except (TypeError, ValueError) as exc:
        raise Unencodable(str(exc)) from None
    if dtype.kind == "b":
        return (pa.Array.from_buffers(pa.bool_(), len(arr), [None, pa.py_buffer(np.packbits(arr, bitorder="little"))]),
                dtype.name, dtype.name)
    return _numbers(pa.from_numpy_dtype(dtype), arr, ~np.isnan(arr) if dtype.kind == "f" else None), \
        dtype.name, dtype.name


# Arrays are built from their buffers: pa.array() imports pandas (to ask whether the values are
# pandas objects), which this module exists to avoid.

def _bitmap(valid: np.ndarray | None) -> Any:
    import pyarrow as pa

    if valid is None or bool(valid.all()):
        return None
    return pa.py_buffer(np.packbits(valid, bitorder="little"))


def _numbers(kind: Any, data: np.ndarray, valid: np.ndarray | None) -> Any:
    """A numeric arrow array of ``data``, null where ``valid`` is False (NaN, as pandas stores it)."""
    import pyarrow as pa

    return pa.Array.from_buffers(kind, len(data), [_bitmap(valid), pa.py_buffer(data)])


def _strings(values: Any, kind: Any, offset: type) -> Any:
    """A (large) string arrow array of the ``str`` values."""
    import pyarrow as pa

    encoded = [v.encode("utf-8") for v in values]
    offsets = np.zeros(len(encoded) + 1, dtype=offset)
    np.cumsum([len(e) for e in encoded], out=offsets[1:])
    return pa.Array.from_buffers(kind, len(encoded), [None, pa.py_buffer(offsets), pa.py_buffer(b"".join(encoded))])


def table_bytes(table: Table) -> bytes:
    """The Parquet file of ``table`` as bytes (see the module's docstring).

    Raises
    ------
    Unencodable
        A column's values are not of the shape its kind says.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays, fields, meta = [], [], []
    for name, (kind, values) in table.items():
        arr, pandas_type, numpy_type = _column(kind, values)
        arrays.append(arr)
        fields.append(pa.field(name, arr.type))
        meta.append({"name": name, "field_name": name, "pandas_type": pandas_type,
                     "numpy_type": numpy_type, "metadata": None})
    doc = {"index_columns": [], "column_indexes": [], "columns": meta, "attributes": {},
           "creator": {"library": "pyarrow", "version": pa.__version__}, "pandas_version": pandas_version()}
    schema = pa.schema(fields, metadata={b"pandas": json.dumps(doc).encode("utf8")})
    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_arrays(arrays, schema=schema), sink)
    return sink.getvalue().to_pybytes()


def signals_table(run_id: str, time: np.ndarray, names: list[str], values: np.ndarray,
                  dtypes: dict[str, str]) -> Table:
    """The signals table of one run (as ``SimulationResult.signals_frame`` builds it): run_id,
    time in s, one column per recorded signal, typed as its variable (``dtypes``, else float64)."""
    table: Table = {"run_id": (STR, [run_id] * len(time)), "time": ("float64", time)}
    for j, n in enumerate(names):
        kind = dtypes.get(n)
        table[n] = ("float64", values[:, j]) if kind is None else (kind, values[:, j].astype(kind))
    return table
