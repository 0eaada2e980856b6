"""Ensembles of runs: the runs of a batch that share their structure run in lock-step.

A batch (what an executor hands one worker) is split by :func:`structure_key`:
runs with the same components, block kinds, port sizes, connections and
experiment are the members of one :class:`~cosim.master.ensemble.EnsembleMaster`
(at most :attr:`EnsembleOptions.size`, and never more than the recorded signals of
:attr:`EnsembleOptions.memory_budget` bytes); a run alone in its group takes the
one-run path. Each member's outcome is built exactly as
:func:`~cosim.pipeline.execute.execute_run` builds a run's.

An FMU that declares ``canBeInstantiatedOnlyOncePerProcess`` is never instantiated twice
in one process (the FMU layer refuses, :mod:`cosim.fmi.library`): its runs are never
batched, the first one of a process runs in it, every further one in a fresh Python
process of its own (:func:`run_in_own_process`), said once in the log.
"""

from __future__ import annotations

import logging
import os
import pickle
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Hashable, Iterator, Sequence

from cosim.blocks.base import Block
from cosim.errors import CosimError, SimulationError
from cosim.master import Experiment
from cosim.master.bus import layout
from cosim.master.ensemble import EnsembleMaster, MemberResult
from cosim.metrics import MetricSpec
from cosim.pipeline.build import build_system
from cosim.pipeline.execute import RunOutcome, _now, execute_run, failed_outcome, outcome_of
from cosim.pipeline.model import SystemSpec
from cosim.pipeline.runs import RunSpec
from cosim.system import FmuComponent, System

log = logging.getLogger(__name__)

#: members of one ensemble at most, whatever the memory budget allows
MAX_MEMBERS = 1000


