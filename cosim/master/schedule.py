"""The schedule of one communication step: which operation runs at which grid point.

Every operation of the step is a :class:`ScheduleOp`, built once before the run:
the Gauss–Seidel output pass (FMU feedthrough exchanges and block outputs in
topological order), the discrete updates, and the subsets that act between grid
points (at located event times) or take part in the probe pass of event location.
The run loop iterates over plain tuples drawn from these records, laid out per grid
point of the schedule's period (:meth:`Schedule.phases`), so the hot path pays no
attribute look-ups and no test of which op acts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from cosim.errors import SimulationError
from cosim.master.bus import Bus
from cosim.system import FmuComponent, System

Call = Callable[[float], None]
Gather = Callable[[], None]

#: the most grid points of a schedule period that :meth:`Schedule.phases` lays out
MAX_PHASES = 1000


@dataclass(frozen=True, slots=True)
class ScheduleOp:
    """One operation of the communication step.

    Attributes
    ----------
    component : str
        Name of the component it belongs to.
    action : str
        ``output``, ``update`` or ``set/get`` (an FMU with direct feedthrough).
    multiple : int
        Acts at grid points k with ``k % multiple == 0`` (period / H; 1 for "every step").
    call : callable
        ``call(t)`` with t in s; gathers the component's inputs first where needed.
    sampled : bool
        The component has a sample period: it never acts between its grid hits.
    gather : callable or None
        Refresh of the component's gathered input buffer (None when aliased).
    output : callable or None
        The block's ``output(t)`` alone where ``call`` chains ``gather`` before it (the run
        loop then makes the two calls itself, :meth:`Schedule.phases`); else None.
    """

    component: str
    action: str
    multiple: int
    call: Call
    sampled: bool
    gather: Gather | None = None
    output: Call | None = None  # a block's output itself where ``call`` = gather, then output

    @property
    def label(self) -> str:
        """``component.action``, as error messages name the operation."""
        return f"{self.component}.{self.action}"


def period_multiple(name: str, period: float | None, step: float) -> int:
    """The component's period as an integer multiple of the communication step (s / s)."""
    if period is None:
        return 1
    m = period / step
    mi = int(round(m))
    if mi < 1 or abs(m - mi) > 1e-9 * max(1.0, m):
        raise SimulationError(
            f"component '{name}': period {period} s is not a multiple of the communication step {step} s")
    return mi


class Schedule:
    """All operations of a communication step of ``system`` on ``bus``, step H in s.

    ``like``: the schedule of a system of the same structure (an ensemble's first member),
    whose plan (which ops, at which multiples) is taken as it is.

    Attributes
    ----------
    outputs : tuple of ScheduleOp
        The output pass, in Gauss–Seidel (topological) order.
    every_step : tuple of ScheduleOp
        The output ops of components without a period: they also act at located event times.
    updates : tuple of ScheduleOp
        Discrete ``update`` of the blocks that define one.
    late_gathers : tuple of callable
        Input refreshes after the output pass, for updating blocks without feedthrough.
    advance_gathers : tuple of callable
        Input refreshes before an advance, for FMUs and blocks with continuous states.
    """

    def __init__(self, system: System, bus: Bus, step: float, like: Schedule | None = None) -> None:
        comps = system.components
        if like is None:
            plan = _plan(system, step)
        else:  # an ensemble member: the same ops as its first member's, bound to this member
            plan = like._plan
            if _signature(system) != plan.signature:
                raise SimulationError("an ensemble member differs from the first in its components' order, "
                                      "periods, feedthrough or continuous states")
        self._plan = plan
        outputs: list[ScheduleOp] = []
        for name, action, multiple, sampled in plan.outputs:
            comp = comps[name]
            gather = bus.inputs[name].gather
            if action == "set/get":
                call: Call = _fmu_feedthrough_op(comp, gather)
            else:
                output = comp.one_run_call("output")
                call = output if gather is None else _chain(gather, output)
            outputs.append(ScheduleOp(name, action, multiple, call, sampled, gather,
                                      output if action != "set/get" and gather is not None else None))
        self.outputs = tuple(outputs)
        self.every_step = tuple(op for op in outputs if not op.sampled)
        self.updates = tuple(ScheduleOp(name, "update", multiple, comps[name].one_run_call("update"), sampled,
                                        bus.inputs[name].gather) for name, multiple, sampled in plan.updates)
        self.late_gathers = tuple(g for g in (bus.inputs[name].gather for name in plan.late) if g is not None)
        self.advance_gathers = tuple(g for g in (bus.inputs[name].gather for name in plan.advancing)
                                     if g is not None)

    def phases(self, ops: tuple[ScheduleOp, ...]) -> tuple[int, list[list[tuple[Gather | None, Call, str]]]] | None:
        """The ops acting at each grid point k, by ``k % period``: ``(period, lists)``.

        ``lists[p]`` holds ``(gather, call, label)`` of the ops with ``p % multiple == 0``,
        in schedule order (the ops acting at k are ``lists[k % period]``, since every
        multiple divides the period); ``gather`` is the input refresh the op's ``call``
        would chain (None: none, or ``call`` does it itself). None where the period, the
        least common multiple of the multiples, exceeds :data:`MAX_PHASES`.
        """
        period = 1
        for op in ops:
            period = math.lcm(period, op.multiple)
            if period > MAX_PHASES:
                return None
        lists = []
        for p in range(period):
            lists.append([(op.gather, op.output, op.label) if op.output is not None
                          else (None, op.call, op.label) for op in ops if p % op.multiple == 0])
        return period, lists


