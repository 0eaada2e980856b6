"""The master algorithm: fixed communication step, Gauss–Seidel outputs, event location.

One communication step [t_k, t_k + H]:

1. *Advance*: every FMU input is refreshed from the bus and set, every FMU does
   ``doStep(t_k, H)``, continuous block states are integrated with their inputs
   held, then FMU outputs are read back (Jacobi between FMUs: each sees the
   others' values at t_k).
2. *Events*: where some block has a continuous-time condition (``event_indicator``)
   and every FMU can roll back, the indicators are probed at t_k + H. If one
   fired, the step is rolled back (FMU state, block state, bus) and bisected to
   ``event_tolerance``; the system then advances to the located time t*, every
   every-step block produces its outputs at t* (where the trigger acts), and the
   rest of the step is taken from t* on, possibly with further events. Where an
   FMU cannot roll back, the condition is checked on the grid only and those events
   are marked ``localized=False``.
3. *Outputs* at t_{k+1} in topological order of the direct-feedthrough graph,
   only for components with a sample hit; *record*; then discrete ``update``.

Time is ``start + k * H`` with an integer k, never accumulated.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from cosim.blocks.base import Block
from cosim.errors import CosimError, SimulationError
from cosim.fmi import FmuStepper
from cosim.master.bus import Bus
from cosim.master.experiment import Event, Experiment, SimulationResult
from cosim.master.integrate import ContinuousStates
from cosim.system import FmuComponent, System


def _period_multiple(name: str, period: float | None, step: float) -> int:
    if period is None:
        return 1
    m = period / step
    mi = int(round(m))
    if mi < 1 or abs(m - mi) > 1e-9 * max(1.0, m):
        raise SimulationError(
            f"component '{name}': period {period} s is not a multiple of the communication step {step} s")
    return mi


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
        self.bus = Bus(system, emit=self._emit)  # _emit reads its state only once the run starts
        self.fmus: list[FmuComponent] = system.fmus()
        self.blocks: list[Block] = system.blocks()
        self.cont = ContinuousStates(self.blocks, experiment.integrator, experiment.substeps)
        self.ct_blocks = [b for b in self.blocks if b.has_event_indicator and b.period is None]
        self.can_locate = all(f.can_rollback for f in self.fmus)
        self.locate = bool(self.ct_blocks) and self.can_locate
        self._grid_only = {b.name for b in self.ct_blocks} if not self.can_locate else set()
        self.rec_idx, self.rec_names = self.bus.record_indices(tuple(experiment.record))
        self._build_schedule()
        self._fmu_states: list[Any] = [None] * len(self.fmus)

    # ------------------------------------------------------------------ set-up
    def _emit(self, component: str, kind: str, time: float, value: float) -> None:
        self.events.append(Event(time, component, kind, value, component not in self._grid_only))

    def _build_schedule(self) -> None:
        H = self.exp.step
        comps = self.system.components
        out_ops: list[tuple[int, Callable[[float], None], str]] = []
        every_ops: list[tuple[Callable[[float], None], str]] = []
        self.ct_index: dict[str, int] = {}
        for name in self.system.order:
            comp = comps[name]
            binding = self.bus.inputs[name]
            if isinstance(comp, FmuComponent):
                if comp.feedthrough:
                    op = self._fmu_feedthrough_op(comp, binding.gather)
                    out_ops.append((1, op, f"{name}.set/get"))
                    every_ops.append((op, f"{name}.set/get"))
                continue
            m = _period_multiple(name, comp.period, H)
            fn = comp.output
            if binding.gather is not None:
                fn = _chain(binding.gather, comp.output)
            out_ops.append((m, fn, f"{name}.output"))
            if comp.period is None:  # sampled blocks never act between their hits
                every_ops.append((fn, f"{name}.output"))
        self.out_ops = out_ops
        self.every_ops = every_ops
        updating = [b for b in self.blocks if type(b).update is not Block.update]
        self.upd_ops = [(_period_multiple(b.name, b.period, H), b.update, f"{b.name}.update")
                        for b in updating]
        # a block without feedthrough runs before its sources: refresh its gathered
        # inputs after the output pass so that update() sees this step's values
        self.late_gathers = [g for g in (self.bus.inputs[b.name].gather for b in updating
                                         if not b.feedthrough) if g is not None]
        # FMU advance: refresh gathered inputs, then one C call sets, steps and reads all.
        # Blocks with continuous states are refreshed too: a gathered input buffer otherwise
        # still holds the values of that block's last output call (one step stale when the
        # block precedes its sources in the output order), unlike an aliased one.
        advancing = (*self.fmus, *(b for b in self.blocks if b.n_continuous))
        self.gathers = [g for g in (self.bus.inputs[c.name].gather for c in advancing) if g is not None]
        self._probe_ops = self._probe_schedule() if self.ct_blocks else []
        self.stepper: FmuStepper | None = None

    @staticmethod
    def _fmu_feedthrough_op(comp: FmuComponent, gather: Callable[[], None] | None) -> Callable[[float], None]:
        set_in, get_out = comp.slave.set_inputs, comp.slave.get_outputs

        def op(t: float) -> None:
            if gather is not None:
                gather()
            set_in()
            get_out()
        return op

    def _setup(self) -> None:
        t0 = self.exp.start
        for f in self.fmus:
            n_out = len(f.slave.output_names)
            f.slave.bind(self.bus.inputs[f.name].buffer, self.bus.fmu_output_view(f.name, n_out))
            f.slave.setup(t0, self.exp.stop)
        if self.fmus:
            self.stepper = FmuStepper([f.slave for f in self.fmus])
        for b in self.blocks:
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

    def _snapshot(self) -> tuple:
        for i, f in enumerate(self.fmus):
            self._fmu_states[i] = f.slave.get_state(self._fmu_states[i])
        return (self.bus.values.copy(), [b.snapshot() for b in self.blocks],
                self.cont.x.copy(), len(self.events))

    def _restore(self, snap: tuple) -> None:
        bus, blocks, x, n_ev = snap
        for i, f in enumerate(self.fmus):
            f.slave.set_state(self._fmu_states[i])
        self.bus.values[:] = bus
        for b, s in zip(self.blocks, blocks):
            b.restore(s)
        self.cont.x[:] = x
        del self.events[n_ev:]

    def _probe_schedule(self) -> list[tuple[int, bool, Callable[[float], None], Any]]:
        """The output ops up to the last continuous-time trigger: (m, sampled, op, ct block or None)."""
        comps = self.system.components
        ct_ids = {id(b) for b in self.ct_blocks}
        ops = []
        for m, fn, label in self.out_ops:
            owner = comps[label.split(".", 1)[0]]
            ct = owner if id(owner) in ct_ids else None
            gather = self.bus.inputs[owner.name].gather if ct is not None else None
            ops.append((m, owner.period is not None, fn, (ct, gather) if ct is not None else None))
        last = max((i for i, op in enumerate(ops) if op[3] is not None), default=-1)
        return ops[:last + 1]

    def _probe_pass(self, t: float, grid_k: int | None) -> bool:
        """Run the output pass up to every trigger and report whether one fires."""
        saved = [b.snapshot() for b in self.blocks]
        n_ev = len(self.events)
        fired = False
        for m, sampled, fn, ct in self._probe_ops:
            if grid_k is None:
                if sampled:
                    continue
            elif grid_k % m:
                continue
            if ct is not None:
                block, gather = ct
                if gather is not None:
                    gather()
                val = block.event_indicator(t)
                if val is not None and val >= 0:
                    fired = True
                    break
            fn(t)
        for b, snap in zip(self.blocks, saved):
            b.restore(snap)
        del self.events[n_ev:]
        return fired

    def _step_with_events(self, k: int) -> None:
        """Advance from t_k to t_{k+1}, locating continuous-time events inside."""
        H, t0, tol = self.exp.step, self.exp.start, self.exp.event_tolerance
        ta = t0 + k * H
        tb = t0 + (k + 1) * H
        for _ in range(self.exp.max_events_per_step + 1):
            snap = self._snapshot()
            self._advance(ta, tb - ta)
            if not self._probe_pass(tb, k + 1):
                return
            lo, hi = ta, tb
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                self._restore(snap)
                self._advance(ta, mid - ta)
                if self._probe_pass(mid, None):
                    hi = mid
                else:
                    lo = mid
            if tb - hi <= tol:
                # the crossing is at the grid point itself: let the grid pass act there
                self._restore(snap)
                self._advance(ta, tb - ta)
                return
            self._restore(snap)
            self._advance(ta, hi - ta)
            for fn, _label in self.every_ops:
                fn(hi)
            ta = hi
        raise SimulationError(f"more than {self.exp.max_events_per_step} events inside the step "
                              f"starting at t={t0 + k * H:.9g} s (Zeno behaviour?)")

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
        every = max(1, exp.record_every)
        rows = list(range(0, N + 1, every))
        if rows[-1] != N:
            rows.append(N)
        rec_k = np.array(rows)
        record_row, finish_record = self._recorder(len(rows))
        out_ops, upd_ops, late_gathers = self.out_ops, self.upd_ops, self.late_gathers
        bus = self.bus.values
        r = 0
        next_rec = 0
        k = 0
        t = t0
        label = "setup"
        # non-finite values are detected and reported as one SimulationError below
        quiet = np.errstate(over="ignore", invalid="ignore", divide="ignore")
        quiet.__enter__()
        try:
            self._setup()
            advance = self._advance
            grid_step = None
            if self.stepper is not None and not self.gathers and not self.cont.n and N < 2**31 - 1:
                self.stepper.start_grid(t0, H)
                grid_step = self.stepper.advance_grid
            locate = self.locate
            for k in range(N + 1):
                t = t0 + k * H
                if k:
                    if locate:
                        label = "event location"
                        self._step_with_events(k - 1)
                    elif grid_step is not None:
                        label = "doStep"
                        grid_step(k - 1)
                    else:
                        label = "doStep"
                        advance(t0 + (k - 1) * H, H)
                for m, fn, label in out_ops:
                    if m == 1 or k % m == 0:
                        fn(t)
                if k == next_rec:
                    record_row(r)
                    r += 1
                    next_rec = rows[r] if r < len(rows) else -1
                if k == N:
                    break
                for g in late_gathers:
                    g()
                for m, fn, label in upd_ops:
                    if m == 1 or k % m == 0:
                        fn(t)
                if k % 1000 == 0 and not np.isfinite(bus).all():
                    self._raise_non_finite(t)
            if not np.isfinite(bus).all():
                self._raise_non_finite(t)
            for b in self.blocks:
                b.finish(t)
        except CosimError:
            raise
        except Exception as exc:
            raise SimulationError(f"{label} failed at t={t:.9g} s: {type(exc).__name__}: {exc}") from exc
        finally:
            quiet.__exit__(None, None, None)
            self._terminate()
        rec = finish_record()
        return SimulationResult(t0 + rec_k * H, list(self.rec_names), rec, list(self.events))

    def _recorder(self, n_rows: int) -> tuple[Callable[[int], None], Callable[[], np.ndarray]]:
        """A row writer for the recorded signals and a function giving the final table.

        A contiguous selection is copied as one slice; a small bus is copied whole and
        the columns picked at the end; otherwise the elements are gathered per row.
        """
        idx, bus = self.rec_idx, self.bus.values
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

    def _raise_non_finite(self, t: float) -> None:
        bad = np.flatnonzero(~np.isfinite(self.bus.values))
        names = [f"{c}.{p}[{e}]" for (c, p), ix in self.bus.out_index.items()
                 for e, i in enumerate(ix) if i in set(bad.tolist())]
        raise SimulationError(f"non-finite value in {', '.join(names[:5])} at t={t:.9g} s")

    def _terminate(self) -> None:
        for i, f in enumerate(self.fmus):
            if self._fmu_states[i] is not None:
                try:
                    f.slave.free_state(self._fmu_states[i])
                except CosimError:
                    pass
                self._fmu_states[i] = None
            f.slave.terminate()


def _chain(first: Callable[[], None], second: Callable[[float], None]) -> Callable[[float], None]:
    def op(t: float) -> None:
        first()
        second(t)
    return op


def simulate(system: System, experiment: Experiment) -> SimulationResult:
    """Run one co-simulation; see :class:`Master`."""
    return Master(system, experiment).run()