@dataclass(frozen=True)
class EnsembleOptions:
    """How runs are grouped into ensembles.

    Attributes
    ----------
    enabled : bool
        False: every run alone (``cosim run --no-ensemble``).
    size : int or None
        Members per ensemble at most (``--ensemble-size``); None: automatic.
    memory_budget : int
        Bytes of recorded signals one ensemble may hold (automatic size), 256 MiB.
    """

    enabled: bool = True
    size: int | None = None
    memory_budget: int = 256 * 2**20

    def batch_cap(self, one_run: int = 25) -> int:
        """Runs per executor batch at most: a batch is what can become one ensemble, so
        with ensembles on it is the member cap, not the one-run path's ``one_run``."""
        if not self.enabled:
            return one_run
        return max(1, min(self.size, MAX_MEMBERS)) if self.size else MAX_MEMBERS

    def batches_per_worker(self) -> int:
        """Executor batches per worker: 2 with ensembles (a batch of event-located members costs
        per round of location about what half as many cost: 53 against 93 us per member-step
        at 100 and 50 members of et-nussbaum-example1), else 4 (finer load balance)."""
        return 2 if self.enabled else 4

    def members(self, system: System, experiment: Experiment) -> int:
        """Members per ensemble for runs of this structure."""
        rows = experiment.n_steps // max(1, experiment.record_every) + 2
        cols = len(experiment.record) * 8 if experiment.record else layout(system)[1]  # upper bound
        per_member = 2 * 8 * rows * max(1, cols)  # the (rows, N, cols) table + each member's copy
        auto = max(1, min(MAX_MEMBERS, self.memory_budget // per_member))
        return max(1, min(auto, self.size)) if self.size else auto


def structure_key(system: System, experiment: Experiment) -> Hashable:
    """What members of one ensemble share: components, kinds, ports, connections, experiment."""
    comps = []
    for name, c in system.components.items():
        ports = (tuple((p.name, p.size) for p in c.inputs), tuple((p.name, p.size) for p in c.outputs))
        if isinstance(c, FmuComponent):
            comps.append((name, "fmu", str(c.slave.path), ports, c.feedthrough, c.can_rollback))
        else:
            b: Block = c
            comps.append((name, type(b).__module__, type(b).__qualname__, ports, b.period, b.feedthrough,
                          b.n_continuous, b.has_event_indicator))
    sources = tuple(sorted((k, tuple(v)) for k, v in system.sources.items()))
    return (tuple(comps), tuple(system.order), sources, repr(experiment))


def _build(run: RunSpec, fmu_paths: dict[tuple[str, Path], Path] | None = None) -> System:
    """The run's system; ``fmu_paths`` shares FMU resolution among the runs of one batch."""
    return build_system(SystemSpec.model_validate(run.system), Path(run.base_dir), fmu_paths=fmu_paths)


def execute_runs(runs: Sequence[RunSpec], metrics: list[MetricSpec], verbose: bool,
                 options: EnsembleOptions) -> Iterator[tuple[int, RunOutcome]]:
    """``(index in runs, outcome)`` of every run, as each finishes (members of one
    ensemble together)."""
    if not options.enabled or len(runs) < 2:
        for i, run in enumerate(runs):
            yield i, _alone(run, metrics, verbose)
        return
    groups: dict[Hashable, list[tuple[int, RunSpec, System]]] = {}
    fmu_paths: dict[tuple[str, Path], Path] = {}
    for i, run in enumerate(runs):
        try:
            system = _build(run, fmu_paths)
        except Exception:  # the one-run path reports it as it always does
            yield i, execute_run(run, metrics, verbose)
            continue
        once = _once_fmus(system)
        if once:
            yield i, _once_per_process(run, metrics, verbose, system, once)
            continue
        if any(getattr(f.slave, "model_exchange", False) for f in system.fmus()):
            # cosim integrates a Model Exchange FMU in Python, one instance at a time
            yield i, execute_run(run, metrics, verbose, system=system)
            continue
        groups.setdefault(structure_key(system, run.experiment), []).append((i, run, system))
    for members in groups.values():
        size = options.members(members[0][2], members[0][1].experiment)
        for a in range(0, len(members), size):
            chunk = members[a:a + size]
            if len(chunk) == 1:
                i, run, system = chunk[0]
                yield i, execute_run(run, metrics, verbose, system=system)
            else:
                yield from _ensemble(chunk, metrics, verbose)


def _alone(run: RunSpec, metrics: list[MetricSpec], verbose: bool) -> RunOutcome:
    """One run on the one-run path (in a process of its own where an FMU of it needs one)."""
    try:
        system = _build(run)
    except Exception:  # the one-run path reports it as it always does
        return execute_run(run, metrics, verbose)
    once = _once_fmus(system)
    if once:
        return _once_per_process(run, metrics, verbose, system, once)
    return execute_run(run, metrics, verbose, system=system)


def _once_fmus(system: System) -> list[FmuComponent]:
    """The FMUs of ``system`` that may be instantiated only once per process."""
    return [f for f in system.fmus() if getattr(f.slave, "once_per_process", False)]


_ONCE_SAID: set[str] = set()  # FMUs whose once-per-process fallback was logged in this process


def _once_per_process(run: RunSpec, metrics: list[MetricSpec], verbose: bool, system: System,
                      once: list[FmuComponent]) -> RunOutcome:
    """One run of a system with an FMU that may be instantiated only once per process: here
    if no such FMU of it was instantiated in this process yet, else in a process of its own."""
    for f in once:
        if f.slave.model_name not in _ONCE_SAID:
            _ONCE_SAID.add(f.slave.model_name)
            log.info("FMU '%s' (%s) declares canBeInstantiatedOnlyOncePerProcess: its runs are not "
                     "batched, each runs alone in a process of its own", f.name, f.slave.model_name)
    if not any(f.slave.instantiated_in_process for f in once):
        return execute_run(run, metrics, verbose, system=system)
    for f in system.fmus():  # loaded only; the run is built again in its own process
        f.slave.terminate()
    return run_in_own_process(run, metrics, verbose)


def run_in_own_process(run: RunSpec, metrics: list[MetricSpec], verbose: bool) -> RunOutcome:
    """:func:`~cosim.pipeline.execute.execute_run` in a fresh Python process (stderr shared).

    A subprocess, not multiprocessing: the local executor's workers are daemonic and may
    not have children of their own. A child that dies fails the run with the reason.
    """
    fd, path = tempfile.mkstemp(prefix="cosim-run-", suffix=".pickle")
    os.close(fd)
    try:
        proc = subprocess.run([sys.executable, "-c", "from cosim.pipeline.ensemble import _own_process_main;"
                               "_own_process_main()", path],
                              input=pickle.dumps((run, metrics, verbose), protocol=pickle.HIGHEST_PROTOCOL),
                              stdout=subprocess.DEVNULL, check=False)
        if proc.returncode == 0:
            with open(path, "rb") as f:
                return pickle.load(f)
        from cosim.pipeline.executors.worker import death_reason

        return failed_outcome(run, f"its own process ended: {death_reason(proc.returncode)}")
    finally:
        os.unlink(path)


def _own_process_main() -> None:
    """Entry of :func:`run_in_own_process`'s child: a pickled run on stdin, its outcome to argv[1]."""
    from cosim.pipeline.executors.watchdog import die_with_parent

    die_with_parent()
    run, metrics, verbose = pickle.loads(sys.stdin.buffer.read())
    outcome = execute_run(run, metrics, verbose)
    with open(sys.argv[1], "wb") as f:
        pickle.dump(outcome, f, protocol=pickle.HIGHEST_PROTOCOL)


def _ensemble(chunk: list[tuple[int, RunSpec, System]], metrics: list[MetricSpec],
              verbose: bool) -> Iterator[tuple[int, RunOutcome]]:
    started = _now()
    t0 = time.perf_counter()
    try:
        results = EnsembleMaster([s for _, _, s in chunk], chunk[0][1].experiment).run()
    except CosimError as exc:  # common to every member (e.g. a bad record list): one at a time
        log.info("ensemble of %d runs falls back to one run at a time: %s", len(chunk), exc)
        for _, _, system in chunk:
            for f in system.fmus():
                f.slave.terminate()
        for i, run, _ in chunk:
            yield i, execute_run(run, metrics, verbose)
        return
    share = (time.perf_counter() - t0) / len(chunk)
    for (i, run, _), res in zip(chunk, results):
        if res.result is None:
            # A member that did not finish normally (an FMU error or stop request, a block
            # that raised or asked to end the run, a non-finite value) is simulated again on
            # the one-run path, the reference: its stored signals up to the failure, its end
            # time and reason and its message are then exactly what --no-ensemble gives.
            yield i, execute_run(run, metrics, verbose)
            continue
        yield i, outcome_of(run, metrics, verbose, started, _member(res), _wall(share))


def _member(res: MemberResult) -> Any:
    def simulate() -> Any:
        if res.result is None:
            raise SimulationError(res.error)
        return res.result
    return simulate


def _wall(share: float) -> Any:
    t0 = time.perf_counter()
    return lambda: share + time.perf_counter() - t0


def split_after_crash(left: list[RunSpec], options: EnsembleOptions) -> tuple[RunSpec | None, list[list[RunSpec]]]:
    """After a worker died in a batch: the run to blame (if known) and the batches to redo.

    On the one-run path the first unfinished run was executing: it is blamed. An
    ensemble's unfinished members were all executing: they are split in halves
    and redone, down to single runs, until the crashing one runs alone.
    """
    if not options.enabled or len(left) == 1:
        return left[0], ([left[1:]] if left[1:] else [])
    half = (len(left) + 1) // 2
    return None, [left[:half], left[half:]]
