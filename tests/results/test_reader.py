"""ResultFolder: the reading side of a result folder, on folders written by the real writers."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.errors import ConfigError
from cosim.results import (RunRecord, StoredRun, encode_signals, table_columns, ResultFolder, ResultStore, ResultsMissing, SignalsMissing, is_result_dir, write_json,
                           write_parquet)

REPO = Path(__file__).resolve().parents[2]


def _signals(rid: str, scale: float) -> pd.DataFrame:
    t = np.linspace(0.0, 1.0, 11)
    return pd.DataFrame({"run_id": rid, "time": t, "p.x[0]": scale * t, "p.x[1]": -scale * t, "c.u[0]": t ** 2})


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    """Three stored runs, of which pipeline.json names two, in the order b, a."""
    store = ResultStore(tmp_path / "demo")
    for rid, variant, scale in (("a", "one", 1.0), ("b", "two", 2.0), ("old", "one", 3.0)):
        record = RunRecord(run_id=rid, pipeline="demo", variant=variant, seed=None, params="{}", status="ok",
                           error="", wall_s=0.5, fmu_hashes="{}", cosim_version="0", started="", finished="")
        events = pd.DataFrame({"run_id": [rid], "time": [0.25], "component": ["tx"], "kind": ["transmit"],
                               "value": [1.0], "localized": [True]})
        metrics = pd.DataFrame({"run_id": [rid], "variant": [variant], "metric": ["rms"], "value": [scale]})
        store.write_run(StoredRun(record, table_columns(events), table_columns(metrics)),
                        encode_signals(_signals(rid, scale)))
    store.finalize(["a", "b", "old"])
    write_json({"spec": {"name": "demo"}, "source": "/x/demo.yaml", "run_ids": ["b", "a"],
                "units": {"p.x": "m", "c.u": "N"}}, store.root / "pipeline.json", sort_keys=False)
    return store.root


def test_tables_keep_to_the_runs_of_pipeline_json_in_their_order(folder: Path) -> None:
    r = ResultFolder(folder)
    assert list(r.runs()["run_id"]) == ["b", "a"]
    assert list(r.runs().index) == [0, 1]
    assert set(r.events()["run_id"]) == {"a", "b"} and len(r.events()) == 2
    m = r.metrics()
    assert dict(zip(m["run_id"], m["value"])) == {"a": 1.0, "b": 2.0}
    # the raw tables still hold the older run: the cache keeps it
    assert set(ResultStore(folder).runs()["run_id"]) == {"a", "b", "old"}
    assert r.runs() is r.runs() and r.metrics() is r.metrics()  # read once
    assert (r.pipeline, r.source, r.units) == ("demo", "/x/demo.yaml", {"p.x": "m", "c.u": "N"})


def test_signals_of_one_run(folder: Path) -> None:
    r = ResultFolder(folder)
    assert r.signal_names("b") == ["p.x[0]", "p.x[1]", "c.u[0]"]
    full = r.signals("b")
    pd.testing.assert_frame_equal(full, _signals("b", 2.0))
    part = r.signals("b", ["c.u[0]"])
    assert list(part.columns) == ["time", "c.u[0]"]
    np.testing.assert_array_equal(part["c.u[0]"], full["c.u[0]"])
    pd.testing.assert_frame_equal(ResultStore(folder).signals("old"), _signals("old", 3.0))
    with pytest.raises(SignalsMissing, match=r"signal\(s\) p.y\[0\] not recorded in run b; recorded: p.x\[0\]"):
        r.signals("b", ["p.y[0]"])
    with pytest.raises(SignalsMissing, match="run old is not a run of demo"):
        r.signals("old")
    (folder / "signals" / "a.parquet").unlink()
    assert not r.has_signals("a") and r.signal_names("a") == []
    with pytest.raises(SignalsMissing, match="run a has no signals file"):
        r.signals("a")
    assert issubclass(SignalsMissing, ConfigError)


def test_missing_tables_read_empty_with_their_columns(folder: Path) -> None:
    (folder / "events.parquet").unlink()
    (folder / "metrics.parquet").unlink()
    r = ResultFolder(folder)
    assert r.events().empty and list(r.events().columns) == ["run_id", "time", "component", "kind", "value",
                                                             "localized"]
    assert r.metrics().empty and list(r.metrics().columns) == ["run_id", "variant", "metric", "value"]


def test_not_a_result_folder(tmp_path: Path, folder: Path) -> None:
    with pytest.raises(ResultsMissing, match="no such folder"):
        ResultFolder(tmp_path / "absent")
    empty = tmp_path / "empty"
    empty.mkdir()
    assert not is_result_dir(empty)
    with pytest.raises(ResultsMissing, match="not a pipeline result folder"):
        ResultFolder(empty)
    half = tmp_path / "half"  # interrupted before runs.parquet was written
    write_parquet(pd.DataFrame({"run_id": ["a"]}), half / "metrics.parquet")
    write_json({"spec": {"name": "x"}}, half / "pipeline.json")
    with pytest.raises(ResultsMissing, match="needs runs.parquet and pipeline.json"):
        ResultFolder(half)
    (folder / "pipeline.json").write_text("{not json")
    with pytest.raises(ResultsMissing, match="pipeline.json: unreadable"):
        ResultFolder(folder).runs()
    (folder / "pipeline.json").write_text(json.dumps({"run_ids": []}))
    with pytest.raises(ResultsMissing, match="no 'spec' mapping"):
        ResultFolder(folder).document


def test_a_pipeline_run_stores_the_units_the_report_shows(tmp_path: Path) -> None:
    from cosim.pipeline import run_pipeline
    from cosim.report.resultset import ResultSet

    summary = run_pipeline(REPO / "pipelines" / "msd-lqr.yaml", tmp_path, ["experiment.stop=0.05"])
    r = ResultFolder(summary.out_dir)
    # from the FMU's description (x, v, F) and along the connection ctrl.u -> plant.F
    assert {k: r.units[k] for k in ("plant.x", "plant.v", "plant.F", "ctrl.u")} == \
        {"plant.x": "m", "plant.v": "m/s", "plant.F": "N", "ctrl.u": "N"}
    assert "ref.y" not in r.units  # a block port wired to no FMU port has no unit
    rs = ResultSet.load(r)
    assert (rs.unit("plant.x[0]"), rs.unit("ctrl.u[0]"), rs.unit("ref.y[0]")) == ("m", "N", "")


# ------------------------------------------------------------ the signal cache

def _typed_signals(rid: str, n: int, scale: float) -> pd.DataFrame:
    """A signals table with a NaN stretch (stored as nulls), an int32 and a bool column."""
    t = np.linspace(0.0, 1.0, n)
    x = scale * np.sin(7.0 * t)
    x[n // 3: n // 2] = np.nan
    return pd.DataFrame({"run_id": rid, "time": t, "p.x[0]": x, "p.x[1]": -scale * t,
                         "c.n[0]": (np.arange(n) % 5).astype(np.int32), "c.on[0]": np.arange(n) % 3 == 0})


@pytest.fixture()
def typed_folder(tmp_path: Path) -> Path:
    """Six runs of 2001 samples each, all named in pipeline.json."""
    store = ResultStore(tmp_path / "typed")
    ids = [f"r{i}" for i in range(6)]
    for i, rid in enumerate(ids):
        record = RunRecord(run_id=rid, pipeline="typed", variant="v", seed=i, params="{}", status="ok",
                           error="", wall_s=0.1, fmu_hashes="{}", cosim_version="0", started="", finished="")
        store.write_run(StoredRun(record, None, None), encode_signals(_typed_signals(rid, 2001, 1.0 + i)))
    store.finalize(ids)
    write_json({"spec": {"name": "typed"}, "source": "", "run_ids": ids}, store.root / "pipeline.json",
               sort_keys=False)
    return store.root


COLUMN_SETS = [["p.x[0]"], ["p.x[1]", "p.x[0]"], ["c.n[0]", "c.on[0]", "p.x[0]"], ["p.x[0]", "p.x[0]"],
               ["time", "p.x[1]"]]


def test_cached_arrays_are_the_frames_numbers_in_the_frames_layout(typed_folder: Path) -> None:
    r = ResultFolder(typed_folder)
    for rid in ("r0", "r3"):
        for cols in COLUMN_SETS:
            t, v = r.signal_arrays(rid, cols)
            df = r.signals(rid, cols)
            want = df[cols].to_numpy(np.float64)
            np.testing.assert_array_equal(t, df["time"].to_numpy(np.float64))
            np.testing.assert_array_equal(v, want)  # NaN where the frame has NaN
            assert v.dtype == want.dtype == np.float64 and v.shape == want.shape
            # the same layout: reductions over it add in the same order
            assert (v.flags.c_contiguous, v.flags.f_contiguous) == (want.flags.c_contiguous,
                                                                    want.flags.f_contiguous)
            assert v.strides == want.strides
    assert np.isnan(r.signal_arrays("r0", ["p.x[0]"])[1]).sum() == 2001 // 2 - 2001 // 3
    t, v = r.signal_arrays("r0", ["c.on[0]"])
    assert not t.flags.writeable and not v.flags.writeable  # shared with later calls: read-only
    with pytest.raises(ValueError):
        t[0] = 1.0


def test_each_signals_file_is_read_once(typed_folder: Path) -> None:
    r = ResultFolder(typed_folder)
    for cols in COLUMN_SETS:
        for rid in (f"r{i}" for i in range(6)):
            r.signal_arrays(rid, cols)
            assert r.signal_names(rid) == ["p.x[0]", "p.x[1]", "c.n[0]", "c.on[0]"]
    assert r.signal_cache.reads == 6 and len(r.signal_cache) == 6
    # each stored array once: 6 runs x 2001 samples x (time, 2 float64 + int32 + bool)
    assert r.signal_cache.nbytes == 6 * 2001 * (8 + 8 + 8 + 4 + 1)


def test_the_budget_bounds_the_arrays_held(typed_folder: Path) -> None:
    from cosim.results.reader import SignalCache

    per_run = 2001 * (8 + 8 + 8 + 4 + 1)
    cache = SignalCache(typed_folder, budget=2 * per_run + 100)  # files too big to read whole
    for rid in (f"r{i}" for i in range(6)):
        held = cache.columns(rid, ["p.x[0]"])
        assert set(held) == {"time", "p.x[0]"}  # only the columns asked for
        assert cache.nbytes <= cache.budget
    assert len(cache) == 3  # 3 runs of time + one column fit in 2 whole runs
    assert cache.nbytes == 3 * 2001 * 16
    cache.columns("r5", ["p.x[1]"])  # a column added to a run held
    assert cache.reads == 7 and cache.nbytes <= cache.budget
    tiny = SignalCache(typed_folder, budget=1000)  # smaller than one run: only the last is kept
    for rid in ("r0", "r1", "r2"):
        held = tiny.columns(rid, ["p.x[1]"])
        np.testing.assert_array_equal(held["p.x[1]"], -(1.0 + int(rid[1])) * np.linspace(0.0, 1.0, 2001))
        assert len(tiny) == 1 and tiny.nbytes == 2001 * 16
    assert tiny.reads == 3
    tiny.columns("r0", ["p.x[1]"])  # dropped, so read again
    assert tiny.reads == 4
    # least recently used goes first
    lru = SignalCache(typed_folder, budget=3 * 2001 * 16)
    for rid in ("r0", "r1", "r2", "r0", "r3"):
        lru.columns(rid, ["p.x[0]"])
    lru.columns("r0", ["p.x[0]"])
    assert lru.reads == 4  # r1 was dropped for r3, r0 stayed


def test_a_rewritten_signals_file_is_read_again(typed_folder: Path) -> None:
    r = ResultFolder(typed_folder)
    assert r.signal_arrays("r1", ["p.x[1]"])[1][-1, 0] == -2.0
    p = typed_folder / "signals" / "r1.parquet"
    data = encode_signals(_typed_signals("r1", 2001, 10.0))
    p.write_bytes(data)
    os_stat = p.stat()
    import os

    os.utime(p, ns=(os_stat.st_atime_ns, os_stat.st_mtime_ns + 1_000_000))
    assert r.signal_arrays("r1", ["p.x[1]"])[1][-1, 0] == -10.0
    assert r.signal_cache.reads == 2


def test_cached_reads_fail_as_frame_reads_do(typed_folder: Path) -> None:
    from cosim.results.reader import SignalCache, SignalsUnreadable, read_signals

    r = ResultFolder(typed_folder)
    with pytest.raises(SignalsMissing, match=r"signal\(s\) p.y\[0\] not recorded in run r0; recorded: p.x\[0\]"):
        r.signal_arrays("r0", ["p.x[0]", "p.y[0]"])
    with pytest.raises(SignalsMissing, match="not recorded in run r0"):
        SignalCache(typed_folder).columns("r0", ["p.y[0]"])
    with pytest.raises(SignalsMissing, match="run nope is not a run of typed"):
        r.signal_arrays("nope", ["p.x[0]"])
    p = typed_folder / "signals" / "r2.parquet"
    p.write_bytes(p.read_bytes()[:-100])  # cut short: no footer
    with pytest.raises(Exception) as frame_read:  # the schema read for the column check fails first
        ResultFolder(typed_folder).signals("r2", ["p.x[0]"])
    with pytest.raises(Exception) as cached_read:
        ResultFolder(typed_folder).signal_arrays("r2", ["p.x[0]"])
    assert (type(cached_read.value), str(cached_read.value)) == (type(frame_read.value), str(frame_read.value))
    with pytest.raises(SignalsUnreadable) as frame_read:
        read_signals(typed_folder, "r2", ["p.x[0]"])
    with pytest.raises(SignalsUnreadable) as cached_read:
        SignalCache(typed_folder).columns("r2", ["p.x[0]"])
    assert str(cached_read.value) == str(frame_read.value)
    (typed_folder / "signals" / "r3.parquet").unlink()
    with pytest.raises(SignalsMissing, match="run r3 has no signals file"):
        ResultFolder(typed_folder).signal_arrays("r3", ["p.x[0]"])
