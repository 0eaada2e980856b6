"""Whole-process start-up times: cosim commands against ``fmpy simulate`` of the same FMU.

Each command is a fresh process, timed from launch to exit (best of ``--repeat``),
all in the same run so the ratios compare like with like:

- ``cosim --help``
- ``cosim check pipelines/msd-lqr.yaml``
- ``cosim run pipelines/msd-lqr.yaml --force`` (one run: one worker, no pool, forked as soon
  as the run count is known; it imports pyarrow while the parent checks, makes the run's
  tables from its arrays without pandas, and encodes the consolidated tables so that the
  parent imports neither), without and with the report (rendered by a process forked
  before the pipeline is loaded, which imports pandas and matplotlib meanwhile)
- ``fmpy simulate`` of the MassSpringDamper FMU with the same stop time and step

Target (issue 12): the one-run ``cosim run`` within 1.5x ``fmpy simulate``.

Conditions: every command runs once untimed first (FMU cache, byte code), and the timed
processes may write byte code even where ``PYTHONDONTWRITEBYTECODE`` is set here: an
installed cosim has its ``.pyc`` files as FMPy has (pip compiles them), and compiling
cosim's ~110 modules on every start (about 0.5 s) is not what a user waits for.
``--keep-env`` times the processes in this shell's environment as it is.

``--breakdown`` adds, for the one-run ``cosim run`` (best of ``--repeat``), the seconds
from launch to the first step (``Master.run`` entered in the worker) and to the last.

usage: python benchmarks/startup.py [--json] [--repeat N] [--imports] [--breakdown] [--repo DIR]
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
#: pyarrow (results: in the worker only, without the report; `cosim check` imports none),
#: scipy.linalg (the LQR gain: the parent's checks, inherited by the worker), matplotlib's
#: Agg figure and pandas (the report only), FMPy, pydantic; python-control, scipy.signal and
#: matplotlib.pyplot for scale (cosim imported them before round 2 of issue 12's item 13)
IMPORTS = ("sys", "control", "scipy.signal", "matplotlib.pyplot", "pandas", "matplotlib.figure",
           "scipy.linalg", "fmpy", "pyarrow.parquet", "pydantic", "numpy", "cosim.pipeline")


def _bin(name: str) -> str:
    here = Path(sys.executable).with_name(name)
    return str(here) if here.exists() else name


# run as `python -c`: times Master.run (entered in the forked worker) against the launch
# time the benchmark passes, then runs the cosim CLI as `python -m cosim.cli.main` would
_PROBE = """
import os, sys, time, importlib.abc, importlib.machinery
T0, OUT = float(os.environ["COSIM_BENCH_T0"]), os.environ["COSIM_BENCH_OUT"]

def _patch(mod):
    run = mod.Master.run
    def timed(self):
        first = time.time() - T0
        try:
            return run(self)
        finally:
            with open(OUT, "a") as fh:
                fh.write(f"{first} {time.time() - T0}\\n")
    mod.Master.run = timed

class _Hook(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name != "cosim.master.algorithm":
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        load = spec.loader.exec_module
        def exec_module(module):
            load(module)
            _patch(module)
        spec.loader.exec_module = exec_module
        return spec

sys.meta_path.insert(0, _Hook())
sys.argv[0] = "cosim"
from cosim.cli.main import main
main()
"""


def _env(repo: Path, keep_env: bool) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=str(repo) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    if not keep_env:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _time(cmd: list[str], repeat: int, repo: Path = REPO, keep_env: bool = False) -> float:
    best = float("inf")
    env = _env(repo, keep_env)
    for i in range(repeat + 1):  # the first one untimed: byte code, FMU cache
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, env=env)
        dt = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
        if i:
            best = min(best, dt)
    return best


def _first_step(args: list[str], repeat: int, repo: Path, keep_env: bool) -> tuple[float, float, float]:
    """(to the first step, to the last, to exit) in s for ``cosim ARGS``: the run with the
    shortest whole time of ``repeat``."""
    best = (float("inf"),) * 3
    with tempfile.TemporaryDirectory(prefix="cosim-startup-probe-") as tmp:
        out = os.path.join(tmp, "steps.txt")
        for _ in range(repeat):
            if os.path.exists(out):
                os.unlink(out)
            t0 = time.time()
            env = dict(_env(repo, keep_env), COSIM_BENCH_T0=repr(t0), COSIM_BENCH_OUT=out)
            proc = subprocess.run([sys.executable, "-c", _PROBE, *args], cwd=repo, capture_output=True,
                                  text=True, env=env)
            total = time.time() - t0
            if proc.returncode != 0:
                raise SystemExit(f"probe of cosim {' '.join(args)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
            first, last = (float(x) for x in open(out).read().split()[:2])
            if total < best[2]:
                best = (first, last, total)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--imports", action="store_true", help="also time `import X` of the heavy packages")
    ap.add_argument("--repo", type=Path, default=REPO, help="checkout whose cosim is timed")
    ap.add_argument("--breakdown", action="store_true",
                    help="also time launch -> first step -> last step of the one-run `cosim run`")
    ap.add_argument("--keep-env", action="store_true",
                    help="time in this environment as it is (PYTHONDONTWRITEBYTECODE included)")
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
        times = {name: _time(cmd, args.repeat, repo, args.keep_env) for name, cmd in cmds.items()}
        if args.breakdown:
            first, last, total = _first_step(["run", str(pipeline), "--force", "--no-report", "--out", out],
                                             args.repeat, repo, args.keep_env)
            times.update({"  run: launch -> first step": first, "  run: launch -> last step": last,
                          "  run: launch -> exit": total})
    if args.imports:
        times.update({f"import {m}": _time([sys.executable, "-c", f"import {m}"], args.repeat, repo, args.keep_env)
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
