"""Executors: how the runs of a pipeline are executed.

An executor is a callable ``executor(runs, metrics, on_outcome, verbose)`` that
executes every :class:`~cosim.pipeline.runs.RunSpec` in ``runs`` and calls
``on_outcome(outcome)`` in the calling process, once per run, as runs finish (in any
order); an optional ``warm_up()`` method is called before the pipeline is expanded.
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
                  ensemble: EnsembleOptions | None = None) -> Executor:
    """The executor called ``name`` (one of :data:`EXECUTORS`).

    Parameters
    ----------
    workers : worker processes (local; dask local cluster), default one per core
    scheduler : Dask scheduler address ``tcp://HOST:PORT`` (dask); a local cluster when None
    ensemble : how runs of one structure are grouped into ensembles (default: automatic)
    """
    ensemble = ensemble or EnsembleOptions()
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {workers}")
    if scheduler is not None and name != "dask":
        raise ConfigError(f"--scheduler only applies to --executor dask, not '{name}'")
    if name == "local":
        return LocalExecutor(workers=workers, ensemble=ensemble)
    if name == "serial":
        return SerialExecutor(ensemble=ensemble)
    if name == "dask":
        from cosim.pipeline.executors.dask import DaskExecutor

        return DaskExecutor(scheduler=scheduler, workers=workers, ensemble=ensemble)
    raise ConfigError(f"unknown executor '{name}'; choose from {', '.join(EXECUTORS)}")


__all__ = ["EXECUTORS", "Executor", "LocalExecutor", "SerialExecutor", "make_executor"]
