"""Member axis by rows: a vectorised block that runs its one-run law on each member's row.

For the study blocks whose law is per-member matrix algebra through model objects
(f(x), g(x), polynomial bases, RBF networks, inverses), stacked numpy products do not
equal the one-run arithmetic bitwise. :class:`MemberRows` makes such a block
vectorised all the same: with ``members`` set, :meth:`start` makes one detached
one-run copy per member, bound to row m of every (N, size) port and of ``self.x``,
and each master call (``output``, ``update``, ``derivatives``, ``event_indicator``)
loops over the rows inside one call. Every row is then computed by the one-run code
itself (bitwise by construction); the master makes one call per block per step
instead of N, and the member's state moves with :meth:`member_state` /
:meth:`set_member_state` as the snapshot of its row copy.

A row's ``end_run`` ends that member alone (the master serves per-member requests through
:meth:`serve_end_requests`). A row that raises (a member's values gone out of the law's
domain) must not fail the other members: its outputs
become NaN from then on and :attr:`MemberRows.n_broken` counts it; the master then fails
that member alone at the end of the step (:meth:`broken_members`) and re-runs it on the
one-run path, where the block raises (or ends the run) as it always did.

A block using it lists :class:`MemberRows` before :class:`~cosim.blocks.base.Block`
and keeps its one-run methods as they are: the mixin's methods dispatch to them when
``members`` is None.
"""

from __future__ import annotations

import copy
from typing import Any, ClassVar

import numpy as np

from cosim.blocks.base import Block, PortViews


