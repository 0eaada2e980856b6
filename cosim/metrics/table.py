"""Metrics of result tables: one value per run and :class:`MetricSpec`.

:func:`metrics_of_run` computes one run's from arrays (what a worker does, without pandas);
:func:`compute_metrics` every run's of the signals and events DataFrames, through the same
per-run code.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from cosim.errors import ConfigError, ConfigErrors
from cosim.metrics.kinds import METRIC_KINDS, MetricSpec, RunWindow
from cosim.metrics.timeseries import MetricInputError

if TYPE_CHECKING:  # pandas only where a table is made: `cosim check` validates metrics without it
    import pandas as pd

SIGNAL_KEYS = ("run_id", "time")
EVENT_COLUMNS = ("run_id", "time", "component", "kind")


def _column_list(columns: Sequence[str]) -> str:
    return ", ".join(str(c) for c in columns) or "(none)"


@dataclass(frozen=True)
class RunEvents:
    """One run's events, as arrays of the events table's columns (rows in any order).

    Attributes
    ----------
    time : ndarray of float64, shape (k,)
        Event times in s.
    component, kind : ndarray of object, shape (k,)
        The component that raised each event and its kind.
    """

    time: np.ndarray
    component: np.ndarray
    kind: np.ndarray

    @classmethod
    def of(cls, table: Any) -> RunEvents:
        """From a table with ``time``, ``component`` and ``kind`` columns (a DataFrame, or
        a mapping of column -> sequence)."""
        return cls(np.asarray(table["time"], dtype=np.float64), np.asarray(table["component"], dtype=object),
                   np.asarray(table["kind"], dtype=object))

    def times(self, kind: str, component: str | None = None) -> np.ndarray:
        """Times in s of the events of ``kind`` (and ``component`` when given), as stored."""
        sel = self.kind == kind
        if component is not None:
            sel &= self.component == component
        return self.time[sel]


def _check_inputs(
    signal_columns: Sequence[str], event_columns: Sequence[str] | None, specs: Sequence[MetricSpec]
) -> None:
    problems: list[ConfigError] = []
    missing_keys = [c for c in SIGNAL_KEYS if c not in signal_columns]
    if missing_keys:
        problems.append(ConfigError(
            f"signals table lacks column(s) {', '.join(missing_keys)}; "
            f"columns: {_column_list(signal_columns)}"))
    seen: set[str] = set()
    for spec in specs:
        if not isinstance(spec, MetricSpec):
            problems.append(ConfigError(f"expected a MetricSpec, got {spec!r}"))
            continue
        if spec.name in seen:
            problems.append(ConfigError(f"metric '{spec.name}' is defined more than once"))
        seen.add(spec.name)
        signal_cols = [c for c in signal_columns if c not in SIGNAL_KEYS]
        for col in spec.columns:
            if col not in signal_columns:
                problems.append(ConfigError(
                    f"metric '{spec.name}' (kind {spec.kind}): column '{col}' is not in the "
                    f"signals table; signals recorded: {_column_list(signal_cols)}"))
        if METRIC_KINDS[spec.kind].source == "events":
            if event_columns is None:
                problems.append(ConfigError(
                    f"metric '{spec.name}' (kind {spec.kind}) needs the events table, "
                    "but none was given"))
            else:
                lacking = [c for c in EVENT_COLUMNS if c not in event_columns]
                if lacking:
                    problems.append(ConfigError(
                        f"metric '{spec.name}' (kind {spec.kind}): events table lacks "
                        f"column(s) {', '.join(lacking)}; columns: {_column_list(event_columns)}"))
    if len(problems) == 1:
        raise problems[0]
    if problems:
        raise ConfigErrors(problems)


#: one run's signal column by name, as float64, rows in the order of its times
Column = Callable[[str], np.ndarray]


def _columns(column: Column, part: str | tuple[str, ...]) -> np.ndarray:
    if isinstance(part, str):
        return column(part)
    # (n, m) in the memory order pandas' DataFrame.to_numpy gives (column-major)
    return np.vstack([column(c) for c in part]).T


_FOR_GOOD = frozenset({"settling_time"})
"""Kinds that ask whether a property holds until the end: a window that an ``until_event`` cut
short cannot show it (the run left its valid range before it was seen to settle), so they are NaN."""


def _cut_by_event(spec: MetricSpec, t: np.ndarray, run_events: RunEvents | None) -> bool:
    """True when the spec's ``until_event`` occurs within the data (the window ends there)."""
    kind = spec.resolved_options().get("until_event")
    if kind is None or run_events is None:
        return False
    cut = run_events.times(kind)
    return bool(cut.size) and float(cut.min()) <= float(t[-1])


def _window(
    spec: MetricSpec, run_id: object, column: Column, t: np.ndarray, run_events: RunEvents | None,
) -> RunWindow:
    opts = spec.resolved_options()
    t_from = -np.inf if opts["t_from"] is None else float(opts["t_from"])
    t_to = np.inf if opts["t_to"] is None else float(opts["t_to"])
    if opts.get("until_event") is not None and run_events is not None:
        cut = run_events.times(opts["until_event"])
        if cut.size:
            t_to = min(t_to, float(cut.min()))
    mask = (t >= t_from) & (t <= t_to)
    n = int(np.count_nonzero(mask))
    if n < 2:
        raise ConfigError(
            f"metric '{spec.name}': run '{run_id}' has {n} sample(s) in the window "
            f"[{t_from:g}, {t_to:g}] s (run covers [{t[0]:g}, {t[-1]:g}] s); at least 2 are needed")
    tw = t[mask]
    kind = METRIC_KINDS[spec.kind]
    if kind.source == "events":
        times = np.empty(0)
        if run_events is not None:
            times = run_events.times(opts["kind"], opts["component"])
            times = np.sort(times[(times >= tw[0]) & (times <= tw[-1])])
        return RunWindow(str(run_id), tw, event_times=times)
    if kind.source == "window":
        return RunWindow(str(run_id), tw)
    assert spec.signal is not None
    signal = _columns(column, spec.signal)[mask]
    reference = None
    if spec.reference is not None:
        if isinstance(spec.reference, (str, tuple)):
            reference = _columns(column, spec.reference)[mask]
        else:
            reference = np.full(signal.shape, float(spec.reference))
    return RunWindow(str(run_id), tw, signal=signal, reference=reference)


