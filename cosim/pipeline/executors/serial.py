"""The serial executor: every run in the calling process, one after the other.

No isolation: an FMU that crashes (SIGSEGV, abort) takes the whole process down. The
runs finished before the crash are stored, and consolidated into ``runs.parquet``
after every run (:attr:`SerialExecutor.consolidates_each_run`), so a crash loses only
the run that crashed; a rerun completes the rest.

Each run executes in a helper thread while the calling thread waits for it, so that
Ctrl-C / SIGTERM and the run's wall-clock limit take effect even while the run is
inside an FMU call that never returns (ctypes releases the interpreter lock there).
Such a run cannot be killed in-process: at its limit it is recorded as ``failed``
("timed out ...") and abandoned, still spinning on a core until the process ends,
and the pipeline goes on with the next run. Use the local executor to have it killed.
"""

from __future__ import annotations

import threading
import time
from typing import Callable, Sequence

from cosim.master import progress
from cosim.metrics import MetricSpec
from cosim.pipeline.execute import RunOutcome, execute_run, failed_outcome
from cosim.pipeline.executors.watchdog import default_limit, run_limit, timeout_error
from cosim.pipeline.runs import RunSpec

_POLL_S = 0.1  # how often the waiting thread looks at the clock (and takes Ctrl-C)


class SerialExecutor:
    """Execute runs in this process (no isolation: an FMU crash ends the pipeline).

    Parameters
    ----------
    run_timeout : float, optional
        Wall-clock limit of a run without ``experiment.timeout``, s (0 = none); see
        :func:`~cosim.pipeline.executors.watchdog.default_limit`.
    """

    #: the pipeline consolidates its results after each run (a crash keeps what finished)
    consolidates_each_run = True

    def __init__(self, run_timeout: float | None = None) -> None:
        self.run_timeout = run_timeout

    def __call__(self, runs: Sequence[RunSpec], metrics: list[MetricSpec],
                 on_outcome: Callable[[RunOutcome], None], verbose: bool = False) -> None:
        default = default_limit(self.run_timeout, len(runs))
        cell = bytearray(8 * progress.SIZE)
        progress.attach(cell)
        for run in runs:
            progress.cell()[2] = progress.IDLE
            result: list[RunOutcome] = []
            worker = threading.Thread(target=lambda r=run: result.append(execute_run(r, metrics, verbose)),
                                      name=f"cosim-run-{run.run_id}", daemon=True)
            t0 = time.monotonic()
            worker.start()
            limit = run_limit(run, default)
            while worker.is_alive():
                worker.join(_POLL_S)
                if limit is not None and worker.is_alive() and time.monotonic() - t0 > limit:
                    message = timeout_error(run, limit, cell) + " (serial executor: abandoned, not killed)"
                    # a fresh cell: the abandoned run may still write into the old one
                    cell = bytearray(8 * progress.SIZE)
                    progress.attach(cell)
                    result.append(failed_outcome(run, message, wall_s=time.monotonic() - t0))
                    break
            if result:
                on_outcome(result[0])
