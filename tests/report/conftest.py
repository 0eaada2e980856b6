"""Fixtures of the report tests: real result folders made by running real pipelines."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

HERE = Path(__file__).parent
REPO = HERE.parents[1]


@pytest.fixture(scope="session")
def ensemble_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Results of ``msd-ensemble.yaml`` (2 variants x 3 seeds), run from a copy of the YAML
    that is deleted afterwards: everything downstream must work from the Parquet files."""
    from cosim.pipeline import run_pipeline

    work = tmp_path_factory.mktemp("ensemble")
    yaml = work / "msd-ensemble.yaml"
    shutil.copy(HERE / "msd-ensemble.yaml", yaml)
    summary = run_pipeline(yaml, work / "results")
    assert summary.exit_code == 0, summary.summary()
    yaml.unlink()
    return summary.out_dir


@pytest.fixture(scope="session")
def ensemble_report(ensemble_dir: Path):
    from cosim.report import render_report

    return render_report(ensemble_dir)


@pytest.fixture(scope="session")
def single_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Results of the shipped ``msd-lqr.yaml`` (one run, no report section), shortened to 2 s."""
    from cosim.pipeline import run_pipeline

    out = tmp_path_factory.mktemp("single")
    summary = run_pipeline(REPO / "pipelines" / "msd-lqr.yaml", out, ["experiment.stop=2.0"])
    assert summary.exit_code == 0, summary.summary()
    return summary.out_dir
