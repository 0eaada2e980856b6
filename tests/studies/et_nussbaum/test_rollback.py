"""Snapshot/restore of the paper-000 blocks replays outputs and events exactly (master rollback)."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import block_class
from tests.blocks.harness import Harness

CASES = {
    "controller.nussbaum_dsc": {"n": 2, "k": [2.0, 20.0], "gamma": [0.5], "filter_tau": [0.05], "nussbaum": "sq_cos"},
    "trigger.relative_csch": {"mu0": 0.2, "mu1": 0.1, "n_errors": 2},
}


def _inputs(block):
    def f(t):
        return {p.name: 0.8 * np.sin(3 * t + np.arange(p.size) + i) for i, p in enumerate(block.inputs)}
    return f


@pytest.mark.parametrize("kind", sorted(CASES))
def test_snapshot_restore_round_trip(kind):
    block = block_class(kind)("b", **CASES[kind])
    h = Harness(block, h=0.01)
    u = _inputs(block)
    h.run(15, u)
    snap = h.snapshot()
    first = h.run(30, u)
    events_first = list(h.events)
    h.restore(snap)
    second = h.run(30, u)
    for name in first:
        np.testing.assert_array_equal(first[name], second[name])
        assert np.ptp(first[name]) > 0 or name in ("N",)
    assert h.events == events_first
    if kind.startswith("trigger."):
        assert block.count == sum(e[1] == "transmit" for e in h.events) > 3


def test_filter_starts_on_its_input():
    """x_{2,c}(0) = alpha_1(0): the first output sets the filter state, once."""
    block = block_class("controller.nussbaum_dsc")("c", n=2)
    h = Harness(block, h=0.01)
    out = h.step(x=[0.4, 0.0], yd=[0.0])
    assert abs(out["alpha"][0]) > 0.1
    # with x_{2,c} = alpha_1 the second error is x2 - alpha_1
    assert out["z"][1] == pytest.approx(0.0 - out["alpha"][0])
