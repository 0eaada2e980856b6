"""What the pipeline adds over calling the runs in a plain loop.

1000 runs of the MassSpringDamper + LQR experiment of ``pipelines/msd-lqr.yaml``,
0.01 s of simulated time each (10 communication steps), made distinct by a sweep of
the stiffness (100 values) x 10 noise seeds:

* **loop**: ``execute_run`` over the runs in one process (no scheduling, hashing,
  Parquet or worker processes);
* **pipeline**: ``run_pipeline`` with the ``local`` executor on 2 workers into a fresh
  result folder (expansion and hashing, worker start-up, batching, every Parquet file,
  consolidation).

Prints both wall times and the ratio pipeline / loop (target: under 1.5), and the CPU
time of each side (parent + workers for the pipeline; the fork server's one-off imports
are not counted), which a busy machine does not distort the way it distorts wall time. Both sides
use a single-threaded BLAS (``OMP/OPENBLAS/MKL_NUM_THREADS=1`` unless set), as the
executor's workers do. ``--workers 1`` shows the pipeline's own cost without the
parallel speed-up.
Usage: ``python benchmarks/pipeline_overhead.py [--json] [--runs N] [--workers W] [--repeat R]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

# Both sides single-threaded BLAS, as the local executor's workers are: a fair loop.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from cosim.pipeline import prepare, run_pipeline  # noqa: E402
from cosim.pipeline.execute import execute_run, metric_specs  # noqa: E402
from cosim.pipeline.executors import LocalExecutor  # noqa: E402

SEEDS = 10


def pipeline_file(folder: Path, runs: int) -> Path:
    """msd-lqr with a stiffness sweep and seeds; metrics restricted to what 0.01 s allows."""
    text = (REPO / "pipelines" / "msd-lqr.yaml").read_text()
    body, _metrics = text.split("\nmetrics:", 1)
    ks = [round(1.0 + 0.01 * i, 4) for i in range(max(1, runs // SEEDS))]
    body += (
        "\nsweep:\n  grid:\n    system.components.plant.parameters.k: " + json.dumps(ks) +
        f"\nseeds: {SEEDS}\n"
        "metrics:\n"
        "  - {name: rms_error, kind: rms, signal: \"plant.x[0]\", reference: \"ref.y[0]\"}\n"
        "  - {name: effort, kind: effort_energy, signal: \"ctrl.u[0]\"}\n"
        "  - {name: max_u, kind: effort_max, signal: \"ctrl.u[0]\"}\n"
    )
    path = folder / "msd-overhead.yaml"
    path.write_text(body.replace("parameters: {m: 1.0, c: 0.5, k: 2.0}",
                                 "parameters: {m: 1.0, c: 0.5, k: 2.0, sigma: 0.01}"))
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1, help="measure both N times, keep the best of each")
    args = ap.parse_args(argv)
    sets = ["experiment.stop=0.01"]
    with tempfile.TemporaryDirectory(prefix="cosim-overhead-") as tmp:
        tmp_path = Path(tmp)
        path = pipeline_file(tmp_path, args.runs)
        spec, runs = prepare(path, sets)  # also builds the FMU, outside both timings
        metrics = metric_specs(spec.metrics)
        execute_run(runs[0], metrics)  # warm the extraction cache and imports

        loop_s = pipe_s = float("inf")
        for rep in range(args.repeat):  # interleaved, best of each: a busy machine adds noise
            t0, c0 = time.perf_counter(), time.process_time()
            bad = [o.record.error for o in (execute_run(r, metrics) for r in runs)
                   if not o.record.ok]
            if time.perf_counter() - t0 < loop_s:
                loop_s, loop_cpu = time.perf_counter() - t0, time.process_time() - c0
            if bad:
                print(f"loop: {len(bad)} run(s) failed, e.g. {bad[0]}", file=sys.stderr)
                return 1

            t0, c0 = time.perf_counter(), time.process_time()
            executor = LocalExecutor(workers=args.workers)
            summary = run_pipeline(path, tmp_path / f"out{rep}", sets, executor=executor)
            if time.perf_counter() - t0 < pipe_s:
                pipe_s = time.perf_counter() - t0
                parent_cpu, worker_cpu = time.process_time() - c0, executor.worker_cpu_s
            if summary.failed or summary.ran != len(runs):
                print(f"pipeline: {summary.summary()}", file=sys.stderr)
                return 1

    result = {"runs": len(runs), "workers": args.workers, "simulated_s": 0.01, "repeat": args.repeat,
              "loop_s": round(loop_s, 3), "pipeline_s": round(pipe_s, 3),
              "ratio": round(pipe_s / loop_s, 3), "target_ratio": 1.5,
              "meets_target": pipe_s / loop_s < 1.5,
              "loop_cpu_s": round(loop_cpu, 3), "parent_cpu_s": round(parent_cpu, 3),
              "worker_cpu_s": round(worker_cpu, 3),
              "cpu_ratio": round((parent_cpu + worker_cpu) / loop_cpu, 3),
              "load_average_1min": round(os.getloadavg()[0], 2), "cpus": os.cpu_count()}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{len(runs)} runs x 0.01 s simulated (MassSpringDamper + LQR)")
        print(f"  plain loop, 1 process      : {loop_s:8.3f} s  ({1e3 * loop_s / len(runs):.2f} ms/run)")
        print(f"  pipeline, local x{args.workers} workers: {pipe_s:8.3f} s  ({1e3 * pipe_s / len(runs):.2f} ms/run)")
        print(f"  ratio pipeline / loop      : {pipe_s / loop_s:8.3f}  (target < 1.5: "
              f"{'met' if result['meets_target'] else 'NOT met'})")
        print(f"  CPU: loop {loop_cpu:.2f} s; pipeline parent {parent_cpu:.2f} s + workers "
              f"{worker_cpu:.2f} s = {result['cpu_ratio']:.2f} x the loop "
              f"(load average {result['load_average_1min']} on {result['cpus']} CPUs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
