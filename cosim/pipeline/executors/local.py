"""The local executor: a small pool of worker processes that survives a worker crash.

Each worker is a process of its own (forkserver on Linux, spawn elsewhere) joined to
the parent by a private pipe. The parent sends a batch of runs; the worker executes
them in order and sends each outcome back as soon as it has it, synchronously, so
when a worker dies (an FMU that segfaults or aborts) the parent knows exactly which
runs of the batch finished: the first unfinished one is the culprit and is recorded
as ``failed`` with the signal, the rest of the batch goes back to the queue, and a
fresh worker takes the dead one's place. ``concurrent.futures.ProcessPoolExecutor``
cannot do this: one dead worker breaks the whole pool.

A run that overruns its wall-clock limit (:mod:`cosim.pipeline.executors.watchdog`:
``experiment.timeout``, else ``run_timeout``) has its worker killed and is recorded as
``failed`` with where it was (the worker's master publishes its phase and time in a
shared cell). A pipeline of one run starts neither the pool nor the fork server: its
single worker is forked from this process (against seconds for a fork server importing it
all again), and keeps the isolation and the limit. Workers ask the kernel to kill
them when their parent dies, so none outlives a killed pipeline.

That single worker is forked as soon as the pipeline is known to have one run (``warm_up``),
before the FMUs are built and the systems checked, and imports pyarrow and the run's modules
on the other core while this process checks; it is sent the run only once the checks have
passed. After its run it also encodes the consolidated tables (``consolidated_files``), so
that the parent of a one-run pipeline imports no pyarrow (no process of it imports pandas:
the tables are made with pyarrow alone, :mod:`cosim.results.encode`).

The parent is the only writer of results (``on_outcome`` runs in the parent; a worker's
tables arrive as Parquet bytes).
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import time
from collections import deque
from multiprocessing.connection import wait
from typing import Any, Callable, Sequence

from cosim.errors import CosimError
from cosim.metrics import MetricSpec
from cosim.pipeline.ensemble import EnsembleOptions, split_after_crash
from cosim.pipeline.execute import RunOutcome, failed_outcome
from cosim.pipeline.executors.batching import DispatchError, batch_size, batches, picklable
from cosim.pipeline.executors.watchdog import default_limit, run_limit, timeout_error
from cosim.pipeline.executors.worker import (_READY, RUN_MODULES, _ask_consolidated, _context, _Idle, _Worker,
                                             _worker_environment, death_reason, import_ahead)
from cosim.pipeline.runs import RunSpec
from cosim.results import load_writer

__all__ = ["LocalExecutor", "death_reason"]


class LocalExecutor:
    """Execute runs in worker processes on this machine.

    Parameters
    ----------
    workers : int, optional
        Worker processes; default one per core (never more than there are batches).
    batch : int, optional
        Runs per message; default :func:`~cosim.pipeline.executors.batching.batch_size`.
    run_timeout : float, optional
        Wall-clock limit of a run without ``experiment.timeout``, s; 0 = none; default
        :func:`~cosim.pipeline.executors.watchdog.default_limit` (600 s when there is
        more than one run, none for a single run).
    """

    def __init__(self, workers: int | None = None, batch: int | None = None,
                 ensemble: EnsembleOptions | None = None, run_timeout: float | None = None) -> None:
        self.workers = workers
        self.ensemble = ensemble or EnsembleOptions()
        self.batch = batch
        self.run_timeout = run_timeout
        #: CPU seconds used by the workers that exited normally (not the ones that died)
        self.worker_cpu_s = 0.0
        self._ahead: _Worker | None = None  # the worker forked by warm_up(1), until it is used
        self._finisher: _Worker | None = None  # a one-run pipeline's worker, after its run
        #: modules this process imports once the runs are dispatched, while the workers run
        #: (``cosim run`` names the report's when it writes one)
        self.imports_while_running: tuple[str, ...] = ()

    def release(self) -> None:
        """End the worker that :meth:`warm_up` forked ahead if no run has taken it, and the
        one kept after a single run for :meth:`consolidated_files`."""
        self._drop_ahead()
        self.release_finisher()

    def _drop_ahead(self) -> None:
        ahead, self._ahead = self._ahead, None
        if ahead is not None:  # it has only imported: nothing to wait for
            ahead.kill(now=True)

    def warm_up(self, n_runs: int | None = None, preload: Sequence[str] = ()) -> None:
        """Start the workers' imports now, while the caller checks the pipeline, instead of
        when the first worker is needed.

        More than one run (or ``n_runs`` None): start the fork server (it imports numpy,
        FMPy, the blocks... and ``preload``). One run: import ``preload`` here (the modules the run's blocks
        import, e.g. SciPy for an LQR design: this process's checks build the blocks too,
        and the worker inherits them), then fork the single worker, which imports
        :data:`RUN_MODULES` on the other core while this process checks the pipeline and
        then waits for the run (never stepped before the checks have passed: it is sent
        only then). :meth:`release` ends it if no run comes.
        """
        if n_runs is not None and n_runs <= 1:
            self.release()
            if n_runs == 1 and sys.platform.startswith("linux"):
                import_ahead(preload)
                self._ahead = _Worker(_context(fork=True), None, RUN_MODULES)
            return
        if sys.platform.startswith("linux"):
            from multiprocessing import forkserver

            _context(preload=preload)
            with _worker_environment():
                forkserver.ensure_running()

    def _limit(self, w: "_Worker", default: float | None) -> float | None:
        """Seconds the worker may spend since its last outcome: the current run's limit, or
        with ensembles (members finish together) the sum of its undone runs' limits."""
        if not self.ensemble.enabled:
            return run_limit(w.current, default)
        limits = [run_limit(r, default) for i, r in enumerate(w.batch) if i not in w.done]
        return None if any(x is None for x in limits) else float(sum(limits))  # type: ignore[arg-type]

    def __call__(self, runs: Sequence[RunSpec], metrics: list[MetricSpec],
                 on_outcome: Callable[[RunOutcome], None], verbose: bool = False) -> None:
        self.release_finisher()
        ahead = self._ahead  # release() ends it until it is taken, whatever raises first
        if ahead is not None and (len(runs) != 1 or not ahead.process.is_alive()):
            self._drop_ahead()
            ahead = None
        if not runs:
            return
        n = self.workers or os.cpu_count() or 1
        size = self.batch or batch_size(len(runs), n, max_batch=self.ensemble.batch_cap(),
                                        per_worker=self.ensemble.batches_per_worker())
        queue: deque[list[RunSpec]] = deque(batches(runs, size))
        n = min(n, len(queue))
        init = picklable((metrics, verbose, self.ensemble), "the pipeline's metric list")
        ctx = _context(fork=len(runs) == 1)
        default = default_limit(self.run_timeout, len(runs))
        pool: list[_Worker] = []
        lost = 0  # workers in a row that died before taking a batch
        dispatched = False
        keep = ahead is not None  # warm_up(1) was called (run_pipeline): keep it to consolidate
        try:
            if ahead is not None:  # forked by warm_up(1): ready once imported, then takes the init
                pool = [ahead]
                ahead = self._ahead = None
                try:
                    wait([pool[0].conn, pool[0].process.sentinel])
                    if pool[0].conn.recv_bytes() != _READY:
                        raise OSError("worker not ready")
                    pool[0].conn.send_bytes(init)
                except (OSError, EOFError):  # it died while it imported: a fresh one takes its place
                    pool[0].kill()
                    pool = [_Worker(ctx, init)]
            else:
                pool = [_Worker(ctx, init) for _ in range(n)]
            while True:
                for k, w in enumerate(pool):
                    if not queue or w.busy:
                        continue
                    if isinstance(w, _Idle) or not w.process.is_alive():  # died while idle
                        w.kill()
                        w = pool[k] = _Worker(ctx, init)
                    batch = queue.popleft()
                    try:
                        w.send(batch, _pickle_batch(batch))
                    except OSError:  # died before taking it: nothing of the batch ran
                        queue.appendleft(batch)
                        code = w.process.exitcode
                        w.kill()
                        lost += 1
                        if lost > 3 * n:
                            raise CosimError(f"local executor: worker processes die before taking "
                                             f"work ({death_reason(code)})") from None
                        pool[k] = _Worker(ctx, init)
                busy = [w for w in pool if w.busy]
                if not busy:
                    break
                if not dispatched:  # what this process needs next, imported while the workers run
                    dispatched = True
                    self._import_while_running(len(runs))
                deadlines = [(w.since + lim, w, lim) for w in busy
                             if (lim := self._limit(w, default)) is not None]
                wake = min((d for d, _, _ in deadlines), default=None)
                ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy],
                                 None if wake is None else max(0.0, wake - time.monotonic())))
                now = time.monotonic()
                for d, w, lim in deadlines:
                    if now < d or w.conn in ready:
                        continue
                    k = pool.index(w)
                    batch = w.batch
                    for i, outcome in w.receive():  # what it finished just before
                        on_outcome(outcome)
                    if not w.busy:
                        continue
                    left = [r for i, r in enumerate(batch) if i not in w.done]
                    if self.ensemble.enabled and len(left) > 1:
                        # an ensemble overran: which member hangs is unknown, so each undone
                        # run is tried again alone, under its own limit
                        w.kill(now=True)
                        queue.extendleft([r] for r in reversed(left))
                    else:
                        run = w.current
                        message = timeout_error(run, lim, w.cell)  # read before the kill
                        w.kill(now=True)
                        on_outcome(failed_outcome(run, message, wall_s=now - w.since))
                        if left[1:]:
                            queue.appendleft(left[1:])
                    pool[k] = _Worker(ctx, init) if queue else _Idle()
                for k, w in enumerate(pool):
                    if not w.busy or (w.conn not in ready and w.process.sentinel not in ready):
                        continue
                    batch = w.batch
                    for i, outcome in w.receive():
                        lost = 0
                        on_outcome(outcome)
                    if w.process.is_alive():
                        continue
                    w.process.join()
                    if w.busy:  # died inside its batch: blame the run it was executing
                        left = [r for i, r in enumerate(batch) if i not in w.done]
                        blame, again = split_after_crash(left, self.ensemble)
                        if blame is not None:
                            on_outcome(failed_outcome(blame, death_reason(w.process.exitcode)))
                        queue.extendleft(reversed(again))
                    w.conn.close()
                    pool[k] = _Worker(ctx, init) if queue else _Idle()
        except BaseException as exc:
            self._drop_ahead()
            for w in pool:
                w.kill(now=True)
            if isinstance(exc, KeyboardInterrupt):  # Ctrl-C / SIGTERM: end the whole tree now
                stop_forkserver()
            raise
        if keep and len(pool) == 1 and isinstance(pool[0], _Worker) and pool[0].process.is_alive():
            # it has pyarrow loaded: it encodes the consolidated tables, so that this process
            # needs none (consolidated_files); release() ends it
            self._finisher = pool[0]
            return
        self.worker_cpu_s += sum(w.stop(timeout=5.0) for w in pool)
        for w in pool:
            w.kill()

    def _import_while_running(self, n_runs: int) -> None:
        """Import :attr:`imports_while_running`, and the results writer's pyarrow unless a
        single run's worker encodes the consolidated tables (consolidated_files)."""
        if n_runs > 1:
            load_writer()
        import_ahead(self.imports_while_running)

    def release_finisher(self) -> None:
        """End the worker kept after a one-run call (a second call does not use it)."""
        done, self._finisher = self._finisher, None
        if done is not None:
            self.worker_cpu_s += done.stop(timeout=5.0)
            done.kill()

    def consolidated_files(self, store: Any, run_ids: list[str],
                           labels: dict[str, dict[str, Any]]) -> dict[str, bytes] | None:
        """The files :meth:`ResultStore.finalize` would write, encoded by the worker of a
        one-run pipeline (kept for this after its run); None: the caller consolidates (an
        interrupted or crashed run: with pyarrow, about 0.2 s to import)."""
        w = self._finisher
        if w is not None and w.process.is_alive():
            return _ask_consolidated(w, store, run_ids, labels)
        return None


