"""trigger.relative_csch: located event times against the threshold equation, no double sends.

A known continuous signal varpi(t) = A sin(w t) and errors z(t) = [b sin t, c] drive the
trigger inside the real master (continuous-time event location by bisection); the
reference event times are found independently by a dense scan plus brentq.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from cosim.blocks import block_class
from cosim.master.algorithm import Master
from cosim.master.experiment import Experiment
from cosim.system import System

A, W, B, C = 3.0, 2.0, 0.5, 0.2
MU0, MU1, SHIFT, Z0 = 0.2, 0.5, 1.0, 1.0
TOL = 1e-9


def varpi(t: float) -> float:
    return A * math.sin(W * t)


def threshold(t: float, held: float) -> float:
    z0 = ((B * math.sin(t)) ** 2 + C**2) / Z0
    return MU0 * abs(held) + MU1 / math.sinh(SHIFT + z0)


def simulate(stop: float = 6.0, step: float = 0.05):
    comps = {
        "src": block_class("sine")("src", amplitude=[A], omega=W),
        "err": block_class("sine")("err", amplitude=[B, 0.0], offset=[0.0, C], omega=1.0),
        "trig": block_class("trigger.relative_csch")("trig", mu0=MU0, mu1=MU1, shift=SHIFT, z0=Z0, n_errors=2),
    }
    system = System(comps, ["src.y -> trig.u", "err.y -> trig.z"])
    exp = Experiment(start=0.0, stop=stop, step=step, record=("trig.y", "src.y"), event_tolerance=TOL)
    return Master(system, exp).run()


def test_located_events_satisfy_the_threshold_equation():
    res = simulate()
    ev = [e for e in res.events if e.component == "trig" and e.kind == "transmit"]
    times = np.array([e.time for e in ev])
    assert times[0] == 0.0 and all(e.localized for e in ev)
    assert len(times) > 15
    for k in range(1, len(times)):
        held = varpi(times[k - 1])
        gap = lambda t: abs(varpi(t) - held) - threshold(t, held)
        # at the located time the condition has just become true (to the bisection width)
        assert gap(times[k]) >= -1e-12
        assert gap(times[k] - 2 * TOL) < 0.0
        # and it is the first crossing after t_{k-1}: an independent scan finds the same time
        grid = np.arange(times[k - 1] + 1e-7, times[k] + 1e-3, 1e-3)
        vals = np.array([gap(t) for t in grid])
        first = int(np.argmax(vals >= 0))
        t_ref = brentq(gap, grid[first - 1], grid[first], xtol=1e-13)
        assert times[k] == pytest.approx(t_ref, abs=2 * TOL)
        # the transmitted value is varpi at the located instant
        assert ev[k].value == pytest.approx(abs(varpi(times[k])), abs=1e-12)


def test_never_twice_in_one_instant_and_zeno_bound():
    res = simulate()
    times = np.array([e.time for e in res.events if e.component == "trig"])
    gaps = np.diff(times)
    assert np.all(gaps > 0.0)
    # |e| must grow from 0 to at least mu1 csch(shift + max Z0) at a rate <= A w
    bound = MU1 / math.sinh(SHIFT + (B**2 + C**2) / Z0) / (A * W)
    assert gaps.min() >= bound * (1 - 1e-6)


def test_threshold_shrinks_with_the_errors():
    trig = block_class("trigger.relative_csch")("trig", mu0=MU0, mu1=MU1, shift=SHIFT, z0=Z0, n_errors=2)
    z = np.zeros(2)
    trig.bind({"u": np.zeros(1), "z": z}, {"y": np.zeros(1)})
    trig.start(0.0)
    values = []
    for mag in (0.0, 0.5, 1.0, 2.0):
        z[:] = [mag, 0.0]
        values.append(trig.threshold())
    assert values[0] == pytest.approx(MU1 / math.sinh(SHIFT))
    assert all(a > b for a, b in zip(values, values[1:]))
