"""The ``cosim fmus`` command group."""

from __future__ import annotations

import json

from click.testing import CliRunner

from cosim.cli.fmus import fmus
from cosim.errors import FmuError


def test_list_build_info_validate(msd2):
    runner = CliRunner()
    out = runner.invoke(fmus, ["list", "--json"])
    assert out.exit_code == 0 and "MassSpringDamper" in json.loads(out.output)
    out = runner.invoke(fmus, ["build", "MassSpringDamper"])
    assert out.exit_code == 0 and str(msd2) in out.output
    out = runner.invoke(fmus, ["info", "MassSpringDamper", "--json"])
    data = json.loads(out.output)
    assert data["outputs"] == {"x": "m", "v": "m/s"} and data["inputs"] == {"F": "N"}
    assert "seed" in data["parameters"] and data["can_rollback"] is True
    out = runner.invoke(fmus, ["info", "MassSpringDamper3"])
    assert out.exit_code == 0 and "3.0" in out.output
    out = runner.invoke(fmus, ["validate"])
    assert out.exit_code == 0 and "MassSpringDamper3: ok" in out.output


def test_unknown_ref_raises_fmu_error():
    out = CliRunner().invoke(fmus, ["info", "Nope"])
    assert isinstance(out.exception, FmuError) and "Nope" in str(out.exception)
