"""Fixtures of the API tests: real pipelines run through cosim.run, shortened with set=."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
ENSEMBLE = REPO / "tests" / "report" / "msd-ensemble.yaml"


@pytest.fixture(scope="session")
def lqr(tmp_path_factory: pytest.TempPathFactory):
    """msd-lqr.yaml, 1 s, in this process."""
    import cosim

    return cosim.run(REPO / "pipelines" / "msd-lqr.yaml", out=tmp_path_factory.mktemp("lqr"),
                     set={"experiment.stop": 1.0}, executor="serial")


@pytest.fixture(scope="session")
def ensemble(tmp_path_factory: pytest.TempPathFactory):
    """msd-ensemble.yaml (2 variants x 3 seeds), 1 s, on two worker processes."""
    import cosim

    return cosim.run(ENSEMBLE, out=tmp_path_factory.mktemp("ensemble"), set=["experiment.stop=1.0"], workers=2)
