"""Trigger metrics from event times: counts, inter-event times, communication saving."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from cosim.metrics.timeseries import MetricInputError


class InterEventTimes(NamedTuple):
    """Smallest, mean and largest time between consecutive events, in s (``nan`` if < 2 events)."""

    min: float
    mean: float
    max: float


def _event_times(times: ArrayLike) -> np.ndarray:
    arr = np.asarray(times, dtype=np.float64)
    if arr.ndim != 1:
        raise MetricInputError(f"event times must have shape (k,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise MetricInputError("event times contain NaN or infinite values")
    return np.sort(arr)


def trigger_count(times: ArrayLike) -> int:
    """Number of events; ``times`` shape (k,) in s."""
    return int(_event_times(times).size)


def inter_event_times(times: ArrayLike) -> InterEventTimes:
    """Min, mean and max of the gaps between consecutive events (s); times shape (k,), any order."""
    gaps = np.diff(_event_times(times))
    if gaps.size == 0:
        nan = float("nan")
        return InterEventTimes(nan, nan, nan)
    return InterEventTimes(float(gaps.min()), float(gaps.mean()), float(gaps.max()))


def _check_horizon(horizon: float, period: float) -> None:
    if not period > 0 or not math.isfinite(period):
        raise MetricInputError(f"period must be a finite number > 0 s, got {period!r}")
    if not horizon >= 0 or not math.isfinite(horizon):
        raise MetricInputError(f"horizon must be a finite number >= 0 s, got {horizon!r}")


def periodic_transmission_count(horizon: float, period: float) -> int:
    """Transmissions a periodic scheme with ``period`` (s) makes in ``horizon`` (s).

    ``floor(horizon / period)`` with a relative slack of 1e-9, so that ``10 / 0.1``
    counts 100 despite rounding.
    """
    _check_horizon(horizon, period)
    return int(math.floor(horizon / period * (1 + 1e-9)))


def communication_saving(n_events: int, horizon: float, period: float) -> float:
    """Fraction of periodic transmissions saved: ``1 - n_events / (horizon / period)``.

    Parameters
    ----------
    n_events : int
        Transmissions the event-triggered scheme made.
    horizon : float
        Length of the observed interval in s, > 0.
    period : float
        Period of the periodic scheme compared against, s.

    Returns
    -------
    float
        Dimensionless; 0.9 means 90 % fewer transmissions, negative means more.
    """
    _check_horizon(horizon, period)
    if horizon == 0:
        raise MetricInputError("communication saving needs a horizon > 0 s")
    if n_events < 0:
        raise MetricInputError(f"n_events must be >= 0, got {n_events!r}")
    return 1.0 - n_events / (horizon / period)
