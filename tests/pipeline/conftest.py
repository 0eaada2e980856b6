"""Fixtures of the pipeline tests: real FMUs, real worker processes, the real CLI."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from .helpers import REPO


@pytest.fixture(scope="session")
def crasher_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The test-only Crasher plant (``fmus/Crasher`` here) built into an FMU.

    ``cosim.fmi.build`` builds from one source tree (``COSIM_FMUS``) holding
    ``common/`` and the plant folders, so the fixture assembles one from links.
    """
    from cosim.fmi.build import build_fmu

    tree = tmp_path_factory.mktemp("fmus")
    (tree / "common").symlink_to(REPO / "fmus" / "common")
    (tree / "Crasher").symlink_to(Path(__file__).parent / "fmus" / "Crasher")
    old = os.environ.get("COSIM_FMUS")
    os.environ["COSIM_FMUS"] = str(tree)
    try:
        return build_fmu("Crasher")
    finally:
        if old is None:
            del os.environ["COSIM_FMUS"]
        else:
            os.environ["COSIM_FMUS"] = old
