"""Pieces of the ensemble master: stacked continuous states, member-axis block binding, recording.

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
from cosim.master import recording_c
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
        self.vec: list[tuple[Block, slice]] = []  # vectorised blocks: one call for every row
        self._rest: list[list[tuple[Block, slice]]] = self.members
        self._fused: Callable[[np.ndarray, np.ndarray, int, str], bool] | None = None

    def vectorise(self, vec: dict[str, Block]) -> None:
        """Serve the blocks named in ``vec`` by their member-axis instance (one call per rhs).

        The instance's ``x`` becomes the (N, n_block) view of every member's state.
        """
        if not self.members:
            return
        self.vec = [(vec[b.name], sl) for b, sl in self.members[0] if b.name in vec]
        for b, sl in self.vec:
            b.x = self.x[:, sl]
        self._rest = [[(b, sl) for b, sl in layout if b.name not in vec] for layout in self.members]
        # one member-axis block holding every state and integrating its members itself: the
        # whole advance is one call of it (its arithmetic is integrate()'s with its derivatives)
        self._fused = None
        if len(self.vec) == 1 and not any(self._rest) and self.vec[0][1] == slice(0, self.n):
            self._fused = getattr(self.vec[0][0], "integrate_members", None)
            self._h = np.zeros((self.x.shape[0], 1))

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
        for b, sl in self.vec:
            try:
                out[:, sl] = b.derivatives(t, x[:, sl])
            except Exception as exc:  # one call serves every member: all fail (and are re-run alone)
                for m in self.live:
                    self.on_error(m, exc)
        rest = self._rest
        for m in self.live:
            if not rest[m]:
                continue
            try:
                for b, sl in rest[m]:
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
        if self._fused is not None:
            self._h[:, 0] = h
            if self._fused(self.x, self._h, self.substeps, self.scheme):
                return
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
    src, ports = bus.input_sources(block.name)
    gather: Callable[[], None] | None = None
    if src.size == 0:
        buf = np.zeros((n, 0))
    elif np.all(src >= 0) and np.all(np.diff(src) == 1):
        buf = values[:, src[0]:src[-1] + 1]
    else:
        buf = np.zeros((n, src.size))
        connected = np.flatnonzero(src >= 0)
        if connected.size == src.size:
            def gather(buf=buf, src=src, take=values.take) -> None:
                take(src, axis=1, out=buf)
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


def same_parameters(blocks: list[Block], ignore: tuple[str, ...] = ()) -> bool:
    """Whether every block of the list has equal parameters (numeric arrays compared bitwise,
    other values by ``==``), those named in ``ignore`` apart."""
    first = {k: v for k, v in blocks[0].p.items() if k not in ignore}
    return all(_equal(first, {k: v for k, v in b.p.items() if k not in ignore}) for b in blocks[1:])


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        if a.dtype.kind in "biufc":  # numbers: bitwise (-0.0 is not 0.0, a NaN is itself), one compare
            return a.tobytes() == b.tobytes()
        return bool(np.array_equal(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    try:
        return bool(a == b) and type(a) is type(b)
    except Exception:  # an object without a usable ==
        return a is b


class EnsembleProbe:
    """The probe pass of event location (:meth:`EventLocator.probe`) for every member at once.

    Runs the output ops up to the last continuous-time trigger at t for all live
    members (a vectorised block once, the others once per member), collects which
    members' indicators fired and puts every block's state and event list back.
    A member whose indicator fired skips its later per-member ops, as on the
    one-run path; a vectorised op computes its row anyway (then restored).

    Parameters
    ----------
    schedules : list of Schedule
        Each member's schedule (the same ops in the same order).
    vectorised : dict
        Block name -> (member-axis instance, its gather or None).
    ct_names : set of str
        Blocks with a continuous-time event indicator.
    plain : list of list of Block
        Each member's blocks that are not vectorised (their state is saved per member).
    events : list of list of Event
        Each member's event list.
    on_error : callable
        ``on_error(m, exc)``: fail member m.
    """

    def __init__(self, schedules: list[Any], vectorised: dict[str, tuple[Block, Any]], ct_names: set[str],
                 plain: list[list[Block]], events: list[list[Any]], on_error: OnError) -> None:
        ops: list[tuple[int, bool, Any, Any]] = []
        for j, op in enumerate(schedules[0].outputs):
            if op.component in vectorised:
                block, gather = vectorised[op.component]
                call = block.output if gather is None else _then(gather, block.output)
                ops.append((op.multiple, op.sampled, None, (block, gather, call, op.component in ct_names)))
            else:
                mops = [s.outputs[j] for s in schedules]
                cts = [(_block_of(plain[m], op.component), mops[m].gather) if op.component in ct_names
                       else None for m in range(len(mops))]
                ops.append((op.multiple, op.sampled, ([mop.call for mop in mops], cts), None))
        last = max((i for i, o in enumerate(ops) if (o[3] is not None and o[3][3]) or
                    (o[2] is not None and o[2][1][0] is not None)), default=-1)
        self.ops = ops[:last + 1]
        if last >= 0 and self.ops[last][3] is not None:
            # the last op is a vectorised trigger whose indicator is all the probe needs: its
            # output (transmissions, events, held values) would be put back at once, as
            # ensemble_locate.probe_pass skips it (where it does not fire, it writes the bus
            # column with the held value the column already has)
            mult, sampled, _, (block, gather, _, is_ct) = self.ops[last]
            self.ops[last] = (mult, sampled, None, (block, gather, None, is_ct))
        self.vec = [b for b, _ in vectorised.values()]
        self.plain, self.events, self.on_error = plain, events, on_error
        self.any_plain = any(plain)

    def __call__(self, t: float, grid_k: int | None, live: tuple[int, ...]) -> np.ndarray:
        """Which members' indicators fire at t (s); ``grid_k`` as for :meth:`EventLocator.probe`."""
        n = len(self.events)
        fired = np.zeros(n, dtype=bool)
        saved_vec = [b.snapshot() for b in self.vec]
        saved = {m: [b.snapshot() for b in self.plain[m]] for m in live} if self.any_plain else {}
        n_ev = [len(e) for e in self.events]
        for mult, sampled, per_member, vec in self.ops:
            if grid_k is None:
                if sampled:
                    continue
            elif grid_k % mult:
                continue
            if vec is not None:
                block, gather, call, is_ct = vec
                try:
                    if is_ct:
                        if gather is not None:
                            gather()
                        ind = block.event_indicator(t)
                        if ind is not None:
                            fired |= np.asarray(ind) >= 0
                    if call is not None:
                        call(t)
                except Exception as exc:  # one call serves every member: all fail (re-run alone)
                    for m in live:
                        self.on_error(m, exc)
                continue
            calls, cts = per_member
            for m in live:
                if fired[m]:
                    continue
                try:
                    ct = cts[m]
                    if ct is not None:
                        block, gather = ct
                        if gather is not None:
                            gather()
                        val = block.event_indicator(t)
                        if val is not None and val >= 0:
                            fired[m] = True
                            continue
                    calls[m](t)
                except Exception as exc:
                    self.on_error(m, exc)
        for b, snap in zip(self.vec, saved_vec):
            b.restore(snap)
        for m, snaps in saved.items():
            for b, snap in zip(self.plain[m], snaps):
                b.restore(snap)
        for ev, k in zip(self.events, n_ev):
            del ev[k:]
        alive = np.zeros(n, dtype=bool)
        alive[list(live)] = True
        return fired & alive


def _block_of(blocks: list[Block], name: str) -> Block:
    return next(b for b in blocks if b.name == name)


def _then(first: Callable[[], None], second: Callable[[float], None]) -> Callable[[float], None]:
    def op(t: float) -> None:
        first()
        second(t)
    return op


class Recording:
    """The recorded columns of every member, row by row, stored member-major.

    Each recorded row of the bus (shape (N, columns)) is copied straight into row r of
    the member-major table, shape (N, rows, columns), by one compiled loop
    (:mod:`cosim.master.recording_c`), so that member m's signals are the contiguous
    ``table[m]`` without a copy per member at the end.
    """

    def __init__(self, values: np.ndarray, idx: np.ndarray, n_rows: int) -> None:
        self._table = np.empty((values.shape[0], n_rows, int(idx.size)))
        self._values = values
        self._idx = np.ascontiguousarray(idx, dtype=np.int64)
        self._row = 0
        self._copy = recording_c.library().record

    def record(self) -> None:
        """Store the bus's recorded columns as the next row."""
        self._copy(self._values, self._idx, self._table, self._row)
        self._row += 1

    def table(self) -> np.ndarray:
        """The member-major table, shape (N, rows, columns) (rows not recorded are undefined)."""
        return self._table
