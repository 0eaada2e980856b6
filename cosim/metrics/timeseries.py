"""Checked conversion of time series arrays and the integrals every metric shares.

Time ``t`` is a 1-D array of shape ``(n,)`` in s, non-decreasing (a repeated time
point, e.g. a sample just before and after a localized event, is allowed); the grid
need not be uniform, so every integral uses the trapezoid rule on ``t`` itself.
A signal is shape ``(n,)`` (one channel) or ``(n, m)`` (``m`` channels); where a
metric needs a scalar magnitude per sample of a multi-channel signal it uses the
Euclidean norm over the channels.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cosim.errors import CosimError


class MetricInputError(CosimError, ValueError):
    """Arrays given to a metric have the wrong shape, order or length."""


def as_time(t: ArrayLike, *, min_samples: int = 1) -> np.ndarray:
    """Return ``t`` as a checked float64 array of shape ``(n,)``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times in s; finite and non-decreasing.
    min_samples : int
        Smallest acceptable ``n`` (2 for metrics that integrate).

    Raises
    ------
    MetricInputError
        If ``t`` is not 1-D, too short, not finite or decreases somewhere.
    """
    arr = np.asarray(t, dtype=np.float64)
    if arr.ndim != 1:
        raise MetricInputError(f"time must have shape (n,), got shape {arr.shape}")
    if arr.size < min_samples:
        raise MetricInputError(
            f"time has {arr.size} sample(s); this metric needs at least {min_samples}"
        )
    if not np.all(np.isfinite(arr)):
        raise MetricInputError("time contains NaN or infinite values")
    steps = np.diff(arr)
    if np.any(steps < 0):
        k = int(np.argmax(steps < 0))
        raise MetricInputError(
            f"time decreases at index {k + 1}: t[{k}]={arr[k]!r} s > t[{k + 1}]={arr[k + 1]!r} s"
        )
    return arr


def as_signal(t: np.ndarray, x: ArrayLike, *, name: str = "signal", vector: bool = True) -> np.ndarray:
    """Return ``x`` as float64 of shape ``(n,)`` or ``(n, m)`` matching ``t``.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Checked time array (see :func:`as_time`).
    x : array_like, shape (n,) or (n, m)
        Signal samples.
    name : str
        Name used in error messages.
    vector : bool
        Whether shape ``(n, m)`` is accepted; if False only ``(n,)`` is.
    """
    arr = np.asarray(x, dtype=np.float64)
    allowed = (1, 2) if vector else (1,)
    if arr.ndim not in allowed:
        shapes = "(n,) or (n, m)" if vector else "(n,)"
        raise MetricInputError(f"{name} must have shape {shapes}, got shape {arr.shape}")
    if arr.shape[0] != t.shape[0]:
        raise MetricInputError(
            f"{name} has {arr.shape[0]} samples but time has {t.shape[0]}"
        )
    return arr


def magnitude(x: np.ndarray) -> np.ndarray:
    """Per-sample magnitude, shape ``(n,)``: ``|x|`` for 1-D, the 2-norm over channels for 2-D."""
    if x.ndim == 1:
        return np.abs(x)
    return np.sqrt(np.sum(x * x, axis=1))


def trapezoid(t: np.ndarray, y: np.ndarray) -> float:
    """Trapezoid-rule integral of ``y`` (shape ``(n,)``) over ``t``; unit of ``y`` times s."""
    if t.size < 2:
        return 0.0
    return float(np.sum(np.diff(t) * (y[1:] + y[:-1])) * 0.5)
