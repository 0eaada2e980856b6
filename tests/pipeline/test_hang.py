"""A run whose FMU never returns from doStep: time limits, SIGTERM/SIGINT, no orphan process.

Uses the test-only Hanger plant (tests/pipeline/fmus/Hanger): its doStep spins forever
once t >= t_hang.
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
import pytest

from .helpers import HANG, REPO, alive, cli_env, cosim_cli, hang_pipeline, wait_for, write_pipeline

def _pipeline(tmp_path: Path, fmu: Path, stop: float = 0.5, ks: str = "[1.0, 2.0]") -> Path:
    return hang_pipeline(tmp_path, fmu, stop=stop, ks=ks)


def _runs(tmp_path: Path) -> pd.DataFrame:
    return pd.read_parquet(tmp_path / "out" / "hang" / "runs.parquet")


def _start(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cosim.cli.main", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=cli_env(), cwd=REPO)


def _tree(proc: subprocess.Popen) -> list[psutil.Process]:
    return [psutil.Process(proc.pid)] + psutil.Process(proc.pid).children(recursive=True)


def test_hung_run_times_out_alone(hanger_fmu, tmp_path):
    pipe = _pipeline(tmp_path, hanger_fmu)
    proc = cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--workers", "2", "--json",
                     "--no-report", "--run-timeout", "3", check_rc=3, timeout=120)
    info = json.loads(proc.stdout)
    assert (info["runs"], info["ran"], info["failed"]) == (4, 4, 2)
    for f in info["failures"]:
        assert f["variant"] == "hung"
        m = re.fullmatch(r"timed out after 3 s in FMU 'plant' fmi2DoStep at t = ([0-9.]+) s", f["error"])
        assert m, f["error"]
        # the step that does not return is the one that reaches t_hang = 0.3 s
        assert abs(float(m.group(1)) - 0.299) < 1.5e-3
    runs = _runs(tmp_path)
    assert runs.groupby("variant")["status"].agg(set).to_dict() == {"fine": {"ok"}, "hung": {"failed"}}
    signals = pd.read_parquet(tmp_path / "out" / "hang" / "signals")
    assert set(signals["run_id"]) == set(runs.loc[runs.variant == "fine", "run_id"])
    assert signals.groupby("run_id").size().eq(501).all()


def test_experiment_timeout_overrides_the_default(hanger_fmu, tmp_path):
    text = HANG.format(name="hang", fmu=hanger_fmu, stop=0.5, ks="[1.0]").replace("record: [plant.x]",
                                                                     "record: [plant.x], timeout: 2")
    pipe = write_pipeline(tmp_path, "hang", text)
    t0 = time.monotonic()
    proc = cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--workers", "2", "--json",
                     "--no-report", check_rc=3, timeout=120)
    assert time.monotonic() - t0 < 60  # the default of 600 s did not apply
    [f] = json.loads(proc.stdout)["failures"]
    assert f["error"].startswith("timed out after 2 s in FMU 'plant' fmi2DoStep at t = 0.29")


def test_serial_limit_holds_and_the_pipeline_goes_on(hanger_fmu, tmp_path):
    pipe = _pipeline(tmp_path, hanger_fmu, ks="[1.0]")
    proc = cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--executor", "serial", "--json",
                     "--no-report", "--run-timeout", "2", check_rc=3, timeout=120)
    info = json.loads(proc.stdout)
    assert (info["ran"], info["failed"]) == (2, 1)
    [f] = info["failures"]
    assert f["variant"] == "hung" and f["error"].startswith("timed out after 2 s in FMU 'plant' fmi2DoStep")
    assert set(_runs(tmp_path)["status"]) == {"ok", "failed"}


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_ends_the_whole_tree_and_the_rerun_completes(hanger_fmu, tmp_path, sig):
    # 2 hung runs occupy both workers forever; the 4 fine ones are batched after or before them
    pipe = _pipeline(tmp_path, hanger_fmu, ks="[1.0, 2.0, 3.0, 4.0]")
    proc = _start("run", str(pipe), "--out", str(tmp_path / "out"), "--workers", "2", "--no-report",
                  "--run-timeout", "0")
    parts = tmp_path / "out" / "hang" / ".runs"
    try:
        # both workers stuck in the hung FMU: the fine runs are done, the CPU is spinning
        assert wait_for(lambda: len(list(parts.glob("*/run.json"))) >= 1, 60), proc.communicate()
        time.sleep(1.0)
        tree = _tree(proc)
        assert len(tree) >= 3  # cosim, the fork server, its workers
        proc.send_signal(sig)
        assert wait_for(lambda: not alive(tree), 2.0), [p.cmdline() for p in alive(tree)]
        _, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == (143 if sig == signal.SIGTERM else 130)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "finished and stored, rerun the same command" in lines[0], err
    stored = _runs(tmp_path)
    n_done = len(stored)
    assert n_done >= 1 and set(stored["status"]) == {"ok"}
    # the rerun computes only what is missing (the hung runs now time out)
    again = json.loads(cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--workers", "2",
                                 "--json", "--no-report", "--run-timeout", "2", check_rc=3,
                                 timeout=120).stdout)
    assert (again["skipped"], again["ran"], again["failed"]) == (n_done, 8 - n_done, 4)
    assert _runs(tmp_path).groupby("variant")["status"].agg(set).to_dict() == {"fine": {"ok"},
                                                                               "hung": {"failed"}}


def test_sigint_ends_a_serial_run_stuck_in_an_fmu(hanger_fmu, tmp_path):
    text = HANG.format(name="hang", fmu=hanger_fmu, stop=0.5, ks="[1.0]").replace("  fine: {}\n", "")
    pipe = write_pipeline(tmp_path, "hang", text)
    proc = _start("run", str(pipe), "--out", str(tmp_path / "out"), "--executor", "serial", "--no-report")
    try:
        # spinning in the FMU: the process keeps burning CPU (a full core when the machine is
        # quiet; on a loaded one its share of it, so the bound is CPU seconds, not a percentage)
        me = psutil.Process(proc.pid)
        # the run has begun once the FMU's library is loaded (before that cosim is still starting)
        assert wait_for(lambda: any("Hanger" in m.path for m in me.memory_maps()), 120)
        time.sleep(1.0)
        before = sum(me.cpu_times()[:2])
        time.sleep(4.0)
        assert sum(me.cpu_times()[:2]) - before > 0.4
        proc.send_signal(signal.SIGINT)
        # ~0.8 s on this 2-core machine while another test suite runs; 5 s leaves room for a
        # heavily loaded one (the SIGTERM tree test above keeps the 2 s bound)
        assert wait_for(lambda: proc.poll() is not None, 5.0)
        _, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().startswith("interrupted: 0 run(s) finished and stored")


def test_non_finite_output_reported_at_its_first_step(hanger_fmu, tmp_path):
    text = HANG.format(name="hang", fmu=hanger_fmu, stop=0.5, ks="[1.0]").replace(
        "hung: {set: {system.components.plant.parameters.t_hang: 0.3}}",
        "nan: {set: {system.components.plant.parameters.nan_at: 0.1234}}")
    pipe = write_pipeline(tmp_path, "hang", text)
    info = json.loads(cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--json", "--no-report",
                                check_rc=3, timeout=120).stdout)
    [f] = info["failures"]
    # x is NaN from the first grid point at or after 0.1234 s: 0.124 s (not at the next check)
    assert f["variant"] == "nan" and f["error"].startswith("non-finite value in plant.x[0]") \
        and f["error"].endswith("at t=0.124 s"), f["error"]
    runs = _runs(tmp_path).set_index("variant")
    signals = pd.read_parquet(tmp_path / "out" / "hang" / "signals")
    kept = signals[signals.run_id == runs.loc["nan", "run_id"]]
    fine = signals[signals.run_id == runs.loc["fine", "run_id"]]
    assert len(kept) == 124 and kept["time"].max() == pytest.approx(0.123, abs=1e-12)
    assert kept["plant.x[0]"].notna().all()
    # the signals before it equal those of the same loop without the NaN, bitwise
    assert (kept["plant.x[0]"].to_numpy() == fine["plant.x[0]"].to_numpy()[:124]).all()


def test_truncated_signals_file_is_recomputed(hanger_fmu, tmp_path):
    pipe = _pipeline(tmp_path, hanger_fmu, ks="[1.0]")
    text = pipe.read_text().replace("  hung: {set: {system.components.plant.parameters.t_hang: 0.3}}\n", "")
    pipe.write_text(text)
    args = ("run", str(pipe), "--out", str(tmp_path / "out"), "--json", "--no-report")
    first = json.loads(cosim_cli(*args, check_rc=0, timeout=120).stdout)
    assert first["ran"] == 1
    [sig] = (tmp_path / "out" / "hang" / "signals").glob("*.parquet")
    whole = sig.read_bytes()
    sig.write_bytes(whole[: len(whole) // 2])
    again = json.loads(cosim_cli(*args, check_rc=0, timeout=120).stdout)
    assert (again["ran"], again["skipped"]) == (1, 0)
    assert pd.read_parquet(sig).shape[0] == 501


def test_sigterm_ends_reproduce_and_its_whole_tree(hanger_fmu, tmp_path):
    """`cosim reproduce` handles SIGTERM like `cosim run`: no worker or fork server outlives it."""
    folder = tmp_path / "pipelines"
    folder.mkdir()
    _pipeline(folder, hanger_fmu, ks="[1.0, 2.0, 3.0, 4.0]")
    proc = _start("reproduce", "--pipelines", str(folder), "--out", str(tmp_path / "reports"), "--workers", "2")
    parts = tmp_path / "reports" / "hang" / ".runs"
    try:
        assert wait_for(lambda: len(list(parts.glob("*/run.json"))) >= 1, 60), proc.communicate()
        time.sleep(1.0)
        tree = _tree(proc)
        assert len(tree) >= 3  # cosim, the fork server, its workers
        proc.send_signal(signal.SIGTERM)
        assert wait_for(lambda: not alive(tree), 2.0), [p.cmdline() for p in alive(tree)]
        _, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143
    lines = [ln for ln in err.splitlines() if ln.strip() and "claims hold" not in ln]
    assert len(lines) == 1 and lines[0].startswith("terminated (SIGTERM)"), err
