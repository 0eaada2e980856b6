"""The master algorithm: fixed communication step, Gauss–Seidel outputs, event location.

One communication step [t_k, t_k + H]:

1. *Advance*: every FMU input is refreshed from the bus and set, every FMU does
   ``doStep(t_k, H)``, continuous block states are integrated with their inputs
   held, then FMU outputs are read back (Jacobi between FMUs: each sees the
   others' values at t_k). One call into the C stepper steps all FMUs.
2. *Events* (:mod:`cosim.master.events`): where some block has a continuous-time
   condition and every FMU can roll back, crossings inside the step are located
   by rollback and bisection. Where an FMU cannot roll back, the condition is
   checked on the grid only and those events are marked ``localized=False``.
3. *Outputs* at t_{k+1} in topological order of the direct-feedthrough graph,
   only for components with a sample hit (:mod:`cosim.master.schedule`);
   *record* (:mod:`cosim.master.recorder`); then discrete ``update``.

Time is ``start + k * H`` with an integer k, never accumulated.

A run may end before ``stop``: when an FMU asks to end the simulation it ends at the
last communication point every component completed (the start of the step that
asked), and when a block calls :meth:`~cosim.blocks.base.Block.end_run` at the point
where it asked, once that point's outputs, record and updates are done. Signals and
events up to there are kept; the result names the end time and reason.
"""

from __future__ import annotations

import logging
from typing import Callable

import numpy as np

from cosim.blocks import step_kernels
from cosim.blocks.base import Block
from cosim.errors import CosimError, FmuError, FmuTerminated, SimulationError
from cosim.fmi import FmuStepper
from cosim.master.bus import Bus
from cosim.master.events import EventLocator
from cosim.master.experiment import Event, Experiment, SimulationResult
from cosim.master.integrate import ContinuousStates
from cosim.master import progress
from cosim.master.recorder import Recorder
from cosim.master.schedule import Schedule
from cosim.system import FmuComponent, System
from cosim.system.fmu_component import attach_readouts, column_dtypes

log = logging.getLogger(__name__)

#: steps between checks of the bus for non-finite values
_CHECK_EVERY = 100


class NonFiniteValue(SimulationError):
    """A signal became non-finite; ``partial`` holds the signals recorded before it."""

    def __init__(self, message: str, partial: SimulationResult) -> None:
        super().__init__(message)
        self.partial = partial


