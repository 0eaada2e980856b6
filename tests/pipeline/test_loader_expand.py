"""Pipeline files: extends, variants, sweeps, seeds and stable run ids."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from cosim.errors import ConfigError
from cosim.pipeline import load_pipeline, prepare
from cosim.pipeline.runs import component_seed, sweep_points

SHARED = """\
system:
  components:
    plant:
      fmu: MassSpringDamper
      parameters: {sigma: 0.1}
    ctrl:
      block: gain
      parameters: {K: [[-3.0, -1.5]]}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> plant.F
experiment:
  stop: 0.5
  step: 0.01
"""

PIPE = """\
name: expand
extends: shared/base.yaml
variants:
  soft: {set: {ctrl.K: [[-1.0, -0.5]]}}
  stiff: {set: {plant.k: 5.0}}
sweep:
  grid: {plant.c: [0.2, 0.4]}
seeds: 3
"""


@pytest.fixture()
def pipeline(tmp_path: Path) -> Path:
    (tmp_path / "shared").mkdir()
    (tmp_path / "shared" / "base.yaml").write_text(SHARED)
    p = tmp_path / "expand.yaml"
    p.write_text(PIPE)
    return p


def test_extends_merges_the_shared_system(pipeline):
    spec, _ = load_pipeline(pipeline)
    assert set(spec.system.components) == {"plant", "ctrl"}
    assert spec.experiment.stop == 0.5


def test_variants_times_points_times_seeds(pipeline):
    spec, runs = prepare(pipeline)
    assert len(runs) == 2 * 2 * 3
    by = {(r.variant, r.point["plant.c"], r.seed): r for r in runs}
    soft = by[("soft", 0.4, 2)]
    assert soft.system["components"]["ctrl"]["parameters"]["K"] == [[-1.0, -0.5]]
    assert soft.system["components"]["plant"]["parameters"]["c"] == 0.4
    # the plant has a `seed` parameter, so it receives the derived run seed
    assert soft.system["components"]["plant"]["parameters"]["seed"] == component_seed(2, "plant")
    stiff = by[("stiff", 0.2, 0)]
    assert stiff.system["components"]["plant"]["parameters"]["k"] == 5.0
    assert "seed" not in stiff.system["components"]["ctrl"]["parameters"]


def test_run_ids_stable_and_sensitive(pipeline):
    _, a = prepare(pipeline)
    _, b = prepare(pipeline)
    assert [r.run_id for r in a] == [r.run_id for r in b]
    assert len({r.run_id for r in a}) == len(a)
    _, c = prepare(pipeline, ["plant.m=2.0"])
    assert not {r.run_id for r in a} & {r.run_id for r in c}


def test_component_seeds_are_decorrelated():
    assert component_seed(1, "plant") != component_seed(1, "channel")
    assert component_seed(1, "plant") != component_seed(2, "plant")


def test_sweep_modes():
    from cosim.pipeline.model import SweepSpec

    pts = sweep_points(SweepSpec.model_validate({"grid": {"a": [1, 2]}, "zip": {"b": [3, 4], "c": [5, 6]}}))
    assert pts == [{"a": 1, "b": 3, "c": 5}, {"a": 1, "b": 4, "c": 6},
                   {"a": 2, "b": 3, "c": 5}, {"a": 2, "b": 4, "c": 6}]
    spec = SweepSpec.model_validate({"random": {"samples": 50, "seed": 4,
                                                "parameters": {"x": {"uniform": [-1, 1]}}}})
    xs = [p["x"] for p in sweep_points(spec)]
    assert xs == [p["x"] for p in sweep_points(spec)]  # its own seed: reproducible
    assert min(xs) >= -1 and max(xs) <= 1 and len(set(xs)) == 50
    with pytest.raises(Exception):
        SweepSpec.model_validate({"zip": {"b": [3, 4], "c": [5]}})


def test_variant_structural_overrides(tmp_path, pipeline):
    p = tmp_path / "v.yaml"
    p.write_text(textwrap.dedent("""\
        name: structural
        extends: shared/base.yaml
        variants:
          saturated:
            components:
              sat: {block: saturation, parameters: {lower: -1.0, upper: 1.0}}
            remove_connections: ["ctrl.y -> plant.F"]
            add_connections: ["ctrl.y -> sat.u", "sat.y -> plant.F"]
          broken:
            remove_connections: ["ctrl.y -> nowhere.u"]
        """))
    with pytest.raises(ConfigError, match="removes connection 'ctrl.y -> nowhere.u'"):
        prepare(p)
    text = p.read_text().replace('  broken:\n    remove_connections: ["ctrl.y -> nowhere.u"]\n', "")
    assert "broken" not in text
    p.write_text(text)
    _, runs = prepare(p)
    sat = runs[0].system
    assert "sat" in sat["components"] and "sat.y -> plant.F" in sat["connections"]
    assert "ctrl.y -> plant.F" not in sat["connections"]


def test_extending_file_drops_an_inherited_variant_with_null(tmp_path, pipeline):
    child = tmp_path / "child.yaml"
    child.write_text("name: child\nextends: expand.yaml\nvariants:\n  stiff: null\nsweep: null\nseeds: null\n")
    spec, runs = prepare(child)
    assert sorted(spec.variants) == ["soft"]
    assert len(runs) == 1 and runs[0].variant == "soft"


def test_vector_metric_signal(tmp_path, pipeline):
    text = pipeline.read_text() + ('metrics:\n  - {name: err_norm, kind: rms, signal: ["plant.x[0]", "plant.v[0]"]}\n')
    pipeline.write_text(text)
    spec, _ = load_pipeline(pipeline)
    assert spec.metrics[0].signal == ["plant.x[0]", "plant.v[0]"]


def test_leftover_temporaries_are_removed(tmp_path):
    from cosim.results import ResultStore

    store = ResultStore(tmp_path / "p")
    (store.root / "signals").mkdir(parents=True)
    stale = store.root / "signals" / ".abc.parquet.1234.tmp"
    stale.write_bytes(b"partial")
    keep = store.root / "signals" / "abc.parquet"
    keep.write_bytes(b"complete")
    assert store.remove_temporaries() == 1
    assert not stale.exists() and keep.exists()


def test_renamed_variant_reuses_stored_runs_under_its_new_name(tmp_path, pipeline):
    import pandas as pd

    from cosim.pipeline import run_pipeline

    sets = ["experiment.stop=0.05", "sweep=null", "seeds=null"]
    run_pipeline(pipeline, tmp_path / "out", sets)
    pipeline.write_text(pipeline.read_text().replace("  soft:", "  gentle:"))
    summary = run_pipeline(pipeline, tmp_path / "out", sets)
    assert summary.skipped == 2 and summary.ran == 0
    root = tmp_path / "out" / "expand"
    runs = pd.read_parquet(root / "runs.parquet")
    assert sorted(runs["variant"]) == ["gentle", "stiff"]


def test_metric_added_later_is_computed_from_stored_signals(tmp_path, pipeline):
    import pandas as pd

    from cosim.pipeline import run_pipeline

    sets = ["experiment.stop=0.2", "sweep=null", "seeds=null"]
    run_pipeline(pipeline, tmp_path / "out", sets)
    root = tmp_path / "out" / "expand"
    assert pd.read_parquet(root / "metrics.parquet").empty
    pipeline.write_text(pipeline.read_text() + 'metrics:\n  - {name: peak_x, kind: max_abs, signal: "plant.x[0]"}\n')
    summary = run_pipeline(pipeline, tmp_path / "out", sets)
    assert summary.ran == 0 and summary.skipped == 2  # nothing simulated again
    metrics = pd.read_parquet(root / "metrics.parquet")
    assert sorted(metrics["variant"]) == ["soft", "stiff"]
    for _, row in metrics.iterrows():
        sig = pd.read_parquet(root / "signals" / f"{row.run_id}.parquet")
        assert row.value == sig["plant.x[0]"].abs().max()
    # a metric that cannot be computed fails the stored run, and the pipeline says so
    pipeline.write_text(pipeline.read_text() + '  - {name: late, kind: rms, signal: "plant.x[0]", options: {t_from: 5.0}}\n')
    summary = run_pipeline(pipeline, tmp_path / "out", sets)
    assert summary.exit_code == 3 and len(summary.failed) == 2
    assert set(pd.read_parquet(root / "runs.parquet")["status"]) == {"failed"}
