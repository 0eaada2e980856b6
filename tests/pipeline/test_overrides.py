"""``--set``: parsed once into Overrides, shown in the spec, winning over variants and sweeps."""

from __future__ import annotations

from pathlib import Path

import pytest

from cosim.errors import ConfigError
from cosim.pipeline import load_pipeline, prepare
from cosim.pipeline.overrides import Override, Overrides

DATA = Path(__file__).parent / "data"


def test_parse_keeps_order_and_yaml_12_values():
    o = Overrides.parse(["experiment.stop=1e-1", "ctrl.R=[[2]]", "plant.k=1e-1", "experiment.stop=0.3"])
    assert o.items == (Override("experiment.stop", 0.1), Override("ctrl.R", [[2]]),
                       Override("plant.k", 0.1), Override("experiment.stop", 0.3))
    assert Overrides.parse(o) is o
    with pytest.raises(ConfigError, match="path=value"):
        Overrides.parse(["no-equals-sign"])


def test_override_is_in_the_spec_and_wins_over_variant_and_sweep():
    sets = ["system.components.plant.parameters.c=0.9", "experiment.stop=0.3"]
    spec, _ = load_pipeline(DATA / "sweep.yaml", Overrides.parse(sets))
    assert spec.experiment.stop == 0.3
    assert spec.system.components["plant"].parameters["c"] == 0.9
    _, runs = prepare(DATA / "sweep.yaml", sets)
    assert len(runs) == 12
    assert all(r.system["components"]["plant"]["parameters"]["c"] == 0.9 for r in runs)
    assert all(r.experiment.stop == 0.3 for r in runs)
    # the variants differ only in R, the sweep only in k: overriding either collapses them
    k = "{'system.components.plant.parameters.k': %s}"
    for key, twins in (("ctrl.R=[[5.0]]", f"soft{k % 1.0} and hard{k % 1.0}"),
                       ("plant.k=7.0", f"soft{k % 1.0} and soft{k % 2.0}")):
        with pytest.raises(ConfigError, match="resolve to the same configuration") as info:
            prepare(DATA / "sweep.yaml", [key])
        assert twins in str(info.value)


def test_unknown_path_names_the_override():
    with pytest.raises(ConfigError) as info:
        prepare(DATA / "sweep.yaml", ["nothing.here=1"])
    assert info.value.key == "--set nothing.here"