class Master:
    """Co-simulate a checked :class:`System` over an :class:`Experiment`.

    Parameters
    ----------
    system : System
    experiment : Experiment
    """

    def __init__(self, system: System, experiment: Experiment) -> None:
        self.system = system
        self.exp = experiment
        if experiment.step <= 0 or experiment.stop <= experiment.start:
            raise SimulationError("experiment needs step > 0 and stop > start")
        self.events: list[Event] = []
        attach_readouts(system, experiment.record)  # recorded variables that are no ports, before the bus
        self.bus = Bus(system, emit=self._emit)  # _emit reads its state only once the run starts
        self.fmus: list[FmuComponent] = system.fmus()
        self.blocks: list[Block] = system.blocks()
        self.cont = ContinuousStates(self.blocks, experiment.integrator, experiment.substeps)
        ct_blocks = [b for b in self.blocks if b.has_event_indicator and b.period is None]
        can_locate = all(f.can_rollback for f in self.fmus)
        self._grid_only = {b.name for b in ct_blocks} if not can_locate else set()
        self.rec_idx, self.rec_names = self.bus.record_indices(tuple(experiment.record))
        self.rec_dtypes = column_dtypes(system, self.rec_names)
        self.schedule = Schedule(system, self.bus, experiment.step)
        # the run loop's input refreshes as C copies (the same elements copied); the schedule's
        # ops keep the bus's own (event location calls those)
        self._c_gathers = _c_gathers(self.bus)
        self._kernels = _output_kernels(system, self.schedule)
        self.gathers = self._fast(self.schedule.advance_gathers)
        self.locator: EventLocator | None = None
        if ct_blocks and can_locate:
            self.locator = EventLocator(
                self.fmus, self.blocks, ct_blocks, self.schedule, self.bus.values, self.cont,
                self.events, self._advance, experiment.start, experiment.step,
                experiment.event_tolerance, experiment.max_events_per_step)
        self.stepper: FmuStepper | None = None
        self._end_requests: list[tuple[str, float, str]] = []  # filled by Block.end_run

    # ------------------------------------------------------------------ set-up
    def _emit(self, component: str, kind: str, time: float, value: float) -> None:
        self.events.append(Event(time, component, kind, value, component not in self._grid_only))

    def _setup(self) -> None:
        t0 = self.exp.start
        for f in self.fmus:
            f.slave.setup(t0, self.exp.stop, self.exp.tolerance)
        if self.fmus:
            self.stepper = FmuStepper([f.slave for f in self.fmus])
        for b in self.blocks:
            b._end_requests = self._end_requests
            b.start(t0)
        self.cont.initialize()

    # ------------------------------------------------------------------ stepping
    def _advance(self, t: float, h: float) -> None:
        # continuous block states first: their inputs must still show time t
        for fn in self.gathers:
            fn()
        if self.cont.n:
            self.cont.advance(t, h)
        if self.stepper is not None:
            self.stepper.advance(t, h)

    # ------------------------------------------------------------------ run
    def run(self) -> SimulationResult:
        """Simulate and return the recorded signals and events.

        Raises
        ------
        FmiCallError
            An FMU returned a status above OK (names FMU, function, time, status).
        SimulationError
            A block raised, or a signal became non-finite (names block and time).
        """
        exp = self.exp
        H, t0, N = exp.step, exp.start, exp.n_steps
        recorder = Recorder(self.bus.values, self.rec_idx, N, exp.record_every)
        rows = recorder.grid
        record_row = recorder.row
        # the ops acting at grid point k: out_phases[k % out_period] (no test per op)
        out_period, out_phases = self._phases(self.schedule.outputs)
        upd_period, upd_phases = self._phases(self.schedule.updates)
        late_gathers = self._fast(self.schedule.late_gathers)
        bus = self.bus.values
        end_requests = self._end_requests
        end_k, reason = N, "stop_time"
        r = 0
        next_rec = 0
        k = 0
        checked = 0  # last grid index at which every bus value was finite
        t = t0
        label = "setup"
        # non-finite values are detected and reported as one SimulationError below
        quiet = np.errstate(over="ignore", invalid="ignore", divide="ignore")
        quiet.__enter__()
        # where the run is, for a watchdog that kills it (cosim.master.progress)
        cell = progress.cell()
        cell[2], cell[0], cell[1] = progress.SETUP, t0, np.nan
        try:
            self._setup()
            # the step's parts as _advance makes them, inline in the loop below
            adv_gathers = self.gathers
            cont_advance = self.cont.advance if self.cont.n else None
            fmu_advance = self.stepper.advance if self.stepper is not None else None
            grid_step = None
            if self.stepper is not None and not self.gathers and not self.cont.n and N < 2**31 - 1:
                self.stepper.start_grid(t0, H)
                grid_step = self.stepper.advance_grid
            step_with_events = self.locator.step_with_events if self.locator is not None else None
            cell[2] = progress.EVENTS if step_with_events is not None else progress.DOSTEP
            cell[0] = cell[1] = t0 - H
            for k in range(N + 1):
                t = t0 + k * H
                if k:
                    cell[0] = t_step = t0 + (k - 1) * H
                    if step_with_events is not None:
                        label = "event location"
                        step_with_events(k - 1)
                    elif grid_step is not None:
                        label = "doStep"
                        grid_step(k - 1)
                    else:
                        label = "doStep"
                        for g in adv_gathers:
                            g()
                        if cont_advance is not None:
                            cont_advance(t_step, H)
                        if fmu_advance is not None:
                            fmu_advance(t_step, H)
                    cell[1] = t_step
                for gather, fn, label in out_phases[k % out_period]:
                    if gather is not None:
                        gather()
                    fn(t)
                if k == next_rec:
                    record_row(r)
                    r += 1
                    next_rec = rows[r] if r < len(rows) else -1
                if k == N:
                    break
                for g in late_gathers:
                    g()
                for _, fn, label in upd_phases[k % upd_period]:
                    fn(t)
                if end_requests:
                    break
                # every _CHECK_EVERY steps (a per-step check would cost more than the step);
                # the first non-finite grid point is then found in the recorded rows
                if k % _CHECK_EVERY == 0:
                    if not np.isfinite(bus).all():
                        self._raise_non_finite(t, recorder, r, checked)
                    checked = k
            if end_requests:
                end_k, reason = k, end_requests[0][2]
            if not np.isfinite(bus).all():
                self._raise_non_finite(t, recorder, r, checked)
            cell[2] = progress.FINISH
            for b in self.blocks:
                b.finish(t)
        except FmuError as exc:
            stop = self._stop_request(exc)
            if stop is None or k < 1:
                raise
            end_k, reason = k - 1, "fmu_terminated"
            log.info("%s; the run ends at t=%.9g s", stop, t0 + end_k * H)
            for b in self.blocks:
                b.finish(t0 + end_k * H)
        except CosimError:
            raise
        except Exception as exc:
            raise SimulationError(f"{label} failed at t={t:.9g} s: {type(exc).__name__}: {exc}") from exc
        finally:
            quiet.__exit__(None, None, None)
            self._terminate()
        if end_k == N:
            return SimulationResult(recorder.times(t0, H), list(self.rec_names), recorder.table(),
                                    list(self.events), t0 + N * H, reason, self.rec_dtypes)
        # ended early: keep the rows recorded so far, and the end point itself
        grid = rows[:r]
        if not grid or grid[-1] != end_k:
            record_row(r)
            r += 1
            grid = grid + [end_k]
        end_time = t0 + end_k * H
        return SimulationResult(t0 + np.array(grid) * H, list(self.rec_names), recorder.table()[:r].copy(),
                                [e for e in self.events if e.time <= end_time], end_time, reason,
                                self.rec_dtypes)

    def _phases(self, ops: tuple) -> tuple[int, _Phases | list]:
        """``(period, lists)``: the ops acting at grid point k are ``lists[k % period]``
        (:meth:`Schedule.phases`, with the C gathers and the blocks' output kernels; worked
        out per grid point where the period is too long)."""
        phases = self.schedule.phases(ops)
        if phases is not None:
            period, lists = phases
            fast, kernels = self._c_gathers, self._kernels
            return period, [_merge_kernels([(None if g is None else fast.get(id(g), g), kernels.get(id(fn), fn), label)
                                            for g, fn, label in ops_k]) for ops_k in lists]
        return 2**62, _Phases(ops)

    def _fast(self, gathers: tuple) -> tuple:
        """``gathers`` with the C copy in place of each bus gather that has one."""
        return tuple(self._c_gathers.get(id(g), g) for g in gathers)

    def _stop_request(self, exc: FmuError) -> FmuTerminated | None:
        """The FMU's request to end the simulation that ``exc`` is, or None for a failure."""
        name = getattr(exc, "fmu", None)
        for f in self.fmus:
            if f.slave.instance_name == name:
                return f.slave.after_failure(exc)
        return None

    def _raise_non_finite(self, t: float, recorder: Recorder, n_rows: int, checked: int) -> None:
        """Raise :class:`NonFiniteValue` at the first recorded grid point with a non-finite
        value (between the last finite check and ``t``), keeping the rows before it."""
        exp = self.exp
        bad = set(np.flatnonzero(~np.isfinite(self.bus.values)).tolist())
        names = [f"{c}.{p}[{e}]" for (c, p), ix in self.bus.out_index.items()
                 for e, i in enumerate(ix) if i in bad]
        times = recorder.times(exp.start, exp.step)[:n_rows]
        table = recorder.table()[:n_rows]
        finite = np.isfinite(table).all(axis=1)
        first = int(np.argmin(finite)) if n_rows and not finite.all() else n_rows
        t_checked = exp.start + checked * exp.step
        # exact on every grid point when a recorded signal is among the non-finite ones
        exact = first < n_rows and exp.record_every == 1
        if exact:
            names = [n for n, ok in zip(self.rec_names, np.isfinite(table[first])) if not ok]
            where = f"at t={times[first]:.9g} s"
        else:
            keep = int(np.searchsorted(times, t_checked, side="right"))
            first = min(first, keep)
            where = f"between t={t_checked:.9g} s and t={t:.9g} s"
        partial = SimulationResult(times[:first].copy(), list(self.rec_names), table[:first].copy(),
                                   list(self.events), dtypes=self.rec_dtypes)
        raise NonFiniteValue(f"non-finite value in {', '.join(names[:5])} {where}", partial)

    def _terminate(self) -> None:
        for b in self.blocks:
            b._end_requests = None
        if self.locator is not None:
            self.locator.free_states()
        for f in self.fmus:
            f.slave.terminate()


