"""Tracking metrics against hand-computed values and python-control's step_info."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from cosim.metrics import (
    MetricInputError,
    iae,
    itae,
    max_abs_error,
    overshoot,
    rise_time,
    rms,
    settling_time,
    steady_state_error,
)

DT = 1e-3
T = np.arange(0.0, 20.0 + DT / 2, DT)


def test_settling_time_of_exponential_is_ln50_for_2_percent():
    ts = settling_time(T, np.exp(-T))
    assert math.log(50) <= ts <= math.log(50) + DT + 1e-12


def test_settling_time_band_and_reference_scale():
    # Band 5 % of scale 1: exp(-t) < 0.05 from ln 20 on.
    assert settling_time(T, np.exp(-T), band=0.05) == pytest.approx(math.log(20), abs=DT)
    # Scale 2 doubles the band width: exp(-t) < 0.04 from ln 25 on.
    ts = settling_time(T, np.exp(-T), reference_scale=2.0)
    assert ts == pytest.approx(math.log(25), abs=DT)
    assert ts < settling_time(T, np.exp(-T)) - 0.5


def test_settling_time_is_measured_from_series_start():
    ts0 = settling_time(T, np.exp(-T))
    assert settling_time(T + 5.0, np.exp(-T)) == pytest.approx(ts0, abs=1e-9)


def test_settling_time_nan_when_never_settled_and_zero_when_always_inside():
    assert math.isnan(settling_time(T, np.sin(T)))
    assert settling_time(T, np.zeros_like(T)) == 0.0
    # Inside a 2 % band of a scale 100 from the start.
    assert settling_time(T, np.exp(-T), reference_scale=100.0) == 0.0


def test_settling_time_uses_the_norm_of_a_vector_error():
    e = np.column_stack([0.6 * np.exp(-T), 0.8 * np.exp(-T)])
    assert settling_time(T, e) == pytest.approx(settling_time(T, np.exp(-T)), abs=1e-12)
    # Each channel alone would settle earlier than their norm.
    assert settling_time(T, e[:, 0], reference_scale=1.0) < settling_time(T, e)


def test_settling_time_on_a_nonuniform_grid_returns_a_sample_time():
    rng = np.random.default_rng(1)
    t = np.sort(np.concatenate([[0.0, 20.0], rng.uniform(0, 20, 5000)]))
    ts = settling_time(t, np.exp(-t))
    assert ts in set(t)
    gap = np.max(np.diff(t))
    assert math.log(50) <= ts <= math.log(50) + gap


def test_rms_of_sine_over_full_periods():
    t = np.linspace(0.0, 4 * math.pi, 2001)
    assert rms(t, np.sin(t)) == pytest.approx(1 / math.sqrt(2), abs=1e-9)
    assert rms(t, 3 * np.sin(t)) == pytest.approx(3 / math.sqrt(2), abs=1e-9)
    # Two channels in quadrature: |e| = 1 at every sample.
    assert rms(t, np.column_stack([np.sin(t), np.cos(t)])) == pytest.approx(1.0, abs=1e-12)


def test_rms_on_a_nonuniform_grid_uses_the_time_column():
    rng = np.random.default_rng(2)
    t = np.sort(np.concatenate([[0.0, 2 * math.pi], rng.uniform(0, 2 * math.pi, 20000)]))
    # Half the samples crowded where sin² is small would bias a plain mean of samples.
    assert rms(t, np.sin(t)) == pytest.approx(1 / math.sqrt(2), abs=1e-4)
    t2 = np.concatenate([np.linspace(0, 0.1, 10000), np.linspace(0.1001, 2 * math.pi, 2000)])
    assert rms(t2, np.sin(t2)) == pytest.approx(1 / math.sqrt(2), abs=1e-4)
    assert abs(np.sqrt(np.mean(np.sin(t2) ** 2)) - 1 / math.sqrt(2)) > 0.1


def test_iae_and_itae_of_exponential():
    assert iae(T, np.exp(-T)) == pytest.approx(1 - math.exp(-20), abs=1e-6)
    assert iae(T, -np.exp(-T)) == pytest.approx(1 - math.exp(-20), abs=1e-6)
    # ∫ t e^-t dt on [0, 20] = 1 - 21 e^-20.
    assert itae(T, np.exp(-T)) == pytest.approx(1 - 21 * math.exp(-20), abs=1e-6)
    # Time is weighted from the series start.
    assert itae(T + 3.0, np.exp(-T)) == pytest.approx(itae(T, np.exp(-T)), abs=1e-9)
    # ∫ t·2 dt on [0, 3] = 9 (exact for the trapezoid rule).
    t = np.array([0.0, 0.5, 2.0, 3.0])
    assert itae(t, np.full(4, -2.0)) == pytest.approx(9.0, abs=1e-12)


def test_max_abs_error():
    t = np.arange(4.0)
    assert max_abs_error(t, [1.0, -3.0, 2.0, 0.0]) == 3.0
    assert max_abs_error(t, [[3.0, 4.0], [0.0, 1.0], [1.0, 1.0], [0, 0]]) == 5.0


def test_steady_state_error_on_linear_error_is_tail_mean():
    t = np.linspace(0.0, 10.0, 101)
    # Tail [8, 10] of e = t: mean 9, exact for the trapezoid rule.
    assert steady_state_error(t, t, window=0.2) == pytest.approx(9.0, abs=1e-12)
    assert steady_state_error(t, t, window=2.0, window_unit="s") == pytest.approx(9.0, abs=1e-12)
    assert steady_state_error(t, -t, window=0.2) == pytest.approx(-9.0, abs=1e-12)
    e = 0.5 + np.exp(-t)
    assert steady_state_error(t, e) == pytest.approx(0.5, abs=1e-3)


def test_steady_state_error_rejects_bad_windows():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(MetricInputError, match="fraction"):
        steady_state_error(t, t, window=1.5)
    with pytest.raises(MetricInputError, match="window_unit"):
        steady_state_error(t, t, window=0.5, window_unit="ms")  # type: ignore[arg-type]


def test_rise_time_of_first_order_response():
    y = 1 - np.exp(-T)
    # 10 % at ln(10/9), 90 % at ln 10.
    assert rise_time(T, y, final=1.0) == pytest.approx(math.log(9), abs=2 * DT)
    assert rise_time(T, y, final=1.0, lo=0.0, hi=0.5) == pytest.approx(math.log(2), abs=DT)
    # Downward step from 3 to 1: the same shape.
    assert rise_time(T, 3 - 2 * y, final=1.0) == pytest.approx(math.log(9), abs=2 * DT)
    assert math.isnan(rise_time(T, 0.5 * y, final=1.0))
    assert math.isnan(rise_time(T, np.ones_like(T)))


def test_overshoot_percent_of_the_step():
    t = np.arange(5.0)
    y = np.array([0.0, 0.5, 1.2, 1.1, 1.0])
    assert overshoot(t, y, final=1.0) == pytest.approx(20.0)
    assert overshoot(t, -y, final=-1.0) == pytest.approx(20.0)
    assert overshoot(t, y, final=1.0, initial=0.5) == pytest.approx(40.0)
    assert overshoot(t, np.minimum(y, 1.0), final=1.0) == 0.0
    assert math.isnan(overshoot(t, np.zeros(5), final=0.0))


@pytest.mark.parametrize("gain", [1.0, -2.5])
@pytest.mark.parametrize(("zeta", "threshold", "limits"), [
    (0.3, 0.02, (0.1, 0.9)),
    (0.5, 0.05, (0.05, 0.95)),
    (1.2, 0.01, (0.2, 0.8)),
])
def test_step_metrics_reproduce_control_step_info(gain, zeta, threshold, limits):
    wn = 2.0
    sys = control.tf([gain * wn**2], [1, 2 * zeta * wn, wn**2])
    t = np.linspace(0.0, 30.0, 6001)
    resp = control.step_response(sys, T=t)
    y = np.squeeze(resp.outputs)
    info = control.step_info(sys, T=t, SettlingTimeThreshold=threshold, RiseTimeLimits=limits)
    yf = float(control.dcgain(sys))
    ts = settling_time(t, y - yf, band=threshold, reference_scale=abs(yf - y[0]))
    assert ts == pytest.approx(info["SettlingTime"], abs=1e-12)
    tr = rise_time(t, y, final=yf, lo=limits[0], hi=limits[1], initial=0.0)
    assert tr == pytest.approx(info["RiseTime"], abs=1e-12)
    assert overshoot(t, y, final=yf, initial=0.0) == pytest.approx(info["Overshoot"], rel=1e-12, abs=1e-12)
    # And the textbook value of the overshoot of a second-order system.
    expected = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)) if zeta < 1 else 0.0
    assert overshoot(t, y, final=yf) == pytest.approx(expected, abs=0.05)


def test_time_and_shape_checks():
    with pytest.raises(MetricInputError, match="decreases at index 2"):
        rms([0.0, 1.0, 0.5], [1.0, 1.0, 1.0])
    with pytest.raises(MetricInputError, match="3 samples but time has 2"):
        iae([0.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(MetricInputError, match="at least 2"):
        rms([0.0], [1.0])
    with pytest.raises(MetricInputError, match=r"shape \(n,\)"):
        rise_time([0.0, 1.0], [[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(MetricInputError, match="band"):
        settling_time([0.0, 1.0], [1.0, 0.0], band=0.0)
    with pytest.raises(MetricInputError, match="lo < hi"):
        rise_time([0.0, 1.0], [0.0, 1.0], lo=0.9, hi=0.1)
    with pytest.raises(MetricInputError, match="NaN"):
        max_abs_error([0.0, np.nan], [0.0, 1.0])
