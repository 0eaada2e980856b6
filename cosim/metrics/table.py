"""Metrics of result tables: one value per run and :class:`MetricSpec`."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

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


def _check_inputs(
    signals: pd.DataFrame, events: pd.DataFrame | None, specs: Sequence[MetricSpec]
) -> None:
    problems: list[ConfigError] = []
    missing_keys = [c for c in SIGNAL_KEYS if c not in signals.columns]
    if missing_keys:
        problems.append(ConfigError(
            f"signals table lacks column(s) {', '.join(missing_keys)}; "
            f"columns: {_column_list(signals.columns)}"))
    seen: set[str] = set()
    for spec in specs:
        if not isinstance(spec, MetricSpec):
            problems.append(ConfigError(f"expected a MetricSpec, got {spec!r}"))
            continue
        if spec.name in seen:
            problems.append(ConfigError(f"metric '{spec.name}' is defined more than once"))
        seen.add(spec.name)
        signal_cols = [c for c in signals.columns if c not in SIGNAL_KEYS]
        for col in spec.columns:
            if col not in signals.columns:
                problems.append(ConfigError(
                    f"metric '{spec.name}' (kind {spec.kind}): column '{col}' is not in the "
                    f"signals table; signals recorded: {_column_list(signal_cols)}"))
        if METRIC_KINDS[spec.kind].source == "events":
            if events is None:
                problems.append(ConfigError(
                    f"metric '{spec.name}' (kind {spec.kind}) needs the events table, "
                    "but none was given"))
            else:
                lacking = [c for c in EVENT_COLUMNS if c not in events.columns]
                if lacking:
                    problems.append(ConfigError(
                        f"metric '{spec.name}' (kind {spec.kind}): events table lacks "
                        f"column(s) {', '.join(lacking)}; columns: {_column_list(events.columns)}"))
    if len(problems) == 1:
        raise problems[0]
    if problems:
        raise ConfigErrors(problems)


def _columns(frame: pd.DataFrame, part: str | tuple[str, ...]) -> np.ndarray:
    if isinstance(part, str):
        return frame[part].to_numpy(dtype=np.float64)
    return frame[list(part)].to_numpy(dtype=np.float64)


_FOR_GOOD = frozenset({"settling_time"})
"""Kinds that ask whether a property holds until the end: a window that an ``until_event`` cut
short cannot show it (the run left its valid range before it was seen to settle), so they are NaN."""


def _cut_by_event(spec: MetricSpec, t: np.ndarray, run_events: pd.DataFrame | None) -> bool:
    """True when the spec's ``until_event`` occurs within the data (the window ends there)."""
    kind = spec.resolved_options().get("until_event")
    if kind is None or run_events is None:
        return False
    cut = run_events.loc[run_events["kind"] == kind, "time"].to_numpy(dtype=np.float64)
    return bool(cut.size) and float(cut.min()) <= float(t[-1])


def _window(
    spec: MetricSpec, run_id: object, run: pd.DataFrame, t: np.ndarray,
    run_events: pd.DataFrame | None,
) -> RunWindow:
    opts = spec.resolved_options()
    t_from = -np.inf if opts["t_from"] is None else float(opts["t_from"])
    t_to = np.inf if opts["t_to"] is None else float(opts["t_to"])
    if opts.get("until_event") is not None and run_events is not None:
        cut = run_events.loc[run_events["kind"] == opts["until_event"], "time"].to_numpy(dtype=np.float64)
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
            sel = run_events["kind"] == opts["kind"]
            if opts["component"] is not None:
                sel &= run_events["component"] == opts["component"]
            times = run_events.loc[sel, "time"].to_numpy(dtype=np.float64)
            times = np.sort(times[(times >= tw[0]) & (times <= tw[-1])])
        return RunWindow(str(run_id), tw, event_times=times)
    if kind.source == "window":
        return RunWindow(str(run_id), tw)
    assert spec.signal is not None
    signal = _columns(run, spec.signal)[mask]
    reference = None
    if spec.reference is not None:
        if isinstance(spec.reference, (str, tuple)):
            reference = _columns(run, spec.reference)[mask]
        else:
            reference = np.full(signal.shape, float(spec.reference))
    return RunWindow(str(run_id), tw, signal=signal, reference=reference)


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
    _check_inputs(signals, events, specs)
    events_by_run: dict[object, pd.DataFrame] = {}
    if events is not None and any(METRIC_KINDS[s.kind].source == "events"
                                  or s.resolved_options().get("until_event") is not None for s in specs):
        events_by_run = {rid: grp for rid, grp in events.groupby("run_id", sort=False)}
    run_ids: list[object] = []
    names: list[str] = []
    values: list[float] = []
    for run_id, run in signals.groupby("run_id", sort=False):
        if not run["time"].is_monotonic_increasing:
            run = run.sort_values("time", kind="stable")
        t = run["time"].to_numpy(dtype=np.float64)
        for spec in specs:
            cut = _cut_by_event(spec, t, events_by_run.get(run_id))
            try:
                window = _window(spec, run_id, run, t, events_by_run.get(run_id))
            except ConfigError:
                if not cut:
                    raise
                # the event came before the window opened: nothing valid to measure
                window = None
            if window is None or (spec.kind in _FOR_GOOD and cut):
                run_ids.append(run_id)
                names.append(spec.name)
                values.append(float("nan"))
                continue
            try:
                value = METRIC_KINDS[spec.kind](window, spec.resolved_options())
            except MetricInputError as err:
                raise ConfigError(f"metric '{spec.name}' (kind {spec.kind}) on run '{run_id}': {err}") from err
            run_ids.append(run_id)
            names.append(spec.name)
            values.append(value)
    return pd.DataFrame({
        "run_id": pd.Series(run_ids, dtype=signals["run_id"].dtype if run_ids else object),
        "metric": pd.Series(names),
        "value": pd.Series(values, dtype=np.float64),
    })