@dataclass(frozen=True)
class _Plan:
    """Which components act where in the step: the same for every member of an ensemble."""

    outputs: tuple[tuple[str, str, int, bool], ...]   # (component, action, multiple, sampled)
    updates: tuple[tuple[str, int, bool], ...]        # (block, multiple, sampled)
    late: tuple[str, ...]                             # blocks whose inputs are refreshed late
    advancing: tuple[str, ...]                        # components refreshed before an advance
    signature: tuple                                  # what the plan depends on (_signature)


def _signature(system: System) -> tuple:
    """What a schedule's plan depends on, besides the step: order, periods, feedthrough, states."""
    return (tuple(system.order),
            tuple((c.period, c.feedthrough, getattr(c, "n_continuous", 0)) for c in system.components.values()))


def _plan(system: System, step: float) -> _Plan:
    comps = system.components
    outputs: list[tuple[str, str, int, bool]] = []
    for name in system.order:
        comp = comps[name]
        if isinstance(comp, FmuComponent):
            if comp.feedthrough:
                outputs.append((name, "set/get", 1, False))
            continue
        outputs.append((name, "output", period_multiple(name, comp.period, step), comp.period is not None))
    blocks = system.blocks()
    updating = [b for b in blocks if b.defines_update()]
    # a block without feedthrough runs before its sources: refresh its gathered
    # inputs after the output pass so that update() sees this step's values
    late = tuple(b.name for b in updating if not b.feedthrough)
    # FMU advance: refresh gathered inputs, then one C call sets, steps and reads all.
    # Blocks with continuous states are refreshed too: a gathered input buffer otherwise
    # still holds the values of that block's last output call (one step stale when the
    # block precedes its sources in the output order), unlike an aliased one.
    advancing = tuple(c.name for c in (*system.fmus(), *(b for b in blocks if b.n_continuous)))
    return _Plan(tuple(outputs),
                 tuple((b.name, period_multiple(b.name, b.period, step), b.period is not None) for b in updating),
                 late, advancing, _signature(system))


def _fmu_feedthrough_op(comp: FmuComponent, gather: Gather | None) -> Call:
    set_in, get_out = comp.slave.set_inputs, comp.slave.get_outputs

    def op(t: float) -> None:
        if gather is not None:
            gather()
        set_in()
        get_out()
    return op


def _chain(first: Gather, second: Call) -> Call:
    def op(t: float) -> None:
        first()
        second(t)
    return op
