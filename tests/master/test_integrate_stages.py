"""The one-run integrator (preallocated stages, ``derivatives_into``) equals :func:`integrate` bitwise.

:class:`~cosim.master.integrate.ContinuousStates` advances the stacked state on buffers
allocated once, with per-block ``derivatives_into`` / ``derivatives_held_into`` calls; the
reference is the allocating :func:`~cosim.master.integrate.integrate` on the same
right-hand side. Every scheme, several substeps, a block overriding ``derivatives_into``
and a step that changes (as event location makes it) must give the same bits.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import Block, Port
from cosim.master.integrate import ContinuousStates, integrate


class Oscillator(Block):
    """dx/dt = [x2, -x1 sin(t) - 0.3 x2^3]: nonlinear, time-varying; default derivatives_into."""

    kind = "test.oscillator"

    def setup(self) -> None:
        self.outputs = (Port("y", 2),)
        self.n_continuous = 2

    def initial_state(self) -> np.ndarray:
        return np.array([0.7, -0.2])

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        return np.array([x[1], -x[0] * np.sin(t) - 0.3 * x[1] ** 3])


class Decay(Block):
    """dx/dt = -a x + t (3 states) with its own derivatives_into and a held variant."""

    kind = "test.decay"

    def setup(self) -> None:
        self.outputs = (Port("y", 3),)
        self.n_continuous = 3
        self.a = np.array([1.3, 0.2, 7.1])
        self.held_calls = 0

    def initial_state(self) -> np.ndarray:
        return np.array([1.0, -2.0, 0.5])

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        return -self.a * x + t

    def derivatives_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        np.multiply(-self.a, x, out=out)
        out += t

    def derivatives_held_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        self.held_calls += 1
        self.derivatives_into(t, x, out)


def _states(scheme: str, substeps: int) -> tuple[ContinuousStates, list[Block]]:
    blocks = [Oscillator("osc"), Decay("dec")]
    cont = ContinuousStates(blocks, scheme, substeps)
    cont.initialize()
    return cont, blocks


@pytest.mark.parametrize("scheme", ["rk4", "euler"])
@pytest.mark.parametrize("substeps", [1, 3])
def test_stage_buffers_equal_integrate_bitwise(scheme, substeps):
    cont, blocks = _states(scheme, substeps)
    reference = cont.x.copy()
    ref_cont, _ = _states(scheme, substeps)
    steps = [1e-3] * 50 + [3.7e-4, 1e-3 - 3.7e-4] + [2e-3] * 20  # a step cut in two, then longer
    t = 0.0
    for h in steps:
        cont.advance(t, h)
        integrate(reference, lambda ti, x: ref_cont.rhs(ti, x), t, h, substeps, scheme)
        assert cont.x.tobytes() == reference.tobytes(), f"t={t}"
        t += h
    # the block views follow the stacked state, and the held variant was used for rk4's later stages
    assert blocks[0].x.tobytes() == cont.x[:2].tobytes()
    assert blocks[1].held_calls == (3 * substeps * len(steps) if scheme == "rk4" else 0)
