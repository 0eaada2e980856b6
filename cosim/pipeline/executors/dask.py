"""The Dask executor: batches of runs as tasks on a Dask distributed cluster.

``DaskExecutor(scheduler="tcp://HOST:PORT")`` connects to a running scheduler;
without an address it starts a ``distributed.LocalCluster`` of worker processes
(one thread each: FMUs and the master are not meant to share a process between
threads) and closes it afterwards. A task is :func:`~cosim.pipeline.execute.execute_batch`
over a batch: FMUs are resolved and loaded inside the worker from the run spec
(a plant name is built into the worker's ``.fmu-cache``, a path must be readable there).
Outcomes come back to the caller, the only writer of results.

A worker that dies under a task (an FMU crash) makes Dask reschedule the task and,
after ``allowed-failures`` deaths, give up with ``KilledWorker``; the batch is then
split into single runs so that only the run that kills its worker is recorded as
``failed``. The metric list travels inside each task (it is small), never scattered:
scattered data lives on workers and dies with them, which cancelled the healthy runs
that needed it (``FutureCancelledError``).

Per-run wall-clock limits (``experiment.timeout``, ``--run-timeout``) are not enforced
here: Dask cannot stop a task stuck inside a C call short of restarting its worker.
Use the local executor for pipelines that may hang.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

from cosim.errors import CosimError
from cosim.metrics import MetricSpec
from cosim.pipeline.execute import RunOutcome, execute_batch, failed_outcome
from cosim.pipeline.executors.batching import batch_size, batches, picklable
from cosim.pipeline.runs import RunSpec


class DaskExecutor:
    """Execute runs on a Dask cluster.

    Parameters
    ----------
    scheduler : str, optional
        Scheduler address ``tcp://HOST:PORT``; a local cluster when None.
    workers : int, optional
        Worker processes of the local cluster (default one per core); ignored with ``scheduler``.
    batch : int, optional
        Runs per task (default :func:`~cosim.pipeline.executors.batching.batch_size`).
    timeout : float
        Seconds to wait for the scheduler connection.
    """

    def __init__(self, scheduler: str | None = None, workers: int | None = None,
                 batch: int | None = None, timeout: float = 10.0, ensemble: Any = None,
                 run_timeout: float | None = None) -> None:
        self.ensemble = ensemble
        self.run_timeout = run_timeout  # accepted for a uniform interface; not enforced (see above)
        self.scheduler = scheduler
        self.workers = workers
        self.batch = batch
        self.timeout = timeout

    def _client(self) -> tuple[Any, Any]:
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - dask is a dependency
            raise CosimError("the dask executor needs dask[distributed] installed") from exc
        if self.scheduler is not None:
            try:
                return Client(self.scheduler, timeout=self.timeout), None
            except OSError as exc:
                raise CosimError(f"cannot reach the Dask scheduler at {self.scheduler} within {self.timeout:g} s "
                                 f"(check that `dask scheduler` runs there and that the host and port are "
                                 f"reachable from here; --scheduler-timeout S waits longer)") from exc
        cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster), cluster

    def __call__(self, runs: Sequence[RunSpec], metrics: list[MetricSpec],
                 on_outcome: Callable[[RunOutcome], None], verbose: bool = False) -> None:
        if not runs:
            return
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        picklable((metrics, verbose), "the pipeline's metric list")
        for run in runs:
            picklable(run, f"run {run.run_id} (variant {run.variant})")
        client, cluster = self._client()
        try:
            n = max(1, len(client.scheduler_info().get("workers", {})) or (self.workers or 1))
            size = self.batch or batch_size(len(runs), n, max_batch=self.ensemble.batch_cap(),
                                            per_worker=self.ensemble.batches_per_worker())
            futures = {client.submit(execute_batch, b, metrics, verbose, self.ensemble, pure=False): b
                       for b in batches(runs, size)}
            pending = as_completed(list(futures))
            for fut in pending:
                batch = futures.pop(fut)
                try:
                    outcomes = fut.result()
                except KilledWorker:
                    if len(batch) == 1:
                        on_outcome(failed_outcome(batch[0], "dask worker died while running this run "
                                                            "(KilledWorker)"))
                        continue
                    for run in batch:  # find the run that kills its worker
                        f = client.submit(execute_batch, [run], metrics, verbose, self.ensemble, pure=False)
                        futures[f] = [run]
                        pending.add(f)
                    continue
                except Exception as exc:  # noqa: BLE001 - e.g. a task cancelled with a lost worker
                    if len(batch) > 1 and type(exc).__name__ in ("FutureCancelledError", "CancelledError"):
                        for run in batch:  # not the batch's fault: retry its runs one by one
                            f = client.submit(execute_batch, [run], metrics, verbose, self.ensemble, pure=False)
                            futures[f] = [run]
                            pending.add(f)
                        continue
                    for run in batch:
                        on_outcome(failed_outcome(run, f"dask task failed: {type(exc).__name__}: {exc}"))
                    continue
                for outcome in outcomes:
                    on_outcome(outcome)
        except BaseException:
            client.cancel(list(futures))
            raise
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