class MemberRows(Block):
    """Mixin: the member axis served by one one-run copy per member (see the module doc)."""

    vectorised: ClassVar[bool] = True
    _rows: list[Block] | None = None
    _row_sources: list[Block] | None = None
    _x_bound: np.ndarray | None = None
    _broken: list[bool] = []
    n_broken: int = 0  # rows that raised so far: the master masks those members (broken_members)

    def bind_member_parameters(self, singles: list[Block]) -> None:
        """Rows start as copies of the members' own instances (their parameters differ)."""
        self._row_sources = singles

    def _detached(self, src: Block) -> Block:
        """A one-run deep copy of ``src`` without its bindings (ports, state, events, rows)."""
        keys = ("u", "y", "x", "_emit", "_rows", "_row_sources", "_x_bound", "_member_emits", "_broken",
                "_end_requests", "_finished")
        saved = {k: src.__dict__.pop(k) for k in keys if k in src.__dict__}
        try:
            row = copy.deepcopy(src)
        finally:
            for k in keys:
                src.__dict__.pop(k, None)
            src.__dict__.update(saved)
        row.u, row.y, row.x, row._emit = PortViews({}), PortViews({}), np.zeros(0), None
        row.members = None
        return row

    def _make_rows(self) -> None:
        n = self.members or 0
        sources = self._row_sources or [self] * n
        rows = [self._detached(s) for s in sources]
        for m, row in enumerate(rows):
            ins = {p.name: self.u[p.name][m] for p in self.inputs}
            outs = {p.name: self.y[p.name][m] for p in self.outputs}
            row.bind(ins, outs, emit=lambda c, k, t, v, m=m: self._member_emits[m](c, k, t, v))
        self._rows = rows
        self._broken = [False] * len(rows)
        self._finished: set[int] = set()
        self.n_broken = 0
        self._bind_x()

    def _bind_x(self) -> None:
        # the master rebinds self.x (EnsembleStates.vectorise): follow it
        if self.n_continuous and self._rows is not None and self._x_bound is not self.x:
            for m, row in enumerate(self._rows):
                row.x = self.x[m]
            self._x_bound = self.x

    # ----------------------------------------------------------- master calls
    def one_run_call(self, name: str) -> Any:
        """One run (``members`` None): the block's own method, without this mixin's dispatch."""
        if self.members is None:
            return getattr(super(), name)
        return getattr(self, name)

    def start(self, t0: float) -> None:
        if self.members is None:
            super().start(t0)
            return
        self._make_rows()
        for row in self._rows:  # type: ignore[union-attr]
            row.start(t0)

    def output(self, t: float) -> None:
        if self.members is None:
            super().output(t)
            return
        self._bind_x()
        self._each("output", t)

    def update(self, t: float) -> None:
        if self.members is None:
            super().update(t)
            return
        self._each("update", t)

    def _each(self, call: str, t: float) -> None:
        broken = self._broken
        for m, row in enumerate(self._rows):  # type: ignore[arg-type]
            if broken[m]:
                self._poison(m)
                continue
            try:
                getattr(row, call)(t)
            except Exception:  # this member only: see the module docstring
                broken[m] = True
                self.n_broken += 1
                self._poison(m)

    def retire_member(self, m: int) -> None:
        """The master masked member m (failed or ended): its row is no longer computed."""
        if self._rows is not None:
            self._broken[m] = True

    def broken_members(self) -> list[int]:
        """Members whose row raised (their outputs are NaN from then on)."""
        return [m for m, b in enumerate(self._broken) if b]

    def _poison(self, m: int) -> None:
        for p in self.outputs:
            self.y[p.name][m] = np.nan

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        if self.members is None:
            return super().derivatives(t, x)
        self._bind_x()
        out = np.empty_like(x)
        broken = self._broken
        for m, row in enumerate(self._rows):  # type: ignore[arg-type]
            if not broken[m]:
                try:
                    out[m] = row.derivatives(t, x[m])
                    continue
                except Exception:  # this member only: see the module docstring
                    broken[m] = True
                    self.n_broken += 1
            out[m] = np.nan
            self._poison(m)
        return out

    def event_indicator(self, t: float) -> Any:
        if self.members is None:
            return super().event_indicator(t)
        self._bind_x()
        values = []
        for m, row in enumerate(self._rows):  # type: ignore[arg-type]
            try:
                values.append(None if self._broken[m] else row.event_indicator(t))
            except Exception:  # this member only: see the module docstring
                self._broken[m] = True
                self.n_broken += 1
                self._poison(m)
                values.append(None)
        if all(v is None for v in values):
            return None
        return np.array([np.nan if v is None else v for v in values], dtype=float)

    def finish(self, t: float) -> None:
        if self.members is None:
            super().finish(t)
            return
        for m, row in enumerate(self._rows or ()):
            if m not in self._finished:
                row.finish(t)

    def serve_end_requests(self, lists: list[list[tuple[str, float, str]]]) -> None:
        """Let row m's ``end_run`` append to ``lists[m]`` (the master's per-member requests)."""
        for row, requests in zip(self._rows or (), lists):
            row._end_requests = requests

    def finish_member(self, m: int, t: float) -> None:
        """Finish row m alone, at its own end of run (later :meth:`finish` skips it)."""
        self._finished.add(m)
        self._rows[m].finish(t)  # type: ignore[index]

    # ----------------------------------------------------------- state
    def member_state(self, m: int) -> Any:
        return self._rows[m].snapshot()  # type: ignore[index]

    def set_member_state(self, m: int, snap: Any) -> None:
        self._rows[m].restore(snap)  # type: ignore[index]

    def snapshot(self) -> Any:
        if self.members is None:
            return super().snapshot()
        return tuple(row.snapshot() for row in self._rows)  # type: ignore[union-attr]

    def restore(self, snap: Any) -> None:
        if self.members is None:
            super().restore(snap)
            return
        for row, s in zip(self._rows, snap):  # type: ignore[arg-type]
            row.restore(s)


def by_rows(cls: type[Block]) -> type[Block]:
    """Class decorator: ``cls`` made vectorised by :class:`MemberRows` (one copy per row).

    Returns a subclass with the mixin first in its method order and ``cls``'s name, so
    that the registry, pickling and ``cosim blocks`` see the block as before.
    """
    return type(cls.__name__, (MemberRows, cls), {"__module__": cls.__module__,
                                                   "__qualname__": cls.__qualname__, "__doc__": cls.__doc__})
