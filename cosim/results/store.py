"""The result folder of one pipeline, written atomically.

Layout (DESIGN.md)::

    <root>/runs.parquet      one row per run (written last)
    <root>/signals/<run_id>.parquet
    <root>/events.parquet    run_id, time, component, kind, value, localized
    <root>/metrics.parquet   run_id, variant, metric, value
    <root>/.runs/<run_id>/   per-run parts; run.json (a StoredRun: the record with the run's
                             events and metrics rows) is written last and marks the run done

Every file is written to a temporary name in the same folder and moved into place
with ``os.replace``, so a reader never sees a half-written file under a final name.
Reading back needs only pandas/pyarrow.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable

from cosim.results.encode import INT_NA, OBJECT, STR, Table, Unencodable, pandas_version, table_bytes
from cosim.results.records import RUN_COLUMNS, Columns, StoredRun

if TYPE_CHECKING:
    import pandas as pd

# pyarrow (about 0.2 s to import) loads where a table is written, pandas (about 0.6 s)
# only where one is read back as a DataFrame: the tables are written by pyarrow alone
# (cosim.results.encode), and what the store does before a run (run.json, pipeline.json,
# discarding) needs neither.


def load_writer() -> None:
    """Import what encoding and consolidating tables needs (pyarrow.parquet; pandas is not
    needed, :mod:`cosim.results.encode`), e.g. while a worker process runs, so that the
    first write does not wait for it."""
    import pyarrow.parquet  # noqa: F401

    pandas_version()

EVENT_COLUMNS = ["run_id", "time", "component", "kind", "value", "localized"]
# the files of a result folder (the reader opens them by these names)
RUNS_FILE, EVENTS_FILE, METRICS_FILE = "runs.parquet", "events.parquet", "metrics.parquet"
PIPELINE_FILE, SIGNALS_DIR = "pipeline.json", "signals"
METRIC_COLUMNS = ["run_id", "variant", "metric", "value"]


def _atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_parquet(df: pd.DataFrame, path: Path) -> None:
    """Write ``df`` to ``path`` atomically (no index)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(df, preserve_index=False)
    _atomic(path, lambda tmp: pq.write_table(table, tmp))


def write_json(obj: Any, path: Path, sort_keys: bool = True) -> None:
    """Write ``obj`` as JSON to ``path`` atomically (``sort_keys=False`` keeps mapping order)."""
    # json.dumps, not json.dump: dump always takes the pure-Python encoder (chunk by chunk),
    # dumps the C one, with the same text; a run.json holds the run's events (10 times
    # faster: 1.5 s less of the parent's time over 400 runs of et-nussbaum-example1)
    text = json.dumps(obj, sort_keys=sort_keys, default=str)

    def w(tmp: str) -> None:
        with open(tmp, "w") as fh:
            fh.write(text)
    _atomic(path, w)


def table_columns(df: pd.DataFrame | None) -> dict[str, list[Any]] | None:
    """A small table as {column: values} (None when empty), for JSON; floats round-trip exactly."""
    if df is None or not len(df):
        return None
    return {c: df[c].to_numpy().tolist() for c in df.columns}


def encode_signals(df: pd.DataFrame) -> bytes:
    """The Parquet file of a signals table, as bytes (what :meth:`ResultStore.write_run` writes;
    the same bytes as :func:`write_parquet` writes)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False), sink)
    return sink.getvalue().to_pybytes()


def _extend(acc: dict[str, list[Any]], cols: dict[str, list[Any]] | None) -> None:
    if not cols:
        return
    n = len(next(iter(cols.values())))
    size = len(next(iter(acc.values()))) if acc else 0
    for c in cols:
        if c not in acc:  # a column the schema does not know: keep it, missing before
            acc[c] = [None] * size
    for c, values in acc.items():
        values.extend(cols.get(c, [None] * n))


_DTYPES = {"time": "float64", "value": "float64", "localized": "bool", "wall_s": "float64",
           "end_time": "float64"}


def _frame(cols: dict[str, list[Any]]) -> pd.DataFrame:
    import pandas as pd

    return pd.DataFrame({c: pd.Series(v, dtype=_DTYPES.get(c, "object")) for c, v in cols.items()})


def _empty(columns: list[str]) -> pd.DataFrame:
    import pandas as pd

    return pd.DataFrame({c: pd.Series(dtype=_DTYPES.get(c, "object")) for c in columns})


def _kinds(cols: Columns) -> Table:
    """:func:`_frame`'s columns for :func:`~cosim.results.encode.table_bytes`."""
    return {c: (_DTYPES.get(c, OBJECT), v) for c, v in cols.items()}


