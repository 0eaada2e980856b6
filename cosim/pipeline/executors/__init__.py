"""Executors: how the runs of a pipeline are executed.

An executor is a callable ``executor(runs, metrics, on_outcome, verbose)`` that
executes every :class:`~cosim.pipeline.runs.RunSpec` in ``runs`` and calls
``on_outcome(outcome)`` in the calling process, once per run, as runs finish (in any
order); an optional ``warm_up(n_runs)`` method is called as soon as the number of runs
is known, before the FMUs are built and the systems checked (with ``preload=``, the
modules the blocks import, when it takes that keyword), and an optional ``release()``
when the pipeline ends. An executor with ``consolidated_files(store, run_ids, labels)``
may hand back the consolidated tables as Parquet bytes (the local executor's one-run
worker does).
It never raises for a failed run: a run that raised, or whose worker died,
arrives as a ``failed`` record. ``KeyboardInterrupt`` stops it after shutting its
workers down; outcomes already delivered stay delivered.

``serial``: in this process. ``local``: a pool of worker processes on this machine
that survives a worker crash. ``dask``: a Dask distributed cluster.
"""

from __future__ import annotations

from typing import Callable, Protocol, Sequence

from cosim.errors import ConfigError
from cosim.metrics import MetricSpec
from cosim.pipeline.ensemble import EnsembleOptions
from cosim.pipeline.execute import RunOutcome
from cosim.pipeline.executors.local import LocalExecutor
from cosim.pipeline.executors.serial import SerialExecutor
from cosim.pipeline.runs import RunSpec


class Executor(Protocol):
    def __call__(self, runs: Sequence[RunSpec], metrics: list[MetricSpec],
                 on_outcome: Callable[[RunOutcome], None], verbose: bool) -> None: ...


EXECUTORS = ("local", "dask", "serial")


def make_executor(name: str, workers: int | None = None, scheduler: str | None = None,
                  ensemble: EnsembleOptions | None = None, run_timeout: float | None = None,
                  scheduler_timeout: float = 10.0) -> Executor:
    """The executor called ``name`` (one of :data:`EXECUTORS`).

    Parameters
    ----------
    workers : worker processes (local; dask local cluster), default one per core
    scheduler : Dask scheduler address ``tcp://HOST:PORT`` (dask); a local cluster when None
    ensemble : how runs of one structure are grouped into ensembles (default: automatic)
    run_timeout : wall-clock limit of a run without ``experiment.timeout``, s; 0 = none;
        None = 600 s for a pipeline of more than one run, none for a single run
        (:mod:`cosim.pipeline.executors.watchdog`)
    scheduler_timeout : seconds to wait for the Dask scheduler (dask)
    """
    ensemble = ensemble or EnsembleOptions()
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {workers}")
    if run_timeout is not None and not run_timeout >= 0:
        raise ConfigError(f"--run-timeout must be a number of seconds >= 0 (0 = no limit), got {run_timeout}")
    if scheduler is not None and name != "dask":
        raise ConfigError(f"--scheduler only applies to --executor dask, not '{name}'")
    if name == "local":
        return LocalExecutor(workers=workers, ensemble=ensemble, run_timeout=run_timeout)
    if name == "serial":
        return SerialExecutor(ensemble=ensemble, run_timeout=run_timeout)
    if name == "dask":
        from cosim.pipeline.executors.dask import DaskExecutor

        return DaskExecutor(scheduler=scheduler, workers=workers, ensemble=ensemble, run_timeout=run_timeout,
                            timeout=scheduler_timeout)
    raise ConfigError(f"unknown executor '{name}'; choose from {', '.join(EXECUTORS)}")


__all__ = ["EXECUTORS", "Executor", "LocalExecutor", "SerialExecutor", "make_executor"]
