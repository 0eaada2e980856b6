"""The schedule of one communication step: which operation runs at which grid point.

Every operation of the step is a :class:`ScheduleOp`, built once before the run:
the Gauss–Seidel output pass (FMU feedthrough exchanges and block outputs in
topological order), the discrete updates, and the subsets that act between grid
points (at located event times) or take part in the probe pass of event location.
The run loop iterates over plain tuples drawn from these records, so the hot path
pays no attribute look-ups.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from cosim.blocks.base import Block
from cosim.errors import SimulationError
from cosim.master.bus import Bus
from cosim.system import FmuComponent, System

Call = Callable[[float], None]
Gather = Callable[[], None]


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
    """

    component: str
    action: str
    multiple: int
    call: Call
    sampled: bool
    gather: Gather | None = None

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

    def __init__(self, system: System, bus: Bus, step: float) -> None:
        comps = system.components
        outputs: list[ScheduleOp] = []
        for name in system.order:
            comp = comps[name]
            gather = bus.inputs[name].gather
            if isinstance(comp, FmuComponent):
                if comp.feedthrough:
                    outputs.append(ScheduleOp(name, "set/get", 1, _fmu_feedthrough_op(comp, gather),
                                              False, gather))
                continue
            call: Call = comp.output if gather is None else _chain(gather, comp.output)
            outputs.append(ScheduleOp(name, "output", period_multiple(name, comp.period, step), call,
                                      comp.period is not None, gather))
        self.outputs = tuple(outputs)
        self.every_step = tuple(op for op in outputs if not op.sampled)
        blocks = system.blocks()
        updating = [b for b in blocks if type(b).update is not Block.update]
        self.updates = tuple(ScheduleOp(b.name, "update", period_multiple(b.name, b.period, step), b.update,
                                        b.period is not None, bus.inputs[b.name].gather) for b in updating)
        # a block without feedthrough runs before its sources: refresh its gathered
        # inputs after the output pass so that update() sees this step's values
        self.late_gathers = tuple(g for g in (bus.inputs[b.name].gather for b in updating
                                              if not b.feedthrough) if g is not None)
        # FMU advance: refresh gathered inputs, then one C call sets, steps and reads all.
        # Blocks with continuous states are refreshed too: a gathered input buffer otherwise
        # still holds the values of that block's last output call (one step stale when the
        # block precedes its sources in the output order), unlike an aliased one.
        advancing = (*system.fmus(), *(b for b in blocks if b.n_continuous))
        self.advance_gathers = tuple(g for g in (bus.inputs[c.name].gather for c in advancing)
                                     if g is not None)

    def loop(self, ops: tuple[ScheduleOp, ...]) -> list[tuple[int, Call, str]]:
        """``(multiple, call, label)`` per op: what the run loop unpacks each step."""
        return [(op.multiple, op.call, op.label) for op in ops]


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
