"""Cutting runs into batches and checking they can be sent to a worker."""

from __future__ import annotations

import pickle
from typing import Any, Sequence

from cosim.errors import CosimError
from cosim.pipeline.runs import RunSpec


class DispatchError(CosimError):
    """A run or the metric list cannot be sent to a worker process."""


def batch_size(n_runs: int, n_workers: int, max_batch: int = 25) -> int:
    """Runs per batch: about 4 batches per worker (load balance), at most ``max_batch``.

    Small batches balance the load and lose little work when a worker dies; large ones
    amortise the per-message cost of short runs.
    """
    return max(1, min(max_batch, n_runs // (4 * max(1, n_workers))))


def batches(runs: Sequence[RunSpec], size: int) -> list[list[RunSpec]]:
    return [list(runs[i:i + size]) for i in range(0, len(runs), size)]


def picklable(obj: Any, what: str) -> bytes:
    """``pickle.dumps(obj)``, or a DispatchError naming ``what`` and the reason."""
    try:
        return pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as exc:  # pickle raises PicklingError, TypeError, AttributeError...
        raise DispatchError(f"{what} cannot be sent to a worker process: "
                            f"{type(exc).__name__}: {exc}") from exc
