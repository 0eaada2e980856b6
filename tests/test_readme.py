"""The README's examples work as written."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from ruamel.yaml import YAML

from cosim.master import Experiment, simulate
from cosim.pipeline.model import PipelineSpec
from cosim.system import System

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, re.S)


def test_block_example_runs_and_matches_its_equation():
    namespace: dict = {}
    exec(compile(_blocks("python")[0], "README.md", "exec"), namespace)  # the documented block
    leaky_cls = namespace["Leaky"]
    from cosim.blocks import block_class

    assert block_class("example.leaky") is leaky_cls
    comps = {"u": block_class("constant")("u", value=[1.0]), "leak": leaky_cls("leak", a=2.0)}
    res = simulate(System(comps, ["u.y -> leak.u"]), Experiment(0.0, 2.0, 0.01, ("leak.y",)))
    exact = 0.5 * (1.0 - np.exp(-2.0 * res.time))  # dx/dt = -2 x + 1, x(0) = 0
    assert np.abs(res.signal("leak.y[0]") - exact).max() < 1e-8


def test_annotated_pipeline_validates():
    doc = YAML(typ="safe").load(_blocks("yaml")[0])
    spec = PipelineSpec.model_validate(doc)
    assert spec.name == "msd-lqr" and set(spec.variants) == {"cheap_control", "short"}
