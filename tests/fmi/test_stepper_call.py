"""The stepper's entry points called through csrc/stepper_call.c (plans of addresses)."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.errors import FmiCallError
from cosim.fmi import FmuSlave
from cosim.fmi.stepper import EnsembleStepper, FmuStepper, _caller


T0 = 0.125  # s


def _slave(path, x0: float) -> tuple[FmuSlave, np.ndarray, np.ndarray]:
    s = FmuSlave(path, "plant", {"x0": x0})
    u, y = np.zeros(len(s.input_names)), np.zeros(len(s.output_names))
    s.bind(u, y)
    s.setup(T0)
    return s, u, y


def test_grid_advance_and_members_take_the_same_steps_bitwise(msd2):
    """advance_grid(k), advance(t0 + k H, H) and the ensemble's advance: one C routine,
    three plans; the FMUs see the same calls and give the same bits."""
    t0, H = T0, 1e-3
    (a, ua, ya), (b, ub, yb) = _slave(msd2, 1.0), _slave(msd2, 1.0)
    members = [_slave(msd2, 1.0 - 0.25 * m) for m in range(3)]
    grid, free = FmuStepper([a]), FmuStepper([b])
    grid.start_grid(t0, H)
    ens = EnsembleStepper([[s] for s, _, _ in members])
    ref = [_slave(msd2, 1.0 - 0.25 * m) for m in range(3)]
    alone = [FmuStepper([s]) for s, _, _ in ref]
    for k in range(200):
        ua[0] = ub[0] = -0.7 * ya[0]
        for (_, u, y), (_, ur, yr) in zip(members, ref):
            u[0] = ur[0] = -0.7 * y[0] + 0.1
        grid.advance_grid(k)
        free.advance(t0 + k * H, H)
        assert ens.advance(t0 + k * H, H) == []
        for st in alone:
            st.advance(t0 + k * H, H)
        assert ya.tobytes() == yb.tobytes()
        assert all(y.tobytes() == yr.tobytes() for (_, _, y), (_, _, yr) in zip(members, ref))
    assert a.time == pytest.approx(t0 + 200 * H) and ya[0] != 1.0
    assert members[0][2].tobytes() != members[2][2].tobytes()


def test_a_failing_call_is_reported_through_the_plan(msd2):
    s, _, _ = _slave(msd2, 1.0)
    st = FmuStepper([s])
    st.advance(T0, 0.01)
    with pytest.raises(FmiCallError, match="fmi2DoStep"):
        st.advance(0.5, 0.01)  # the FMU is at t = T0 + 0.01 s


@pytest.mark.parametrize("call,args,error", [
    ("members", (b"short", 0.0, 1.0), ValueError),
    ("system", (bytearray(32), 0.0, 1.0), ValueError),   # a plan is bytes, nothing else
    ("grid", (bytes(48),), TypeError),
    ("system", (bytes(32), "t", 1.0), TypeError),
])
def test_a_call_without_its_plan_is_refused(call, args, error):
    with pytest.raises(error):
        getattr(_caller(), call)(*args)
