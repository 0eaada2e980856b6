"""The result folder of one pipeline, written atomically.

Layout (DESIGN.md)::

    <root>/runs.parquet      one row per run (written last)
    <root>/signals/<run_id>.parquet
    <root>/events.parquet    run_id, time, component, kind, value, localized
    <root>/metrics.parquet   run_id, variant, metric, value
    <root>/.runs/<run_id>/   per-run parts; run.json is written last and marks the run done

Every file is written to a temporary name in the same folder and moved into place
with ``os.replace``, so a reader never sees a half-written file under a final name.
Reading back needs only pandas/pyarrow.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

RUN_COLUMNS = ["run_id", "pipeline", "variant", "seed", "params", "status", "error", "wall_s",
               "fmu_hashes", "cosim_version", "started", "finished"]
EVENT_COLUMNS = ["run_id", "time", "component", "kind", "value", "localized"]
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
    table = pa.Table.from_pandas(df, preserve_index=False)
    _atomic(path, lambda tmp: pq.write_table(table, tmp))


def write_json(obj: Any, path: Path, sort_keys: bool = True) -> None:
    """Write ``obj`` as JSON to ``path`` atomically (``sort_keys=False`` keeps mapping order)."""
    def w(tmp: str) -> None:
        with open(tmp, "w") as fh:
            json.dump(obj, fh, sort_keys=sort_keys, default=str)
    _atomic(path, w)


def _empty(columns: list[str]) -> pd.DataFrame:
    dtypes = {"time": "float64", "value": "float64", "localized": "bool", "wall_s": "float64"}
    return pd.DataFrame({c: pd.Series(dtype=dtypes.get(c, "object")) for c in columns})


class ResultStore:
    """Read and write the result folder ``root`` of one pipeline."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.parts = self.root / ".runs"

    # ------------------------------------------------------------ per run
    def run_done(self, run_id: str) -> dict[str, Any] | None:
        """The stored run record if the run finished (ok or failed), else None."""
        p = self.parts / run_id / "run.json"
        if not p.is_file():
            return None
        try:
            return json.loads(p.read_text())
        except (OSError, ValueError):
            return None

    def write_run(self, record: dict[str, Any], signals: pd.DataFrame | None,
                  events: pd.DataFrame | None, metrics: pd.DataFrame | None) -> None:
        """Store one finished run: signals, events, metrics, then the run record (last)."""
        rid = record["run_id"]
        d = self.parts / rid
        if signals is not None:
            write_parquet(signals, self.root / "signals" / f"{rid}.parquet")
        write_parquet(events if events is not None else _empty(EVENT_COLUMNS), d / "events.parquet")
        write_parquet(metrics if metrics is not None else _empty(METRIC_COLUMNS), d / "metrics.parquet")
        write_json(record, d / "run.json")

    def discard_run(self, run_id: str) -> None:
        """Forget a stored run (``--force``)."""
        for p in [self.parts / run_id / n for n in ("run.json", "events.parquet", "metrics.parquet")] + \
                 [self.root / "signals" / f"{run_id}.parquet"]:
            try:
                p.unlink()
            except FileNotFoundError:
                pass

    # ------------------------------------------------------------ consolidation
    def finalize(self, run_ids: Iterable[str]) -> pd.DataFrame:
        """Write events.parquet, metrics.parquet and finally runs.parquet for ``run_ids``.

        Runs without a record (not finished) are left out of every table.
        """
        records, events, metrics = [], [], []
        for rid in run_ids:
            rec = self.run_done(rid)
            if rec is None:
                continue
            records.append(rec)
            for name, acc in (("events.parquet", events), ("metrics.parquet", metrics)):
                p = self.parts / rid / name
                if p.is_file():
                    df = pd.read_parquet(p)
                    if len(df):
                        acc.append(df)
        ev = pd.concat(events, ignore_index=True) if events else _empty(EVENT_COLUMNS)
        me = pd.concat(metrics, ignore_index=True) if metrics else _empty(METRIC_COLUMNS)
        write_parquet(ev, self.root / "events.parquet")
        write_parquet(me, self.root / "metrics.parquet")
        runs = pd.DataFrame(records, columns=RUN_COLUMNS) if records else _empty(RUN_COLUMNS)
        runs["seed"] = runs["seed"].astype("Int64")
        runs["wall_s"] = runs["wall_s"].astype("float64")
        write_parquet(runs, self.root / "runs.parquet")
        return runs

    # ------------------------------------------------------------ reading
    def runs(self) -> pd.DataFrame:
        return pd.read_parquet(self.root / "runs.parquet")

    def events(self) -> pd.DataFrame:
        return pd.read_parquet(self.root / "events.parquet")

    def metrics(self) -> pd.DataFrame:
        return pd.read_parquet(self.root / "metrics.parquet")

    def signals(self, run_id: str) -> pd.DataFrame:
        return pd.read_parquet(self.root / "signals" / f"{run_id}.parquet")
