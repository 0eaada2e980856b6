"""Results: tables against hand aggregation, signal selection, figures, scorecard, display."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

import cosim
from cosim.pipeline.loader import load_document

from .conftest import REPO


def test_table_equals_metrics_aggregated_by_hand(ensemble) -> None:
    m = ensemble.metrics
    assert len(m) == 6 * 6 and set(m["variant"]) == {"fine", "coarse"}
    by_hand = m.groupby(["metric", "variant"])["value"].mean().unstack("variant")
    table = ensemble.table()
    assert list(table.columns) == ["fine", "coarse"]  # pipeline order, not alphabetical
    assert list(table.index) == ["settling_time", "rms_error", "effort", "max_u", "trigger_count", "iet_min"]
    pd.testing.assert_frame_equal(table, by_hand.loc[table.index, table.columns], check_names=False, atol=1e-12)

    worst = ensemble.table(metric=["max_u", "effort"], stat="max")
    assert list(worst.index) == ["max_u", "effort"]
    hand = m.groupby(["metric", "variant"])["value"].max().unstack("variant")
    np.testing.assert_allclose(worst.to_numpy(), hand.loc[["max_u", "effort"], ["fine", "coarse"]].to_numpy())

    seeds = ensemble.runs.set_index("run_id")["seed"]
    per_seed = m.assign(seed=m["run_id"].map(seeds)).query("metric == 'rms_error'")
    table = ensemble.table(metric="rms_error", by=["variant", "seed"], stat="median")
    assert table.columns.names == ["variant", "seed"] and table.shape == (1, 6)
    for (variant, seed), value in table.loc["rms_error"].items():
        sel = per_seed[(per_seed["variant"] == variant) & (per_seed["seed"] == seed)]["value"]
        assert value == pytest.approx(float(sel.iloc[0]), abs=0)
    with pytest.raises(cosim.ConfigError, match="unknown stat 'average'"):
        ensemble.table(stat="average")
    with pytest.raises(cosim.ConfigError, match="not a group key"):
        ensemble.table(by="colour")


def test_signals_selection_by_run_variant_and_seed(ensemble) -> None:
    runs = ensemble.runs
    fine = ensemble.signals(variant="fine")
    assert isinstance(fine, dict) and list(fine) == list(runs.loc[runs["variant"] == "fine", "run_id"])
    one = ensemble.signals(variant="coarse", seed=2)
    rid = runs.loc[(runs["variant"] == "coarse") & (runs["seed"] == 2), "run_id"].item()
    stored = pd.read_parquet(ensemble.root / "signals" / f"{rid}.parquet")
    assert one.index.name == "time" and "run_id" not in one.columns
    np.testing.assert_array_equal(one.index.to_numpy(), stored["time"].to_numpy())
    np.testing.assert_array_equal(one["plant.x[0]"].to_numpy(), stored["plant.x[0]"].to_numpy())
    pd.testing.assert_frame_equal(ensemble.signals(run_id=rid), one)
    by_seed = ensemble.signals(seed=0)
    assert sorted(runs.set_index("run_id").loc[list(by_seed), "variant"]) == ["coarse", "fine"]
    assert len(ensemble.signals()) == 6
    # the seeds differ (noise): the selection is not the same run twice
    assert not np.allclose(fine[list(fine)[0]]["plant.v[0]"], fine[list(fine)[1]]["plant.v[0]"])
    with pytest.raises(cosim.ConfigError, match="not both"):
        ensemble.signals(run_id=rid, variant="fine")
    with pytest.raises(cosim.ConfigError, match="unknown variant 'medium'"):
        ensemble.signals(variant="medium")
    with pytest.raises(cosim.ConfigError, match="no run with signals matches variant=fine, seed=7"):
        ensemble.signals(variant="fine", seed=7)
    with pytest.raises(cosim.ConfigError, match="is not a run of msd-ensemble"):
        ensemble.signals(run_id="0123456789abcdef")


def test_figure_kinds_draw_what_the_report_draws(ensemble) -> None:
    fig = ensemble.figure("response", signals=["plant.x"], reference="ref.y")
    assert isinstance(fig, Figure) and len(fig.axes) == 1
    ax = fig.axes[0]
    assert ax.get_ylabel() == "plant.x[0] [m]" and ax.get_xlabel() == "time [s]"
    lines = {ln.get_label(): ln for ln in ax.lines}
    assert {"fine mean of 3", "coarse mean of 3", "reference ref.y[0]"} <= set(lines)
    runs = ensemble.signals(variant="fine")
    mean = np.mean([df["plant.x[0]"].to_numpy() for df in runs.values()], axis=0)
    np.testing.assert_allclose(lines["fine mean of 3"].get_ydata(), mean, rtol=0, atol=1e-12)

    signals = ensemble.figure("signals", runs="first")
    assert len(signals.axes) == len(ensemble.signals(variant="fine", seed=0).columns) == 6
    hist = ensemble.figure("histogram", metric="rms_error", bins=5, variants=["coarse"])
    assert hist.axes[0].get_legend_handles_labels()[1] == ["coarse (n=3)"]
    assert sum(p.get_height() for p in hist.axes[0].patches) == 3
    with pytest.raises(cosim.ConfigError, match="figure.kind"):
        ensemble.figure("pie")
    with pytest.raises(cosim.ConfigError, match="figure.colour: unknown key"):
        ensemble.figure("signals", colour="red")
    with pytest.raises(cosim.ConfigError, match="unknown variant"):
        ensemble.figure("signals", variants=["medium"])


def test_scorecard_rows(tmp_path: Path, lqr) -> None:
    data, _ = load_document(REPO / "pipelines" / "msd-lqr.yaml")
    data["report"] = {"scorecard": [
        {"name": "input stays below 100 N", "paper": 100, "measured": "max(max_u)", "test": "< paper"},
        {"name": "tiny tracking error", "measured": "mean(rms_error)", "test": "< 0.01"},
        {"name": "shown only", "measured": "mean(effort)"}]}
    res = cosim.run(data, out=tmp_path, set={"experiment.stop": 1.0}, executor="serial")
    card = res.scorecard()
    assert list(card["holds"]) == ["yes", "no", "info"]
    assert list(card["claim"]) == ["measured", "measured", "info"]
    values = lqr.metrics.set_index("metric")["value"]
    np.testing.assert_allclose(card["value"].astype(float), values[["max_u", "rms_error", "effort"]], rtol=1e-12)
    assert lqr.scorecard().empty and list(lqr.scorecard().columns) == list(card.columns)


def test_rich_display(ensemble) -> None:
    md = ensemble._repr_markdown_()
    assert md.startswith("### Results: `msd-ensemble`")
    assert "6 ok, 0 failed" in md and "| metric | unit | fine (n=3) | coarse (n=3) |" in md
    html = ensemble._repr_html_()
    assert "msd-ensemble" in html and "6 run(s), 6 ok, 0 failed" in html and "<table" in html
    assert f"{ensemble.table().loc['effort', 'coarse']:.6f}" in html
    assert "msd-ensemble: 6 run(s)" in repr(ensemble)
