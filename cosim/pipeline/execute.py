"""Execute one resolved run: build, simulate, compute metrics. Used by every executor."""

from __future__ import annotations

import json
import time
import traceback
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import cosim
from cosim.errors import CosimError
from cosim.master import Master, NonFiniteValue, SimulationResult
from cosim.metrics import MetricSpec, RunEvents, compute_metrics, metrics_of_run
from cosim.pipeline.build import build_system
from cosim.pipeline.model import MetricConfig, SystemSpec
from cosim.pipeline.runs import RunSpec
from cosim.system import System
from cosim.results import Columns, RunRecord, StoredRun, encode_signals, signals_table, table_bytes
from cosim.results.encode import Table, Unencodable

if TYPE_CHECKING:  # a run's tables are made with pyarrow alone: pandas loads only where a
    import pandas as pd  # stored run's metrics are recomputed from its DataFrames (run_metrics)


@dataclass(frozen=True)
class RunOutcome:
    """What one run produced, in the stored form (cheap to send from a worker process).

    Attributes
    ----------
    run : StoredRun
        The record and the run's events and metrics rows (None when it failed).
    signals : bytes or None
        The signals table as a Parquet file (:func:`~cosim.results.encode_signals`);
        None for a failed run.
    """

    run: StoredRun
    signals: bytes | None = None

    @property
    def record(self) -> RunRecord:
        return self.run.record


def metric_specs(configs: list[MetricConfig]) -> list[MetricSpec]:
    """The metrics layer's specs from the pipeline's metric entries."""
    return [MetricSpec(name=m.name, kind=m.kind, signal=_tuple(m.signal), reference=_tuple(m.reference),
                       options=dict(m.options)) for m in configs]


def _tuple(v: Any) -> Any:
    return tuple(v) if isinstance(v, list) else v


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _record(run: RunSpec, started: str, status: str = "ok", error: str = "",
            wall_s: float = float("nan"), traceback_text: str = "",
            end: tuple[float | None, str] = (None, "")) -> RunRecord:
    return RunRecord(end_time=end[0], end_reason=end[1],run_id=run.run_id, pipeline=run.pipeline, variant=run.variant, seed=run.seed,
                     params=run.params_json(), status=status, error=error.splitlines()[0] if error else "",
                     wall_s=wall_s, fmu_hashes=json.dumps(run.fmu_hashes, sort_keys=True),
                     cosim_version=cosim.__version__, started=started, finished=_now(),
                     traceback=traceback_text)


def failed_outcome(run: RunSpec, error: str, started: str | None = None,
                   wall_s: float = float("nan")) -> RunOutcome:
    """The outcome of a run that could not report for itself (e.g. its worker died)."""
    return RunOutcome(StoredRun(_record(run, started or _now(), "failed", error, wall_s)))


def execute_batch(runs: list[RunSpec], metrics: list[MetricSpec], verbose: bool = False,
                  ensemble: Any = None) -> list[RunOutcome]:
    """Every run of a batch, in order (what a Dask task runs).

    Runs that share their structure are simulated together as the members of an
    ensemble (:mod:`cosim.pipeline.ensemble`), unless ``ensemble`` (an
    :class:`~cosim.pipeline.ensemble.EnsembleOptions`) says otherwise.
    """
    from cosim.pipeline.ensemble import EnsembleOptions, execute_runs
    from cosim.results import load_writer

    load_writer()  # pyarrow: imported before the runs, not inside a run's time limit
    options = ensemble if ensemble is not None else EnsembleOptions()
    done = dict(execute_runs(runs, metrics, verbose, options))
    return [done[i] for i in range(len(runs))]


def run_metrics(signals: pd.DataFrame, events: pd.DataFrame, metrics: list[MetricSpec],
                variant: str) -> pd.DataFrame | None:
    """The metrics table of one run (run_id, variant, metric, value); None without metrics."""
    if not metrics:
        return None
    table = compute_metrics(signals, events, metrics)
    table.insert(1, "variant", variant)
    return table


