"""FMI 3.0 twin through the master; stochastic plant determinism with event location."""

from __future__ import annotations

import numpy as np

from cosim.master import Experiment, simulate
from cosim.system import FmuComponent, System

from .helpers import block, msd_state_feedback


def test_fmi3_twin_matches_fmi2_in_closed_loop(msd_fmu, msd3_fmu):
    exp = Experiment(0.0, 3.0, 0.01, ("plant.x", "plant.v", "ctrl.y"))
    a = simulate(msd_state_feedback(msd_fmu, (3.0, 1.5)), exp)
    b = simulate(msd_state_feedback(msd3_fmu, (3.0, 1.5)), exp)
    assert np.abs(a.values - b.values).max() < 1e-12
    assert np.ptp(a.signal("plant.x[0]")) > 0.5


def _noisy(fmu, seed, delta=None):
    comps = {"plant": FmuComponent("plant", fmu, {"sigma": 0.5, "seed": seed, "x0": 0.0})}
    conns = ["zero.y -> plant.F"]
    comps["zero"] = block("constant", "zero", value=[0.0])
    if delta is not None:
        comps["trig"] = block("trigger.send_on_delta", "trig", delta=delta)
        conns.append("plant.x -> trig.u")
    return System(comps, conns)


def test_same_seed_same_path_bitwise_and_seeds_differ(msd_fmu):
    exp = Experiment(0.0, 2.0, 0.01, ("plant.x", "plant.v"))
    a = simulate(_noisy(msd_fmu, 7), exp)
    b = simulate(_noisy(msd_fmu, 7), exp)
    c = simulate(_noisy(msd_fmu, 8), exp)
    assert np.array_equal(a.values, b.values)
    assert not np.allclose(a.values, c.values)


def test_rollback_replays_identical_increments(msd_fmu):
    # event location rolls the stochastic plant back many times; the committed
    # path is reproducible bitwise and stays close to the path without events
    exp = Experiment(0.0, 2.0, 0.01, ("plant.x",))
    a = simulate(_noisy(msd_fmu, 3, delta=0.02), exp)
    b = simulate(_noisy(msd_fmu, 3, delta=0.02), exp)
    plain = simulate(_noisy(msd_fmu, 3), exp)
    assert len(a.event_times("trig")) > 5
    assert np.array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.event_times(), b.event_times())
    # split substeps use a Brownian bridge: the path differs from the unsplit one only
    # by the Euler-Maruyama discretisation of split substeps (tiny, not zero)
    assert np.abs(a.signal("plant.x[0]") - plain.signal("plant.x[0]")).max() < 1e-3
