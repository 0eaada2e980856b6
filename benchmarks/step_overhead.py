"""Per-step overhead of stepping an FMU from Python, against a pure-C loop.

The same closed loop (MassSpringDamper, x0 = 1 m, state feedback u = -K x with
K = [1.0, 0.5], communication step h) is run four ways:

(a) cosim      -- ``run_cosim``: the full master (System + gain block, one C call per
                  step for the FMU, every step recorded)
(b) fmpy loop  -- a hand-written FMPy ``FMU2Slave`` loop (setReal/doStep/getReal)
(c) simulate   -- ``fmpy.simulate_fmu`` with a ``step_finished`` callback that
                  applies the controller (reads x, v and sets F through ``recorder.fmu``)
(d) C loop     -- benchmarks/c_loop/c_loop_ensemble.c with one instance, dlopen-ing the same FMU binary

usage: python benchmarks/step_overhead.py [--json] [--steps N] [--h H]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

K = (1.0, 0.5)
X0 = 1.0
HERE = Path(__file__).resolve().parent


def run_cosim(fmu_path: Path, steps: int, h: float) -> float:
    """(a) The full cosim master (System, gain block, recording); returns ns per step."""
    ns, _ = _cosim(fmu_path, steps, h)
    return ns


def _cosim(fmu_path: Path, steps: int, h: float) -> tuple[float, np.ndarray]:
    from cosim.blocks import block_class
    from cosim.master import Experiment, Master
    from cosim.system import FmuComponent, System

    k1, k2 = K
    system = System(
        {"plant": FmuComponent("plant", fmu_path, {"x0": X0}),
         "ctrl": block_class("gain")("ctrl", K=[[-k1, -k2]])},
        ["plant.x -> ctrl.u[0]", "plant.v -> ctrl.u[1]", "ctrl.y -> plant.F"])
    master = Master(system, Experiment(0.0, steps * h, h, ("plant.x", "plant.v")))
    t0 = time.perf_counter_ns()
    result = master.run()  # includes set-up, recording every step and tear-down
    elapsed = time.perf_counter_ns() - t0
    return elapsed / steps, result.values[-1].copy()


def _fmpy_loop(fmu_path: Path, steps: int, h: float) -> tuple[float, np.ndarray]:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fmpy")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["x0"]], [X0])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr_in, vr_out = [vr["F"]], [vr["x"], vr["v"]]
    y = fmu.getReal(vr_out)
    k1, k2 = K
    t0 = time.perf_counter_ns()
    for n in range(steps):
        fmu.setReal(vr_in, [-(k1 * y[0] + k2 * y[1])])
        fmu.doStep(n * h, h)
        y = fmu.getReal(vr_out)
    elapsed = time.perf_counter_ns() - t0
    fmu.terminate()
    fmu.freeInstance()
    import shutil

    shutil.rmtree(unzip, ignore_errors=True)
    return elapsed / steps, np.array(y)


def _simulate_fmu(fmu_path: Path, steps: int, h: float) -> tuple[float, np.ndarray]:
    from fmpy import read_model_description, simulate_fmu

    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    vr_in, vr_out = [vr["F"]], [vr["x"], vr["v"]]
    k1, k2 = K

    def step_finished(t: float, recorder) -> bool:
        x, v = recorder.fmu.getReal(vr_out)
        recorder.fmu.setReal(vr_in, [-(k1 * x + k2 * v)])
        return True

    t0 = time.perf_counter_ns()
    result = simulate_fmu(str(fmu_path), stop_time=steps * h, output_interval=h,
                          start_values={"x0": X0, "F": -K[0] * X0}, output=["x", "v"],
                          step_finished=step_finished)
    elapsed = time.perf_counter_ns() - t0
    return elapsed / steps, np.array([result["x"][-1], result["v"][-1]])


def c_loop_ns(fmu_path: Path, n: int, steps: int, h: float) -> tuple[float, np.ndarray]:
    """ns per member-step of n instances of the loop stepped from C (the limit), and the last
    member's final [x, v]; n = 1 is the single-run limit."""
    import fmpy
    from fmpy import read_model_description

    from cosim.fmi import extract_fmu
    from cosim.fmi.locations import cache_dir

    md = read_model_description(str(fmu_path))
    library = extract_fmu(fmu_path) / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    exe = cache_dir() / "c_loop_ensemble"
    source = HERE / "c_loop" / "c_loop_ensemble.c"
    if not exe.exists() or exe.stat().st_mtime < source.stat().st_mtime:
        headers = Path(fmpy.__file__).parent / "c-code"
        subprocess.run(["gcc", "-O2", "-std=c99", f"-I{headers}", str(source), "-o", str(exe), "-ldl"],
                       check=True)
    out = subprocess.run([str(exe), str(library), md.guid, str(steps), repr(h), repr(X0),
                          repr(K[0]), repr(K[1]), str(n)], check=True, capture_output=True, text=True)
    ns, x, v = (float(s) for s in out.stdout.split())
    return ns, np.array([x, v])


def _c_loop(fmu_path: Path, steps: int, h: float) -> tuple[float, np.ndarray]:
    return c_loop_ns(fmu_path, 1, steps, h)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--h", type=float, default=1e-3, help="communication step in s")
    args = parser.parse_args(argv)

    sys.path.insert(0, str(HERE.parent))
    from cosim.fmi import build_fmu

    fmu = build_fmu("MassSpringDamper")
    runs = {
        "cosim": _cosim(fmu, args.steps, args.h),
        "fmpy_loop": _fmpy_loop(fmu, args.steps, args.h),
        "simulate_fmu": _simulate_fmu(fmu, args.steps, args.h),
        "c_loop": _c_loop(fmu, args.steps, args.h),
    }
    ref = runs["c_loop"][1]
    report: dict[str, float | int] = {"steps": args.steps, "h": args.h}
    for name, (ns, _) in runs.items():
        report[f"{name}_ns_per_step"] = round(ns, 1)
    for name in ("cosim", "fmpy_loop", "simulate_fmu"):
        report[f"{name}_over_c_loop"] = round(runs[name][0] / runs["c_loop"][0], 2)
    report["fmpy_loop_over_cosim"] = round(runs["fmpy_loop"][0] / runs["cosim"][0], 2)
    report["simulate_fmu_over_cosim"] = round(runs["simulate_fmu"][0] / runs["cosim"][0], 2)
    report["max_final_state_difference"] = float(max(np.max(np.abs(s - ref)) for _, s in runs.values()))
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"MassSpringDamper, u = -K x, K = {list(K)}, {args.steps} steps of h = {args.h:g} s")
    print(f"{'loop':<14}{'ns/step':>12}{'x C loop':>10}   final [x, v]")
    for name, (ns, state) in runs.items():
        print(f"{name:<14}{ns:>12.1f}{ns / runs['c_loop'][0]:>10.2f}   {state}")
    print(f"max difference of the final states: {report['max_final_state_difference']:.3g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
