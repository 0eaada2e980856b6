"""``cosim run`` / ``cosim check`` at the command line: exit codes, --json, --verbose, progress, Ctrl-C."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd

from cosim.cli.progress import RunProgress
from cosim.pipeline.engine import PipelineRun
from cosim.pipeline.execute import RunOutcome
from cosim.results import RunRecord, StoredRun

from .helpers import DATA, REPO, cli_env, cosim_cli, write_pipeline


def test_check_on_a_bad_file_exits_2_and_names_the_place(tmp_path):
    bad = write_pipeline(tmp_path, "bad", (DATA / "sweep.yaml").read_text().replace("stop: 0.2", "stop: soon"))
    proc = cosim_cli("check", str(bad), check_rc=2)
    assert f"{bad}:" in proc.stderr and "experiment.stop" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) >= 1 and "Traceback" not in proc.stderr
    run = cosim_cli("run", str(bad), "--out", str(tmp_path / "out"), "--json", check_rc=2)
    assert run.stdout == "" and not (tmp_path / "out").exists()


def test_failed_runs_exit_3_with_json_failures_and_verbose_tracebacks(tmp_path):
    # at 0.01 s simulated time the settling-time window [0.5, inf) s is empty: every run fails
    args = ["run", str(REPO / "pipelines" / "msd-lqr.yaml"), "--out", str(tmp_path), "--set",
            "experiment.stop=0.01", "--executor", "serial", "--json", "--no-report"]
    proc = cosim_cli(*args, check_rc=3)
    info = json.loads(proc.stdout)
    assert set(info) >= {"pipeline", "out", "runs", "ran", "skipped", "failed", "failures", "wall_s"}
    assert (info["pipeline"], info["runs"], info["ran"], info["skipped"], info["failed"]) == ("msd-lqr", 1, 1, 0, 1)
    assert info["out"] == str(tmp_path / "msd-lqr") and info["wall_s"] > 0
    [failure] = info["failures"]
    assert failure["variant"] == "base" and "settling_time" in failure["error"]
    assert "Traceback" not in proc.stderr
    runs = pd.read_parquet(tmp_path / "msd-lqr" / "runs.parquet")
    assert list(runs["status"]) == ["failed"] and runs["error"][0] == failure["error"]
    verbose = cosim_cli("--verbose", *args, check_rc=3)
    assert "Traceback" in verbose.stderr and "settling_time" in verbose.stderr
    # off a terminal there is no progress bar: stderr holds only the failure lines
    assert "━" not in verbose.stderr and "ETA" not in verbose.stderr


def test_progress_bar_counts_runs_and_failures():
    def outcome(status: str) -> RunOutcome:
        return RunOutcome(StoredRun(RunRecord("r", "demo", "base", None, "{}", status, "", 0.1, "{}", "0",
                                              "", "")))

    stream = io.StringIO()
    with RunProgress(stream=stream, enabled=True) as progress:
        progress.start(PipelineRun("demo", REPO, 3), 3)
        for status in ("ok", "failed", "ok"):
            progress.advance(outcome(status))
    text = stream.getvalue()
    assert "demo" in text and "3/3" in text and "1 failed" in text
    quiet = io.StringIO()
    with RunProgress(stream=quiet) as progress:  # StringIO is not a terminal
        progress.start(PipelineRun("demo", REPO, 1), 1)
        progress.advance(outcome("ok"))
    assert quiet.getvalue() == ""


def test_ctrl_c_stops_finalizes_what_finished_and_exits_130(tmp_path):
    out = tmp_path / "out"
    root = out / "sweep"
    args = [sys.executable, "-m", "cosim.cli.main", "run", str(DATA / "sweep.yaml"), "--out", str(out),
            "--set", "experiment.stop=0.5", "--workers", "2", "--json", "--no-report"]
    proc = subprocess.Popen(args, env=cli_env(), cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while len(list(root.glob(".runs/*/run.json"))) < 2:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no run finished in time"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C does: the whole foreground group
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    assert proc.returncode == 130, stderr
    assert stdout == ""
    assert stderr.strip().splitlines()[-1].startswith("interrupted: ")
    stored = {p.parent.name for p in root.glob(".runs/*/run.json")}
    runs = pd.read_parquet(root / "runs.parquet")
    assert set(runs["run_id"]) == stored and 2 <= len(runs) < 12
