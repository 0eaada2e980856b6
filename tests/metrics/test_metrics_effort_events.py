"""Control effort, constraint violations and trigger metrics against hand-computed values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.metrics import (
    ConstraintViolations,
    MetricInputError,
    communication_saving,
    constraint_violations,
    control_effort,
    effort_energy,
    effort_max,
    effort_variation,
    inter_event_times,
    periodic_transmission_count,
    trigger_count,
)


def test_total_variation_of_a_staircase():
    t = np.arange(6.0)
    u = np.array([0.0, 1.0, 1.0, 3.0, 2.0, 2.0])
    assert effort_variation(t, u) == pytest.approx(4.0)
    assert effort_variation(t, -u) == pytest.approx(4.0)
    # Channels add up.
    assert effort_variation(t, np.column_stack([u, 2 * u])) == pytest.approx(12.0)


def test_effort_energy_and_max():
    t = np.array([0.0, 0.5, 3.0])
    assert effort_energy(t, np.full(3, -2.0)) == pytest.approx(12.0)
    tf = np.linspace(0.0, 1.0, 1001)
    # ∫ t² dt = 1/3; trapezoid error ~ dt²/6.
    assert effort_energy(tf, tf) == pytest.approx(1 / 3, abs=1e-6)
    uu = np.column_stack([np.ones(3), np.full(3, 2.0)])
    assert effort_energy(t, uu) == pytest.approx(5 * 3.0)
    assert effort_max(t, [[1.0, -4.0], [2.0, 0.0], [0.0, 3.0]]) == 4.0


def test_control_effort_bundles_the_three_figures():
    t = np.linspace(0.0, 2.0, 201)
    u = np.sin(3 * t)
    eff = control_effort(t, u)
    assert eff.energy == effort_energy(t, u)
    assert eff.max_abs == effort_max(t, u)
    assert eff.total_variation == effort_variation(t, u)
    # sin(3t) on [0, 2] rises 0 -> 1, falls to -1, rises to sin 6: 1 + 2 + (1 + sin 6).
    expected_tv = 1 + 2 + (math.sin(6) + 1)
    assert eff.total_variation == pytest.approx(expected_tv, abs=1e-3)


def test_constraint_violations_count_and_margin():
    res = constraint_violations([0.5, -1.2, 0.9, 1.0], 1.0)
    assert isinstance(res, ConstraintViolations)
    # -1.2 exceeds and 1.0 sits on the bound.
    assert res.count == 2
    assert res.worst_margin == pytest.approx(-0.2)
    ok = constraint_violations([0.5, -0.7, 0.1], 1.0)
    assert ok == (0, pytest.approx(0.3))


def test_constraint_violations_per_channel_bound():
    x = np.array([[0.5, 5.0], [1.5, 1.0], [0.2, 11.0], [2.0, 12.0]])
    res = constraint_violations(x, [1.0, 10.0])
    assert res.count == 3
    assert res.worst_margin == pytest.approx(-2.0)
    with pytest.raises(MetricInputError, match="does not fit"):
        constraint_violations(x, [1.0, 2.0, 3.0])
    with pytest.raises(MetricInputError, match="> 0"):
        constraint_violations(x, 0.0)


def test_inter_event_times_and_count():
    times = [1.0, 0.0, 0.1, 0.4]
    assert trigger_count(times) == 4
    iet = inter_event_times(times)
    assert iet.min == pytest.approx(0.1)
    assert iet.mean == pytest.approx(1 / 3)
    assert iet.max == pytest.approx(0.6)
    assert all(math.isnan(v) for v in inter_event_times([2.0]))
    assert trigger_count([]) == 0


def test_communication_saving_against_periodic():
    assert communication_saving(10, 10.0, 0.1) == pytest.approx(0.9)
    assert communication_saving(0, 5.0, 0.5) == 1.0
    assert communication_saving(200, 10.0, 0.1) == pytest.approx(-1.0)
    assert periodic_transmission_count(10.0, 0.1) == 100
    # 0.3 / 0.1 is 2.9999999999999996 in floating point.
    assert periodic_transmission_count(0.3, 0.1) == 3
    assert periodic_transmission_count(0.35, 0.1) == 3
    with pytest.raises(MetricInputError, match="period"):
        communication_saving(3, 1.0, 0.0)
    with pytest.raises(MetricInputError, match="horizon > 0"):
        communication_saving(3, 0.0, 0.1)
