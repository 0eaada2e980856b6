"""The top-level package: public names, lazy loading, the exception tree."""

from __future__ import annotations

import subprocess
import sys

import pytest

import cosim
from cosim import errors


def test_import_cosim_loads_no_heavy_module() -> None:
    code = ("import sys, cosim; heavy = ('pandas', 'fmpy', 'matplotlib', 'pyarrow', 'numpy', 'pydantic');"
            "print(','.join(m for m in heavy if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_every_public_name_resolves() -> None:
    from cosim.api import Results, System, load, run, simulate

    expected = {"run": run, "load": load, "simulate": simulate, "System": System, "Results": Results,
                "ConfigError": errors.ConfigError, "SimulationError": errors.SimulationError,
                "CosimError": errors.CosimError, "FmuError": errors.FmuError, "FmiCallError": errors.FmiCallError}
    for name, obj in expected.items():
        assert getattr(cosim, name) is obj, name
        assert name in cosim.__all__
        assert name in dir(cosim)
    assert set(cosim.__all__) == set(expected) | {"__version__"}


def test_unknown_attribute_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        cosim.simulat  # noqa: B018


def test_exception_tree() -> None:
    assert issubclass(cosim.ConfigError, cosim.CosimError) and issubclass(cosim.ConfigError, ValueError)
    assert issubclass(cosim.SimulationError, cosim.CosimError)
    assert issubclass(cosim.FmiCallError, cosim.FmuError) and issubclass(cosim.FmuError, cosim.CosimError)
    assert (cosim.ConfigError.exit_code, cosim.SimulationError.exit_code) == (2, 1)
