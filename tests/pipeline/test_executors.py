"""serial, local and dask executors produce identical results (bitwise)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from cosim.pipeline import run_pipeline
from cosim.pipeline.executors import LocalExecutor, SerialExecutor, make_executor
from cosim.pipeline.executors.batching import DispatchError
from cosim.errors import ConfigError

from .helpers import DATA, cli_env

SETS = ["experiment.stop=0.1"]


def _signals(root: Path) -> dict[str, pd.DataFrame]:
    return {p.stem: pd.read_parquet(p) for p in sorted((root / "signals").glob("*.parquet"))}


def _metrics(root: Path) -> pd.DataFrame:
    return pd.read_parquet(root / "metrics.parquet").sort_values(["run_id", "metric"]).reset_index(drop=True)


@pytest.fixture(scope="module")
def serial_result(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial")
    summary = run_pipeline(DATA / "sweep.yaml", out, SETS, executor=SerialExecutor())
    assert summary.ran == 12 and not summary.failed
    return out / "sweep"


def _assert_identical(a: Path, b: Path) -> None:
    sa, sb = _signals(a), _signals(b)
    assert sa.keys() == sb.keys() and len(sa) == 12
    for rid in sa:
        pd.testing.assert_frame_equal(sa[rid], sb[rid], check_exact=True)
    pd.testing.assert_frame_equal(_metrics(a), _metrics(b), check_exact=True)
    ra = pd.read_parquet(a / "runs.parquet").set_index("run_id").sort_index()
    rb = pd.read_parquet(b / "runs.parquet").set_index("run_id").sort_index()
    assert ra[["variant", "seed", "params", "status", "fmu_hashes"]].equals(
        rb[["variant", "seed", "params", "status", "fmu_hashes"]])


def test_local_two_workers_matches_serial(serial_result, tmp_path):
    seen = []
    summary = run_pipeline(DATA / "sweep.yaml", tmp_path, SETS, executor=LocalExecutor(workers=2, batch=2),
                           on_result=lambda o: seen.append(o.record.run_id))
    assert summary.ran == 12 and not summary.failed
    assert sorted(seen) == sorted(_signals(serial_result))
    _assert_identical(serial_result, tmp_path / "sweep")


@pytest.fixture
def dask_cluster(tmp_path):
    """A real ``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1."""
    sched_file = tmp_path / "scheduler.json"
    env = cli_env()
    procs = []
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(sched_file)],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 30
        while not sched_file.is_file() or not sched_file.read_text().strip():
            assert time.monotonic() < deadline, "dask scheduler did not start"
            assert procs[0].poll() is None, "dask scheduler exited"
            time.sleep(0.1)
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(sched_file),
                 "--nworkers", "1", "--nthreads", "1", "--no-nanny", "--no-dashboard"],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(sched_file.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=30)
        yield address
    finally:
        # the workers hold nothing worth a graceful close (which waits seconds)
        for p in procs[1:]:
            p.kill()
        if procs:
            procs[0].terminate()
        for p in procs:
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)


def test_dask_cluster_matches_serial(serial_result, dask_cluster, tmp_path):
    executor = make_executor("dask", scheduler=dask_cluster)
    summary = run_pipeline(DATA / "sweep.yaml", tmp_path, SETS, executor=executor)
    assert summary.ran == 12 and not summary.failed
    _assert_identical(serial_result, tmp_path / "sweep")


def test_make_executor_rejects_bad_options():
    with pytest.raises(ConfigError, match="--workers"):
        make_executor("local", workers=0)
    with pytest.raises(ConfigError, match="--scheduler"):
        make_executor("local", scheduler="tcp://127.0.0.1:1")
    with pytest.raises(ConfigError, match="unknown executor"):
        make_executor("threads")


def test_unpicklable_run_is_named_before_dispatch(tmp_path):
    from cosim.pipeline import prepare
    from dataclasses import replace

    _s, runs = prepare(DATA / "sweep.yaml", SETS)
    bad = replace(runs[0], point={"f": lambda: 0})
    with pytest.raises(DispatchError, match=f"run {bad.run_id} .*cannot be sent to a worker"):
        LocalExecutor(workers=1)([bad], [], lambda o: None)
