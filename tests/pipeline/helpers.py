"""Helpers of the pipeline tests: paths and the real CLI in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parent / "data"


def cli_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def cosim_cli(*args: str, timeout: float = 60, check_rc: int | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m cosim.cli.main ARGS`` (stdout/stderr captured, so not a terminal)."""
    proc = subprocess.run([sys.executable, "-m", "cosim.cli.main", *args], capture_output=True, text=True,
                          timeout=timeout, env=cli_env(), cwd=REPO)
    if check_rc is not None:
        assert proc.returncode == check_rc, f"rc {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    return proc


def write_pipeline(folder: Path, name: str, text: str) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path


def wait_for(predicate, timeout: float) -> bool:
    """Whether ``predicate()`` becomes true within ``timeout`` s (polled every 50 ms)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def alive(procs: list) -> list:
    """The processes (psutil) of ``procs`` still running, zombies not counted; one that exits
    while it is asked about is not running."""
    import psutil

    out = []
    for p in procs:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except psutil.NoSuchProcess:
            pass
    return out


#: the system of the test pipelines on a test plant ({fmu}: Hanger, Crasher, ...), a spring
#: of k = 2 under state feedback (a str.format template, as the pipelines below)
GAIN_LOOP = """system:
  components:
    plant: {{fmu: {fmu}, parameters: {{k: 2.0}}}}
    ctrl: {{block: gain, parameters: {{K: [[-1.0, -0.5]]}}}}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> plant.F
"""

#: a pipeline on the test-only Hanger plant (doStep spins forever once t >= t_hang): variant
#: ``fine`` and variant ``hung`` (t_hang 0.3 s), each swept over the spring constants ``ks``
HANG = """
name: {name}
""" + GAIN_LOOP + """experiment: {{start: 0.0, stop: {stop}, step: 1e-3, record: [plant.x]}}
variants:
  fine: {{}}
  hung: {{set: {{system.components.plant.parameters.t_hang: 0.3}}}}
sweep:
  grid: {{system.components.plant.parameters.k: {ks}}}
"""


def hang_pipeline(folder: Path, fmu: Path, name: str = "hang", stop: float = 0.5, ks: str = "[1.0, 2.0]") -> Path:
    """Write :data:`HANG` as ``folder/<name>.yaml``; returns its path."""
    return write_pipeline(folder, name, HANG.format(name=name, fmu=fmu, stop=stop, ks=ks))
