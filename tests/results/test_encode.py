"""The tables written with pyarrow alone are the files pandas writes for the same frames.

``cosim.results.encode`` makes a run's signals and the consolidated tables without pandas
(a one-run pipeline's worker imports none); these tests hold its bytes to those of
``pa.Table.from_pandas`` of the DataFrames the pandas path builds, empty tables included.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.master.experiment import Event, SimulationResult
from cosim.results import ResultStore, RunRecord, StoredRun, encode_signals, signals_table, table_bytes
from cosim.results.encode import OBJECT, Unencodable


def _record(rid: str, status: str = "ok", seed: int | None = None, end: float | None = 10.0) -> RunRecord:
    return RunRecord(run_id=rid, pipeline="demo", variant="base", seed=seed, params="{}", status=status,
                     error="" if status == "ok" else "boom", end_time=end if status == "ok" else None,
                     end_reason="stop_time" if status == "ok" else "", wall_s=0.25 if status == "ok" else float("nan"),
                     fmu_hashes="{}", cosim_version="0", started="s", finished="f")


@pytest.mark.parametrize("n", [0, 1, 9])
def test_signals_bytes_are_pandas_bytes_with_typed_columns_and_nan(n: int) -> None:
    t = np.arange(n) * 0.1
    values = np.column_stack([np.sin(t), np.round(3 * t), t > 0.35, t / 3, t]) if n else np.zeros((0, 5))
    if n:
        values[0, 0] = np.nan  # stored as null, as pandas stores it
    names = ["p.x[0]", "p.i[0]", "p.b[0]", "p.f[0]", "p.u8[0]"]
    dtypes = {"p.i[0]": "int64", "p.b[0]": "bool", "p.f[0]": "float32", "p.u8[0]": "uint8"}
    result = SimulationResult(t, names, values, dtypes=dtypes)
    data = table_bytes(signals_table("r1", t, names, values, dtypes))
    assert data == encode_signals(result.signals_frame("r1"))


def _store(tmp_path: Path, runs: list[StoredRun]) -> ResultStore:
    store = ResultStore(tmp_path / "demo")
    for r in runs:
        store.write_run(r)
    return store


def _pandas_files(store: ResultStore, ids: list[str], labels: dict | None = None) -> dict[str, bytes]:
    return {name: encode_signals(df) for name, df in store.consolidated(ids, labels).items()}


def test_consolidated_bytes_are_pandas_bytes(tmp_path: Path) -> None:
    ev = {"run_id": ["a", "a"], "time": [0.5, 1.5], "component": ["tx", "tx"], "kind": ["transmit", "transmit"],
          "value": [1.0, float("nan")], "localized": [True, False]}
    me = {"run_id": ["a", "a"], "variant": ["base", "base"], "metric": ["rms", "settle"], "value": [0.5, float("nan")]}
    runs = [StoredRun(_record("a", seed=3), ev, me), StoredRun(_record("b", "failed")),
            StoredRun(_record("c", seed=None, end=4.5))]
    store = _store(tmp_path, runs)
    cases = [["a", "b", "c"], ["b"], ["a"], [], ["missing"]]
    for ids in cases:
        for labels in (None, {"a": {"variant": "renamed", "seed": 7}}):
            got = store.encode_consolidated(ids, labels)
            assert list(got) == ["events.parquet", "metrics.parquet", "runs.parquet"]
            assert got == _pandas_files(store, ids, labels), (ids, labels)
    # what is written reads back as the frames (Int64 seed, NaN of a failed run's end)
    store.finalize(["b", "a"])
    runs_back = pd.read_parquet(store.root / "runs.parquet")
    pd.testing.assert_frame_equal(runs_back, store.consolidated(["b", "a"])["runs.parquet"])
    assert str(runs_back["seed"].dtype) == "Int64" and runs_back["seed"].isna().tolist() == [True, False]


def test_empty_tables_keep_their_dtypes(tmp_path: Path) -> None:
    store = _store(tmp_path, [])
    files = store.encode_consolidated([])
    assert files == _pandas_files(store, [])
    store.write_consolidated(files)
    runs = pd.read_parquet(store.root / "runs.parquet")
    assert len(runs) == 0 and str(runs["seed"].dtype) == "Int64" and runs["wall_s"].dtype == np.float64


def test_values_pandas_would_type_otherwise_go_through_pandas(tmp_path: Path) -> None:
    with pytest.raises(Unencodable):
        table_bytes({"x": (OBJECT, ["a", 1])})
    # an events column of mixed values: the frame's file, as pandas makes it
    ev = {"run_id": ["a"], "time": [0.5], "component": ["tx"], "kind": ["transmit"], "value": [1.0],
          "localized": [True], "note": [3]}
    store = _store(tmp_path, [StoredRun(_record("a"), ev, None)])
    assert store.encode_consolidated(["a"]) == _pandas_files(store, ["a"])


def test_the_events_a_run_stores_are_those_of_its_events_frame() -> None:
    from cosim.pipeline.execute import _event_columns
    from cosim.results import table_columns

    events = [Event(0.5, "tx", "transmit", 1, True), Event(0.75, "fault", "onset", None, False)]
    result = SimulationResult(np.arange(3.0), [], np.zeros((3, 0)), events=events)
    # as JSON (what run.json holds): NaN compares, and 1 is not 1.0
    assert json.dumps(_event_columns(result, "r")) == json.dumps(table_columns(result.events_frame("r")))
    assert _event_columns(SimulationResult(np.arange(3.0), [], np.zeros((3, 0))), "r") is None
