"""Every shipped pipeline: a few seeds of each variant agree in ensemble and --no-ensemble mode."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.pipeline import load_pipeline, run_pipeline
from cosim.pipeline.ensemble import EnsembleOptions
from cosim.pipeline.executors import SerialExecutor

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p for p in (ROOT / "pipelines").glob("*.yaml") if not p.name.startswith("_"))


def _run(path: Path, out: Path, sets: list[str], enabled: bool) -> Path:
    run_pipeline(path, out, sets, executor=SerialExecutor(EnsembleOptions(enabled=enabled)))
    return out


def _frame(folder: Path, name: str) -> pd.DataFrame:
    p = folder / name
    if p.is_dir():
        return pd.read_parquet(p)
    return pd.read_parquet(p) if p.exists() else pd.DataFrame()


def _sorted(df: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    keys = [k for k in keys if k in df.columns]
    return df.sort_values(keys, kind="stable").reset_index(drop=True) if keys else df


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_ensemble_equals_one_run_at_a_time(path, tmp_path):
    spec, _ = load_pipeline(path)
    stop = spec.experiment.start + min(0.3, spec.experiment.stop - spec.experiment.start)
    # metrics with windows past the short horizon would fail every run: compared on signals
    # and events (metrics are functions of these); a failing metric per member is tested apart
    sets = [f"experiment.stop={stop}", "sweep=null", "metrics=[]",
            "seeds=null" if spec.seeds is None else "seeds=3"]
    one = _run(path, tmp_path / "one", sets, False) / spec.name
    ens = _run(path, tmp_path / "ens", sets, True) / spec.name
    runs_one = _sorted(pd.read_parquet(one / "runs.parquet"), ["run_id"])
    runs_ens = _sorted(pd.read_parquet(ens / "runs.parquet"), ["run_id"])
    assert list(runs_one.run_id) == list(runs_ens.run_id)
    assert list(runs_one.status) == list(runs_ens.status)
    assert list(runs_one.error) == list(runs_ens.error)
    assert (runs_one.status == "ok").any()
    s1 = _sorted(_frame(one, "signals"), ["run_id", "time"])
    s2 = _sorted(_frame(ens, "signals"), ["run_id", "time"])
    assert list(s1.columns) == list(s2.columns) and len(s1) == len(s2) > 0
    for c in s1.columns:
        if c == "run_id":
            assert list(s1[c]) == list(s2[c])
        else:
            np.testing.assert_allclose(s2[c].to_numpy(float), s1[c].to_numpy(float), rtol=1e-12, atol=1e-300,
                                       err_msg=c)
    e1 = _sorted(_frame(one, "events.parquet"), ["run_id", "time", "component", "kind"])
    e2 = _sorted(_frame(ens, "events.parquet"), ["run_id", "time", "component", "kind"])
    assert len(e1) == len(e2)
    if len(e1):
        assert list(e1.run_id) == list(e2.run_id) and list(e1.kind) == list(e2.kind)
        np.testing.assert_allclose(e2.time.to_numpy(), e1.time.to_numpy(), rtol=0, atol=1e-12)
    m1 = _sorted(_frame(one, "metrics.parquet"), ["run_id", "metric"])
    m2 = _sorted(_frame(ens, "metrics.parquet"), ["run_id", "metric"])
    assert len(m1) == len(m2)
    if len(m1):
        assert list(m1.metric) == list(m2.metric)
        np.testing.assert_allclose(m2.value.to_numpy(float), m1.value.to_numpy(float), rtol=1e-12, atol=1e-300)
