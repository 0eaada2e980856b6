"""Blocks that run before their sources still see this step's inputs."""

from __future__ import annotations

import numpy as np

from cosim.blocks import Block, Param, Port
from cosim.master import Experiment, simulate
from cosim.system import System

from .helpers import block


class Accumulate(Block):
    """Discrete sum s_{k+1} = s_k + u_k (no feedthrough: y = s_k)."""

    kind = "test.accumulate"
    params = (Param("size", "int", 2),)
    state_fields = ("s",)

    def setup(self) -> None:
        n = self.p["size"]
        self.inputs = (Port("u", n),)
        self.outputs = (Port("y", n),)
        self.feedthrough = False

    def start(self, t0: float) -> None:
        self.s = np.zeros(self.p["size"])

    def output(self, t: float) -> None:
        self.y.y[:] = self.s

    def update(self, t: float) -> None:
        self.s = self.s + self.u.u


def test_update_sees_inputs_of_the_same_step_with_gathered_inputs():
    # acc.u is gathered from two separate sources (no alias), and acc comes first in the
    # output order (no feedthrough): update() must still use the current step's values
    comps = {"a": block("sine", "a", amplitude=[1.0], omega=1.0),
             "b": block("step", "b", initial=[0.0], final=[2.0], time=0.5),
             "acc": Accumulate("acc")}
    system = System(comps, ["a.y -> acc.u[0]", "b.y -> acc.u[1]"])
    assert system.order[0] == "acc"
    H = 0.1
    res = simulate(system, Experiment(0.0, 2.0, H, ("acc.y",)))
    t = res.time
    expect0 = np.concatenate([[0.0], np.cumsum(np.sin(t[:-1]))])
    expect1 = np.concatenate([[0.0], np.cumsum(np.where(t[:-1] >= 0.5, 2.0, 0.0))])
    np.testing.assert_allclose(res.signal("acc.y[0]"), expect0, atol=1e-12)
    np.testing.assert_allclose(res.signal("acc.y[1]"), expect1, atol=1e-12)
