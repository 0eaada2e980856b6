"""Pieces of the ensemble master: stacked continuous states, member-axis block binding.

An ensemble of N members keeps one bus of shape (N, bus_size); member m's
components are bound to row m exactly as on the one-run path. A vectorised block
is one instance bound to column slices of the whole bus instead: its port arrays
have shape (N, size).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from cosim.blocks.base import Block
from cosim.errors import ConfigError
from cosim.master.bus import Bus
from cosim.master.integrate import SCHEMES, integrate

OnError = Callable[[int, BaseException], None]


class EnsembleStates:
    """The continuous block states of every member, one array X of shape (N, n).

    Member m's block ``x`` is the view ``X[m, slice]``; the integration arithmetic
    is that of :class:`~cosim.master.integrate.ContinuousStates` applied to all rows
    at once (element-wise, so each row equals the one-run result bitwise).

    Parameters
    ----------
    blocks : list of list of Block
        The blocks of each member (same kinds and sizes in every member).
    scheme : str
        ``rk4`` or ``euler``.
    substeps : int
        Integration substeps per advance.
    on_error : callable
        ``on_error(m, exc)``: member m's ``derivatives`` raised.
    """

    def __init__(self, blocks: list[list[Block]], scheme: str, substeps: int, on_error: OnError) -> None:
        if scheme not in SCHEMES:
            raise ConfigError(f"unknown integrator '{scheme}' (choose from {', '.join(SCHEMES)})",
                              key="experiment.integrator")
        if substeps < 1:
            raise ConfigError("substeps must be >= 1", key="experiment.substeps")
        self.scheme, self.substeps, self.on_error = scheme, substeps, on_error
        self.members: list[list[tuple[Block, slice]]] = []
        n = 0
        for member in blocks:
            layout, off = [], 0
            for b in member:
                if b.n_continuous:
                    layout.append((b, slice(off, off + b.n_continuous)))
                    off += b.n_continuous
            self.members.append(layout)
            n = off
        self.n = n
        self.x = np.zeros((len(blocks), n))
        for m, layout in enumerate(self.members):
            for b, sl in layout:
                b.x = self.x[m, sl]
        self.live: tuple[int, ...] = tuple(range(len(blocks)))

    def initialize(self, m: int) -> None:
        """Take member m's ``initial_state()`` of every block."""
        for b, sl in self.members[m]:
            x0 = np.asarray(b.initial_state(), dtype=float).reshape(-1)
            if x0.size != sl.stop - sl.start:
                raise ConfigError(f"block '{b.name}': initial_state has {x0.size} elements, "
                                  f"n_continuous is {sl.stop - sl.start}", key=b.name)
            self.x[m, sl] = x0

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt of every live member's stacked state, shape (N, n); 0 for the others."""
        out = np.zeros_like(x)
        for m in self.live:
            try:
                for b, sl in self.members[m]:
                    out[m, sl] = b.derivatives(t, x[m, sl])
            except Exception as exc:  # fails member m only
                self.on_error(m, exc)
                out[m] = 0.0
        return out

    def row_rhs(self, m: int) -> Callable[[float, np.ndarray], np.ndarray]:
        """dx/dt of member m alone (an exception propagates: the caller fails m)."""
        layout = self.members[m]

        def f(t: float, x: np.ndarray) -> np.ndarray:
            out = np.empty_like(x)
            for b, sl in layout:
                out[sl] = b.derivatives(t, x[sl])
            return out
        return f

    def advance(self, t: float, h: float) -> None:
        """Integrate every member from t over h seconds, in place."""
        integrate(self.x, self.rhs, t, h, self.substeps, self.scheme)

    def advance_member(self, m: int, t: float, h: float) -> None:
        """Integrate member m alone (event location), same arithmetic as :meth:`advance`."""
        integrate(self.x[m], self.row_rhs(m), t, h, self.substeps, self.scheme)


class StateRow:
    """Member m's row of :class:`EnsembleStates`, as an event locator sees ``cont``."""

    def __init__(self, states: EnsembleStates, m: int) -> None:
        self.x = states.x[m]
        self.n = states.n


def bind_member_axis(block: Block, bus: Bus, values: np.ndarray) -> Callable[[], None] | None:
    """Bind a vectorised ``block`` to the whole (N, bus_size) bus ``values``.

    Output ports become column slices of ``values`` (shape (N, size)); an input
    port is a column slice where its sources are one contiguous range, otherwise a
    gathered (N, size) buffer. Returns the gather to call before the block runs
    (None when every input is a slice). ``bus`` is member 0's layout.
    """
    n = values.shape[0]
    src, ports = bus._source_indices(block.name, block)
    gather: Callable[[], None] | None = None
    if src.size == 0:
        buf = np.zeros((n, 0))
    elif np.all(src >= 0) and np.all(np.diff(src) == 1):
        buf = values[:, src[0]:src[-1] + 1]
    else:
        buf = np.zeros((n, src.size))
        connected = np.flatnonzero(src >= 0)
        if connected.size == src.size:
            def gather(buf=buf, src=src, values=values) -> None:
                np.take(values, src, axis=1, out=buf)
        else:
            sel = src[connected]

            def gather(buf=buf, pos=connected, sel=sel, values=values) -> None:
                buf[:, pos] = values[:, sel]
    views = {p: buf[:, off:off + size] for p, off, size in ports}
    outs = {}
    for p in block.outputs:
        ix = bus.out_index[(block.name, p.name)]
        outs[p.name] = values[:, ix[0]:ix[-1] + 1]
    block.bind(views, outs, emit=None)
    return gather


def same_parameters(blocks: list[Block]) -> bool:
    """Whether every block of the list has equal parameters (arrays compared by value)."""
    first = blocks[0].p
    return all(_equal(first, b.p) for b in blocks[1:])


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and bool(np.array_equal(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    try:
        return bool(a == b) and type(a) is type(b)
    except Exception:  # an object without a usable ==
        return a is b