class _Phases:
    """``lists[k]`` of :meth:`Schedule.phases` worked out at each k, for a period too long
    to lay out (multiples without a small common multiple)."""

    def __init__(self, ops: tuple) -> None:
        self.ops = [(op.multiple, (op.gather, op.output, op.label) if op.output is not None
                     else (None, op.call, op.label)) for op in ops]

    def __getitem__(self, k: int) -> list:
        return [entry for m, entry in self.ops if k % m == 0]


def _c_gathers(bus: Bus) -> dict[int, Callable[[], None]]:
    """By ``id`` of each component's bus gather, a C kernel copying the same bus elements
    into the same input buffer (:func:`cosim.blocks.step_kernels.gather`), where it can be made."""
    fast: dict[int, Callable[[], None]] = {}
    for name, binding in bus.inputs.items():
        if binding.gather is None:
            continue
        src, _ = bus.input_sources(name)
        connected = np.flatnonzero(src >= 0)
        if connected.size == src.size:
            kernel = step_kernels.gather(bus.values, src, binding.buffer)
        else:
            kernel = step_kernels.gather(bus.values, src[connected], binding.buffer, connected)
        if kernel is not None:
            fast[id(binding.gather)] = kernel
    return fast


def _merge_kernels(ops: list[tuple]) -> list[tuple]:
    """``(gather, call, label)`` ops with each run of consecutive ops made of C kernels only
    (:func:`cosim.blocks.step_kernels.is_kernel`: they raise nothing) as one kernel running
    them in the same order."""
    out: list[tuple] = []
    run: list[tuple] = []

    def flush() -> None:
        if len(run) > 1:
            parts = tuple(k for g, fn, _ in run for k in (g, fn) if k is not None)
            out.append((None, step_kernels.sequence(parts), " + ".join(label for _, _, label in run)))
        else:
            out.extend(run)
        run.clear()

    for op in ops:
        gather, fn, _ = op
        if step_kernels.is_kernel(fn) and (gather is None or step_kernels.is_kernel(gather)):
            run.append(op)
        else:
            flush()
            out.append(op)
    flush()
    return out


def _output_kernels(system: System, schedule: Schedule) -> dict[int, Callable[[float], None]]:
    """By ``id`` of each block output call of the schedule's phases, the block's compiled
    stand-in (:meth:`Block.one_run_kernel`), where it has one. Asked here, once the bus has
    bound the ports and the continuous states their views (the kernels point into both)."""
    kernels: dict[int, Callable[[float], None]] = {}
    for op in schedule.outputs:
        comp = system.components[op.component]
        if op.action != "output" or not isinstance(comp, Block):
            continue
        kernel = comp.one_run_kernel("output")
        if kernel is not None:
            kernels[id(op.output if op.output is not None else op.call)] = kernel
    return kernels


def simulate(system: System, experiment: Experiment) -> SimulationResult:
    """Run one co-simulation; see :class:`Master`."""
    return Master(system, experiment).run()
