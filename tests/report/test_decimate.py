"""Decimation of drawn signals keeps every column's extrema; fixed margins widen when a label sticks out."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.report import figures
from cosim.report.decimate import COLUMNS, decimate, decimate_band


def _per_column(index: np.ndarray, values: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Min and max of ``values`` per column of ``width`` samples (by sample index), by reshaping."""
    cols = index // width
    out_min = np.full(cols.max() + 1, np.inf)
    out_max = np.full(cols.max() + 1, -np.inf)
    np.minimum.at(out_min, cols, values)
    np.maximum.at(out_max, cols, values)
    return out_min, out_max


def _walk(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return np.linspace(0.0, 20.0, n), np.cumsum(rng.normal(size=n))


def test_every_column_keeps_its_min_max_first_and_last_sample() -> None:
    t, v = _walk(200_001)
    v[123_457] = 1e3  # a one-sample spike
    td, vd = decimate(t, v)
    assert td.size <= 4 * COLUMNS and np.all(np.diff(td) > 0)
    assert (td[0], vd[0], td[-1], vd[-1]) == (t[0], v[0], t[-1], v[-1])
    # kept samples are samples of the signal, unchanged
    idx = np.searchsorted(t, td)
    assert np.array_equal(t[idx], td) and np.array_equal(v[idx], vd)
    # column by column the same extremes: uniform samples make a column 200 samples wide
    # (20 s / 1000 columns at 10 kHz), counted here by sample index, not by time
    n = t.size - 1  # the last sample joins the last column
    ref_min = v[:n].reshape(COLUMNS, -1).min(axis=1)
    ref_max = v[:n].reshape(COLUMNS, -1).max(axis=1)
    ref_min[-1], ref_max[-1] = min(ref_min[-1], v[-1]), max(ref_max[-1], v[-1])
    got_min, got_max = _per_column(np.minimum(idx, n - 1), vd, n // COLUMNS)
    assert np.array_equal(got_min, ref_min) and np.array_equal(got_max, ref_max)
    assert 1e3 in vd and v.min() in vd


def test_a_limited_time_axis_gets_columns_as_fine_as_its_pixels() -> None:
    t, v = _walk(400_001, seed=1)
    td, vd = decimate(t, v, span=(5.0, 7.0))  # 2 of 20 s visible
    # 1000 columns over the 2 visible seconds: 10000 over the run, 40 samples each
    idx = np.searchsorted(t, td)
    assert np.array_equal(v[idx], vd) and td.size <= 4 * 10_000
    n = t.size - 1
    ref_min, ref_max = v[:n].reshape(10_000, -1).min(axis=1), v[:n].reshape(10_000, -1).max(axis=1)
    got_min, got_max = _per_column(np.minimum(idx, n - 1), vd, 40)
    inner = slice(0, -1)  # the last column also holds the last sample
    assert np.array_equal(got_min[inner], ref_min[inner]) and np.array_equal(got_max[inner], ref_max[inner])


@pytest.mark.parametrize("case", ["short", "nan", "inf"])
def test_signals_that_gain_nothing_or_have_gaps_are_drawn_as_they_are(case: str) -> None:
    t, v = _walk(3_000 if case == "short" else 100_000)
    if case == "nan":
        v[500] = np.nan
    if case == "inf":
        v[500] = np.inf
    td, vd = decimate(t, v)
    assert td is t and vd is v


def test_band_keeps_every_sample_inside_it() -> None:
    t, v = _walk(150_001, seed=2)
    lo, hi = v - 0.5 - np.abs(np.sin(t * 40)), v + 0.5
    tb, lob, hib = decimate_band(t, lo, hi)
    assert tb.size <= 2 * COLUMNS + 2 and np.all(np.diff(tb) >= 0)
    # the drawn band (linear between kept points) contains the whole band at every sample
    assert np.all(np.interp(t, tb, lob) <= lo + 1e-12) and np.all(np.interp(t, tb, hib) >= hi - 1e-12)
    assert lob.min() == lo.min() and hib.max() == hi.max()


def test_margins_widen_only_when_a_label_would_stick_out() -> None:
    fig, axes = figures._new(2, "title")
    before = (fig.subplotpars.left, fig.subplotpars.right, fig.subplotpars.bottom, fig.subplotpars.top)
    figures._fit(fig)  # short labels fit the fixed margins: nothing moves
    assert (fig.subplotpars.left, fig.subplotpars.right, fig.subplotpars.bottom, fig.subplotpars.top) == before

    for ax in axes:
        ax.plot([0.0, 1.0], [123456789.5, 123456790.5])
        ax.set_ylabel("torque [N.m]", fontsize=14)
        ax.ticklabel_format(useOffset=False, style="plain")
    renderer = fig.canvas.get_renderer()
    assert fig.get_tightbbox(renderer).x0 < 0  # sticks out on the left
    figures._fit(fig)
    assert fig.subplotpars.left > before[0]
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    w, h = fig.get_size_inches()
    assert box.x0 >= 0 and box.x1 <= w and box.y0 >= 0 and box.y1 <= h
