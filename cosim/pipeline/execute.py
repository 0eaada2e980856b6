"""Execute one resolved run: build, simulate, compute metrics. Used by every executor."""

from __future__ import annotations

import json
import time
import traceback
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import pandas as pd

import cosim
from cosim.errors import CosimError
from cosim.master import Master
from cosim.metrics import MetricSpec, compute_metrics
from cosim.pipeline.build import build_system
from cosim.pipeline.model import MetricConfig, SystemSpec
from cosim.pipeline.runs import RunSpec
from cosim.results import encode_signals, table_columns


@dataclass
class RunOutcome:
    """What one run produced (tables are None for a failed run).

    After :func:`encode_outcome` (done in worker processes, so that the single writer
    only writes bytes) ``signals`` is the Parquet file as bytes and ``events`` /
    ``metrics`` are {column: values}; :meth:`ResultStore.write_run` takes either form.
    """

    record: dict[str, Any]
    signals: pd.DataFrame | bytes | None
    events: pd.DataFrame | dict[str, list[Any]] | None
    metrics: pd.DataFrame | dict[str, list[Any]] | None


def encode_outcome(outcome: RunOutcome) -> RunOutcome:
    """The outcome with its tables in the stored form (bytes and plain lists, cheap to send)."""
    sig = outcome.signals
    return RunOutcome(outcome.record,
                      encode_signals(sig) if isinstance(sig, pd.DataFrame) else sig,
                      table_columns(outcome.events) if isinstance(outcome.events, pd.DataFrame) else outcome.events,
                      table_columns(outcome.metrics) if isinstance(outcome.metrics, pd.DataFrame) else outcome.metrics)


def metric_specs(configs: list[MetricConfig]) -> list[MetricSpec]:
    """The metrics layer's specs from the pipeline's metric entries."""
    return [MetricSpec(name=m.name, kind=m.kind, signal=_tuple(m.signal), reference=_tuple(m.reference),
                       options=dict(m.options)) for m in configs]


def _tuple(v: Any) -> Any:
    return tuple(v) if isinstance(v, list) else v


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _record(run: RunSpec, started: str) -> dict[str, Any]:
    return {
        "run_id": run.run_id, "pipeline": run.pipeline, "variant": run.variant, "seed": run.seed,
        "params": run.params_json(), "status": "ok", "error": "",
        "fmu_hashes": json.dumps(run.fmu_hashes, sort_keys=True),
        "cosim_version": cosim.__version__, "started": started,
    }


def failed_outcome(run: RunSpec, error: str, started: str | None = None,
                   wall_s: float = float("nan")) -> RunOutcome:
    """The outcome of a run that could not report for itself (e.g. its worker died)."""
    record = _record(run, started or _now())
    record.update(status="failed", error=error, wall_s=wall_s, finished=_now())
    return RunOutcome(record, None, None, None)


def execute_batch(runs: list[RunSpec], metrics: list[MetricSpec], verbose: bool = False,
                  encode: bool = True) -> list[RunOutcome]:
    """:func:`execute_run` over a batch, in order (what a Dask task runs), encoded for storage."""
    out = [execute_run(r, metrics, verbose) for r in runs]
    return [encode_outcome(o) for o in out] if encode else out


def run_metrics(signals: pd.DataFrame, events: pd.DataFrame, metrics: list[MetricSpec],
                variant: str) -> pd.DataFrame | None:
    """The metrics table of one run (run_id, variant, metric, value); None without metrics."""
    if not metrics:
        return None
    table = compute_metrics(signals, events, metrics)
    table.insert(1, "variant", variant)
    return table


def execute_run(run: RunSpec, metrics: list[MetricSpec], verbose: bool = False) -> RunOutcome:
    """Run one configuration; a failure becomes a ``failed`` record, never an exception."""
    started = _now()
    t0 = time.perf_counter()
    record = _record(run, started)
    signals = events = table = None
    try:
        system = build_system(SystemSpec.model_validate(run.system), Path(run.base_dir))
        result = Master(system, run.experiment).run()
        signals = result.signals_frame(run.run_id)
        events = result.events_frame(run.run_id)
        table = run_metrics(signals, events, metrics, run.variant)
    except CosimError as exc:
        record.update(status="failed", error=str(exc).splitlines()[0])
        if verbose:
            record["traceback"] = traceback.format_exc()
    except Exception as exc:  # a bug or a block that raised outside the master
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}".splitlines()[0])
        record["traceback"] = traceback.format_exc()
    record["wall_s"] = time.perf_counter() - t0
    record["finished"] = _now()
    return RunOutcome(record, signals, events, table)
