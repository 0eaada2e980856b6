"""Cutting runs into batches and checking they can be sent to a worker."""

from __future__ import annotations

import pickle
from typing import Any, Sequence

from cosim.errors import CosimError
from cosim.pipeline.runs import RunSpec


class DispatchError(CosimError):
    """A run or the metric list cannot be sent to a worker process."""


def batch_size(n_runs: int, n_workers: int, max_batch: int = 25, per_worker: int = 4) -> int:
    """Runs per batch: about ``per_worker`` batches per worker (load balance), at most ``max_batch``.

    Small batches balance the load and lose little work when a worker dies; large ones
    amortise the per-message cost of short runs, and, with ensembles, the per-round cost
    of a batch's event location over more members (see
    :meth:`~cosim.pipeline.ensemble.EnsembleOptions.batches_per_worker`).
    """
    return max(1, min(max_batch, n_runs // (per_worker * max(1, n_workers))))


def batches(runs: Sequence[RunSpec], size: int) -> list[list[RunSpec]]:
    """``runs`` cut into batches of at most ``size``, a new batch at every change of variant.

    Runs of different variants seldom share a structure, so one batch holding the end of one
    variant and the start of the next would become two small ensembles in the worker.
    """
    out: list[list[RunSpec]] = []
    for run in runs:
        if not out or len(out[-1]) >= size or run.variant != out[-1][-1].variant:
            out.append([])
        out[-1].append(run)
    return out


def picklable(obj: Any, what: str) -> bytes:
    """``pickle.dumps(obj)``, or a DispatchError naming ``what`` and the reason."""
    try:
        return pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as exc:  # pickle raises PicklingError, TypeError, AttributeError...
        raise DispatchError(f"{what} cannot be sent to a worker process: "
                            f"{type(exc).__name__}: {exc}") from exc
