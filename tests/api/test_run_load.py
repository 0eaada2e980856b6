"""cosim.run and cosim.load: every keyword, round trips, errors."""

from __future__ import annotations

import gc
from pathlib import Path

import pandas as pd
import pytest

import cosim
from cosim.pipeline import load_pipeline
from cosim.pipeline.loader import load_document

from .conftest import ENSEMBLE, REPO

LQR = REPO / "pipelines" / "msd-lqr.yaml"


def test_run_then_load_round_trip(ensemble) -> None:
    loaded = cosim.load(ensemble.root)
    assert loaded.summary is None and ensemble.summary.ran == 6 and not ensemble.summary.failed
    pd.testing.assert_frame_equal(loaded.runs, ensemble.runs)
    pd.testing.assert_frame_equal(loaded.metrics, ensemble.metrics)
    pd.testing.assert_frame_equal(loaded.events, ensemble.events)
    for rid in ensemble.runs["run_id"]:
        pd.testing.assert_frame_equal(loaded.signals(rid), ensemble.signals(rid))
    # the stop time of set= reached the runs
    assert ensemble.signals(ensemble.runs["run_id"][0]).index[-1] == pytest.approx(1.0)
    # the folder above a single result loads too
    assert cosim.load(ensemble.root.parent).root == ensemble.root


def test_second_run_into_the_same_out_reuses_runs_and_force_recomputes(lqr) -> None:
    again = cosim.run(LQR, out=lqr.root.parent, set={"experiment.stop": 1.0}, executor="serial")
    assert (again.summary.ran, again.summary.skipped) == (0, 1)
    forced = cosim.run(LQR, out=lqr.root.parent, set={"experiment.stop": 1.0}, executor="serial", force=True)
    assert (forced.summary.ran, forced.summary.skipped) == (1, 0)
    pd.testing.assert_frame_equal(forced.metrics, lqr.metrics)


def test_loaded_spec_mapping_and_path_give_the_same_runs(lqr, tmp_path: Path) -> None:
    spec, _ = load_pipeline(LQR)
    data, _ = load_document(LQR)
    ids = []
    for pipeline, kw in ((spec, {"set": {"experiment.stop": 1.0}}),
                         (data, {"set": ["experiment.stop=1.0"]})):
        res = cosim.run(pipeline, out=tmp_path / str(len(ids)), executor="serial", **kw)
        ids.append(list(res.runs["run_id"]))
        pd.testing.assert_frame_equal(res.metrics, lqr.metrics)
    assert ids[0] == ids[1] == list(lqr.runs["run_id"])


def test_set_changes_a_gain(lqr, tmp_path: Path) -> None:
    soft = cosim.run(LQR, out=tmp_path, set={"experiment.stop": 1.0, "ctrl.R": [[10.0]]}, executor="serial")
    assert soft.runs["run_id"][0] != lqr.runs["run_id"][0]
    # a costlier input (R 100x larger) gives a gentler controller
    assert soft.table().loc["max_u", "base"] < 0.5 * lqr.table().loc["max_u", "base"]


def test_variants_keeps_only_the_named_ones(tmp_path: Path) -> None:
    res = cosim.run(ENSEMBLE, out=tmp_path, set={"experiment.stop": 0.3, "seeds": 1}, variants=["coarse"],
                    executor="serial")
    assert list(res.runs["variant"]) == ["coarse"]
    assert list(res.table().columns) == ["coarse"]
    with pytest.raises(cosim.ConfigError, match="unknown variant.*medium.*variants: fine, coarse"):
        cosim.run(ENSEMBLE, out=tmp_path, variants=["medium"], executor="serial")


def test_temporary_out_is_removed_with_the_results() -> None:
    res = cosim.run(LQR, set={"experiment.stop": 0.2}, executor="serial")
    root = res.root
    assert (root / "runs.parquet").is_file()
    del res
    gc.collect()
    assert not root.parent.exists()


def test_errors_are_typed(tmp_path: Path) -> None:
    with pytest.raises(cosim.ConfigError, match="ctrl.nope|nope"):
        cosim.run(LQR, out=tmp_path, set={"nope.x": 1}, executor="serial")
    with pytest.raises(cosim.ConfigError, match="unknown executor 'threads'"):
        cosim.run(LQR, out=tmp_path, executor="threads")
    with pytest.raises(cosim.ConfigError, match="workers must be at least 1"):
        cosim.run(LQR, out=tmp_path, workers=0)
    with pytest.raises(cosim.ConfigError, match="not the string"):
        cosim.run(LQR, out=tmp_path, set="experiment.stop=1")
    with pytest.raises(cosim.ConfigError, match=r"^pipeline: system\.components\.p\.zz: unknown key$"):
        cosim.run({"name": "x", "system": {"components": {"p": {"fmu": "MassSpringDamper", "zz": 1}}},
                   "experiment": {"stop": 1.0, "step": 0.1}}, out=tmp_path)
    with pytest.raises(cosim.ConfigError, match="cannot read pipeline"):
        cosim.run(tmp_path / "missing.yaml", out=tmp_path)
    assert not list(tmp_path.glob("*/runs.parquet"))  # nothing ran


def test_load_errors(tmp_path: Path, ensemble, lqr) -> None:
    with pytest.raises(cosim.ConfigError, match="not a pipeline result folder"):
        cosim.load(tmp_path)
    with pytest.raises(cosim.ConfigError, match="no such folder"):
        cosim.load(tmp_path / "nothing")
    both = tmp_path / "both"
    both.mkdir()
    for r in (ensemble, lqr):
        (both / r.root.name).symlink_to(r.root)
    with pytest.raises(cosim.ConfigError, match="holds 2 result folders"):
        cosim.load(both)
