"""Parquet result datasets: written atomically (:mod:`.store`), read back (:mod:`.reader`)."""

from __future__ import annotations

from typing import Any

from cosim.results.encode import signals_table, table_bytes
from cosim.results.records import Columns, RunRecord, StoredRun
from cosim.results.store import (EVENT_COLUMNS, METRIC_COLUMNS, RUN_COLUMNS, ResultStore, encode_signals,
                                 load_writer, table_columns, write_json, write_parquet)

# the reader imports pandas and pyarrow (about 0.8 s): loaded on first use of its names, so
# that writing run.json and pipeline.json before a run is dispatched needs neither
_READER = ("ResultFolder", "ResultsMissing", "SignalsMissing", "is_result_dir", "read_signals", "read_table")


def __getattr__(name: str) -> Any:
    if name in _READER:
        from cosim.results import reader

        return getattr(reader, name)
    raise AttributeError(f"module 'cosim.results' has no attribute {name!r}")


__all__ = ["Columns", "EVENT_COLUMNS", "METRIC_COLUMNS", "RUN_COLUMNS", "ResultFolder", "ResultStore",
           "ResultsMissing", "RunRecord", "SignalsMissing", "StoredRun", "encode_signals", "is_result_dir",
           "load_writer", "read_signals", "read_table", "signals_table", "table_bytes", "table_columns",
           "write_json", "write_parquet"]
