"""Ensemble aggregation against numpy, and mean ± std formatting."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from cosim.errors import ConfigError
from cosim.metrics import STAT_COLUMNS, aggregate, format_mean_std


@pytest.fixture
def tables() -> tuple[pd.DataFrame, pd.DataFrame]:
    rng = np.random.default_rng(7)
    runs = pd.DataFrame({
        "run_id": [f"r{i}" for i in range(20)],
        "variant": ["beets"] * 12 + ["periodic"] * 8,
        "seed": list(range(12)) + list(range(8)),
        "params": [json.dumps({"ctrl.lh": 0.01 * (i % 2 + 1), "plant": {"mass": i % 3}})
                   for i in range(20)],
        "status": "ok",
    })
    rows = []
    for rid in runs["run_id"]:
        rows.append({"run_id": rid, "metric": "rms", "value": rng.normal(1.0, 0.1)})
        rows.append({"run_id": rid, "metric": "settle", "value": rng.uniform(2, 4)})
    metrics = pd.DataFrame(rows)
    # Two runs never settled.
    metrics.loc[(metrics["metric"] == "settle") & metrics["run_id"].isin(["r0", "r5"]), "value"] = np.nan
    return metrics, runs


def test_aggregate_matches_numpy(tables):
    metrics, runs = tables
    out = aggregate(metrics, runs)
    assert list(out.columns) == ["variant", "metric", *STAT_COLUMNS]
    assert len(out) == 4
    merged = metrics.merge(runs[["run_id", "variant"]], on="run_id")
    for row in out.itertuples(index=False):
        vals = merged.loc[(merged["variant"] == row.variant) & (merged["metric"] == row.metric), "value"]
        v = vals.to_numpy()
        finite = v[~np.isnan(v)]
        assert row.count == finite.size
        assert row.n_nan == v.size - finite.size
        assert row.mean == pytest.approx(np.mean(finite), rel=1e-12)
        assert row.std == pytest.approx(np.std(finite, ddof=1), rel=1e-12)
        assert row.median == pytest.approx(np.median(finite), rel=1e-12)
        for name, q in [("q05", 0.05), ("q25", 0.25), ("q75", 0.75), ("q95", 0.95)]:
            assert getattr(row, name) == pytest.approx(np.quantile(finite, q), rel=1e-12)
        assert row.min == finite.min() and row.max == finite.max()
    settle = out[(out["variant"] == "beets") & (out["metric"] == "settle")].iloc[0]
    assert settle["count"] == 10 and settle["n_nan"] == 2


def test_aggregate_by_nothing_by_seed_and_by_param(tables):
    metrics, runs = tables
    total = aggregate(metrics, runs, by=())
    assert list(total.columns) == ["metric", *STAT_COLUMNS]
    assert total.set_index("metric").loc["rms", "count"] == 20
    per_seed = aggregate(metrics, runs, by=("seed",))
    one = per_seed[(per_seed["seed"] == 10) & (per_seed["metric"] == "rms")].iloc[0]
    assert one["count"] == 1 and math.isnan(one["std"])
    by_lh = aggregate(metrics, runs, by=("ctrl.lh",))
    assert set(by_lh["ctrl.lh"]) == {0.01, 0.02}
    assert by_lh[by_lh["metric"] == "rms"]["count"].tolist() == [10, 10]
    by_mass = aggregate(metrics, runs, by=("variant", "plant.mass"))
    assert len(by_mass) == 2 * 3 * 2


def test_aggregate_uses_grouping_columns_already_in_metrics(tables):
    metrics, runs = tables
    with_variant = metrics.merge(runs[["run_id", "variant"]], on="run_id")
    a = aggregate(with_variant, None)
    b = aggregate(metrics, runs)
    pd.testing.assert_frame_equal(a, b)


def test_aggregate_all_nan_group():
    metrics = pd.DataFrame({"run_id": ["a", "b"], "metric": "settle", "value": [np.nan, np.nan]})
    runs = pd.DataFrame({"run_id": ["a", "b"], "variant": ["v", "v"]})
    row = aggregate(metrics, runs).iloc[0]
    assert row["count"] == 0 and row["n_nan"] == 2 and math.isnan(row["mean"])


def test_aggregate_errors(tables):
    metrics, runs = tables
    with pytest.raises(ConfigError, match="'nope'.*neither a column.*columns: run_id, variant"):
        aggregate(metrics, runs, by=("nope",))
    with pytest.raises(ConfigError, match="not in the runs table, e.g. 'r0'"):
        aggregate(metrics, runs[runs["run_id"] != "r0"])
    with pytest.raises(ConfigError, match="no runs table"):
        aggregate(metrics, None)
    with pytest.raises(ConfigError, match="lacks column.*value"):
        aggregate(metrics.drop(columns="value"), runs)


@pytest.mark.parametrize(("mean", "std", "n", "expected"), [
    (1.2345, 0.0412, 10, "1.23 ± 0.04"),
    (1.2345, 0.0412, 1, "1.234"),
    (1.2345, float("nan"), 5, "1.234"),
    (0.123, 0.096, 4, "0.1 ± 0.1"),
    (12345.0, 321.0, 3, "12300 ± 300"),
    (-0.001, 0.02, 3, "0.00 ± 0.02"),
    (2.7, 1.4, 3, "3 ± 1"),
    (float("nan"), 0.1, 3, "nan"),
])
def test_format_mean_std(mean, std, n, expected):
    assert format_mean_std(mean, std, n) == expected


def test_format_mean_std_more_digits():
    assert format_mean_std(1.2345, 0.0412, 10, std_digits=2) == "1.234 ± 0.041"
