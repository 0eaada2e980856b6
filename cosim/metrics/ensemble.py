"""Ensemble statistics of metrics over runs (seeds, sweep points) and their formatting."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from cosim.errors import ConfigError

if TYPE_CHECKING:  # pandas only where a table is made: `cosim check` validates metrics without it
    import pandas as pd

STAT_COLUMNS = ("count", "n_nan", "mean", "std", "median",
                "q05", "q25", "q75", "q95", "min", "max")
"""Statistic columns of :func:`aggregate`, in order."""

_QUANTILES = {"q05": 0.05, "q25": 0.25, "q75": 0.75, "q95": 0.95}


def _param(params: Any, path: str) -> Any:
    """Value at dotted ``path`` in a run's ``params`` JSON; the whole key first."""
    data = json.loads(params) if isinstance(params, str) else params
    if not isinstance(data, dict):
        return None
    if path in data:
        value = data[path]
    else:
        value = data
        for part in path.split("."):
            if not isinstance(value, dict) or part not in value:
                return None
            value = value[part]
    # Lists and dicts cannot be group keys; their JSON text can.
    return json.dumps(value, sort_keys=True) if isinstance(value, (list, dict)) else value


def _group_columns(metrics: pd.DataFrame, runs: pd.DataFrame | None, by: Sequence[str]) -> pd.DataFrame:
    import pandas as pd

    frame = metrics[["run_id", "metric", "value"]].copy()
    need = [b for b in by if b not in metrics.columns]
    for b in by:
        if b in metrics.columns:
            frame[b] = metrics[b].to_numpy()
    if not need:
        return frame
    if runs is None or "run_id" not in runs.columns:
        raise ConfigError(
            f"aggregate by {', '.join(map(repr, need))}: these are not metrics columns and no runs table "
            "with run_id was given")
    unknown = [b for b in need if b not in runs.columns and "params" not in runs.columns]
    if unknown:
        raise ConfigError(
            f"aggregate by {', '.join(map(repr, unknown))}: not a column of the runs table; "
            f"columns: {', '.join(map(str, runs.columns))}")
    table = runs[["run_id"]].copy()
    for b in need:
        if b in runs.columns:
            table[b] = runs[b].to_numpy()
        else:
            values = [_param(p, b) for p in runs["params"]]
            if all(v is None for v in values):
                raise ConfigError(
                    f"aggregate by {b!r}: neither a column of the runs table nor a key of params; "
                    f"columns: {', '.join(map(str, runs.columns))}")
            table[b] = pd.Series(values, index=table.index, dtype=object)
    if table["run_id"].duplicated().any():
        dup = table.loc[table["run_id"].duplicated(), "run_id"].iloc[0]
        raise ConfigError(f"runs table lists run '{dup}' more than once")
    absent = sorted(set(frame["run_id"]) - set(table["run_id"]))
    if absent:
        raise ConfigError(
            f"aggregate: {len(absent)} run(s) of the metrics are not in the runs table, "
            f"e.g. '{absent[0]}'")
    return frame.merge(table, on="run_id", how="left", validate="many_to_one")


def _stats(values: np.ndarray) -> dict[str, float]:
    finite = values[~np.isnan(values)]
    n = finite.size
    out: dict[str, float] = {"count": n, "n_nan": int(values.size - n)}
    if n == 0:
        out.update({k: np.nan for k in STAT_COLUMNS[2:]})
        return out
    out["mean"] = float(np.mean(finite))
    out["std"] = float(np.std(finite, ddof=1)) if n > 1 else np.nan
    out["median"] = float(np.median(finite))
    for key, q in _QUANTILES.items():
        out[key] = float(np.quantile(finite, q))
    out["min"] = float(np.min(finite))
    out["max"] = float(np.max(finite))
    return out


def aggregate(
    metrics: pd.DataFrame,
    runs: pd.DataFrame | None,
    by: Sequence[str] = ("variant",),
) -> pd.DataFrame:
    """Statistics of each metric over the runs of each group.

    Parameters
    ----------
    metrics : DataFrame
        Columns ``run_id``, ``metric``, ``value`` (as from :func:`compute_metrics`);
        may already carry grouping columns (e.g. ``variant``).
    runs : DataFrame or None
        Runs table: ``run_id`` and the grouping columns; a name in ``by`` that is not
        a column is looked up in the ``params`` JSON (a top-level key such as
        ``ctrl.lh``, or a dotted path into nested objects). None if ``metrics``
        has all of ``by``.
    by : sequence of str
        Grouping columns; ``()`` for one group per metric.

    Returns
    -------
    DataFrame
        Columns ``*by``, ``metric``, then :data:`STAT_COLUMNS`: ``count`` (non-NaN
        values), ``n_nan``, ``mean``, ``std`` (ddof=1, nan when count < 2),
        ``median``, ``q05``, ``q25``, ``q75``, ``q95`` (linear interpolation),
        ``min``, ``max``; NaN values are left out of every statistic. Groups in
        order of first appearance.
    """
    import pandas as pd

    by = list(by)
    lacking = [c for c in ("run_id", "metric", "value") if c not in metrics.columns]
    if lacking:
        raise ConfigError(
            f"metrics table lacks column(s) {', '.join(lacking)}; "
            f"columns: {', '.join(map(str, metrics.columns))}")
    if "metric" in by:
        raise ConfigError("aggregate: 'metric' is always a group key; leave it out of by")
    frame = _group_columns(metrics, runs, by)
    keys = [*by, "metric"]
    rows = []
    for key, grp in frame.groupby(keys, sort=False, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        rows.append({**dict(zip(keys, key)), **_stats(grp["value"].to_numpy(dtype=np.float64))})
    out = pd.DataFrame(rows, columns=[*keys, *STAT_COLUMNS])
    out["count"] = out["count"].astype(np.int64)
    out["n_nan"] = out["n_nan"].astype(np.int64)
    return out


def format_mean_std(mean: float, std: float, n: int, std_digits: int = 1) -> str:
    """Format ``mean ± std`` for report tables, both rounded to the std's precision.

    Parameters
    ----------
    mean, std : float
        Ensemble mean and standard deviation (same unit).
    n : int
        Number of values; with ``n <= 1`` (or a nan / zero std) the plain mean is
        given with 4 significant digits.
    std_digits : int
        Significant digits of the std; the mean gets the same decimal places.

    Examples
    --------
    >>> format_mean_std(1.2345, 0.0412, 10)
    '1.23 ± 0.04'
    >>> format_mean_std(1.2345, 0.0412, 1)
    '1.234'
    >>> format_mean_std(0.009999999999999998, 2e-18, 100)
    '0.01 ± 2e-18'
    """
    if mean is None or not math.isfinite(mean):
        return str(mean)
    if n <= 1 or std is None or not math.isfinite(std) or std == 0:
        return f"{mean:.4g}"
    std = abs(std)
    if std < 1e-6 * abs(mean):
        # a spread of rounding noise: the std's precision would print 18 digits of mean
        return f"{mean:.4g} ± {std:.1g}"
    decimals = std_digits - 1 - math.floor(math.log10(std))
    # Rounding std can carry into a new digit (0.096 -> 0.1); recompute the places then.
    rounded = round(std, decimals)
    if rounded > 0 and math.floor(math.log10(rounded)) > math.floor(math.log10(std)):
        decimals -= 1
        rounded = round(std, decimals)
    places = max(decimals, 0)
    # Adding 0.0 turns a rounded -0.0 into 0.0.
    return f"{round(mean, decimals) + 0.0:.{places}f} ± {rounded:.{places}f}"
