"""Continuous-time events are located inside the step by rollback and bisection."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from cosim.master import Experiment, simulate
from cosim.system import FmuComponent, System

from .helpers import block

M, C, K = 1.0, 0.5, 2.0


def _free_response(t, x0=1.0):
    """Analytic x(t) of m x'' + c x' + k x = 0, x(0) = x0, x'(0) = 0 (underdamped)."""
    zeta_w = C / (2 * M)
    wd = np.sqrt(K / M - zeta_w**2)
    return x0 * np.exp(-zeta_w * t) * (np.cos(wd * t) + zeta_w / wd * np.sin(wd * t))


def _system(fmu, delta, rollback=True):
    comps = {
        "plant": FmuComponent("plant", fmu, {"m": M, "c": C, "k": K, "x0": 1.0, "v0": 0.0}),
        "zero": block("constant", "zero", value=[0.0]),
        "trig": block("trigger.send_on_delta", "trig", delta=delta),
    }
    return System(comps, ["zero.y -> plant.F", "plant.x -> trig.u"])


def test_send_on_delta_crossing_located_to_1e_8(msd_fmu):
    delta = 0.3
    H = 0.1  # grid snapping would be off by up to 0.1 s
    res = simulate(_system(msd_fmu, delta), Experiment(0.0, 1.5, H, ("plant.x", "trig.y")))
    times = res.event_times("trig", "transmit")
    assert times[0] == 0.0
    t1 = brentq(lambda t: _free_response(t) - (1.0 - delta), 1e-6, 1.5, xtol=1e-15)
    assert abs(times[1] - t1) < 1e-8, (times[1], t1)
    # the located instant is far from any grid point, so snapping would have missed it
    assert min(abs(times[1] - k * H) for k in range(16)) > 1e-3
    # second crossing: |x - x_held| = delta again, from the new held value
    x1 = 1.0 - delta
    t2 = brentq(lambda t: _free_response(t) - (x1 - delta), t1 + 1e-9, 1.5, xtol=1e-15)
    assert abs(times[2] - t2) < 1e-8
    assert all(e.localized for e in res.events)
    # the held output equals the value transmitted at the last event before each grid point
    held = res.signal("trig.y[0]")
    k = int(np.ceil(times[1] / H))
    assert abs(held[k] - _free_response(times[1])) < 1e-7


def test_event_location_does_not_disturb_the_plant(msd_fmu):
    delta = 0.3
    with_events = simulate(_system(msd_fmu, delta), Experiment(0.0, 1.5, 0.1, ("plant.x",)))
    analytic = _free_response(with_events.time)
    assert np.abs(with_events.signal("plant.x[0]") - analytic).max() < 1e-9


def test_never_two_transmissions_at_one_instant(msd_fmu):
    res = simulate(_system(msd_fmu, 0.05), Experiment(0.0, 5.0, 0.05, ("plant.x",)))
    times = res.event_times("trig", "transmit")
    assert len(times) > 10
    assert np.all(np.diff(times) > 0)
    # each located time satisfies the threshold equation |x(t) - x_held| = delta
    held_vals = _free_response(times)
    for a, b in zip(held_vals[:-1], times[1:]):
        assert abs(abs(_free_response(b) - a) - 0.05) < 1e-7
