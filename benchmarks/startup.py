"""Whole-process start-up times: cosim commands against ``fmpy simulate`` of the same FMU.

Each command is a fresh process, timed from launch to exit (best of ``--repeat``),
all in the same run so the ratios compare like with like:

- ``cosim --help``
- ``cosim check pipelines/msd-lqr.yaml``
- ``cosim run pipelines/msd-lqr.yaml --force`` (one run: one forked worker, no pool)
- ``fmpy simulate`` of the MassSpringDamper FMU with the same stop time and step

Target (issue 12): the one-run ``cosim run`` within 1.5x ``fmpy simulate``.

usage: python benchmarks/startup.py [--json] [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
STOP, STEP = 10.0, 1e-3  # as in pipelines/msd-lqr.yaml


#: what a one-run `cosim run` of msd-lqr imports, heaviest first (python -X importtime):
#: pandas and pyarrow (results; `cosim check` imports neither), scipy.linalg (the LQR gain),
#: matplotlib's Agg figure (the report), FMPy, pydantic; python-control, scipy.signal and
#: matplotlib.pyplot for scale (cosim imported them before round 2 of issue 12's item 13)
IMPORTS = ("sys", "control", "scipy.signal", "matplotlib.pyplot", "pandas", "matplotlib.figure",
           "scipy.linalg", "fmpy", "pyarrow.parquet", "pydantic", "numpy", "cosim.pipeline")


def _bin(name: str) -> str:
    here = Path(sys.executable).with_name(name)
    return str(here) if here.exists() else name


def _time(cmd: list[str], repeat: int, repo: Path = REPO) -> float:
    best = float("inf")
    env = dict(os.environ, PYTHONPATH=str(repo) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, env=env)
        dt = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
        best = min(best, dt)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--imports", action="store_true", help="also time `import X` of the heavy packages")
    ap.add_argument("--repo", type=Path, default=REPO, help="checkout whose cosim is timed")
    args = ap.parse_args()
    repo = args.repo.resolve()
    pipeline = repo / "pipelines" / "msd-lqr.yaml"
    from cosim.fmi import build_fmu

    fmu = str(build_fmu("MassSpringDamper"))
    cosim = [sys.executable, "-m", "cosim.cli.main"]
    with tempfile.TemporaryDirectory(prefix="cosim-startup-") as out:
        cmds = {
            "cosim --help": cosim + ["--help"],
            "cosim check": cosim + ["check", str(pipeline)],
            "cosim run (1 run)": cosim + ["run", str(pipeline), "--force", "--no-report", "--out", out],
            "cosim run (1 run, report)": cosim + ["run", str(pipeline), "--force", "--out", out],
            "fmpy simulate": [_bin("fmpy"), "simulate", fmu, "--stop-time", str(STOP),
                              "--output-interval", str(STEP), "--output-file", os.path.join(out, "fmpy.csv")],
        }
        times = {name: _time(cmd, args.repeat, repo) for name, cmd in cmds.items()}
    if args.imports:
        times.update({f"import {m}": _time([sys.executable, "-c", f"import {m}"], args.repeat)
                      for m in IMPORTS})
    base = times["fmpy simulate"]
    result = {"seconds": times, "ratio_to_fmpy_simulate": {k: v / base for k, v in times.items()},
              "target_run_ratio": 1.5}
    if args.json:
        print(json.dumps(result, indent=2))
        return
    for name, t in times.items():
        print(f"{name:26s} {t:7.3f} s   {t / base:5.2f}x fmpy simulate")


if __name__ == "__main__":
    main()
