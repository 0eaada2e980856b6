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
