"""Parquet result datasets: written atomically, read back with plain pandas/pyarrow."""

from cosim.results.records import Columns, RunRecord, StoredRun
from cosim.results.store import (EVENT_COLUMNS, METRIC_COLUMNS, RUN_COLUMNS, ResultStore, encode_signals,
                                 table_columns,
                                 write_json, write_parquet)

__all__ = ["Columns", "RunRecord", "StoredRun", "EVENT_COLUMNS", "METRIC_COLUMNS", "RUN_COLUMNS", "ResultStore", "encode_signals", "table_columns",
           "write_json", "write_parquet"]
