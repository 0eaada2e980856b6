"""Resumability: a pipeline killed with SIGKILL, rerun, completes only what is missing."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd

from .helpers import DATA, REPO, cli_env, cosim_cli

# 20 runs of 0.3 s simulated time, small enough to finish quickly, long enough to be caught
SETS = ["--set", "experiment.stop=0.3", "--set", "seeds=[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]",
        "--set", "sweep.grid={system.components.plant.parameters.k: [2.0]}"]


def _done(root) -> int:
    return len(list((root / ".runs").glob("*/run.json"))) if (root / ".runs").is_dir() else 0


def test_sigkill_then_rerun_completes_only_the_missing_runs(tmp_path):
    out = tmp_path / "out"
    root = out / "sweep"
    args = [sys.executable, "-m", "cosim.cli.main", "run", str(DATA / "sweep.yaml"), "--out", str(out),
            *SETS, "--workers", "1", "--json", "--no-report"]
    proc = subprocess.Popen(args, env=cli_env(), cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while _done(root) < 3:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no run finished in time"
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    done = _done(root)
    assert 3 <= done < 20
    assert not (root / "runs.parquet").exists()  # never consolidated: nothing looks finished
    # no half-written file sits under a final name
    for part in (root / ".runs").iterdir():
        assert not [p.name for p in part.iterdir() if p.name != "run.json"]
        if (part / "run.json").exists():
            assert json.loads((part / "run.json").read_text())["record"]["status"] == "ok"
    for sig in (root / "signals").glob("*.parquet"):
        if (root / ".runs" / sig.stem / "run.json").exists():
            assert len(pd.read_parquet(sig)) == 301
    # the orphaned worker notices its parent is gone and exits (it must not keep writing)
    time.sleep(1.0)
    rerun = json.loads(cosim_cli("run", str(DATA / "sweep.yaml"), "--out", str(out), *SETS, "--json",
                                 "--no-report", check_rc=0).stdout)
    assert rerun["runs"] == 20
    assert rerun["skipped"] == done
    assert rerun["ran"] == 20 - rerun["skipped"]
    runs = pd.read_parquet(root / "runs.parquet")
    assert len(runs) == 20 and runs["run_id"].is_unique and set(runs["status"]) == {"ok"}
    assert not list(root.rglob(".*.tmp"))  # what the killed writer left is swept away
    metrics = pd.read_parquet(root / "metrics.parquet")
    assert len(metrics) == 20 * 3 and not metrics.duplicated(["run_id", "metric"]).any()
    assert set(pd.read_parquet(root / "signals")["run_id"]) == set(runs["run_id"])
    # --force recomputes every run
    forced = json.loads(cosim_cli("run", str(DATA / "sweep.yaml"), "--out", str(out), *SETS, "--json",
                                  "--no-report", "--force", check_rc=0).stdout)
    assert (forced["ran"], forced["skipped"]) == (20, 0)
    assert len(pd.read_parquet(root / "runs.parquet")) == 20

