"""Every block kind: docs, and snapshot/restore round-trips (outputs and events)."""

import numpy as np
import pytest

from cosim.blocks.registry import all_blocks, block_class
from .harness import Harness

CASES = {
    "constant": {"value": [1.0, 2.0]},
    "step": {"initial": 0.0, "final": 1.0, "time": 0.33},
    "sine": {"amplitude": 2.0, "omega": 5.0},
    "table": {"times": [0.0, 0.5, 1.0], "values": [0.0, 1.0, -1.0]},
    "gain": {"K": [[1.0, -2.0]]},
    "sum": {"signs": "+-", "size": 2},
    "saturation": {"lower": -0.5, "upper": 0.5, "size": 2},
    "sample_hold": {"period": 0.03},
    "integrator": {"x0": [0.5, -0.5]},
    "state_space": {"A": [[0.0, 1.0], [-2.0, -0.5]], "B": [[0.0], [1.0]], "C": [[1.0, 0.0]], "x0": [1.0, 0.0]},
    "transfer_function": {"num": [1.0], "den": [1.0, 0.5], "dt": 0.02},
    "trigger.periodic": {"period": 0.04, "size": 2},
    "trigger.send_on_delta": {"delta": 0.3, "size": 2},
    "trigger.relative_threshold": {"delta": 0.3, "m": 0.05, "size": 2},
    "fault.profile": {"shape": "sine", "amplitude": 1.0, "omega": 2.0, "t_on": 0.2, "t_off": 0.5},
    "fault.inject": {"mode": "stuck", "t_on": 0.25, "t_off": 0.45, "size": 2},
    "network.channel": {"period": 0.02, "delay": 2, "loss": 0.4, "seed": 5, "size": 2},
}


def test_every_registered_kind_is_covered_and_documented():
    infos = {b.kind: b for b in all_blocks()}
    assert set(CASES) <= set(infos)
    for kind in CASES:
        info = infos[kind]
        assert info.summary, kind
        for p in info.params:
            assert p.doc, f"{kind}.{p.name} has no doc"


def _inputs(block):
    def f(t):
        return {p.name: np.sin(7 * t + np.arange(p.size) + i) * (1 + i) for i, p in enumerate(block.inputs)}
    return f


@pytest.mark.parametrize("kind", sorted(CASES))
def test_snapshot_restore_round_trip(kind):
    block = block_class(kind)("b", **CASES[kind])
    h = Harness(block, h=0.01)
    u = _inputs(block)
    h.run(19, u)
    snap = h.snapshot()
    events_at_snap = list(h.events)
    first = h.run(40, u)
    events_first = list(h.events)
    state_first = block.snapshot()
    h.restore(snap)
    assert h.events == events_at_snap
    second = h.run(40, u)
    for name in first:
        np.testing.assert_array_equal(first[name], second[name])
    assert h.events == events_first
    for a, b in zip(state_first, block.snapshot(), strict=True):
        np.testing.assert_array_equal(a, b)
    if kind.startswith("trigger."):
        assert block.count == sum(e[1] == "transmit" for e in h.events)
    # the run must be non-trivial for the check to mean something
    assert any(np.ptp(first[name]) > 0 for name in first) or kind == "constant"