def stop_forkserver() -> None:
    """Kill the fork server and the resource tracker (both started again on demand), rather
    than wait for them to notice that their parent has gone: a loaded machine takes seconds
    to unwind their imports."""
    if not sys.platform.startswith("linux"):
        return
    from multiprocessing import forkserver, resource_tracker

    # the fork server's pipe closes with _stop(); the resource tracker ends only when every
    # holder of its pipe has gone, so it is ended too (no worker is left whose semaphores
    # it could still need to clean up)
    _kill_helper(forkserver._forkserver, "_forkserver_pid")
    _kill_helper(resource_tracker._resource_tracker, "_pid")


def _kill_helper(helper: object, pid_attr: str) -> None:
    """SIGKILL a multiprocessing helper process and let it forget it (restarted on demand)."""
    pid = getattr(helper, pid_attr, None)
    if not pid:
        return
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    try:
        helper._stop()  # type: ignore[attr-defined]  # reaps and forgets it (private, since 3.8)
    except (OSError, AttributeError, ChildProcessError):
        pass


def _pickle_batch(batch: list[RunSpec]) -> bytes:
    try:
        return pickle.dumps(batch, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:
        for run in batch:  # name the run that cannot travel
            picklable(run, f"run {run.run_id} (variant {run.variant})")
        raise DispatchError("a batch of runs cannot be sent to a worker process")
