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
    "reference.ode": {"d0": [0.0, 0.1]},
    "controller.state_feedback": {"A": [[0.0, 1.0], [-2.0, -0.5]], "B": [[0.0], [1.0]], "Q": [[10.0, 0.0], [0.0, 1.0]], "R": [[0.1]]},
    "trigger.beets": {"period": 0.02, "size": 2, "weight": 0.05},
    "trigger.relative_csch": {},
    "controller.adp_critic": {},
    "controller.discounted_lqr": {},
    "controller.fault_compensation": {},
    "observer.nn_fault": {"xhat0": [0.0, 0.0]},
    "controller.nussbaum_dsc": {},
    "controller.predefined_time_nn": {},
    "controller.finite_time_nn": {},
    "controller.computed_torque_pd": {},
}

# Inputs are scaled down where large ones leave a controller's valid region (constraint barriers).
INPUT_SCALE = {"controller.predefined_time_nn": 0.05, "controller.finite_time_nn": 0.05,
               "controller.nussbaum_dsc": 0.1}


def test_every_registered_kind_is_covered_and_documented():
    infos = {b.kind: b for b in all_blocks()}
    assert set(infos) == set(CASES), (f"registered but not covered: {sorted(set(infos) - set(CASES))}; "
                                      f"covered but not registered: {sorted(set(CASES) - set(infos))}")
    for kind in CASES:
        info = infos[kind]
        assert info.summary, kind
        for p in info.params:
            assert p.doc, f"{kind}.{p.name} has no doc"


def _inputs(block, scale=1.0):
    def f(t):
        return {p.name: scale * np.sin(7 * t + np.arange(p.size) + i) * (1 + i) for i, p in enumerate(block.inputs)}
    return f


def _state(block, harness):
    """Everything that evolves: the block's snapshot and its continuous state."""
    return block.snapshot(), harness.x.copy()


def _differs(a, b) -> bool:
    flat_a = [np.asarray(v, dtype=object) for v in a[0]] + [a[1]]
    flat_b = [np.asarray(v, dtype=object) for v in b[0]] + [b[1]]
    return any(x.shape != y.shape or not np.array_equal(x, y) for x, y in zip(flat_a, flat_b))


@pytest.mark.parametrize("kind", sorted(CASES))
def test_snapshot_restore_round_trip(kind):
    block = block_class(kind)("b", **CASES[kind])
    h = Harness(block, h=0.01, ode="rk4")
    u = _inputs(block, INPUT_SCALE.get(kind, 1.0))
    h.run(19, u)
    snap = h.snapshot()
    state_at_snap = _state(block, h)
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
    for name in first:
        assert np.all(np.isfinite(first[name])), f"{kind}.{name} became non-finite: the case is not valid"


@pytest.mark.parametrize("kind", sorted(CASES))
def test_restore_replays_a_fresh_run(kind):
    """A run restored to step 19 continues exactly like a fresh run that never rolled back.

    Unlike the round trip above, this fails when ``state_fields`` (or a custom snapshot)
    leaves out a piece of state that changes between step 19 and step 59: the restored
    block would then continue from the later value.
    """
    scale = INPUT_SCALE.get(kind, 1.0)
    fresh = block_class(kind)("b", **CASES[kind])
    hf = Harness(fresh, h=0.01, ode="rk4")
    uf = _inputs(fresh, scale)
    hf.run(19, uf)
    reference = hf.run(40, uf)

    block = block_class(kind)("b", **CASES[kind])
    h = Harness(block, h=0.01, ode="rk4")
    u = _inputs(block, scale)
    h.run(19, u)
    snap = h.snapshot()
    count_at_snap = getattr(block, "count", None)
    h.run(40, u)
    if kind.startswith("trigger."):  # the case must transmit again after the snapshot
        assert block.count > count_at_snap, f"{kind}: no transmission after the snapshot"
    h.restore(snap)
    replay = h.run(40, u)
    for name in reference:
        np.testing.assert_array_equal(reference[name], replay[name], err_msg=f"{kind}.{name}")
    # and every piece of the block's own state agrees, not only what reaches the outputs
    ref_state, replay_state = _attributes(fresh), _attributes(block)
    assert ref_state.keys() == replay_state.keys()
    for name, value in ref_state.items():
        np.testing.assert_array_equal(value, replay_state[name], err_msg=f"{kind}: attribute {name}")


def _attributes(block) -> dict:
    """The block's numeric instance attributes (arrays, numbers, flags), by name."""
    out = {}
    for name, value in vars(block).items():
        if name in {"u", "y", "p", "_emit", "name"}:
            continue
        if isinstance(value, (np.ndarray, int, float, bool, np.number, np.bool_)):
            out[name] = np.array(value, copy=True)
        elif isinstance(value, (list, tuple)) and all(isinstance(v, (int, float, np.number, np.ndarray)) for v in value):
            out[name] = [np.array(v, copy=True) for v in value]
    return out