def execute_run(run: RunSpec, metrics: list[MetricSpec], verbose: bool = False,
                system: System | None = None) -> RunOutcome:
    """Run one configuration; a failure becomes a ``failed`` record, never an exception.

    The tables are encoded here (signals to Parquet bytes, events and metrics to
    columns): in a worker process that spares the single writer, and a table that
    cannot be stored fails its run here rather than in the writer. ``system`` is
    the run's system when already built.
    """
    started = _now()
    t0 = time.perf_counter()

    def simulate() -> SimulationResult:
        built = system if system is not None else build_system(SystemSpec.model_validate(run.system),
                                                               Path(run.base_dir))
        return Master(built, run.experiment).run()
    return outcome_of(run, metrics, verbose, started, simulate, lambda: time.perf_counter() - t0)


def outcome_of(run: RunSpec, metrics: list[MetricSpec], verbose: bool, started: str,
               simulate: Callable[[], SimulationResult], wall: Callable[[], float]) -> RunOutcome:
    """The stored outcome of ``simulate()`` for ``run``: signals, events, metrics or the error.

    ``wall()`` gives the run's wall time in s once simulated and evaluated. The tables are
    made from the result's arrays, with pyarrow alone (no pandas: a one-run pipeline's
    worker imports none), as the DataFrames of :meth:`SimulationResult.signals_frame` and
    :func:`run_metrics` would be stored.
    """
    error = trace = ""
    result: SimulationResult | None = None
    signals = events = table = None
    end: tuple[float | None, str] = (None, "")
    try:
        result = simulate()
        end = (result.end_time, result.end_reason)
        signals = signals_table(run.run_id, result.time, result.names, result.values, result.dtypes)
        events = _event_columns(result, run.run_id)
        table = _metric_columns(run, signals, events, metrics)
    except NonFiniteValue as exc:  # the signals before the first non-finite value are kept
        error = str(exc)
        trace = traceback.format_exc() if verbose else ""
        result = exc.partial
        signals = signals_table(run.run_id, result.time, result.names, result.values, result.dtypes)
        events = _event_columns(result, run.run_id)
    except CosimError as exc:
        error = str(exc)
        trace = traceback.format_exc() if verbose else ""
    except Exception as exc:  # a bug or a block that raised outside the master
        error, trace = f"{type(exc).__name__}: {exc}", traceback.format_exc()
    wall_s = wall()
    try:  # what was computed is kept, also when a later stage failed (e.g. a metric)
        data = _signals_bytes(signals, result, run.run_id) if signals is not None else None
    except Exception as exc:  # e.g. a block put something unstorable in a table
        data = events = table = None
        error = error or f"result cannot be stored: {type(exc).__name__}: {exc}"
    record = _record(run, started, "failed" if error else "ok", error, wall_s, trace,
                     end if not error else (None, ""))
    return RunOutcome(StoredRun(record, events, table), data)


def _signals_bytes(signals: Table, result: SimulationResult | None, run_id: str) -> bytes:
    """The signals table's Parquet file (from its DataFrame where pyarrow alone cannot
    make pandas' file, :class:`~cosim.results.encode.Unencodable`)."""
    try:
        return table_bytes(signals)
    except Unencodable:
        assert result is not None
        return encode_signals(result.signals_frame(run_id))


def _event_columns(result: SimulationResult, run_id: str) -> Columns | None:
    """The run's rows of the events table as columns (None without events)."""
    return result.event_columns(run_id) if result.events else None


def _metric_columns(run: RunSpec, signals: Table, events: Columns | None,
                    metrics: list[MetricSpec]) -> Columns | None:
    """The run's rows of the metrics table (run_id, variant, metric, value) as columns, from
    its arrays (:func:`~cosim.metrics.metrics_of_run`: what :func:`run_metrics` gives for
    its tables); None without metrics or without samples."""
    t = signals["time"][1]
    if not metrics or not len(t):
        return None
    columns = {n: v for n, (_, v) in signals.items() if n not in ("run_id", "time")}
    ev = events or {"time": [], "component": [], "kind": []}
    values = metrics_of_run(run.run_id, t, columns, RunEvents.of(ev), metrics)
    return {"run_id": [run.run_id] * len(metrics), "variant": [run.variant] * len(metrics),
            "metric": [m.name for m in metrics], "value": [float(v) for v in values]}
