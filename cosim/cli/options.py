"""Options that several commands share, declared once (``run`` and ``reproduce``)."""

from __future__ import annotations

from typing import Any, Callable

import click

F = Callable[..., Any]


def _stack(*decorators: Callable[[F], F]) -> Callable[[F], F]:
    def apply(f: F) -> F:
        for d in reversed(decorators):  # listed top to bottom, as they show in --help
            f = d(f)
        return f
    return apply


#: --executor, --workers, --scheduler: where the runs execute (the names of
#: cosim.pipeline.executors.EXECUTORS, written out so that --help imports no pipeline code)
execution_options = _stack(
    click.option("--executor", type=click.Choice(["local", "dask", "serial"]), default="local",
                 show_default=True, help="Where runs execute: worker processes, a Dask cluster, this process."),
    click.option("--workers", type=int, default=None, help="Worker processes (local) [default: one per core]."),
    click.option("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT (dask)."),
)

#: --no-ensemble, --ensemble-size: whether runs of one structure are stepped together
ensemble_options = _stack(
    click.option("--no-ensemble", is_flag=True,
                 help="Simulate every run alone (the reference path) instead of in ensembles."),
    click.option("--ensemble-size", type=click.IntRange(min=1), default=None,
                 help="Members per ensemble at most [default: automatic, within a 256 MiB "
                      "budget of recorded signals]."),
)

#: --force: recompute stored runs
force_option = click.option("--force", is_flag=True, help="Recompute runs that are already stored.")

#: --max-runs: the run-count limit, checked before a pipeline is expanded (the number is
#: cosim.pipeline.checks.MAX_RUNS, written out so that --help imports no pipeline code)
max_runs_option = click.option("--max-runs", type=click.IntRange(min=1), default=100_000, show_default=True,
                               help="Refuse a pipeline of more runs (variants x sweep points x seeds).")
