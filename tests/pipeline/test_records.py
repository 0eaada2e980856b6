"""Run records between the layers: typed, stored in run.json, older run.json still read."""

from __future__ import annotations

import json

import pandas as pd

from cosim.pipeline import prepare, run_pipeline
from cosim.pipeline.execute import execute_run, metric_specs
from cosim.results import RUN_COLUMNS, ResultStore, RunRecord, StoredRun

from .helpers import DATA

SETS = ["experiment.stop=0.02", "seeds=1"]


def test_outcome_has_one_shape_and_round_trips_through_run_json(tmp_path):
    spec, runs = prepare(DATA / "sweep.yaml", SETS)
    outcome = execute_run(runs[0], metric_specs(spec.metrics))
    assert isinstance(outcome.record, RunRecord) and outcome.record.ok
    assert isinstance(outcome.signals, bytes)
    assert outcome.run.metrics["metric"] == ["rms_error", "effort", "max_u"]
    assert outcome.run.events is None  # no trigger in this system
    store = ResultStore(tmp_path)
    store.write_run(outcome.run, outcome.signals)
    back = ResultStore(tmp_path).run_done(runs[0].run_id)
    assert back == outcome.run
    assert len(store.signals(runs[0].run_id)) == 21  # 0 .. 0.02 s at 1 ms
    assert list(back.record.row()) == RUN_COLUMNS


def test_format_1_run_json_is_still_read(tmp_path):
    first = run_pipeline(DATA / "sweep.yaml", tmp_path, SETS)
    assert first.ran == 6 and not first.failed
    root = first.out_dir
    before = pd.read_parquet(root / "runs.parquet")
    metrics_before = pd.read_parquet(root / "metrics.parquet")
    for p in (root / ".runs").glob("*/run.json"):  # rewrite as the previous writer did
        doc = json.loads(p.read_text())
        old = {**doc["record"], "_events": doc["events"], "_metrics": doc["metrics"]}
        old.pop("traceback")
        p.write_text(json.dumps(old))
    again = run_pipeline(DATA / "sweep.yaml", tmp_path, SETS)
    assert (again.ran, again.skipped, again.failed) == (0, 6, [])
    pd.testing.assert_frame_equal(pd.read_parquet(root / "runs.parquet"), before)
    pd.testing.assert_frame_equal(pd.read_parquet(root / "metrics.parquet"), metrics_before)


def test_failed_record_keeps_first_line_only():
    rec = RunRecord("r", "p", "v", None, "{}", "ok", "", 1.0, "{}", "0", "s", "f")
    bad = rec.failed("first line\nsecond line")
    assert (bad.status, bad.error, bad.ok, rec.ok) == ("failed", "first line", False, True)
    assert StoredRun.from_json(json.loads(json.dumps(StoredRun(bad).to_json()))) == StoredRun(bad)
