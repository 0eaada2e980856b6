"""The block integrators converge at their order; substeps are finer steps; the Zeno guard.

The reference is the closed-form solution of a forced linear ODE, so a wrong step
(length, stage time or weights) shows up as a wrong convergence order.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.blocks import Block, Param, Port
from cosim.errors import SimulationError
from cosim.master import Experiment, simulate
from cosim.system import System

A, W, X0 = 1.5, 3.0, 0.7  # dx/dt = -A x + sin(W t), x(0) = X0


class ForcedDecay(Block):
    """dx/dt = -a x + sin(w t), y = x: a time-dependent right-hand side, no inputs."""

    kind = "test.forced_decay"
    params = (Param("a", "float", A), Param("w", "float", W), Param("x0", "float", X0))

    def setup(self) -> None:
        self.outputs = (Port("y", 1),)
        self.feedthrough = False
        self.n_continuous = 1

    def initial_state(self) -> np.ndarray:
        return np.array([self.p["x0"]])

    def output(self, t: float) -> None:
        self.y.y[0] = self.x[0]

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        return -self.p["a"] * x + math.sin(self.p["w"] * t)


def exact(t: np.ndarray) -> np.ndarray:
    """Closed form of ForcedDecay: x = (x0 - c) e^{-a t} + (a sin wt - w cos wt) / (a² + w²), c = -w / (a² + w²)."""
    d = A * A + W * W
    return (X0 + W / d) * np.exp(-A * t) + (A * np.sin(W * t) - W * np.cos(W * t)) / d


def run(step: float, integrator: str = "rk4", substeps: int = 1, stop: float = 2.0,
        record_every: int = 1):
    system = System({"p": ForcedDecay("p")}, [])
    exp = Experiment(start=0.0, stop=stop, step=step, integrator=integrator, substeps=substeps,
                     record_every=record_every)
    return simulate(system, exp)


def max_error(step: float, integrator: str) -> float:
    res = run(step, integrator)
    return float(np.max(np.abs(res.signal("p.y[0]") - exact(res.time))))


@pytest.mark.parametrize("integrator, order, steps", [
    ("euler", 1, (0.02, 0.01, 0.005)),
    ("rk4", 4, (0.1, 0.05, 0.025)),
])
def test_measured_convergence_order(integrator, order, steps):
    errors = [max_error(h, integrator) for h in steps]
    measured = [math.log2(e1 / e2) for e1, e2 in zip(errors, errors[1:])]
    # the global error of a p-th order one-step method scales as H^p
    assert all(abs(p - order) < 0.15 for p in measured), (integrator, errors, measured)
    # and the error constant e / H^p of this well-scaled problem is small
    assert errors[-1] / steps[-1] ** order < 0.5, errors


def test_rk4_error_is_small_on_a_fine_grid():
    assert max_error(1e-3, "rk4") < 1e-12


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("k", [2, 5])
def test_substeps_equal_a_finer_communication_step(integrator, k):
    H = 0.04
    coarse = run(H, integrator, substeps=k)
    fine = run(H / k, integrator, substeps=1, record_every=k)
    np.testing.assert_allclose(fine.time, coarse.time, rtol=0, atol=1e-14)
    np.testing.assert_allclose(coarse.signal("p.y[0]"), fine.signal("p.y[0]"), rtol=0, atol=1e-13)
    # and substeps are not a no-op: one step of H is measurably different
    single = run(H, integrator, substeps=1)
    assert np.max(np.abs(single.signal("p.y[0]") - coarse.signal("p.y[0]"))) > 1e-9


class Chatter(Block):
    """Continuous-time trigger that fires again ``gap`` seconds after each transmission."""

    kind = "test.chatter"
    params = (Param("gap", "float", 1e-3),)
    state_fields = ("next",)
    has_event_indicator = True

    def setup(self) -> None:
        self.outputs = (Port("y", 1),)
        self.feedthrough = False

    def start(self, t0: float) -> None:
        self.next = t0 + self.p["gap"]

    def event_indicator(self, t: float) -> float:
        return t - self.next

    def output(self, t: float) -> None:
        if t >= self.next:
            self.emit(t, "transmit")
            self.next = t + self.p["gap"]
        self.y.y[0] = self.next


def chatter(gap: float, max_events: int):
    system = System({"c": Chatter("c", gap=gap)}, [])
    return simulate(system, Experiment(start=0.0, stop=0.05, step=0.01, max_events_per_step=max_events,
                                       event_tolerance=1e-12))


def test_zeno_guard_stops_too_many_events_in_one_step():
    with pytest.raises(SimulationError, match=r"more than 5 events inside the step starting at t=0 s "
                                              r"\(Zeno behaviour\?\)"):
        chatter(gap=1e-3, max_events=5)  # 10 crossings inside the first step


def test_events_below_the_guard_are_all_located():
    res = chatter(gap=1e-3, max_events=20)
    times = res.event_times("c", "transmit")
    # every crossing located to the tolerance, each one gap after the last
    assert len(times) >= 45
    np.testing.assert_allclose(np.diff(times), 1e-3, rtol=0, atol=1e-9)
