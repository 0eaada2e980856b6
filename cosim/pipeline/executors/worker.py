"""The worker side of the local executor: the worker process's loop and the parent's handle on it.

A worker receives its init (metrics, verbose, ensemble options), then pickled batches of
runs, and sends one ``(index, outcome)`` per run as soon as it has it; ``("consolidate",
...)`` asks it for the Parquet bytes of the consolidated tables (the worker of a one-run
pipeline has pyarrow loaded, its parent has not); ``b""`` stops it. A worker forked ahead
of its run (``init`` None) first imports its modules, says it is ready, and takes the init
as its first message. No worker imports pandas: a run's tables are made from its arrays
with pyarrow alone (:mod:`cosim.results.encode`).
"""

from __future__ import annotations

import importlib
import multiprocessing as mp
import os
import pickle
import signal
import sys
import time
from contextlib import contextmanager
from multiprocessing.connection import Connection, wait
from typing import Any, Iterator, Sequence

from cosim.master import progress
from cosim.pipeline.ensemble import execute_runs
from cosim.pipeline.execute import RunOutcome, failed_outcome
from cosim.pipeline.executors.watchdog import die_with_parent
from cosim.pipeline.runs import RunSpec
from cosim.results.encode import pandas_version

_STOP = b""
_READY = b"ready"
_PRELOAD = ["cosim.pipeline.executors.preload"]
#: what every run's worker imports to run, tabulate and encode (the blocks come on top):
#: a worker forked ahead of a single run imports them beside the parent's checks
RUN_MODULES = ("pyarrow.parquet", "cosim.pipeline.ensemble", "cosim.metrics.table", "cosim.results.encode")


def import_ahead(names: Sequence[str]) -> None:
    """Import ``names`` now, as a head start; a module that fails is left to its user, who
    imports it again where it is needed and says why."""
    for name in names:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 - only a head start
            pass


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
    from cosim.fmi.model_description import quiet_validation_warnings

    quiet_validation_warnings()  # the parent warned about each FMU while checking
    progress.attach(cell)
    here = progress.cell()
    import_ahead(preload)
    if preload:
        pandas_version()  # what the encoder looks up once (for the files' metadata), ahead too
    if init is None:
        try:
            conn.send_bytes(_READY)  # the run's clock starts after the imports, as for any worker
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
        if isinstance(batch, tuple):  # ("consolidate", ...): see LocalExecutor.consolidated_files
            try:
                conn.send_bytes(pickle.dumps(_encode_consolidated(*batch[1:])))
            except (BrokenPipeError, OSError):
                return
            continue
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


def _encode_consolidated(root: str, written: dict[str, Any], run_ids: list[str],
                         labels: dict[str, dict[str, Any]]) -> dict[str, bytes] | None:
    """The consolidated tables' files (:meth:`ResultStore.encode_consolidated`), None if
    they cannot be made here (the parent then makes them and reports why)."""
    from cosim.results import ResultStore

    try:
        store = ResultStore(root)
        store._written.update(written)  # the runs the parent has just written, as it holds them
        return store.encode_consolidated(run_ids, labels)
    except Exception:  # noqa: BLE001 - the parent's own consolidation raises it again, in its place
        return None


def _ask_consolidated(w: "_Worker", store: Any, run_ids: list[str],
                      labels: dict[str, dict[str, Any]]) -> dict[str, bytes] | None:
    """The consolidated tables' files, encoded by the idle worker ``w`` (None if it cannot)."""
    written = {rid: store._written[rid] for rid in run_ids if rid in store._written}
    try:
        w.conn.send_bytes(pickle.dumps(("consolidate", str(store.root), written, list(run_ids), labels),
                                       protocol=pickle.HIGHEST_PROTOCOL))
        wait([w.conn, w.process.sentinel], 60.0)
        if not w.conn.poll():
            return None
        return pickle.loads(w.conn.recv_bytes())
    except (OSError, EOFError, pickle.PickleError):
        return None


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


def _context(fork: bool = False, preload: Sequence[str] = ()) -> mp.context.BaseContext:
    """The start method of workers; ``preload``: modules a fork server started from here
    imports too (the blocks' ``preload_modules``)."""
    if sys.platform.startswith("linux") and fork:  # one worker: a copy of this process
        return mp.get_context("fork")
    if sys.platform.startswith("linux"):
        ctx = mp.get_context("forkserver")
        # workers fork from a server that has already imported numpy, pyarrow, fmpy...
        ctx.set_forkserver_preload(_PRELOAD + [m for m in preload if m not in _PRELOAD])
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


class _Idle:
    """Placeholder for a worker slot that has nothing left to do."""

    busy = False

    def stop(self, timeout: float) -> float:
        return 0.0

    def kill(self) -> None:
        pass

    def send(self, batch: Any, data: bytes) -> None:  # pragma: no cover - never busy
        raise AssertionError("idle slot")
