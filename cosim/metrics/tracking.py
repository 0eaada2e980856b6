"""Tracking metrics of an error or a step response: settling, rise, overshoot, integrals.

Conventions shared by every function here:

* Times returned (settling time) are measured from ``t[0]``, the start of the
  series given, so a series cut at the step time gives the time since the step.
* A figure that does not exist for the data (a response that never settles, never
  reaches the rise level, a zero step) is ``nan``, never ``inf``: ensemble
  aggregation skips ``nan`` and counts it in ``n_nan``.
* Figures are read on the sample grid without interpolation, which is what
  :func:`control.step_info` does; with the same conventions the results agree
  exactly (see :func:`settling_time`, :func:`rise_time`, :func:`overshoot`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from cosim.metrics.timeseries import MetricInputError, as_signal, as_time, magnitude, trapezoid


def settling_time(
    t: ArrayLike,
    e: ArrayLike,
    band: float = 0.02,
    reference_scale: float | None = None,
) -> float:
    """Time after which the error stays inside ``band * scale`` for good.

    A sample is outside the band when ``|e| >= band * scale``; the settling time is
    ``t[k] - t[0]`` for the first sample ``k`` after the last one outside.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time in s, non-decreasing.
    e : array_like, shape (n,) or (n, m)
        Error; for ``m`` channels its 2-norm per sample is used.
    band : float
        Relative band half-width (0.02 is 2 %).
    reference_scale : float, optional
        Scale the band is relative to, in the unit of ``e`` (e.g. the step
        amplitude). Default: ``max |e|`` over the series.

    Returns
    -------
    float
        Settling time in s from ``t[0]``; ``0.0`` if never outside the band,
        ``nan`` if the last sample is still outside (not settled within the data).

    Notes
    -----
    :func:`control.step_info` on a response ``y`` with final value ``yf`` gives
    ``settling_time(t, y - yf, band=SettlingTimeThreshold, reference_scale=abs(yf))``
    (for ``t[0] == 0``; ``abs(yf - y0)`` is the same for a response from rest).
    """
    tt = as_time(t)
    mag = magnitude(as_signal(tt, e, name="e"))
    if not band > 0:
        raise MetricInputError(f"band must be > 0, got {band!r}")
    scale = float(np.max(mag)) if reference_scale is None else abs(float(reference_scale))
    threshold = band * scale
    # With a zero scale the band is a point: only a nonzero error is outside it.
    outside = np.nonzero(mag >= threshold if threshold > 0 else mag > 0)[0]
    if outside.size == 0:
        return 0.0
    k = int(outside[-1]) + 1
    if k >= tt.size:
        return float("nan")
    return float(tt[k] - tt[0])


def _step_levels(y: np.ndarray, final: float | None, initial: float | None) -> tuple[float, float]:
    yf = float(y[-1]) if final is None else float(final)
    y0 = float(y[0]) if initial is None else float(initial)
    return y0, yf


def rise_time(
    t: ArrayLike,
    y: ArrayLike,
    final: float | None = None,
    lo: float = 0.1,
    hi: float = 0.9,
    initial: float | None = None,
) -> float:
    """Time for a step response to go from ``lo`` to ``hi`` of the way to ``final``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time in s.
    y : array_like, shape (n,)
        Response.
    final : float, optional
        Final value (unit of ``y``); default ``y[-1]``.
    lo, hi : float
        Fractions of the step, ``0 <= lo < hi``.
    initial : float, optional
        Value the step starts from; default ``y[0]``. :func:`control.step_info`
        measures from 0: pass ``initial=0.0`` to reproduce its ``RiseTime``.

    Returns
    -------
    float
        ``t[k_hi] - t[k_lo]`` in s, where ``k_x`` is the first sample at or past
        ``initial + x * (final - initial)``; ``nan`` if the step is zero or the
        ``hi`` level is never reached.
    """
    tt = as_time(t)
    yy = as_signal(tt, y, name="y", vector=False)
    if not 0 <= lo < hi:
        raise MetricInputError(f"need 0 <= lo < hi, got lo={lo!r}, hi={hi!r}")
    y0, yf = _step_levels(yy, final, initial)
    step = yf - y0
    if step == 0 or not np.isfinite(step):
        return float("nan")
    sgn = np.sign(step)
    reached_lo = np.nonzero(sgn * (yy - (y0 + lo * step)) >= 0)[0]
    reached_hi = np.nonzero(sgn * (yy - (y0 + hi * step)) >= 0)[0]
    if reached_hi.size == 0:
        return float("nan")
    return float(tt[reached_hi[0]] - tt[reached_lo[0]])


def overshoot(
    t: ArrayLike,
    y: ArrayLike,
    final: float | None = None,
    initial: float | None = None,
) -> float:
    """Peak excursion past ``final``, in percent of the step ``final - initial``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time in s (checked against ``y``).
    y : array_like, shape (n,)
        Response.
    final : float, optional
        Final value; default ``y[-1]``.
    initial : float, optional
        Value the step starts from; default ``y[0]``. Pass ``initial=0.0`` to
        reproduce :func:`control.step_info`'s ``Overshoot``.

    Returns
    -------
    float
        Overshoot in % (>= 0; 0 for a response that never passes ``final``);
        ``nan`` for a zero step.
    """
    tt = as_time(t)
    yy = as_signal(tt, y, name="y", vector=False)
    y0, yf = _step_levels(yy, final, initial)
    step = yf - y0
    if step == 0 or not np.isfinite(step):
        return float("nan")
    excess = float(np.max(np.sign(step) * (yy - yf)))
    return max(0.0, 100.0 * excess / abs(step))


def rms(t: ArrayLike, e: ArrayLike) -> float:
    """Root mean square over time, ``sqrt(∫|e|² dt / (t[-1] - t[0]))``, unit of ``e``.

    ``e`` has shape (n,) or (n, m) (2-norm per sample); needs ``n >= 2`` and a
    positive duration.
    """
    tt = as_time(t, min_samples=2)
    mag = magnitude(as_signal(tt, e, name="e"))
    duration = tt[-1] - tt[0]
    if duration <= 0:
        raise MetricInputError("rms needs a positive duration, all times are equal")
    return float(np.sqrt(trapezoid(tt, mag * mag) / duration))


def iae(t: ArrayLike, e: ArrayLike) -> float:
    """Integral of the absolute error ``∫|e| dt``; unit of ``e`` times s. ``e``: (n,) or (n, m)."""
    tt = as_time(t, min_samples=2)
    return trapezoid(tt, magnitude(as_signal(tt, e, name="e")))


def itae(t: ArrayLike, e: ArrayLike) -> float:
    """Integral of time-weighted absolute error ``∫(t - t[0])|e| dt``; unit of ``e`` times s².

    Time is weighted from ``t[0]`` (the start of the series, e.g. the step time).
    """
    tt = as_time(t, min_samples=2)
    mag = magnitude(as_signal(tt, e, name="e"))
    return trapezoid(tt, (tt - tt[0]) * mag)


def max_abs_error(t: ArrayLike, e: ArrayLike) -> float:
    """Largest ``|e|`` (2-norm per sample for (n, m)); unit of ``e``."""
    tt = as_time(t)
    return float(np.max(magnitude(as_signal(tt, e, name="e"))))


def steady_state_error(
    t: ArrayLike,
    e: ArrayLike,
    window: float = 0.1,
    window_unit: Literal["fraction", "s"] = "fraction",
) -> float:
    """Time average of the (signed) error over the tail of the series.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time in s.
    e : array_like, shape (n,)
        Error.
    window : float
        Length of the tail: a fraction of the duration (``window_unit="fraction"``,
        in (0, 1]) or seconds (``window_unit="s"``, > 0).
    window_unit : {"fraction", "s"}
        How ``window`` is read.

    Returns
    -------
    float
        ``∫ e dt / T`` over the tail ``t >= t[-1] - T`` (trapezoid rule), unit of
        ``e``; the last sample if the tail holds a single sample.
    """
    tt = as_time(t)
    ee = as_signal(tt, e, name="e", vector=False)
    if window_unit == "fraction":
        if not 0 < window <= 1:
            raise MetricInputError(f"window as a fraction must be in (0, 1], got {window!r}")
        length = window * (tt[-1] - tt[0])
    elif window_unit == "s":
        if not window > 0:
            raise MetricInputError(f"window in s must be > 0, got {window!r}")
        length = float(window)
    else:
        raise MetricInputError(f"window_unit must be 'fraction' or 's', got {window_unit!r}")
    # A relative slack keeps the sample at exactly t[-1] - length despite rounding.
    tail = tt >= tt[-1] - length - 1e-9 * max(1.0, abs(tt[-1]))
    t_tail, e_tail = tt[tail], ee[tail]
    span = t_tail[-1] - t_tail[0]
    if span <= 0:
        return float(e_tail[-1])
    return trapezoid(t_tail, e_tail) / span
