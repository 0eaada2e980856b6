"""Where the master is: a tiny cell of shared memory a watchdog in another process reads.

A worker process attaches a buffer shared with its parent (:func:`attach`); the master
writes into it while it runs (two float stores per communication step, no call), and
the parent, when it kills a run that overran its time limit, reads where the run was
(:func:`position`): in which phase and at which simulation time. Without an attached
buffer the master writes into a private one, so the hot path has no branch.

Layout, float64: ``[0]`` time at which the current ``doStep`` began, s; ``[1]`` equal
to ``[0]`` once that step returned (the master is then in the blocks); ``[2]`` the
phase code (:data:`PHASES`).
"""

from __future__ import annotations

from typing import Any

#: phase codes: index into this tuple
PHASES = ("idle", "setup", "doStep", "event location", "finish")
IDLE, SETUP, DOSTEP, EVENTS, FINISH = range(len(PHASES))
SIZE = 3  # float64 slots

_cell: memoryview = memoryview(bytearray(8 * SIZE)).cast("d")


def _view(buffer: Any) -> memoryview:
    return memoryview(buffer).cast("B").cast("d")


def attach(buffer: Any) -> None:
    """Let the master of this process write into ``buffer`` (``SIZE`` float64, shared)."""
    global _cell
    _cell = _view(buffer)


def cell() -> memoryview:
    """The cell the master writes into (float64 memoryview of ``SIZE`` slots)."""
    return _cell


def position(buffer: Any) -> tuple[str, float, bool]:
    """``(phase, t, in_fmu)`` read from a shared cell: the phase name, the time in s at
    which the current step began, and whether an FMU call had not returned yet."""
    v = _view(buffer)
    code = int(v[2])
    phase = PHASES[code] if 0 <= code < len(PHASES) else "idle"
    return phase, float(v[0]), v[1] != v[0]
