"""Parquet result datasets: written atomically, read back with plain pandas/pyarrow."""

from cosim.results.store import (EVENT_COLUMNS, METRIC_COLUMNS, RUN_COLUMNS, ResultStore, encode_signals,
                                 table_columns,
                                 write_json, write_parquet)

__all__ = ["EVENT_COLUMNS", "METRIC_COLUMNS", "RUN_COLUMNS", "ResultStore", "encode_signals", "table_columns",
           "write_json", "write_parquet"]
