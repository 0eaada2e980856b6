"""Fewer points to draw when a signal has far more samples than the figure has pixel columns.

A time axis is cut into columns (about one per pixel of the drawn width); a column keeps
its first and last sample and the samples of its minimum and maximum, in time order. A
line through them covers, column by column, exactly the values the full line covers:
every peak and every dip stays where it was, at the pixel it was drawn at. Signals with
non-finite values are left as they are (a NaN is a gap the line must keep).
"""

from __future__ import annotations

import math

import numpy as np

#: columns across the visible time span; the drawn axes are about 770 px wide at 110 dpi
COLUMNS = 1000


def _columns(t: np.ndarray, span: tuple[float, float] | None) -> np.ndarray | None:
    """Start index of each non-empty column, or None when decimation would not pay."""
    n = t.size
    if n < 2 or not np.isfinite(t[[0, -1]]).all() or t[-1] <= t[0]:
        return None
    lo, hi = span if span is not None else (t[0], t[-1])
    visible = (hi - lo) if hi > lo else t[-1] - t[0]
    bins = int(math.ceil(COLUMNS * (t[-1] - t[0]) / visible))
    if n <= 4 * bins:  # four points kept per column: nothing saved
        return None
    edges = np.linspace(t[0], t[-1], bins + 1)[:-1]
    return np.unique(np.searchsorted(t, edges, side="left"))


def _extreme_index(v: np.ndarray, starts: np.ndarray, reduce: np.ufunc) -> np.ndarray:
    """Index of the first sample equal to each column's extreme (``reduce`` is min or max)."""
    counts = np.diff(np.append(starts, v.size))
    column = np.repeat(np.arange(starts.size), counts)
    hit = np.flatnonzero(v == np.repeat(reduce.reduceat(v, starts), counts))
    _, first = np.unique(column[hit], return_index=True)
    return hit[first]


def decimate(t: np.ndarray, v: np.ndarray, span: tuple[float, float] | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
    """The samples of ``v(t)`` a line needs to look the same: per column first, min, max, last.

    Parameters
    ----------
    t : sample times, increasing (s), shape (n,)
    v : values, shape (n,)
    span : visible time range (s) when the axis is limited (``t_from``/``t_to``), so that
        columns stay one pixel wide there

    Returns
    -------
    t, v
        The kept samples in time order (the inputs themselves when nothing is saved or
        ``v`` has non-finite values).
    """
    t = np.asarray(t)
    v = np.asarray(v)
    starts = _columns(t, span)
    if starts is None or v.shape != t.shape or not np.isfinite(v).all():
        return t, v
    last = np.append(starts[1:], v.size) - 1
    keep = np.unique(np.concatenate([starts, last, _extreme_index(v, starts, np.minimum),
                                     _extreme_index(v, starts, np.maximum)]))
    return t[keep], v[keep]


def decimate_band(t: np.ndarray, lo: np.ndarray, hi: np.ndarray, span: tuple[float, float] | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A band ``lo(t) .. hi(t)`` with fewer points that still contains every value of it.

    Each column becomes its first and last time with the column's lowest ``lo`` and
    highest ``hi``; the drawn band is at most one column wider at a jump, never narrower.

    Returns
    -------
    t, lo, hi
        The inputs themselves when nothing is saved or a value is not finite.
    """
    t, lo, hi = np.asarray(t), np.asarray(lo), np.asarray(hi)
    starts = _columns(t, span)
    if starts is None or not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        return t, lo, hi
    last = np.append(starts[1:], t.size) - 1
    low = np.repeat(np.minimum.reduceat(lo, starts), 2)
    high = np.repeat(np.maximum.reduceat(hi, starts), 2)
    times = np.stack([t[starts], t[last]], axis=1).ravel()
    return times, low, high
