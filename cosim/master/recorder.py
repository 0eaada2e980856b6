"""Recording of the selected bus signals on the communication grid."""

from __future__ import annotations

from typing import Callable

import numpy as np


class Recorder:
    """Rows of the recorded signals, written from the bus at chosen grid points.

    Parameters
    ----------
    bus : ndarray
        The signal bus values (read, never written).
    index : ndarray of int
        Bus index of each recorded column.
    n_steps : int
        Number of communication steps N of the run (grid points 0..N).
    every : int
        Record every n-th grid point; the last one is always recorded.

    Attributes
    ----------
    grid : list of int
        The grid indices k that are recorded, increasing.
    row : callable
        ``row(r)`` copies the bus into row r of the table (no allocation).
    """

    def __init__(self, bus: np.ndarray, index: np.ndarray, n_steps: int, every: int) -> None:
        rows = list(range(0, n_steps + 1, max(1, every)))
        if rows[-1] != n_steps:
            rows.append(n_steps)
        self.grid = rows
        self.row, self._table = _writer(bus, index, len(rows))

    def times(self, start: float, step: float) -> np.ndarray:
        """Recorded times in s, ``start + k * step`` (never accumulated)."""
        return start + np.array(self.grid) * step

    def table(self) -> np.ndarray:
        """The recorded values, shape (len(grid), len(index))."""
        return self._table()


def _writer(bus: np.ndarray, idx: np.ndarray, n_rows: int) -> tuple[Callable[[int], None], Callable[[], np.ndarray]]:
    """A row writer for the recorded signals and a function giving the final table.

    A contiguous selection is copied as one slice; a small bus is copied whole and
    the columns picked at the end; otherwise the elements are gathered per row.
    """
    if idx.size and np.all(np.diff(idx) == 1):
        src = bus[idx[0]:idx[-1] + 1]
        rec = np.empty((n_rows, idx.size))

        def row(r: int) -> None:
            rec[r] = src
        return row, lambda: rec
    if bus.size <= max(64, 2 * idx.size):
        full = np.empty((n_rows, bus.size))

        def row(r: int) -> None:
            full[r] = bus
        return row, lambda: np.ascontiguousarray(full[:, idx])
    rec = np.empty((n_rows, idx.size))

    def row(r: int) -> None:
        np.take(bus, idx, out=rec[r])
    return row, lambda: rec
