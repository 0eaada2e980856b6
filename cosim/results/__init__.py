"""Parquet result datasets: written atomically (:mod:`.store`), read back (:mod:`.reader`)."""

from cosim.results.reader import (ResultFolder, ResultsMissing, SignalsMissing, is_result_dir, read_signals,
                                  read_table)
from cosim.results.records import Columns, RunRecord, StoredRun
from cosim.results.store import (EVENT_COLUMNS, METRIC_COLUMNS, RUN_COLUMNS, ResultStore, encode_signals,
                                 table_columns,
                                 write_json, write_parquet)

__all__ = ["Columns", "EVENT_COLUMNS", "METRIC_COLUMNS", "RUN_COLUMNS", "ResultFolder", "ResultStore",
           "ResultsMissing", "RunRecord", "SignalsMissing", "StoredRun", "encode_signals", "is_result_dir",
           "read_signals", "read_table", "table_columns",
           "write_json", "write_parquet"]
