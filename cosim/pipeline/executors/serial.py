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

With ensembles on, the helper thread simulates a chunk of runs (grouped into ensembles
by :func:`~cosim.pipeline.ensemble.execute_runs`) and the limit applies to the chunk as
the sum of its runs' limits: an ensemble of N members may take as long as N runs. Runs of
a chunk not delivered by then are tried again one at a time, each under its own limit.
"""

from __future__ import annotations

import threading
from collections import deque
import time
from typing import Callable, Sequence

from cosim.master import progress
from cosim.metrics import MetricSpec
from cosim.pipeline.ensemble import EnsembleOptions, execute_runs
from cosim.pipeline.execute import RunOutcome, failed_outcome
from cosim.pipeline.executors.batching import batches
from cosim.pipeline.executors.watchdog import default_limit, run_limit, timeout_error
from cosim.pipeline.runs import RunSpec
from cosim.results import load_writer

_POLL_S = 0.1  # how often the waiting thread looks at the clock (and takes Ctrl-C)


class SerialExecutor:
    """Execute runs in this process (no isolation: an FMU crash ends the pipeline).

    Parameters
    ----------
    ensemble : EnsembleOptions, optional
        How runs of one structure are grouped into ensembles (default: automatic).
    run_timeout : float, optional
        Wall-clock limit of a run without ``experiment.timeout``, s (0 = none); see
        :func:`~cosim.pipeline.executors.watchdog.default_limit`.
    """

    #: the pipeline consolidates its results after each run (a crash keeps what finished)
    consolidates_each_run = True

    def __init__(self, ensemble: EnsembleOptions | None = None, run_timeout: float | None = None) -> None:
        self.ensemble = ensemble or EnsembleOptions()
        self.run_timeout = run_timeout

    def __call__(self, runs: Sequence[RunSpec], metrics: list[MetricSpec],
                 on_outcome: Callable[[RunOutcome], None], verbose: bool = False) -> None:
        if runs:  # the tables' modules, imported before any run's clock starts (as a worker has them)
            load_writer()
        default = default_limit(self.run_timeout, len(runs))
        size = 1000 if self.ensemble.enabled else 1  # a chunk bounds the systems built at once
        cell = bytearray(8 * progress.SIZE)
        progress.attach(cell)
        queue = deque(batches(runs, size))
        while queue:
            chunk = queue.popleft()
            progress.cell()[2] = progress.IDLE
            done: list[tuple[int, RunOutcome]] = []

            def work(chunk: list[RunSpec] = chunk, done: list[tuple[int, RunOutcome]] = done) -> None:
                for i, outcome in execute_runs(chunk, metrics, verbose, self.ensemble):
                    done.append((i, outcome))  # list.append is atomic under the GIL

            worker = threading.Thread(target=work, name=f"cosim-runs-{chunk[0].run_id}", daemon=True)
            limits = [run_limit(r, default) for r in chunk]
            limit = None if any(x is None for x in limits) else sum(limits)  # type: ignore[arg-type]
            t0 = time.monotonic()
            worker.start()
            delivered = 0
            while True:
                worker.join(_POLL_S)
                while delivered < len(done):
                    on_outcome(done[delivered][1])
                    delivered += 1
                if not worker.is_alive():
                    break
                if limit is not None and time.monotonic() - t0 > limit:
                    finished = {i for i, _ in done[:delivered]}
                    left = [run for i, run in enumerate(chunk) if i not in finished]
                    if len(left) > 1:
                        # an ensemble overran: which member hangs is unknown, so each undone
                        # run is tried again alone, under its own limit
                        queue.extendleft([r] for r in reversed(left))
                    else:
                        message = timeout_error(left[0], limits[chunk.index(left[0])] or limit, cell) + \
                            " (serial executor: abandoned, not killed)"
                        on_outcome(failed_outcome(left[0], message, wall_s=time.monotonic() - t0))
                    # a fresh cell: the abandoned run may still write into the old one
                    cell = bytearray(8 * progress.SIZE)
                    progress.attach(cell)
                    break
