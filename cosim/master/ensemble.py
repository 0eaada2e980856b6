"""The ensemble master: N members of one structure simulated in lock-step.

The members are N checked systems of the same structure (components, block
kinds, port sizes, connections) under one :class:`Experiment`, differing in
seeds and parameters. Each communication step follows the one-run algorithm
(:mod:`cosim.master.algorithm`) for every member:

* one bus of shape (N, bus_size); member m's components are bound to row m;
* every FMU instance of every member is advanced by one call into the C stepper
  (:class:`~cosim.fmi.EnsembleStepper`);
* a block that is not vectorised runs once per member (its own instance); a
  vectorised block (``vectorised = True``, equal parameters in every member) is
  served by one extra instance with a member axis, called once, with port arrays
  of shape (N, size), its discrete state and continuous state ``x`` per row;
* continuous block states of all members are integrated at once
  (:class:`~cosim.master.ensemble_parts.EnsembleStates`; a vectorised block's
  ``derivatives`` in one call);
* continuous-time events: all members advance together and are probed together
  (vectorised indicators); only the members whose indicator fired are rolled back
  and bisected. Where every block is vectorised and takes member times and at least
  ``GROUP_MIN`` members fired, they are bisected together, each with its own bracket
  (:class:`~cosim.master.ensemble_locate.GroupLocator`); otherwise each on its own,
  with its own one-run instances, into which the vectorised blocks' state of that
  member is moved for the bisection and back after;
* a member that fails (FMU status, a block that raised, a non-finite value) is
  terminated and masked; the others finish.

Each member's arithmetic is that of the one-run path, so its signals and events
equal :class:`~cosim.master.algorithm.Master`'s bitwise.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Callable

import numpy as np

from cosim.blocks.base import Block
from cosim.errors import CosimError, SimulationError
from cosim.fmi import EnsembleStepper, FmuStepper
from cosim.fmi.member_jobs import MemberSnapshots
from cosim.master.bus import Bus, layout
from cosim.master.ensemble_parts import (EnsembleProbe, EnsembleStates, Recording, StateRow, bind_member_axis,
                                         same_parameters)
from cosim.master.ensemble_locate import GroupLocator, can_group
from cosim.master.ensemble_rounds import group_locator
from cosim.master.events import EventLocator
from cosim.master.experiment import Event, Experiment, SimulationResult
from cosim.master.schedule import Schedule
from cosim.system import System
from cosim.system.fmu_component import attach_readouts, column_dtypes

Call = Callable[[float], None]
# (multiple, label, per-member calls or None, vectorised call or None)
_Op = tuple[int, str, "list[Call] | None", "Call | None"]


# Fewer fired members than this in a step are located one by one. With the paper-000
# law in C (cosim/blocks/csrc/member_math.c) a grouped round costs less than one member's
# one-run round even for one member (measured: a 100-seed batch 1.5x faster than with 8).
# Both ways give the same numbers bitwise.
GROUP_MIN = 1


@dataclass(frozen=True)
class MemberResult:
    """What one member produced: its result, or the error that failed it."""

    result: SimulationResult | None
    error: str = ""


class EnsembleMaster:
    """Co-simulate N systems of one structure over one :class:`Experiment` in lock-step.

    Parameters
    ----------
    systems : list of System
        The members; built independently, each with its own FMU instances and blocks.
    experiment : Experiment
    group_events : bool
        Locate the events of the members that fired in one step together
        (:class:`~cosim.master.ensemble_locate.GroupLocator`); False: one by one.
    """

    def __init__(self, systems: list[System], experiment: Experiment, group_events: bool = True) -> None:
        if not systems:
            raise SimulationError("an ensemble needs at least one member")
        if experiment.step <= 0 or experiment.stop <= experiment.start:
            raise SimulationError("experiment needs step > 0 and stop > start")
        self.exp = experiment
        self.n = n = len(systems)
        for s in systems:  # recorded variables that are no ports, before the bus
            attach_readouts(s, experiment.record)
        _, size = layout(systems[0])
        self.values = np.zeros((n, size))
        self.events: list[list[Event]] = [[] for _ in range(n)]
        self.errors: dict[int, str] = {}
        self.fmus = [s.fmus() for s in systems]
        self.blocks = [s.blocks() for s in systems]
        ct_names = [b.name for b in self.blocks[0] if b.has_event_indicator and b.period is None]
        can_locate = all(f.can_rollback for f in self.fmus[0])
        self._grid_only = set(ct_names) if not can_locate else set()
        # one layout and one set of input plans for every member: member 0's
        first = Bus(systems[0], emit=self._emitter(0), values=self.values[0])
        self.buses = [first] + [Bus(s, emit=self._emitter(m), values=self.values[m], like=first)
                                for m, s in enumerate(systems) if m]
        self.rec_idx, self.rec_names = self.buses[0].record_indices(tuple(experiment.record))
        self.rec_dtypes = column_dtypes(systems[0], self.rec_names)
        plan = Schedule(systems[0], self.buses[0], experiment.step)
        self.schedules = [plan] + [Schedule(s, bus, experiment.step, like=plan)
                                   for s, bus in zip(systems[1:], self.buses[1:])]
        self.live: tuple[int, ...] = tuple(range(n))
        self.cont = EnsembleStates(self.blocks, experiment.integrator, experiment.substeps, self._fail)
        self.locate = bool(ct_names) and can_locate
        self._ct_names = set(ct_names)
        self.vectorised = self._vectorised_blocks()
        self.cont.vectorise({name: b for name, (b, _) in self.vectorised.items()})
        # per member: (member-axis instance, that member's one-run instance) of each vectorised block
        self._singles = [[(vec, b) for b in blocks if (vec := self.vectorised.get(b.name, (None,))[0])]
                         for blocks in self.blocks]
        self._plain = [[b for b in blocks if b.name not in self.vectorised] for blocks in self.blocks]
        # blocks that serve the member axis row by row report a row that raised (an end_run
        # among them): that member is masked at once and simulated again on the one-run path
        self._row_blocks = [b for b, _ in self.vectorised.values() if hasattr(b, "broken_members")]
        self._rows_seen = [0] * len(self._row_blocks)
        # Block.end_run per member: requests, and the members that ended (grid index, reason,
        # the recorded columns at that point), as the one-run path ends them
        self._ending = [False]  # set by any member's request, so the step loop checks one flag
        self._end_lists: list[list[tuple[str, float, str]]] = [_EndRequests(self._ending) for _ in range(n)]
        self._ended: dict[int, tuple[int, str, np.ndarray]] = {}
        self._label, self._t = "setup", experiment.start
        self.stepper: EnsembleStepper | None = None
        self.locators: list[EventLocator | None] = [None] * n
        # locate the fired members' events together where every vectorised block takes
        # member times (else one by one on one-run instances)
        self.group_events = group_events
        self.group_min = GROUP_MIN
        self._group: GroupLocator | None = None
        self._snap_all: MemberSnapshots | None = None

    # ------------------------------------------------------------------ set-up
    def _emitter(self, m: int) -> Callable[[str, str, float, float], None]:
        events, grid_only = self.events[m], self._grid_only

        def emit(component: str, kind: str, time: float, value: float) -> None:
            events.append(Event(time, component, kind, value, component not in grid_only))
        return emit

    def _vectorised_blocks(self) -> dict[str, tuple[Block, Callable[[], None] | None]]:
        """The blocks served by one member-axis instance: vectorised, equal parameters.

        The instance is a copy of member 0's (the one-run instances stay, for event
        location of one member); its ``x`` is bound by :meth:`EnsembleStates.vectorise`.
        """
        if self.n == 1:
            return {}
        out = {}
        for j, b in enumerate(self.blocks[0]):
            if not getattr(b, "vectorised", False):
                continue
            singles = [blocks[j] for blocks in self.blocks]
            if not same_parameters(singles, b.member_params):
                continue
            vec = copy.deepcopy(b)
            vec.members = self.n
            if b.member_params and not same_parameters(singles):
                vec.bind_member_parameters(singles)
            gather = bind_member_axis(vec, self.buses[0], self.values)
            vec._member_emits = [self._emitter(m) for m in range(self.n)]
            out[b.name] = (vec, gather)
        return out

    def _ops(self, which: str) -> list[_Op]:
        ops: list[_Op] = []
        for j, op in enumerate(getattr(self.schedules[0], which)):
            vec = self.vectorised.get(op.component)
            if vec is None:
                ops.append((op.multiple, op.label, [getattr(s, which)[j].call for s in self.schedules], None))
                continue
            block, gather = vec
            fn = block.output if which == "outputs" else block.update
            ops.append((op.multiple, op.label, None, fn if gather is None or which != "outputs"
                        else _chain(gather, fn)))
        return ops

    def _gathers(self, which: str) -> list[Callable[[], None]]:
        skip = {id(self.buses[m].inputs[name].gather) for name in self.vectorised for m in range(self.n)}
        out = [g for s in self.schedules for g in getattr(s, which) if id(g) not in skip]
        if which == "late_gathers":
            out += [g for b, g in self.vectorised.values()
                    if g is not None and not b.feedthrough and type(b).update is not Block.update]
        elif which == "advance_gathers":  # derivatives see this step's inputs, as on the one-run path
            out += [g for b, g in self.vectorised.values() if g is not None and b.n_continuous]
        return out

    def _fail(self, m: int, exc: BaseException | str) -> None:
        """Fail member m: record its error, terminate its FMUs, mask its slot."""
        if m in self.errors:
            return
        if isinstance(exc, str):
            text = exc
        elif isinstance(exc, CosimError):
            text = str(exc)
        else:
            text = f"{self._label} failed at t={self._t:.9g} s: {type(exc).__name__}: {exc}"
        self.errors[m] = text
        self._retire(m)

    def _retire(self, m: int) -> None:
        """Member m steps no more: out of the live set, its instances off in the stepper, ended."""
        self.live = tuple(i for i in self.live if i != m)
        self.cont.live = self.live
        if self.stepper is not None:
            self.stepper.active[m] = 0
        self._terminate_member(m)

    def _terminate_member(self, m: int) -> None:
        for b in self._row_blocks:  # stop computing its rows (the broken count stays as it is)
            b.retire_member(m)
        loc = self.locators[m]
        if loc is not None:
            loc.free_states()
        for f in self.fmus[m]:
            try:
                f.slave.terminate()
            except CosimError:
                pass

    def _setup(self) -> None:
        t0, exp = self.exp.start, self.exp
        for m in range(self.n):
            try:
                for f in self.fmus[m]:
                    f.slave.setup(t0, exp.stop)
            except Exception as exc:
                self._fail(m, exc)
        if self.fmus[0]:
            self.stepper = EnsembleStepper([[f.slave for f in fmus] if m not in self.errors else None
                                            for m, fmus in enumerate(self.fmus)])
        for m in self.live:
            try:
                for b in self.blocks[m]:
                    b.start(t0)
                self.cont.initialize(m)
            except Exception as exc:
                self._fail(m, exc)
        try:
            for vec, _ in self.vectorised.values():
                vec.start(t0)
                if hasattr(vec, "serve_end_requests"):
                    vec.serve_end_requests(self._end_lists)
        except Exception as exc:
            for m in self.live:
                self._fail(m, exc)
        for m in range(self.n):
            for b in self._plain[m]:
                b._end_requests = self._end_lists[m]
        if self.locate:
            for m in self.live:
                self.locators[m] = self._locator(m)
            self._probe_ops = self._vec_probe_ops()
            # per member: its locator's FMU state handles and each FMU's get_state (the
            # snapshot at the start of every step), looked up once
            self._snapshots = [(loc._fmu_states, [(i, f.slave.get_state) for i, f in enumerate(loc.fmus)])
                               if loc is not None else ([], []) for loc in self.locators]
            # ... taken for every live member in one C call where the members have FMUs
            self._snap_all = MemberSnapshots([[f.slave for f in fmus] if self.locators[m] is not None else None
                                              for m, fmus in enumerate(self.fmus)],
                                             [s[0] for s in self._snapshots]) if self.stepper is not None else None
            if self.group_events and can_group(self):
                self._group = group_locator(self)

    def _locator(self, m: int) -> EventLocator:
        exp = self.exp
        stepper = FmuStepper([f.slave for f in self.fmus[m]]) if self.fmus[m] else None
        gathers = self.schedules[m].advance_gathers
        cont = self.cont

        def advance(t: float, h: float) -> None:  # member m alone (bisection)
            for g in gathers:
                g()
            if cont.n:
                cont.advance_member(m, t, h)
            if stepper is not None:
                stepper.advance(t, h)
        ct = [b for b in self.blocks[m] if b.has_event_indicator and b.period is None]
        return EventLocator(self.fmus[m], self.blocks[m], ct, self.schedules[m], self.values[m],
                            StateRow(cont, m), self.events[m], advance, exp.start, exp.step,  # type: ignore[arg-type]
                            exp.event_tolerance, exp.max_events_per_step)

    # ------------------------------------------------------------------ stepping
    def _advance(self, t: float, h: float) -> None:
        for g in self.gathers:
            g()
        if self.cont.n:
            self.cont.advance(t, h)
        if self.stepper is not None:
            for m, exc in self.stepper.advance(t, h):
                self._fail(m, exc)

    def _step_with_events(self, k: int) -> None:
        exp = self.exp
        ta = exp.start + k * exp.step
        tb = exp.start + (k + 1) * exp.step
        snaps = {}
        for m in self.live:
            try:
                snaps[m] = self.locators[m].snapshot()  # type: ignore[union-attr]
            except Exception as exc:
                self._fail(m, exc)
        self._advance(ta, tb - ta)
        for m in self.live:
            loc = self.locators[m]
            try:
                if loc.probe(tb, k + 1):  # type: ignore[union-attr]
                    loc.resolve(k, snaps[m])  # type: ignore[union-attr]
            except Exception as exc:
                self._fail(m, exc)

    def _vec_probe_ops(self) -> EnsembleProbe:
        return EnsembleProbe(self.schedules, self.vectorised, self._ct_names, self._plain, self.events, self._fail)

    def _step_vectorised_events(self, k: int) -> None:
        """:meth:`_step_with_events` where some blocks are vectorised: every member is
        advanced and probed at once; the ones that fired are resolved one by one."""
        exp = self.exp
        ta = exp.start + k * exp.step
        tb = exp.start + (k + 1) * exp.step
        if self._snap_all is not None:
            for m, exc in self._snap_all.snapshot(self.live):
                self._fail(m, exc)
        else:
            snapshots = self._snapshots
            for m in self.live:
                states, gets = snapshots[m]
                try:
                    for i, get in gets:
                        states[i] = get(states[i])
                except Exception as exc:
                    self._fail(m, exc)
        bus, x, n_ev = self.values.copy(), self.cont.x.copy(), [len(e) for e in self.events]
        self._advance(ta, tb - ta)
        fired = self._probe_ops(tb, k + 1, self.live)
        if self._group is not None:
            rows = np.array([m for m in np.flatnonzero(fired).tolist() if m not in self.errors], dtype=np.intp)
            if rows.size >= self.group_min:
                self._group.resolve(k, rows, bus, x, n_ev)
                return
            fired = np.zeros(self.n, dtype=bool)
            fired[rows] = True
        for m in np.flatnonzero(fired).tolist():
            if m in self.errors:
                continue
            try:
                singles = self._singles[m]
                for vec, b in singles:  # member m's state of the vectorised blocks, for its bisection
                    b.restore(vec.member_state(m))
                locator = self.locators[m]
                snap = (bus[m].copy(), [b.snapshot() for b in locator.blocks], x[m].copy(), n_ev[m])  # type: ignore[union-attr]
                locator.resolve(k, snap)  # type: ignore[union-attr]
                for vec, b in singles:
                    vec.set_member_state(m, b.snapshot())
            except Exception as exc:
                self._fail(m, exc)

    def _call(self, label: str, calls: list[Call] | None, vec: Call | None, t: float) -> None:
        self._label = label
        if vec is not None:
            try:
                vec(t)
            except Exception as exc:  # one call serves every member: all fail
                for m in self.live:
                    self._fail(m, exc)
            return
        for m in self.live:
            try:
                calls[m](t)  # type: ignore[index]
            except Exception as exc:
                self._fail(m, exc)

    def _end_members(self, k: int, t: float) -> None:
        """End the members that asked to (Block.end_run) at grid point k, as the one-run path does.

        Their columns at this point are kept (the one-run path records the end point), their
        blocks finish at t, their FMUs are terminated and their slots masked. A member whose
        values are not all finite at its end fails instead (its rerun alone names them).
        """
        for m in [m for m in self.live if self._end_lists[m]]:
            if not np.isfinite(self.values[m]).all():
                self._fail(m, _non_finite_message(self.buses[m], t))
                continue
            try:
                for b in self._plain[m]:
                    b.finish(t)
                for vec, _ in self.vectorised.values():
                    if hasattr(vec, "finish_member"):
                        vec.finish_member(m, t)
            except Exception as exc:
                self._fail(m, exc)
                continue
            self._ended[m] = (k, self._end_lists[m][0][2], self.values[m, self.rec_idx].copy())
            self._retire(m)

    def _check_rows(self, t: float) -> None:
        """Fail the members whose row of a row-by-row block raised since the last check."""
        for i, b in enumerate(self._row_blocks):
            if b.n_broken != self._rows_seen[i]:
                self._rows_seen[i] = b.n_broken
                for m in b.broken_members():
                    if m in self.live:
                        self._fail(m, f"block '{b.name}' raised for this member at t={t:.9g} s "
                                      f"(simulated again alone)")

    def _check_finite(self, t: float) -> None:
        live = np.array(self.live, dtype=np.intp)
        if not live.size:
            return
        bad = ~np.isfinite(self.values[live]).all(axis=1)
        for m in live[bad].tolist():
            self._fail(m, _non_finite_message(self.buses[m], t))

    # ------------------------------------------------------------------ run
    def run(self) -> list[MemberResult]:
        """Simulate every member; return each one's result or error, in member order."""
        exp = self.exp
        H, t0, N = exp.step, exp.start, exp.n_steps
        rows = list(range(0, N + 1, max(1, exp.record_every)))
        if rows[-1] != N:
            rows.append(N)
        rec = Recording(self.values, self.rec_idx, len(rows))
        record = rec.record
        out_ops = self._ops("outputs")
        upd_ops = self._ops("updates")
        self.gathers = self._gathers("advance_gathers")
        late = self._gathers("late_gathers")
        call = self._call
        r = next_rec = 0
        t = t0
        quiet = np.errstate(over="ignore", invalid="ignore", divide="ignore")
        quiet.__enter__()
        try:
            self._setup()
            for k in range(N + 1):
                if not self.live:
                    break
                t = self._t = t0 + k * H
                if k:
                    if self.locate:
                        self._label = "event location"
                        if self.vectorised:
                            self._step_vectorised_events(k - 1)
                        else:
                            self._step_with_events(k - 1)
                    else:
                        self._label = "doStep"
                        self._advance(t0 + (k - 1) * H, H)
                for mult, label, calls, vec in out_ops:
                    if mult == 1 or k % mult == 0:
                        call(label, calls, vec, t)
                if k == next_rec:
                    record()
                    r += 1
                    next_rec = rows[r] if r < len(rows) else -1
                if k == N:
                    break
                for g in late:
                    g()
                for mult, label, calls, vec in upd_ops:
                    if mult == 1 or k % mult == 0:
                        call(label, calls, vec, t)
                if self._row_blocks:
                    self._check_rows(t)
                if self._ending[0]:
                    self._ending[0] = False
                    self._end_members(k, t)
                if k % 1000 == 0:
                    self._check_finite(t)
            self._check_finite(t)
            for m in self.live:
                try:
                    for b in self._plain[m]:
                        b.finish(t)
                except Exception as exc:
                    self._fail(m, exc)
            try:
                for vec, _ in self.vectorised.values():
                    vec.finish(t)
            except Exception as exc:
                for m in self.live:
                    self._fail(m, exc)
        finally:
            quiet.__exit__(None, None, None)
            for m in range(self.n):
                self._terminate_member(m)
        table = rec.table()
        times = t0 + np.array(rows) * H
        times.flags.writeable = False  # one grid for every member that ran to the end (no copy each)
        return [MemberResult(None, self.errors[m]) if m in self.errors else
                self._ended_result(m, rows, table) if m in self._ended else
                MemberResult(SimulationResult(times, list(self.rec_names),
                                              table[m], list(self.events[m]),
                                              t0 + N * H, self._end_lists[m][0][2] if self._end_lists[m]
                                              else "stop_time", self.rec_dtypes))
                for m in range(self.n)]

    def _ended_result(self, m: int, rows: list[int], rec: np.ndarray) -> MemberResult:
        """Member m's result when it ended early: the rows up to its end point, and that point.

        ``rec`` is the member-major table, shape (N, rows, columns)."""
        end_k, reason, last = self._ended[m]
        t0, H = self.exp.start, self.exp.step
        r = sum(1 for g in rows if g <= end_k)
        grid, table = rows[:r], rec[m, :r, :]
        if not grid or grid[-1] != end_k:
            grid = grid + [end_k]
            table = np.vstack([table, last[None, :]])
        end_time = t0 + end_k * H
        return MemberResult(SimulationResult(t0 + np.array(grid) * H, list(self.rec_names),
                                             np.ascontiguousarray(table),
                                             [e for e in self.events[m] if e.time <= end_time],
                                             end_time, reason, self.rec_dtypes))


class _EndRequests(list):
    """One member's Block.end_run requests; appending also raises the master's shared flag."""

    def __init__(self, flag: list[bool]) -> None:
        super().__init__()
        self._flag = flag

    def append(self, request: tuple[str, float, str]) -> None:  # type: ignore[override]
        super().append(request)
        self._flag[0] = True


def _non_finite_message(bus: Bus, t: float) -> str:
    bad = set(np.flatnonzero(~np.isfinite(bus.values)).tolist())
    names = [f"{c}.{p}[{e}]" for (c, p), ix in bus.out_index.items() for e, i in enumerate(ix) if i in bad]
    return f"non-finite value in {', '.join(names[:5])} at t={t:.9g} s"


def _chain(first: Callable[[], None], second: Call) -> Call:
    def op(t: float) -> None:
        first()
        second(t)
    return op
