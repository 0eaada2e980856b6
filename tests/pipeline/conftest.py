"""Fixtures of the pipeline tests: real FMUs, real worker processes, the real CLI."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from .helpers import REPO


def build_test_fmu(tmp_path_factory: pytest.TempPathFactory, model: str) -> Path:
    """A test-only plant (``fmus/<model>`` here) built into an FMU.

    ``cosim.fmi.build`` builds from one source tree (``COSIM_FMUS``) holding
    ``common/`` and the plant folders, so the fixture assembles one from links.
    """
    from cosim.fmi.build import build_fmu

    tree = tmp_path_factory.mktemp("fmus")
    (tree / "common").symlink_to(REPO / "fmus" / "common")
    (tree / model).symlink_to(Path(__file__).parent / "fmus" / model)
    old = os.environ.get("COSIM_FMUS")
    os.environ["COSIM_FMUS"] = str(tree)
    try:
        return build_fmu(model)
    finally:
        if old is None:
            del os.environ["COSIM_FMUS"]
        else:
            os.environ["COSIM_FMUS"] = old


@pytest.fixture(scope="session")
def crasher_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The Crasher plant: SIGSEGV (mode 0) or SIGABRT (mode 1) once t >= crash_at."""
    return build_test_fmu(tmp_path_factory, "Crasher")


@pytest.fixture(scope="session")
def hanger_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The Hanger plant: doStep spins forever once t >= t_hang; x is NaN from nan_at on."""
    return build_test_fmu(tmp_path_factory, "Hanger")
