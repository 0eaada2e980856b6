"""Ensemble engine: ns per member-step against the one-run path, FMPy and a pure-C loop.

Part 1, the MassSpringDamper + gain loop of benchmarks/step_overhead.py, at N members:

* ensemble -- :class:`cosim.master.ensemble.EnsembleMaster` over N systems (one C call
              per step for all N FMU instances, the gain vectorised, every step recorded)
* single   -- the one-run master (``Master``), per step
* fmpy     -- a hand-written FMPy loop, per step
* c loop   -- benchmarks/c_loop/c_loop_ensemble.c: N instances stepped from C (the limit)
* set-up   -- µs per member of building the N systems and the ensemble master before
              the run (``ensemble_setup_us_per_member``; its parts
              ``ensemble_setup_systems_us_per_member`` and ``ensemble_setup_master_us_per_member``),
              and the ensemble's ns per member-step with it spread over the run
              (``ensemble_total_ns_per_member_step``)

Part 2: ``et-nussbaum-example1`` with SEEDS seeds x 4 rules, ``--no-ensemble`` vs the
ensemble path (local executor, same machine, same run), wall time in s. ``--study-floor``
also times the same study stopped after its first communication step, in both modes
(``study_one_step_no_ensemble_s``, ``study_one_step_ensemble_s``): what is left with no
stepping at all (loading and checking the pipeline, starting the workers, building the 400
systems, encoding and writing the results), which bounds the study's ratio for any
ensemble engine: ``study_no_ensemble_s / study_one_step_ensemble_s``.

usage: python benchmarks/ensemble.py [--json] [--steps S] [--sizes 1,10,100,1000]
       [--study-seeds 100] [--study-stop T] [--no-study] [--no-members] [--study-batch B]
       [--study-floor]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import step_overhead as so  # noqa: E402  (the single-run loops, measured the same way)


def _systems(fmu: Path, n: int) -> list:
    from cosim.blocks import block_class
    from cosim.system import FmuComponent, System

    k1, k2 = so.K
    return [System({"plant": FmuComponent("plant", fmu, {"x0": so.X0}),
                    "ctrl": block_class("gain")("ctrl", K=[[-k1, -k2]])},
                   ["plant.x -> ctrl.u[0]", "plant.v -> ctrl.u[1]", "ctrl.y -> plant.F"])
            for _ in range(n)]


def ensemble_ns(fmu: Path, n: int, steps: int, h: float) -> tuple[float, float, float, np.ndarray]:
    """ns per member-step of the ensemble master's run (FMU instantiation, recording and
    tear-down included); µs per member of building the N member systems (FMU loading,
    ports, graph) and of building the master on them (bus, schedule) before it; and the
    last member's final [x, v]."""
    from cosim.master import Experiment
    from cosim.master.ensemble import EnsembleMaster

    t0 = time.perf_counter_ns()
    systems = _systems(fmu, n)
    ts = time.perf_counter_ns()
    master = EnsembleMaster(systems, Experiment(0.0, steps * h, h, ("plant.x", "plant.v")))
    t1 = time.perf_counter_ns()
    res = master.run()
    elapsed = time.perf_counter_ns() - t1
    return elapsed / (steps * n), (ts - t0) / n / 1e3, (t1 - ts) / n / 1e3, res[-1].result.values[-1].copy()


def study_wall(seeds: int, stop: float | None, enabled: bool) -> float:
    """Wall time in s of et-nussbaum-example1 (SEEDS seeds x 4 rules), local executor."""
    from cosim.pipeline import run_pipeline
    from cosim.pipeline.ensemble import EnsembleOptions
    from cosim.pipeline.executors import make_executor

    sets = [f"seeds={seeds}"] + ([f"experiment.stop={stop}"] if stop else [])
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        run_pipeline(HERE.parent / "pipelines" / "et-nussbaum-example1.yaml", out, sets,
                     executor=make_executor("local", ensemble=EnsembleOptions(enabled=enabled)))
        return time.perf_counter() - t0


def study_step() -> float:
    """The communication step H in s of et-nussbaum-example1."""
    from cosim.pipeline.engine import prepare

    _, runs = prepare(HERE.parent / "pipelines" / "et-nussbaum-example1.yaml", ["seeds=1"])
    return runs[0].experiment.step


