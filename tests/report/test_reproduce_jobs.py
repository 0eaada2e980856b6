"""`cosim reproduce --jobs N`: pipelines at a time, each in a process of its own, give the
same results, reports and index as one after another; SIGTERM still ends the whole tree."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import psutil
import pytest

from tests.pipeline.conftest import hanger_fmu  # noqa: F401  (the fixture, shared)
from tests.pipeline.helpers import alive, cli_env, cosim_cli, hang_pipeline, wait_for

from .conftest import HERE, REPO

#: what differs between any two executions of the same runs (not results): the clock
TIMING_COLUMNS = ["wall_s", "started", "finished"]


def _folder(tmp_path: Path) -> Path:
    """Four small pipelines: one run, an ensemble with a run that fails at run time, a
    sweep of seeds, and one whose configuration is refused."""
    folder = tmp_path / "pipelines"
    folder.mkdir()
    lqr = (REPO / "pipelines" / "msd-lqr.yaml").read_text().replace("stop: 10.0", "stop: 1.0")
    (folder / "msd-lqr.yaml").write_text(lqr)
    ensemble = (HERE / "msd-ensemble.yaml").read_text().replace("stop: 3.0", "stop: 0.5")
    (folder / "msd-failing.yaml").write_text(
        ensemble.replace("name: msd-ensemble", "name: msd-failing").replace("seeds: 3", "seeds: 2")
        .replace("set: {tx.delta: 0.1}", "set: {tx.delta: 0.1, plant.k: -1.0e8}"))
    (folder / "msd-seeds.yaml").write_text(
        ensemble.replace("name: msd-ensemble", "name: msd-seeds").replace("seeds: 3", "seeds: 5"))
    (folder / "broken.yaml").write_text(ensemble.replace("name: msd-ensemble", "name: broken")
                                        .replace("block: step", "block: no_such_block"))
    return folder


def _reproduce(folder: Path, out: Path, jobs: int) -> subprocess.CompletedProcess:
    return cosim_cli("reproduce", "--pipelines", str(folder), "--out", str(out), "--workers", "2",
                     "--jobs", str(jobs), timeout=300, check_rc=3)


def _report_text(path: Path) -> list[str]:
    """report.md without its wall-time line (the clock of the runs, not their results)."""
    return [ln for ln in path.read_text().splitlines() if not ln.startswith("- **Wall time:**")]


def _table(path: Path) -> pd.DataFrame:
    frame = pd.read_parquet(path)
    return frame.drop(columns=[c for c in TIMING_COLUMNS if c in frame]).reset_index(drop=True)


def test_concurrent_reproduce_gives_the_same_index_reports_and_results(tmp_path: Path) -> None:
    folder = _folder(tmp_path)
    one, three = tmp_path / "one", tmp_path / "three"
    first = _reproduce(folder, one, jobs=1)
    second = _reproduce(folder, three, jobs=3)
    # the index lists the pipelines in file order, whatever order they finished in
    index = (one / "README.md").read_text()
    assert (three / "README.md").read_text() == index
    assert "| broken | `broken` | 0 | error: " in index and "unknown block 'no_such_block'" in index
    assert "(msd-failing/report.md) | `msd-failing` | 4 | 2 failed |" in index
    assert "(msd-seeds/report.md) | `msd-seeds` | 10 | ok |" in index
    assert index.index("`broken`") < index.index("`msd-failing`") < index.index("`msd-lqr`")
    # one line per pipeline on stderr, in the order they finish
    assert sorted(first.stderr.splitlines()) == sorted(second.stderr.splitlines())
    for name in ("msd-lqr", "msd-failing", "msd-seeds"):
        a, b = one / name, three / name
        assert _report_text(a / "report.md") == _report_text(b / "report.md"), name
        assert (a / "scorecard.json").read_bytes() == (b / "scorecard.json").read_bytes(), name
        figures = sorted(p.name for p in (a / "figures").iterdir())
        assert figures and figures == sorted(p.name for p in (b / "figures").iterdir()), name
        for fig in figures:
            assert (a / "figures" / fig).read_bytes() == (b / "figures" / fig).read_bytes(), (name, fig)
        for table in ("runs", "metrics", "events"):
            if (a / f"{table}.parquet").exists() or (b / f"{table}.parquet").exists():
                pd.testing.assert_frame_equal(_table(a / f"{table}.parquet"), _table(b / f"{table}.parquet"))
        signals = sorted(p.name for p in (a / "signals").glob("*.parquet"))
        assert signals == sorted(p.name for p in (b / "signals").glob("*.parquet")), name
        for sig in signals:
            assert pd.read_parquet(a / "signals" / sig).equals(pd.read_parquet(b / "signals" / sig)), (name, sig)
    assert not (three / "broken").exists()


@pytest.mark.parametrize(("signum", "code", "line"), [(signal.SIGTERM, 143, "terminated (SIGTERM)"),
                                                     (signal.SIGINT, 130, "interrupted")])
def test_signal_ends_concurrent_reproduce_and_every_pipelines_tree(hanger_fmu: Path, tmp_path: Path, signum: int,
                                                                   code: int, line: str) -> None:
    """Two pipelines at a time, each with hung runs: SIGTERM or SIGINT to cosim (alone: the
    pipelines' processes have groups of their own) ends every process it started within
    2 s, with one line, and the runs that finished stay stored."""
    folder = tmp_path / "pipelines"
    folder.mkdir()
    for name in ("hang-a", "hang-b"):
        hang_pipeline(folder, hanger_fmu, name=name, ks="[1.0, 2.0, 3.0, 4.0]")
    out = tmp_path / "reports"
    proc = subprocess.Popen([sys.executable, "-m", "cosim.cli.main", "reproduce", "--pipelines", str(folder),
                             "--out", str(out), "--workers", "2", "--jobs", "2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=cli_env(), cwd=REPO)
    try:
        done = lambda name: len(list((out / name / ".runs").glob("*/run.json")))  # noqa: E731
        assert wait_for(lambda: done("hang-a") >= 1 and done("hang-b") >= 1, 120), proc.communicate()
        time.sleep(1.0)
        me = psutil.Process(proc.pid)
        tree = [me] + me.children(recursive=True)
        # cosim, two pipelines' processes, the fork server they share, their workers
        assert len(tree) >= 6, [p.cmdline() for p in tree]
        proc.send_signal(signum)
        assert wait_for(lambda: not alive(tree), 2.0), [p.cmdline() for p in alive(tree)]
        _, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == code
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(line), err
    for name in ("hang-a", "hang-b"):  # the finished runs were consolidated before the end
        runs = pd.read_parquet(out / name / "runs.parquet")
        assert (runs["status"] == "ok").sum() >= 1, runs
    assert not (out / "README.md").exists()
