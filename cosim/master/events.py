"""Event location inside a communication step: probe, roll back, bisect.

Where some block has a continuous-time condition (``event_indicator``) and every
FMU can roll back, the step [t_k, t_k + H] is advanced and the indicators are
probed at its end. If one fired, the step is rolled back (FMU state, block state,
continuous states, bus, recorded events) and bisected to ``event_tolerance``; the
system then advances to the located time t*, every every-step output acts at t*
(where the trigger transmits), and the rest of the step is taken from t* on,
possibly with further events, at most ``max_events_per_step`` of them.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from cosim.blocks.base import Block, keeps_state
from cosim.errors import CosimError, SimulationError
from cosim.master.experiment import Event
from cosim.master.integrate import ContinuousStates
from cosim.master.schedule import Schedule
from cosim.system import FmuComponent

Advance = Callable[[float, float], None]

# (multiple, sampled, call, the input gather to make before it or None, the block with a
#  continuous-time trigger or None, the block whose state a probe puts back or None, its
#  output_keeps_state or None, the trigger block's output_is_idle or None)
_ProbeOp = tuple[int, bool, Callable[[float], None], Any, Any, Any, Any, Any]


class EventLocator:
    """Locate continuous-time events of ``ct_blocks`` by rollback and bisection.

    Parameters
    ----------
    fmus, blocks : list
        Every FMU component (all able to roll back) and every block of the system.
    ct_blocks : list of Block
        Blocks with an ``event_indicator`` and no sample period.
    schedule : Schedule
        The step's operations (output pass, every-step ops).
    bus : ndarray
        The signal bus values.
    cont : ContinuousStates
        The master's continuous block states.
    events : list of Event
        The run's event list (truncated on rollback).
    advance : callable
        ``advance(t, h)``: the master's advance of FMUs and continuous states over [t, t + h] s.
    start, step, tolerance : float
        Grid start and communication step H in s; bisection width in s.
    max_events : int
        More events than this inside one step raise :class:`SimulationError` (Zeno guard).
    """

    def __init__(self, fmus: list[FmuComponent], blocks: list[Block], ct_blocks: list[Block],
                 schedule: Schedule, bus: np.ndarray, cont: ContinuousStates, events: list[Event],
                 advance: Advance, start: float, step: float, tolerance: float, max_events: int) -> None:
        self.fmus = fmus
        # the blocks a rollback restores (and a snapshot holds, in this order): those with a state
        self.blocks = [b for b in blocks if keeps_state(b)]
        self.bus = bus
        self.cont = cont
        self.events = events
        self.advance = advance
        self.start, self.step, self.tolerance, self.max_events = start, step, tolerance, max_events
        self.every_ops = [op.call for op in schedule.every_step]
        self.probe_ops = _probe_ops(schedule, self.blocks, ct_blocks)
        self._fmu_states: list[Any] = [None] * len(fmus)
        self._set_states = [f.slave.set_state for f in fmus]

    # ------------------------------------------------------------------ rollback
    def snapshot(self) -> tuple:
        """Everything a rollback restores; FMU state handles are reused in place."""
        for i, f in enumerate(self.fmus):
            self._fmu_states[i] = f.slave.get_state(self._fmu_states[i])
        return (self.bus.copy(), [b.snapshot() for b in self.blocks],
                self.cont.x.copy(), len(self.events))

    def restore(self, snap: tuple) -> None:
        """Roll back to a :meth:`snapshot` (FMUs to the last one taken)."""
        bus, blocks, x, n_ev = snap
        for set_state, handle in zip(self._set_states, self._fmu_states):
            set_state(handle)
        np.copyto(self.bus, bus)
        for b, s in zip(self.blocks, blocks):
            b.restore(s)
        np.copyto(self.cont.x, x)
        del self.events[n_ev:]

    def free_states(self) -> None:
        """Release the FMU state handles (errors ignored: the run is ending)."""
        for i, f in enumerate(self.fmus):
            if self._fmu_states[i] is not None:
                try:
                    f.slave.free_state(self._fmu_states[i])
                except CosimError:
                    pass
                self._fmu_states[i] = None

    # ------------------------------------------------------------------ location
    def probe(self, t: float, grid_k: int | None) -> bool:
        """Run the output pass up to every trigger at t (s); report whether one fires.

        ``grid_k`` is the grid index when t is a grid point (sampled components with
        a hit act), None between grid points (sampled components hold).

        A block's output changes at most its own state, so the state put back afterwards
        is that of the blocks whose output ran, each snapshotted just before its call,
        unless it declares that this call leaves its state alone
        (:meth:`~cosim.blocks.base.Block.output_keeps_state`). A trigger's output that would
        change nothing at all (:meth:`~cosim.blocks.base.Block.output_is_idle`) is left out.
        """
        n_ev = len(self.events)
        saved: list[tuple[Block, Any]] = []
        fired = False
        for m, sampled, call, gather, ct, block, keeps, idle in self.probe_ops:
            if grid_k is None:
                if sampled:
                    continue
            elif grid_k % m:
                continue
            if ct is None:
                if block is not None and (keeps is None or not keeps(None)):
                    saved.append((block, block.snapshot()))
                if gather is not None:
                    gather()
                call(t)
                continue
            if gather is not None:
                gather()
            val = ct.event_indicator(t)
            if val is not None and val >= 0:
                fired = True
                break
            if idle is not None and idle(val):
                continue  # its output would change nothing (its inputs are gathered)
            if block is not None and (keeps is None or not keeps(val)):
                saved.append((block, block.snapshot()))
            if gather is not None:
                gather()  # as the op's call gathers before the output
            call(t)
        for b, snap in saved:
            b.restore(snap)
        del self.events[n_ev:]
        return fired

    def step_with_events(self, k: int) -> None:
        """Advance from t_k to t_{k+1}, locating continuous-time events inside."""
        ta = self.start + k * self.step
        tb = self.start + (k + 1) * self.step
        snap = self.snapshot()
        self.advance(ta, tb - ta)
        if self.probe(tb, k + 1):
            self.resolve(k, snap)

    def resolve(self, k: int, snap: tuple) -> None:
        """Locate the events of step k once a trigger fired at its end.

        The step was advanced from t_k with ``snap`` taken there (an ensemble
        advances all its members first and resolves only the ones that fired).
        """
        H, t0, tol = self.step, self.start, self.tolerance
        advance, probe = self.advance, self.probe
        ta = t0 + k * H
        tb = t0 + (k + 1) * H
        for i in range(self.max_events + 1):
            if i:
                snap = self.snapshot()
                advance(ta, tb - ta)
                if not probe(tb, k + 1):
                    return
            lo, hi = ta, tb
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                self.restore(snap)
                advance(ta, mid - ta)
                if probe(mid, None):
                    hi = mid
                else:
                    lo = mid
            if tb - hi <= tol:
                # the crossing is at the grid point itself: let the grid pass act there
                self.restore(snap)
                advance(ta, tb - ta)
                return
            self.restore(snap)
            advance(ta, hi - ta)
            for fn in self.every_ops:
                fn(hi)
            ta = hi
        raise SimulationError(f"more than {self.max_events} events inside the step "
                              f"starting at t={t0 + k * H:.9g} s (Zeno behaviour?)")


def _probe_ops(schedule: Schedule, blocks: list[Block], ct_blocks: list[Block]) -> list[_ProbeOp]:
    """The output ops up to the last continuous-time trigger, each with the block a probe
    puts back (None: the op is an FMU's, or its block has no state), that block's
    :meth:`~cosim.blocks.base.Block.output_keeps_state` and, for a trigger's op, the
    trigger's :meth:`~cosim.blocks.base.Block.output_is_idle` (None: Block's, always False)."""
    ct = {b.name: b for b in ct_blocks}
    stateful = {b.name: b for b in blocks}
    ops: list[_ProbeOp] = []
    for op in schedule.outputs:
        block = stateful.get(op.component) if op.action == "output" else None
        keeps = None
        if block is not None and type(block).output_keeps_state is not Block.output_keeps_state:
            keeps = block.output_keeps_state
        trigger = ct.get(op.component)
        idle = None
        if trigger is not None and type(trigger).output_is_idle is not Block.output_is_idle:
            idle = trigger.output_is_idle
        # the op's call is gather, then output, where op.output is set: made here as two calls
        call, gather = (op.output, op.gather) if op.output is not None else (op.call, None)
        ops.append((op.multiple, op.sampled, call, gather, trigger, block, keeps, idle))
    last = max((i for i, op in enumerate(ops) if op[4] is not None), default=-1)
    return ops[:last + 1]