def batch_location(members: int, stop: float | None) -> dict[str, float]:
    """CPU-process wall time in s of one batch of MEMBERS seeds of each threshold rule of
    et-nussbaum-example1, in this process: events located together (the default) and
    member by member; both give the same numbers (checked)."""
    from cosim.master.ensemble import EnsembleMaster
    from cosim.pipeline.engine import prepare
    from cosim.pipeline.ensemble import _build

    sets = [f"seeds={members}"] + ([f"experiment.stop={stop}"] if stop else [])
    out = {"grouped": 0.0, "per_member": 0.0}
    for variant in ("relative_csch", "fixed_threshold", "relative_threshold"):
        _, runs = prepare(HERE.parent / "pipelines" / "et-nussbaum-example1.yaml", sets, variants=[variant])
        values = {}
        for mode in ("grouped", "per_member"):
            master = EnsembleMaster([_build(r) for r in runs], runs[0].experiment)
            if mode == "per_member":
                master.group_min = 1 << 30
            t0 = time.perf_counter()
            got = master.run()
            out[mode] += time.perf_counter() - t0
            values[mode] = [g.result.values for g in got]
        assert all(np.array_equal(a, b) for a, b in zip(values["grouped"], values["per_member"]))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--h", type=float, default=1e-3)
    ap.add_argument("--sizes", default="1,10,100,1000")
    ap.add_argument("--study-seeds", type=int, default=100)
    ap.add_argument("--study-stop", type=float, default=None, help="shorten the study horizon (s)")
    ap.add_argument("--no-study", action="store_true")
    ap.add_argument("--no-members", action="store_true", help="only the study part")
    ap.add_argument("--study-batch", type=int, default=0,
                    help="also time one batch of this many members per threshold rule in this process, "
                         "events located together and member by member")
    ap.add_argument("--study-floor", action="store_true",
                    help="also time the study stopped after one communication step, both modes")
    args = ap.parse_args(argv)
    from cosim.fmi import resolve_fmu

    fmu = resolve_fmu("MassSpringDamper")
    sizes = [] if args.no_members else [int(s) for s in args.sizes.split(",")]
    report: dict = {}
    ens, cl, build, systems_us, master_us = {}, {}, {}, {}, {}
    if sizes:
        single, ref = so._cosim(fmu, args.steps, args.h)
        fmpy_ns, _ = so._fmpy_loop(fmu, args.steps, args.h)
        for n in sizes:
            ens[n], systems_us[n], master_us[n], last = ensemble_ns(fmu, n, args.steps, args.h)
            build[n] = systems_us[n] + master_us[n]
            assert np.allclose(last, ref, rtol=1e-12, atol=1e-14), (n, last, ref)  # same loop, same answer
            cl[n], _ = so.c_loop_ns(fmu, n, args.steps, args.h)
        report = {
            "ensemble_ns_per_member_step": {str(n): round(ens[n], 1) for n in sizes},
            "ensemble_setup_us_per_member": {str(n): round(build[n], 1) for n in sizes},
            # the set-up's two parts: the member systems, then the ensemble master on them
            "ensemble_setup_systems_us_per_member": {str(n): round(systems_us[n], 1) for n in sizes},
            "ensemble_setup_master_us_per_member": {str(n): round(master_us[n], 1) for n in sizes},
            "ensemble_total_ns_per_member_step": {str(n): round(ens[n] + 1e3 * build[n] / args.steps, 1)
                                                  for n in sizes},
            "single_ns_per_step": round(single, 1),
            "fmpy_loop_ns_per_step": round(fmpy_ns, 1),
            "c_loop_ns_per_member_step": {str(n): round(cl[n], 1) for n in sizes},
        }
    if not args.no_study:
        report["study_seeds"] = args.study_seeds
        report["study_stop_s"] = args.study_stop
        report["study_no_ensemble_s"] = round(study_wall(args.study_seeds, args.study_stop, False), 2)
        report["study_ensemble_s"] = round(study_wall(args.study_seeds, args.study_stop, True), 2)
        if args.study_floor:
            h = study_step()
            report["study_one_step_no_ensemble_s"] = round(study_wall(args.study_seeds, h, False), 2)
            report["study_one_step_ensemble_s"] = round(study_wall(args.study_seeds, h, True), 2)
        if args.study_batch:
            times = batch_location(args.study_batch, args.study_stop)
            report["study_batch_members"] = args.study_batch
            report["study_batch_grouped_s"] = round(times["grouped"], 2)
            report["study_batch_per_member_s"] = round(times["per_member"], 2)
    if args.json:
        print(json.dumps(report))
        return 0
    if sizes:
        single, fmpy_ns = report["single_ns_per_step"], report["fmpy_loop_ns_per_step"]
        print(f"single run: {single:.1f} ns/step   FMPy loop: {fmpy_ns:.1f} ns/step")
        total = report["ensemble_total_ns_per_member_step"]
        print(f"{'N':>6}{'ensemble ns/member-step':>26}{'C loop ns/member-step':>24}{'vs FMPy':>10}"
              f"{'set-up us/member':>18}{'with set-up ns':>16}")
        for n in sizes:
            print(f"{n:>6}{ens[n]:>26.1f}{cl[n]:>24.1f}{fmpy_ns / ens[n]:>9.1f}x{build[n]:>18.1f}"
                  f"{total[str(n)]:>16.1f}")
    if not args.no_study:
        a, b = report["study_no_ensemble_s"], report["study_ensemble_s"]
        print(f"et-nussbaum-example1 ({args.study_seeds} seeds x 4): --no-ensemble {a:.1f} s, "
              f"ensemble {b:.1f} s ({a / b:.2f}x)")
        if args.study_floor:
            c, d = report["study_one_step_no_ensemble_s"], report["study_one_step_ensemble_s"]
            print(f"  stopped after one step: --no-ensemble {c:.2f} s, ensemble {d:.2f} s; "
                  f"bound on the ratio with free stepping: {a / d:.1f}x")
        if args.study_batch:
            g, p = report["study_batch_grouped_s"], report["study_batch_per_member_s"]
            print(f"  one batch of {args.study_batch} per threshold rule: events located together {g:.1f} s, "
                  f"member by member {p:.1f} s ({p / g:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
