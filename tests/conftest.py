"""Shared test set-up: a headless matplotlib and the FMUs built from our C sources."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def msd_fmu():
    """Path of the MassSpringDamper FMU (FMI 2.0), built from fmus/ on first use."""
    from cosim.fmi import resolve_fmu

    return resolve_fmu("MassSpringDamper")


@pytest.fixture(scope="session")
def msd3_fmu():
    """Path of the FMI 3.0 twin of MassSpringDamper."""
    from cosim.fmi import resolve_fmu

    return resolve_fmu("MassSpringDamper3")