def _run_values(run_id: object, t: np.ndarray, column: Column, run_events: RunEvents | None,
                specs: list[MetricSpec]) -> list[float]:
    """The value of every spec for one run (inputs checked, ``t`` sorted): the one
    implementation behind :func:`metrics_of_run` and :func:`compute_metrics`."""
    values: list[float] = []
    for spec in specs:
        cut = _cut_by_event(spec, t, run_events)
        try:
            window = _window(spec, run_id, column, t, run_events)
        except ConfigError:
            if not cut:
                raise
            # the event came before the window opened: nothing valid to measure
            window = None
        if window is None or (spec.kind in _FOR_GOOD and cut):
            values.append(float("nan"))
            continue
        try:
            values.append(METRIC_KINDS[spec.kind](window, spec.resolved_options()))
        except MetricInputError as err:
            raise ConfigError(f"metric '{spec.name}' (kind {spec.kind}) on run '{run_id}': {err}") from err
    return values


def metrics_of_run(run_id: str, t: np.ndarray, columns: Mapping[str, np.ndarray], events: RunEvents | None,
                specs: Sequence[MetricSpec]) -> list[float]:
    """Every spec's value for one run, from arrays: what :func:`compute_metrics` gives for
    the run's rows of the tables, without building them (no pandas).

    Parameters
    ----------
    run_id : str
    t : ndarray, shape (n,)
        Times in s, in any order (sorted here, stably).
    columns : mapping of str to ndarray, shape (n,)
        The run's signal columns ``"<component>.<port>[<index>]"`` as stored (any numeric
        or bool dtype; read as float64).
    events : RunEvents or None
        The run's events; None: no events table (event kinds then raise ConfigError).
    specs : sequence of MetricSpec

    Returns
    -------
    list of float
        One value per spec, in the given order (``nan`` where a figure does not exist).

    Raises
    ------
    ConfigError
        As :func:`compute_metrics`.
    """
    specs = list(specs)
    _check_inputs([*SIGNAL_KEYS, *(c for c in columns if c not in SIGNAL_KEYS)], None if events is None else EVENT_COLUMNS, specs)
    t = np.asarray(t, dtype=np.float64)
    order = None if bool(np.all(t[1:] >= t[:-1])) else np.argsort(t, kind="stable")
    if order is not None:
        t = t[order]

    def column(name: str) -> np.ndarray:
        if name == "time":
            return t
        values = np.asarray(columns[name], dtype=np.float64)
        return values if order is None else values[order]
    return _run_values(run_id, t, column, events, specs)


def compute_metrics(
    signals: pd.DataFrame,
    events: pd.DataFrame | None,
    specs: Sequence[MetricSpec],
) -> pd.DataFrame:
    """Compute every spec for every run of the signals table.

    Parameters
    ----------
    signals : DataFrame
        Columns ``run_id``, ``time`` (s) and one float column per signal,
        ``"<component>.<port>[<index>]"``; rows of a run in any order (sorted by time here).
    events : DataFrame or None
        Columns ``run_id``, ``time`` (s), ``component``, ``kind`` (and ``value``,
        ``localized``, unused); needed only for event kinds. A run without events
        has ``trigger_count`` 0.
    specs : sequence of MetricSpec
        What to compute; names must be unique.

    Returns
    -------
    DataFrame
        Columns ``run_id``, ``metric``, ``value`` (float64), one row per run and
        spec, runs in order of first appearance, specs in the given order.
        ``nan`` where a figure does not exist (e.g. never settled).

    Raises
    ------
    ConfigError
        Missing columns (naming the metric, the column and the columns there are),
        duplicate names, an events kind without events table, a window holding fewer
        than 2 samples, option values the metric rejects. Several problems are
        reported together as :class:`ConfigErrors`.
    """
    import pandas as pd

    specs = list(specs)
    _check_inputs(list(signals.columns), None if events is None else list(events.columns), specs)
    events_by_run: dict[object, RunEvents] = {}
    if events is not None and any(METRIC_KINDS[s.kind].source == "events"
                                  or s.resolved_options().get("until_event") is not None for s in specs):
        events_by_run = {rid: RunEvents.of(grp) for rid, grp in events.groupby("run_id", sort=False)}
    run_ids: list[object] = []
    names: list[str] = []
    values: list[float] = []
    for run_id, run in signals.groupby("run_id", sort=False):
        if not run["time"].is_monotonic_increasing:
            run = run.sort_values("time", kind="stable")
        t = run["time"].to_numpy(dtype=np.float64)
        values += _run_values(run_id, t, lambda c, run=run: run[c].to_numpy(dtype=np.float64),
                              events_by_run.get(run_id), specs)
        run_ids += [run_id] * len(specs)
        names += [spec.name for spec in specs]
    return pd.DataFrame({
        "run_id": pd.Series(run_ids, dtype=signals["run_id"].dtype if run_ids else object),
        "metric": pd.Series(names),
        "value": pd.Series(values, dtype=np.float64),
    })
