"""ResultSet's run, event and signal selections against the pandas selections they replace."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.results import (ResultFolder, ResultStore, RunRecord, StoredRun, encode_signals, table_columns,
                           write_json)
from cosim.report.resultset import ResultSet


def _frame_event_times(events: pd.DataFrame, run_id: str, component: str | None, kind: str | None) -> np.ndarray:
    """The selection as the report made it before: boolean indexing of the events table."""
    ev = events[events["run_id"] == run_id]
    if component is not None:
        ev = ev[ev["component"] == component]
    if kind is not None:
        ev = ev[ev["kind"] == kind]
    return np.sort(ev["time"].to_numpy(np.float64))


@pytest.fixture()
def events_folder(tmp_path: Path) -> Path:
    """Four runs, of which one has no events, with events of two components and two kinds."""
    rng = np.random.default_rng(3)
    store = ResultStore(tmp_path / "ev")
    ids = ["a", "b", "c", "quiet"]
    for i, rid in enumerate(ids):
        n = 0 if rid == "quiet" else 40 + 10 * i
        times = np.round(rng.uniform(0.0, 2.0, n), 2)  # ties, in no order
        times[:2] = [0.0, -0.0] if n else times[:2]
        events = pd.DataFrame({"run_id": [rid] * n, "time": times,
                               "component": rng.choice(["tx", "rx"], n).tolist(),
                               "kind": rng.choice(["transmit", "reset"], n).tolist(),
                               "value": np.ones(n), "localized": np.ones(n, dtype=bool)})
        record = RunRecord(run_id=rid, pipeline="ev", variant="v", seed=i, params="{}", status="ok", error="",
                           wall_s=0.1, fmu_hashes="{}", cosim_version="0", started="", finished="")
        t = np.linspace(0.0, 2.0, 21 if rid != "c" else 11)  # run c on a coarser grid
        signals = pd.DataFrame({"run_id": rid, "time": t, "p.x[0]": (1.0 + i) * t, "p.x[1]": np.cos(t + i)})
        store.write_run(StoredRun(record, table_columns(events) if n else None, None), encode_signals(signals))
    store.finalize(ids)
    write_json({"spec": {"name": "ev"}, "source": "", "run_ids": ids}, store.root / "pipeline.json",
               sort_keys=False)
    return store.root


def test_event_times_are_the_frame_selection(events_folder: Path) -> None:
    r = ResultSet(ResultFolder(events_folder), spec=None)  # type: ignore[arg-type]  # no spec needed here
    assert len(r.events) == 40 + 50 + 60
    for rid in ("a", "b", "c", "quiet", "not-a-run"):
        for component in (None, "tx", "rx", "other"):
            for kind in (None, "transmit", "reset"):
                got = r.event_times(rid, component, kind)
                want = _frame_event_times(r.events, rid, component, kind)
                assert got.dtype == want.dtype == np.float64
                np.testing.assert_array_equal(got, want)
                assert np.array_equal(np.signbit(got), np.signbit(want))  # 0.0 and -0.0 in the same order
    assert r.event_times("a", None, None).size == 40 and r.event_times("quiet", "tx", None).size == 0


def test_stacked_signals_are_the_frame_numbers(events_folder: Path) -> None:
    r = ResultSet(ResultFolder(events_folder), spec=None)  # type: ignore[arg-type]
    cols = ["p.x[1]", "p.x[0]"]
    t, v = r.stacked(["a", "b", "c", "quiet"], cols)
    frames = [r.folder.signals(rid, cols) for rid in ("a", "b", "c", "quiet")]
    t0 = frames[0]["time"].to_numpy(np.float64)
    want = []
    for df in frames:
        tt, vv = df["time"].to_numpy(np.float64), df[cols].to_numpy(np.float64)
        if tt.shape != t0.shape or not np.allclose(tt, t0):  # run c: interpolated onto run a's grid
            vv = np.column_stack([np.interp(t0, tt, vv[:, j], left=np.nan, right=np.nan) for j in range(2)])
        want.append(vv)
    want_v = np.stack(want)
    np.testing.assert_array_equal(t, t0)
    np.testing.assert_array_equal(v, want_v)
    assert v.strides == want_v.strides
    assert r.folder.signal_cache.reads == 4
    r.stacked(["c", "a"], ["p.x[0]"])
    assert r.folder.signal_cache.reads == 4  # read once


def test_run_ids_are_cached_copies(ensemble_dir: Path) -> None:
    r = ResultSet.load(ensemble_dir)
    ids = r.run_ids()
    assert ids == list(r.runs.loc[r.runs["status"] == "ok", "run_id"])
    ids.append("mutated")
    assert "mutated" not in r.run_ids()
    for v in r.variants:
        assert r.run_ids(v) == list(r.ok_runs(v)["run_id"])
        assert r.run_ids(v, "first") == r.run_ids(v)[:1]
    assert r.metric_names == frozenset(r.metrics["metric"])