def _runs_table(records: list[dict[str, Any]]) -> Table:
    """The runs table :meth:`ResultStore.consolidated` builds (``pd.DataFrame(records)``,
    seed as Int64, wall_s as float64), for :func:`~cosim.results.encode.table_bytes`."""
    if not records:
        return {c: (INT_NA if c == "seed" else _DTYPES.get(c, OBJECT), []) for c in RUN_COLUMNS}
    table: Table = {}
    for c in RUN_COLUMNS:
        values = [r[c] for r in records]
        if c == "seed":
            kind = INT_NA
        elif c == "wall_s":
            kind = "float64"
        elif c == "end_time":  # None where failed: pandas makes floats NaN, or objects if all None
            if not all(v is None or isinstance(v, float) for v in values):
                raise Unencodable("end_time holds values other than float")
            kind = OBJECT if all(v is None for v in values) else "float64"
        else:
            kind = STR
        table[c] = (kind, values)
    return table


class ResultStore:
    """Read and write the result folder ``root`` of one pipeline."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.parts = self.root / ".runs"
        # runs written through this store, so finalize need not read them back
        self._written: dict[str, StoredRun] = {}
        #: ids of stored runs whose files did not read back (run_done treats them as not done)
        self.damaged: list[str] = []

    # ------------------------------------------------------------ per run
    def run_done(self, run_id: str) -> StoredRun | None:
        """The stored run if it finished (ok or failed), else None."""
        p = self.parts / run_id / "run.json"
        if not p.is_file():
            return None
        try:
            doc = json.loads(p.read_text())
            stored = StoredRun.from_json(doc)
        except (OSError, ValueError, TypeError, KeyError):
            return None
        if StoredRun.is_legacy_without_tables(doc):  # its tables are Parquet parts beside it
            import pandas as pd

            tables = {}
            for name in ("events", "metrics"):
                part = self.parts / run_id / f"{name}.parquet"
                tables[name] = table_columns(pd.read_parquet(part)) if part.is_file() else None
            stored = StoredRun(stored.record, tables["events"], tables["metrics"])
        if stored.record.ok and not self._signals_readable(run_id):
            self.damaged.append(run_id)
            return None  # recomputed, as if it had never finished
        return stored

    def _signals_readable(self, run_id: str) -> bool:
        """The run's signals file is a whole Parquet file (its footer reads back); a file
        truncated by a full disk or a copy cut short fails here, at a few µs per run."""
        path = self.root / SIGNALS_DIR / f"{run_id}.parquet"
        if not path.is_file():
            return False
        import pyarrow as pa
        import pyarrow.parquet as pq

        try:
            pq.read_metadata(path)
        except FileNotFoundError:
            return False
        except (OSError, pa.ArrowException):
            return False
        return True

    def write_run(self, run: StoredRun, signals: bytes | None = None) -> None:
        """Store one finished run: its signals, then run.json (last: it marks the run done).

        ``signals`` is the run's signals table as Parquet bytes (:func:`encode_signals`: a
        worker process encodes, the single writer only writes bytes); None leaves any
        stored signals as they are. The small per-run tables travel inside run.json: one
        small file per run, not three.
        """
        rid = run.record.run_id
        if signals is not None:
            data = bytes(signals)
            _atomic(self.root / SIGNALS_DIR / f"{rid}.parquet", lambda tmp: Path(tmp).write_bytes(data))
        write_json(run.to_json(), self.parts / rid / "run.json")
        self._written[rid] = run

    def remove_temporaries(self) -> int:
        """Delete ``.*.tmp`` files a killed writer left behind; returns how many.

        Call only while no other process writes into this folder (at pipeline start).
        """
        n = 0
        if self.root.is_dir():
            for p in self.root.rglob(".*.tmp"):
                try:
                    p.unlink()
                    n += 1
                except FileNotFoundError:
                    pass
        return n

    def discard_run(self, run_id: str) -> None:
        """Forget a stored run (``--force``)."""
        self._written.pop(run_id, None)
        for p in [self.parts / run_id / n for n in ("run.json", "events.parquet", "metrics.parquet")] + \
                 [self.root / SIGNALS_DIR / f"{run_id}.parquet"]:
            try:
                p.unlink()
            except FileNotFoundError:
                pass

    # ------------------------------------------------------------ consolidation
    def finalize(self, run_ids: Iterable[str], labels: dict[str, dict[str, Any]] | None = None) -> None:
        """Write events.parquet, metrics.parquet and finally runs.parquet for ``run_ids``.

        Runs without a record (not finished) are left out of every table. ``labels``
        (run id -> record fields such as variant and params) relabel stored runs: a run
        id hashes the configuration, not the variant's name, so a renamed variant reuses
        its stored runs under the new name. The files are :meth:`encode_consolidated`'s
        (pyarrow alone: this process imports no pandas for them).
        """
        self.write_consolidated(self.encode_consolidated(run_ids, labels))

    def _gathered(self, run_ids: Iterable[str], labels: dict[str, dict[str, Any]] | None
                  ) -> tuple[list[dict[str, Any]], Columns, Columns]:
        """The runs table's rows and the events and metrics tables' columns of ``run_ids``."""
        labels = labels or {}
        records: list[dict[str, Any]] = []
        events: Columns = {c: [] for c in EVENT_COLUMNS}
        metrics: Columns = {c: [] for c in METRIC_COLUMNS}
        for rid in run_ids:
            run = self._written.get(rid) or self.run_done(rid)
            if run is None:
                continue
            label = labels.get(rid, {})
            records.append(run.record.relabel(label).row())
            _extend(events, run.events)
            cols = run.metrics
            if cols and "variant" in label:
                cols = {**cols, "variant": [label["variant"]] * len(cols.get("run_id", []))}
            _extend(metrics, cols)
        return records, events, metrics

    def consolidated(self, run_ids: Iterable[str],
                     labels: dict[str, dict[str, Any]] | None = None) -> dict[str, pd.DataFrame]:
        """The tables :meth:`finalize` writes, as DataFrames by file name, in the order it
        writes them (the files hold these frames: ``pd.read_parquet`` gives them back)."""
        import pandas as pd

        records, events, metrics = self._gathered(run_ids, labels)
        ev, me = _frame(events), _frame(metrics)
        runs = pd.DataFrame(records, columns=RUN_COLUMNS) if records else _empty(RUN_COLUMNS)
        runs["seed"] = runs["seed"].astype("Int64")
        runs["wall_s"] = runs["wall_s"].astype("float64")
        return {EVENTS_FILE: ev, METRICS_FILE: me, RUNS_FILE: runs}

    def encode_consolidated(self, run_ids: Iterable[str],
                            labels: dict[str, dict[str, Any]] | None = None) -> dict[str, bytes]:
        """The Parquet files :meth:`finalize` writes, as bytes by file name (runs.parquet
        last): those of :meth:`consolidated`'s frames, made by pyarrow alone
        (:mod:`cosim.results.encode`; a table of values it does not mirror pandas for is
        encoded from its frame)."""
        run_ids = list(run_ids)
        records, events, metrics = self._gathered(run_ids, labels)
        tables = {EVENTS_FILE: _kinds(events), METRICS_FILE: _kinds(metrics), RUNS_FILE: _runs_table(records)}
        out: dict[str, bytes] = {}
        frames: dict[str, pd.DataFrame] | None = None
        for name, table in tables.items():
            try:
                out[name] = table_bytes(table)
            except Unencodable:
                frames = frames or self.consolidated(run_ids, labels)
                out[name] = encode_signals(frames[name])
        return out

    def write_consolidated(self, files: dict[str, bytes]) -> None:
        """Write the files of :meth:`encode_consolidated` atomically, in their order (runs.parquet
        last): the same files as :meth:`finalize`, without pandas or pyarrow in this process."""
        for name, data in files.items():
            _atomic(self.root / name, lambda tmp, data=data: Path(tmp).write_bytes(data))

    # ------------------------------------------------------------ reading
    # raw tables of the folder (also while it is being written); a finished folder is read
    # through cosim.results.reader.ResultFolder, which keeps to the runs of pipeline.json
    def runs(self) -> pd.DataFrame:
        """runs.parquet as stored (every run ever consolidated into this folder)."""
        from cosim.results.reader import read_table  # the reader imports this module

        return read_table(self.root / RUNS_FILE)

    def events(self) -> pd.DataFrame:
        """events.parquet as stored (empty table when missing)."""
        from cosim.results.reader import read_table

        return read_table(self.root / EVENTS_FILE, EVENT_COLUMNS)

    def metrics(self) -> pd.DataFrame:
        """metrics.parquet as stored (empty table when missing)."""
        from cosim.results.reader import read_table

        return read_table(self.root / METRICS_FILE, METRIC_COLUMNS)

    def signals(self, run_id: str) -> pd.DataFrame:
        """The stored signals of one run (:class:`~cosim.results.reader.SignalsMissing` if none)."""
        from cosim.results.reader import read_signals

        return read_signals(self.root, run_id)
