"""A one-run pipeline's worker is forked ahead of its run and encodes the consolidated tables.

The local executor forks the single worker as soon as the pipeline is known to have one run
(before the FMUs are built and the systems checked); the worker imports pyarrow meanwhile
(no pandas: the tables are made from the run's arrays), gets the run only after the checks
have passed, and afterwards encodes events/metrics/runs.parquet for the parent. These tests hold that to the in-process path:
the same files, byte for byte, and no worker left behind when the checks fail or when
every run is already stored.
"""

from __future__ import annotations

import time
from pathlib import Path

import pandas as pd
import psutil
import pytest

from cosim.errors import ConfigError
from cosim.pipeline import prepare, run_pipeline
from cosim.pipeline.executors import LocalExecutor, SerialExecutor
from cosim.results import ResultStore

from .helpers import REPO, write_pipeline

MSD_LQR = REPO / "pipelines" / "msd-lqr.yaml"
SHORT = ["experiment.stop=1.0"]


_BEFORE: set[int] = set()


@pytest.fixture(autouse=True)
def _children_before() -> None:
    """Child processes alive before the test (earlier tests of this session may leave a
    fork server or a resource tracker to the test process); they are not the test's."""
    _BEFORE.clear()
    _BEFORE.update(p.pid for p in psutil.Process().children(recursive=True))


def _workers() -> list[psutil.Process]:
    """Live child processes this test started (a worker left behind shows here)."""
    out = []
    for p in psutil.Process().children(recursive=True):
        try:
            if p.pid not in _BEFORE and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except psutil.NoSuchProcess:
            pass
    return out


def _no_workers_within(seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not _workers():
            return True
        time.sleep(0.05)
    return not _workers()


def test_one_run_local_equals_serial_and_the_worker_encoded_tables_are_finalize_s(tmp_path: Path) -> None:
    local = LocalExecutor()
    summary = run_pipeline(MSD_LQR, tmp_path / "local", SHORT, executor=local)
    serial = run_pipeline(MSD_LQR, tmp_path / "serial", SHORT, executor=SerialExecutor())
    assert summary.ran == serial.ran == 1 and not summary.failed
    assert local._finisher is None and local._ahead is None  # released by run_pipeline
    root = summary.out_dir
    (rid,) = [p.stem for p in (root / "signals").glob("*.parquet")]
    # the simulation is the same in the worker as in this process: bitwise
    a = pd.read_parquet(root / "signals" / f"{rid}.parquet")
    b = pd.read_parquet(serial.out_dir / "signals" / f"{rid}.parquet")
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    ma, mb = pd.read_parquet(root / "metrics.parquet"), pd.read_parquet(serial.out_dir / "metrics.parquet")
    assert len(ma) == 5
    pd.testing.assert_frame_equal(ma, mb, check_exact=True)  # NaN (not settled by 1 s) included
    # the files the worker encoded are those this process's finalize makes from run.json
    _, runs = prepare(MSD_LQR, SHORT)
    labels = {r.run_id: {"pipeline": r.pipeline, "variant": r.variant, "seed": r.seed,
                         "params": r.params_json()} for r in runs}
    expected = ResultStore(root).encode_consolidated([r.run_id for r in runs], labels)
    assert list(expected) == ["events.parquet", "metrics.parquet", "runs.parquet"]
    for name, data in expected.items():
        assert (root / name).read_bytes() == data, name
    assert pd.read_parquet(root / "runs.parquet")["status"].tolist() == ["ok"]
    assert _no_workers_within(5.0)


def test_a_config_error_ends_the_worker_forked_ahead(tmp_path: Path) -> None:
    # Q is not symmetric: found when the checks build the block, after the worker was forked
    text = MSD_LQR.read_text().replace("Q: [[10.0, 0.0], [0.0, 1.0]]", "Q: [[10.0, 3.0], [0.0, 1.0]]")
    pipe = write_pipeline(tmp_path, "msd-lqr", text)
    local = LocalExecutor()
    with pytest.raises(ConfigError, match="Q must be a symmetric matrix|symmetric"):
        run_pipeline(pipe, tmp_path / "out", SHORT, executor=local)
    assert local._ahead is None
    assert _no_workers_within(5.0), [p.cmdline() for p in _workers()]
    assert not (tmp_path / "out" / "msd-lqr" / "runs.parquet").exists()


def test_every_run_stored_the_worker_forked_ahead_ends_without_a_run(tmp_path: Path) -> None:
    first = run_pipeline(MSD_LQR, tmp_path, SHORT, executor=LocalExecutor())
    before = (first.out_dir / "runs.parquet").read_bytes()
    local = LocalExecutor()
    again = run_pipeline(MSD_LQR, tmp_path, SHORT, executor=local)
    assert (again.ran, again.skipped) == (0, 1)
    assert _no_workers_within(5.0), [p.cmdline() for p in _workers()]
    # consolidated by this process from what is stored: the same table
    assert pd.read_parquet(first.out_dir / "runs.parquet").equals(pd.read_parquet(again.out_dir / "runs.parquet"))
    assert before == (again.out_dir / "runs.parquet").read_bytes()


def test_warm_up_of_one_run_forks_one_worker_that_waits(tmp_path: Path) -> None:
    local = LocalExecutor()
    local.warm_up(1)
    try:
        kids = _workers()
        assert len(kids) == 1 and local._ahead is not None and local._ahead.process.is_alive()
        time.sleep(0.3)
        assert local._ahead.process.is_alive()  # it imports, then waits for its run
    finally:
        local.release()
    assert _no_workers_within(5.0)


def test_a_one_run_worker_that_dies_leaves_the_parent_to_consolidate(crasher_fmu, tmp_path: Path) -> None:
    from .test_crash import CRASH

    one = CRASH.split("variants:")[0] + "metrics:" + CRASH.split("metrics:")[1]
    one = one.replace("plant: {{fmu: {fmu}, parameters: {{k: 2.0}}}}",
                      "plant: {{fmu: {fmu}, parameters: {{k: 2.0, crash_at: 0.05}}}}")
    pipe = write_pipeline(tmp_path, "crash", one.format(fmu=crasher_fmu))
    local = LocalExecutor()
    summary = run_pipeline(pipe, tmp_path / "out", executor=local)
    assert (summary.total, summary.ran, len(summary.failed)) == (1, 1, 1)
    assert summary.failed[0].error == "worker died with signal SIGSEGV"
    root = summary.out_dir
    # no worker is left to encode the tables: this process wrote them (pyarrow alone), the
    # files finalize writes from what is stored
    runs = pd.read_parquet(root / "runs.parquet")
    assert runs["status"].tolist() == ["failed"] and runs["error"].tolist() == ["worker died with signal SIGSEGV"]
    assert len(pd.read_parquet(root / "metrics.parquet")) == 0
    ids = runs["run_id"].tolist()
    for name, data in ResultStore(root).encode_consolidated(ids, {r: {"pipeline": "crash", "variant": "base"}
                                                                   for r in ids}).items():
        assert (root / name).read_bytes() == data, name
    assert _no_workers_within(5.0)
