"""Comparison.row: the first stats row of a metric and group, as the row-by-row filter finds it."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from cosim.report.tables import Comparison


def test_row_is_the_first_row_the_filters_find() -> None:
    stats = pd.DataFrame({
        "metric": ["rms", "rms", "rms", "rms", "peak", "rms", "peak"],
        "variant": ["a", "a", "b", "b", "a", "a", "b"],
        "k": [1.0, 2.0, np.nan, 1.0, 1.0, 1.0, "x"],  # a NaN key and one of another type
        "mean": np.arange(7.0), "count": 1})
    groups = [("a", 1.0), ("a", 2.0), ("b", np.nan), ("b", 1.0), ("b", "x"), ("a", 1), ("a", True),
              ("c", 1.0), ("b", float("nan"))]
    cmp = Comparison(["rms", "peak", "other"], frozenset(), ["variant", "k"], groups, [1] * len(groups), stats)
    for metric, group in itertools.product(["rms", "peak", "other"], groups):
        got, want = cmp.row(metric, group), cmp._row_by_row(metric, group)
        if want is None:
            assert got is None, (metric, group)
        else:
            pd.testing.assert_series_equal(got, want)
    assert cmp.row("rms", ("a", 1.0))["mean"] == 0.0  # the first of rows 0 and 5
    assert cmp.row("rms", ("b", np.nan)) is None  # NaN equals nothing
    assert cmp.row("peak", ("b", "x"))["mean"] == 6.0
    with pytest.raises(ValueError, match="Lengths must match"):  # unhashable: compared row by row, as before
        cmp.row("rms", ("a", [1, 2]))


def test_row_with_no_keys() -> None:
    stats = pd.DataFrame({"metric": ["rms", "peak"], "mean": [1.0, 2.0], "count": 2})
    cmp = Comparison(["rms", "peak"], frozenset(), [], [()], [2], stats)
    assert cmp.row("peak", ())["mean"] == 2.0 and cmp.row("x", ()) is None
