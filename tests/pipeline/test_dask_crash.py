"""Dask executor: an FMU that segfaults fails its own run only (issue 12, item 8).

A real ``dask scheduler`` and two real ``dask worker`` processes with nannies (a nanny
restarts the worker that the FMU killed, as on a real cluster), the Crasher test plant.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import pandas as pd
import pytest

from .helpers import GAIN_LOOP, cli_env, cosim_cli, write_pipeline

THREE = """
name: dcrash
""" + GAIN_LOOP + """experiment: {{start: 0.0, stop: 0.1, step: 1e-3, record: [plant.x]}}
variants:
  soft: {{set: {{system.components.plant.parameters.k: 1.0}}}}
  segv: {{set: {{system.components.plant.parameters.crash_at: 0.05}}}}
  stiff: {{set: {{system.components.plant.parameters.k: 3.0}}}}
metrics:
  - {{name: peak_x, kind: max_abs, signal: "plant.x[0]"}}
"""


@pytest.fixture
def nanny_cluster(tmp_path: Path) -> Iterator[str]:
    """A scheduler and two single-threaded workers under nannies, on 127.0.0.1."""
    sched_file = tmp_path / "scheduler.json"
    env = cli_env()
    # one death per task before KilledWorker (the default, 3, only repeats the same crash)
    env["DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES"] = "1"
    procs: list[subprocess.Popen] = []
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(sched_file)],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 60
        while not sched_file.is_file() or not sched_file.read_text().strip():
            assert time.monotonic() < deadline, "dask scheduler did not start"
            assert procs[0].poll() is None, "dask scheduler exited"
            time.sleep(0.1)
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(sched_file),
                 "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(sched_file.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in procs[1:]:  # a worker's nanny takes its worker with it on SIGTERM
            p.terminate()
        if procs:
            procs[0].terminate()
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)


def test_segfault_under_dask_fails_only_its_run(crasher_fmu, nanny_cluster, tmp_path):
    pipe = write_pipeline(tmp_path, "dcrash", THREE.format(fmu=crasher_fmu))
    out = tmp_path / "out"
    proc = cosim_cli("run", str(pipe), "--out", str(out), "--executor", "dask", "--scheduler", nanny_cluster,
                     "--json", "--no-report", check_rc=3, timeout=300)
    info = json.loads(proc.stdout)
    assert (info["runs"], info["ran"], info["failed"]) == (3, 3, 1), info
    [f] = info["failures"]
    assert f["variant"] == "segv" and "KilledWorker" in f["error"], f
    root = out / "dcrash"
    runs = pd.read_parquet(root / "runs.parquet").set_index("variant")
    assert runs["status"].to_dict() == {"soft": "ok", "segv": "failed", "stiff": "ok"}
    # the healthy runs are whole: 101 samples each, and their metric is that of their signals
    metrics = pd.read_parquet(root / "metrics.parquet").set_index("run_id")
    for variant in ("soft", "stiff"):
        rid = runs.loc[variant, "run_id"]
        sig = pd.read_parquet(root / "signals" / f"{rid}.parquet")
        assert len(sig) == 101 and sig["time"].iloc[-1] == pytest.approx(0.1, abs=1e-12)
        assert metrics.loc[rid, "value"] == sig["plant.x[0]"].abs().max()
    assert not (root / "signals" / f"{runs.loc['segv', 'run_id']}.parquet").exists()
