"""Variants x sweep x seeds expansion at pipeline level: the runs, their ids, their results."""

from __future__ import annotations

import json

import pandas as pd

from cosim.pipeline import prepare, run_pipeline

from .helpers import DATA


def test_expansion_is_variants_times_points_times_seeds():
    _spec, runs = prepare(DATA / "sweep.yaml")
    assert len(runs) == 2 * 3 * 2
    combos = {(r.variant, r.point["system.components.plant.parameters.k"], r.seed) for r in runs}
    assert combos == {(v, k, s) for v in ("soft", "hard") for k in (1.0, 2.0, 3.0) for s in (0, 1)}
    for r in runs:
        plant = r.system["components"]["plant"]["parameters"]
        assert plant["k"] == r.point["system.components.plant.parameters.k"]
        R = r.system["components"]["ctrl"]["parameters"]["R"]
        assert R == ([[1.0]] if r.variant == "soft" else [[0.01]])
    assert len({r.run_id for r in runs}) == len(runs)
    # the seed reaches the plant's seed parameter, different per seed
    seeds = {r.seed: r.system["components"]["plant"]["parameters"]["seed"] for r in runs}
    assert seeds[0] != seeds[1]


def test_ids_are_stable_and_follow_the_configuration():
    _s, a = prepare(DATA / "sweep.yaml")
    _s, b = prepare(DATA / "sweep.yaml")
    assert [r.run_id for r in a] == [r.run_id for r in b]
    _s, c = prepare(DATA / "sweep.yaml", ["system.components.plant.parameters.c=0.6"])
    assert not {r.run_id for r in a} & {r.run_id for r in c}
    # a change that touches only the stop time changes every id too
    _s, d = prepare(DATA / "sweep.yaml", ["experiment.stop=0.3"])
    assert not {r.run_id for r in a} & {r.run_id for r in d}


def test_stored_tables_hold_every_run_once(tmp_path):
    summary = run_pipeline(DATA / "sweep.yaml", tmp_path, ["experiment.stop=0.05"])
    assert (summary.ran, summary.skipped, summary.failed) == (12, 0, [])
    _s, runs = prepare(DATA / "sweep.yaml", ["experiment.stop=0.05"])
    root = tmp_path / "sweep"
    table = pd.read_parquet(root / "runs.parquet")
    assert sorted(table["run_id"]) == sorted(r.run_id for r in runs)
    assert set(table["status"]) == {"ok"}
    by_id = {r.run_id: r for r in runs}
    for row in table.itertuples():
        params = json.loads(row.params)
        assert params["seed"] == by_id[row.run_id].seed == row.seed
        assert row.variant == by_id[row.run_id].variant
        assert json.loads(row.fmu_hashes)["plant"]
    metrics = pd.read_parquet(root / "metrics.parquet")
    assert len(metrics) == 12 * 3
    assert metrics.groupby("run_id").size().eq(3).all()
    signals = pd.read_parquet(root / "signals")  # the dataset as a whole
    assert set(signals["run_id"]) == set(table["run_id"])
    assert signals.groupby("run_id").size().eq(51).all()  # 0 .. 0.05 s at 1 ms
    # the noise seed matters: two seeds of the same point differ
    one = signals[signals.run_id == runs[0].run_id]["plant.x[0]"].to_numpy()
    two = signals[signals.run_id == runs[1].run_id]["plant.x[0]"].to_numpy()
    assert runs[0].point == runs[1].point and runs[0].seed != runs[1].seed
    assert abs(one - two).max() > 1e-6
    # a rerun finds everything stored and recomputes nothing
    again = run_pipeline(DATA / "sweep.yaml", tmp_path, ["experiment.stop=0.05"])
    assert (again.ran, again.skipped) == (0, 12)
