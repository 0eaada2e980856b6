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
single worker is forked from this process, which has imported everything by then (measured
about 0.1 s more than running the run in a thread of this process, against seconds for a
fork server importing it all again), and keeps the isolation and the limit. Workers ask the kernel to kill
them when their parent dies, so none outlives a killed pipeline.

The parent is the only writer of results (``on_outcome`` runs in the parent).
"""

from __future__ import annotations

import importlib
import multiprocessing as mp
import os
import pickle
import signal
import sys
import time
from collections import deque
from contextlib import contextmanager
from multiprocessing.connection import Connection, wait
from typing import Any, Callable, Iterator, Sequence

from cosim.errors import CosimError
from cosim.master import progress
from cosim.metrics import MetricSpec
from cosim.pipeline.ensemble import EnsembleOptions, execute_runs, split_after_crash
from cosim.pipeline.execute import RunOutcome, failed_outcome
from cosim.pipeline.executors.batching import DispatchError, batch_size, batches, picklable
from cosim.pipeline.executors.watchdog import default_limit, die_with_parent, run_limit, timeout_error
from cosim.pipeline.runs import RunSpec
from cosim.results import load_writer

_STOP = b""
_PRELOAD = ["cosim.pipeline.executors.preload"]
#: what every run's worker imports to run, tabulate and encode (the blocks come on top):
#: a worker forked ahead of a single run imports them beside the parent's checks
RUN_MODULES = ("pandas", "pyarrow.parquet", "cosim.pipeline.ensemble", "cosim.metrics.table")


def _worker_main(conn: Connection, init: bytes | None, cell: Any, preload: Sequence[str] = ()) -> None:
    """Worker loop: receive a pickled batch, send ``(index, outcome)`` per run; b"" stops.

    ``preload``: modules imported first (a worker forked ahead of its run imports them
    while the parent checks the pipeline); ``init`` None: it is the first message.
    """
    # Ctrl-C reaches the whole process group: the parent decides, the workers ignore it;
    # SIGTERM (from the parent) ends a worker at once, also inside an FMU call
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent()
    progress.attach(cell)
    here = progress.cell()
    for name in preload:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 - only a head start: the run imports it again and says why
            pass
    if init is None:
        try:
            init = conn.recv_bytes()
        except (EOFError, OSError):  # the parent is gone, or had nothing for it
            return
        if init == _STOP:
            return
    metrics, verbose, ensemble = pickle.loads(init)
    while True:
        try:
            data = conn.recv_bytes()
        except (EOFError, OSError):  # the parent is gone
            return
        if data == _STOP:  # report the CPU time this worker used (for benchmarks), then exit
            t = os.times()
            try:
                conn.send_bytes(pickle.dumps(("cpu_s", t.user + t.system)))
            except OSError:
                pass
            return
        batch = pickle.loads(data)
        here[2] = progress.IDLE  # building the systems until a master starts
        for i, outcome in execute_runs(batch, metrics, verbose, ensemble):  # encoded: the writer only writes
            run = batch[i]
            here[2] = progress.IDLE
            try:
                msg = pickle.dumps((i, outcome), protocol=pickle.HIGHEST_PROTOCOL)
            except Exception as exc:  # e.g. a metric value pickle cannot take
                msg = pickle.dumps((i, failed_outcome(run, f"result cannot be sent back: "
                                                           f"{type(exc).__name__}: {exc}")))
            try:
                conn.send_bytes(msg)
            except (BrokenPipeError, OSError):
                return


def death_reason(exitcode: int | None) -> str:
    """Why a worker process ended, e.g. ``worker died with signal SIGSEGV``."""
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = str(-exitcode)
        return f"worker died with signal {name}"
    return f"worker exited with code {exitcode}"


# One worker per core: a multi-threaded BLAS in every worker oversubscribes the cores and
# makes the many tiny solves of a run (LQR design, ...) several times slower.
_SINGLE_THREADED = {v: "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


def _context(fork: bool = False) -> mp.context.BaseContext:
    if sys.platform.startswith("linux") and fork:  # one worker: a copy of this process
        return mp.get_context("fork")
    if sys.platform.startswith("linux"):
        ctx = mp.get_context("forkserver")
        # workers fork from a server that has already imported numpy, pandas, fmpy...
        ctx.set_forkserver_preload(_PRELOAD)
        return ctx
    return mp.get_context("spawn")


@contextmanager
def _worker_environment() -> Iterator[None]:
    """Single-threaded BLAS for processes started inside (unless the user chose a value)."""
    added = {k: v for k, v in _SINGLE_THREADED.items() if k not in os.environ}
    os.environ.update(added)
    try:
        yield
    finally:
        for k in added:
            os.environ.pop(k, None)


class _Worker:
    """One worker process and the batch it is executing."""

    def __init__(self, ctx: mp.context.BaseContext, init: bytes | None, preload: Sequence[str] = ()) -> None:
        parent, child = ctx.Pipe(duplex=True)
        self.cell = ctx.RawArray("d", progress.SIZE)
        self.process = ctx.Process(target=_worker_main, args=(child, init, self.cell, tuple(preload)),
                                   daemon=True, name="cosim-worker")
        # a forked child inherits unflushed output and would write it again at its exit
        sys.stdout.flush()
        sys.stderr.flush()
        with _worker_environment():  # the forkserver starts with the first worker
            self.process.start()
        child.close()
        self.conn = parent
        self.batch: list[RunSpec] = []
        self.done: set[int] = set()
        self.since = 0.0  # time.monotonic() at which the current run started

    @property
    def current(self) -> RunSpec:
        """The run the worker is executing (runs of a batch execute in order)."""
        return self.batch[len(self.done)]

    @property
    def busy(self) -> bool:
        return bool(self.batch)

    def send(self, batch: list[RunSpec], data: bytes) -> None:
        self.conn.send_bytes(data)
        self.batch, self.done = batch, set()
        self.since = time.monotonic()

    def receive(self) -> list[tuple[int, RunOutcome]]:
        """Every outcome the worker has sent so far (without blocking on a dead worker)."""
        got = []
        try:
            while self.conn.poll():
                got.append(pickle.loads(self.conn.recv_bytes()))
        except (EOFError, OSError):
            pass
        for i, _ in got:
            self.done.add(i)
        if got:
            self.since = time.monotonic()
        if len(self.done) == len(self.batch):
            self.batch, self.done = [], set()
        return got

    def stop(self, timeout: float) -> float:
        """Ask the worker to exit; returns the CPU seconds it reports (0 if none)."""
        cpu = 0.0
        if self.process.is_alive():
            try:
                self.conn.send_bytes(_STOP)
                if self.conn.poll(timeout):
                    cpu = float(pickle.loads(self.conn.recv_bytes())[1])
            except (OSError, EOFError):
                pass
            self.process.join(timeout)
        return cpu

    def kill(self, now: bool = False) -> None:
        if now and self.process.is_alive():
            self.process.kill()
            self.process.join(2.0)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(2.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(2.0)
        self.conn.close()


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

    def cancel_warm_up(self) -> None:
        """End the worker that :meth:`warm_up` forked ahead, if no run has taken it."""
        ahead, self._ahead = self._ahead, None
        if ahead is not None:  # it has only imported: nothing to wait for
            ahead.kill(now=True)

    def warm_up(self, n_runs: int | None = None, preload: Sequence[str] = ()) -> None:
        """Start the workers' imports now, while the caller checks the pipeline, instead of
        when the first worker is needed.

        More than one run (or ``n_runs`` None): start the fork server (it imports numpy,
        FMPy, the blocks...). One run: fork its single worker from this process now; it
        imports :data:`RUN_MODULES` and ``preload`` (the modules the run's blocks import,
        e.g. SciPy for an LQR design) on the other core, then waits for the run (never
        stepped before the checks have passed: it is sent only then). :meth:`cancel_warm_up`
        ends it if no run comes.
        """
        if n_runs is not None and n_runs <= 1:
            self.cancel_warm_up()
            if n_runs == 1 and sys.platform.startswith("linux"):
                self._ahead = _Worker(_context(fork=True), None, (*RUN_MODULES, *preload))
            return
        if sys.platform.startswith("linux"):
            from multiprocessing import forkserver

            _context()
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
        ahead, self._ahead = self._ahead, None
        if ahead is not None and (len(runs) != 1 or not ahead.process.is_alive()):
            ahead.kill(now=True)
            ahead = None
        if not runs:
            return
        n = self.workers or os.cpu_count() or 1
        size = self.batch or batch_size(len(runs), n, max_batch=self.ensemble.batch_cap())
        queue: deque[list[RunSpec]] = deque(batches(runs, size))
        n = min(n, len(queue))
        init = picklable((metrics, verbose, self.ensemble), "the pipeline's metric list")
        ctx = _context(fork=len(runs) == 1)
        default = default_limit(self.run_timeout, len(runs))
        pool: list[_Worker] = []
        lost = 0  # workers in a row that died before taking a batch
        dispatched = False
        try:
            if ahead is not None:  # forked by warm_up(1): its first message is the init
                pool = [ahead]
                ahead = None
                try:
                    pool[0].conn.send_bytes(init)
                except OSError:  # it died while it waited: a fresh one takes its place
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
                if not dispatched:  # what this process writes with, imported while the workers run
                    dispatched = True
                    load_writer()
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
            if ahead is not None:
                ahead.kill(now=True)
            for w in pool:
                w.kill(now=True)
            if isinstance(exc, KeyboardInterrupt):  # Ctrl-C / SIGTERM: end the whole tree now
                _stop_forkserver()
            raise
        self.worker_cpu_s += sum(w.stop(timeout=5.0) for w in pool)
        for w in pool:
            w.kill()


def _stop_forkserver() -> None:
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


class _Idle:
    """Placeholder for a worker slot that has nothing left to do."""

    busy = False

    def stop(self, timeout: float) -> float:
        return 0.0

    def kill(self) -> None:
        pass

    def send(self, batch: Any, data: bytes) -> None:  # pragma: no cover - never busy
        raise AssertionError("idle slot")


def _pickle_batch(batch: list[RunSpec]) -> bytes:
    try:
        return pickle.dumps(batch, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:
        for run in batch:  # name the run that cannot travel
            picklable(run, f"run {run.run_id} (variant {run.variant})")
        raise DispatchError("a batch of runs cannot be sent to a worker process")
