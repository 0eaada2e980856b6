"""Every shipped pipeline validates, and a shortened run of each of its variants succeeds."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from cosim.cli.main import main
from cosim.pipeline.report_spec import band_variants
from cosim.pipeline import load_pipeline, run_pipeline

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted(p for p in (ROOT / "pipelines").glob("*.yaml") if not p.name.startswith("_"))


def test_there_are_shipped_pipelines():
    names = {p.stem for p in SHIPPED}
    assert "msd-lqr" in names and len(names) >= 4


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_check_passes(path):
    res = CliRunner().invoke(main, ["check", str(path)])
    assert res.exit_code == 0, res.output


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_short_run_of_every_variant(path, tmp_path):
    spec, _ = load_pipeline(path)
    stop = spec.experiment.start + min(0.2, spec.experiment.stop - spec.experiment.start)
    sets = [f"experiment.stop={stop}", "sweep=null", "metrics=[]",
            "seeds=null" if spec.seeds is None else "seeds=1"]
    summary = run_pipeline(path, tmp_path, sets)
    runs = pd.read_parquet(tmp_path / spec.name / "runs.parquet")
    declared = {k: v.model_dump(mode="json", exclude_unset=True) for k, v in spec.variants.items()}
    bands = band_variants(declared, spec.report.scorecard)  # robustness-band runs of the scorecard
    assert len(runs) == max(1, len(spec.variants)) + len(bands)
    bad = runs[runs.status != "ok"]
    assert bad.empty, bad[["variant", "error"]].to_string()
    assert summary.exit_code == 0
