"""The serial executor: every run in the calling process, one after the other."""

from __future__ import annotations

from typing import Callable, Sequence

from cosim.metrics import MetricSpec
from cosim.pipeline.execute import RunOutcome, execute_run
from cosim.pipeline.runs import RunSpec


class SerialExecutor:
    """Execute runs in this process (no isolation: an FMU crash ends the pipeline)."""

    def __call__(self, runs: Sequence[RunSpec], metrics: list[MetricSpec],
                 on_outcome: Callable[[RunOutcome], None], verbose: bool = False) -> None:
        for run in runs:
            on_outcome(execute_run(run, metrics, verbose))
