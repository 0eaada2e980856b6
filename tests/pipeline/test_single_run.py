"""A pipeline of one run: no worker pool and no fork server, the limits and signals still hold.

The local executor forks the one run's worker straight from the `cosim` process (it has
imported everything by then) instead of starting a fork server that imports it all
again beside it. The worker is still a process of its own, so the run's wall-clock limit
kills it and an FMU crash fails the run rather than cosim. Uses the Hanger test plant.
"""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import psutil

from .helpers import REPO, alive, cli_env, cosim_cli, wait_for, write_pipeline

ONE = """
name: one
system:
  components:
    plant: {{fmu: {fmu}, parameters: {{k: 2.0, t_hang: {t_hang}}}}}
    ctrl: {{block: gain, parameters: {{K: [[-1.0, -0.5]]}}}}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> plant.F
experiment: {{start: 0.0, stop: 0.5, step: 1e-3, record: [plant.x]}}
"""


def _start(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cosim.cli.main", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=cli_env(), cwd=REPO)


def _in_fmu(p: psutil.Process) -> bool:
    """Whether ``p`` has loaded the Hanger FMU's library (the worker is forked before the
    parent loads it, and spends its first moments importing pyarrow: not yet in the FMU)."""
    return any("Hanger" in m.path for m in p.memory_maps())


def _spinning_child(proc: subprocess.Popen, timeout: float = 60.0) -> list[psutil.Process]:
    """The children of ``proc`` once one of them spins in the hung FMU (a full core)."""
    me = psutil.Process(proc.pid)
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        kids = me.children(recursive=True)
        for k in kids:
            try:
                if k.cpu_times().user > 0.5 and k.status() == psutil.STATUS_RUNNING and _in_fmu(k):
                    return kids
            except psutil.NoSuchProcess:
                pass
        time.sleep(0.1)
    raise AssertionError(f"no worker spinning in the FMU: {proc.communicate()}")


def test_one_run_forks_one_worker_and_its_limit_kills_it(hanger_fmu, tmp_path):
    pipe = write_pipeline(tmp_path, "one", ONE.format(fmu=hanger_fmu, t_hang=0.3))
    proc = _start("run", str(pipe), "--out", str(tmp_path / "out"), "--json", "--no-report",
                  "--run-timeout", "4")
    try:
        kids = _spinning_child(proc)
        parent = psutil.Process(proc.pid).cmdline()
        # exactly one child, a fork of cosim itself: no fork server, no pool
        assert len(kids) == 1 and kids[0].cmdline() == parent, [k.cmdline() for k in kids]
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 3, err
    info = json.loads(out)
    assert (info["runs"], info["ran"], info["failed"]) == (1, 1, 1)
    [f] = info["failures"]
    m = re.fullmatch(r"timed out after 4 s in FMU 'plant' fmi2DoStep at t = ([0-9.]+) s", f["error"])
    assert m and abs(float(m.group(1)) - 0.299) < 1.5e-3, f["error"]
    assert not alive(kids)  # killed at its limit, not abandoned
    runs = pd.read_parquet(tmp_path / "out" / "one" / "runs.parquet")
    assert list(runs["status"]) == ["failed"]


def test_sigterm_ends_a_one_run_pipeline_and_the_rerun_completes(hanger_fmu, tmp_path):
    pipe = write_pipeline(tmp_path, "one", ONE.format(fmu=hanger_fmu, t_hang=0.3))
    out = tmp_path / "out"
    proc = _start("run", str(pipe), "--out", str(out), "--no-report")  # one run: no limit by default
    try:
        tree = [psutil.Process(proc.pid)] + _spinning_child(proc)
        proc.send_signal(signal.SIGTERM)
        assert wait_for(lambda: not alive(tree), 2.0), [p.cmdline() for p in alive(tree)]
        _, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines == ["terminated (SIGTERM): 0 run(s) finished and stored, rerun the same command to "
                     "complete the rest"], err
    assert not (out / "one" / ".runs").exists() or not list((out / "one" / ".runs").glob("*/run.json"))
    # the rerun completes: under a limit, the hung run is killed and recorded as failed
    again = json.loads(cosim_cli("run", str(pipe), "--out", str(out), "--json", "--no-report",
                                 "--run-timeout", "2", check_rc=3, timeout=120).stdout)
    assert (again["ran"], again["skipped"], again["failed"]) == (1, 0, 1)
    assert again["failures"][0]["error"].startswith("timed out after 2 s in FMU 'plant' fmi2DoStep")


def test_one_run_that_finishes_matches_the_serial_executor(hanger_fmu, tmp_path):
    # t_hang beyond stop: the plant never hangs; the forked run equals the in-process one bitwise
    pipe = write_pipeline(tmp_path, "one", ONE.format(fmu=hanger_fmu, t_hang=10.0))
    roots = {}
    for executor in ("local", "serial"):
        out = tmp_path / executor
        info = json.loads(cosim_cli("run", str(pipe), "--out", str(out), "--json", "--no-report",
                                    "--executor", executor, check_rc=0, timeout=120).stdout)
        assert (info["ran"], info["failed"]) == (1, 0)
        roots[executor] = out / "one"
    [a] = (roots["local"] / "signals").glob("*.parquet")
    b = roots["serial"] / "signals" / a.name
    sa, sb = pd.read_parquet(a), pd.read_parquet(b)
    assert len(sa) == 501
    pd.testing.assert_frame_equal(sa, sb, check_exact=True)
