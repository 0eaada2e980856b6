"""The serial executor: every run in the calling process, one after the other."""

from __future__ import annotations

from typing import Callable, Sequence

from cosim.metrics import MetricSpec
from cosim.pipeline.ensemble import EnsembleOptions, execute_runs
from cosim.pipeline.execute import RunOutcome
from cosim.pipeline.executors.batching import batches
from cosim.pipeline.runs import RunSpec


class SerialExecutor:
    """Execute runs in this process (no isolation: an FMU crash ends the pipeline)."""

    def __init__(self, ensemble: EnsembleOptions | None = None) -> None:
        self.ensemble = ensemble or EnsembleOptions()

    def __call__(self, runs: Sequence[RunSpec], metrics: list[MetricSpec],
                 on_outcome: Callable[[RunOutcome], None], verbose: bool = False) -> None:
        for batch in batches(runs, 1000):  # bounds the systems built at once
            for _, outcome in execute_runs(batch, metrics, verbose, self.ensemble):
                on_outcome(outcome)
