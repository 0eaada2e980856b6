"""An FMU that crashes its worker process fails that run only (local executor)."""

from __future__ import annotations

import json

import pandas as pd

from .helpers import cosim_cli, write_pipeline

CRASH = """
name: crash
system:
  components:
    plant: {{fmu: {fmu}, parameters: {{k: 2.0}}}}
    ref: {{block: step, parameters: {{initial: [0.0], final: [1.0], time: 0.01}}}}
    ctrl:
      block: controller.state_feedback
      parameters: {{A: [[0.0, 1.0], [-2.0, -0.5]], B: [[0.0], [1.0]], Q: [[10.0, 0.0], [0.0, 1.0]], R: [[0.1]]}}
  connections:
    - plant.x -> ctrl.x[0]
    - plant.v -> ctrl.x[1]
    - ref.y -> ctrl.r
    - ctrl.u -> plant.F
experiment: {{start: 0.0, stop: 0.1, step: 1e-3, record: [plant.x, ctrl.u]}}
variants:
  fine: {{}}
  segv: {{set: {{system.components.plant.parameters.crash_at: 0.05}}}}
  abort: {{set: {{system.components.plant.parameters.crash_at: 0.05, system.components.plant.parameters.mode: 1}}}}
sweep:
  grid: {{system.components.plant.parameters.k: [1.0, 2.0, 3.0]}}
metrics:
  - {{name: max_u, kind: effort_max, signal: "ctrl.u[0]"}}
"""


def test_crashing_fmu_fails_only_its_run(crasher_fmu, tmp_path):
    pipe = write_pipeline(tmp_path, "crash", CRASH.format(fmu=crasher_fmu))
    # batches of 3 runs: a crash in the middle of a batch must not take its neighbours
    proc = cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--workers", "2", "--json",
                     "--no-report", check_rc=3, timeout=240)
    info = json.loads(proc.stdout)
    assert (info["runs"], info["ran"], info["failed"]) == (9, 9, 6)
    reasons = {f["variant"]: set() for f in info["failures"]}
    for f in info["failures"]:
        reasons[f["variant"]].add(f["error"])
    assert reasons == {"segv": {"worker died with signal SIGSEGV"}, "abort": {"worker died with signal SIGABRT"}}
    runs = pd.read_parquet(tmp_path / "out" / "crash" / "runs.parquet")
    assert len(runs) == 9 and runs["run_id"].is_unique
    assert (runs.groupby("variant")["status"].agg(set).to_dict()
            == {"fine": {"ok"}, "segv": {"failed"}, "abort": {"failed"}})
    assert runs.loc[runs.variant == "segv", "error"].eq("worker died with signal SIGSEGV").all()
    metrics = pd.read_parquet(tmp_path / "out" / "crash" / "metrics.parquet")
    assert sorted(metrics["run_id"]) == sorted(runs.loc[runs.variant == "fine", "run_id"])
    signals = pd.read_parquet(tmp_path / "out" / "crash" / "signals")
    assert set(signals["run_id"]) == set(runs.loc[runs.variant == "fine", "run_id"])
    assert signals.groupby("run_id").size().eq(101).all()
    # a rerun retries the failed runs only (they fail again), the good ones stay stored
    again = json.loads(cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--json", "--no-report",
                                 check_rc=3, timeout=240).stdout)
    assert (again["ran"], again["skipped"], again["failed"]) == (6, 3, 6)


SERIAL = CRASH.replace("""  segv: {{set: {{system.components.plant.parameters.crash_at: 0.05}}}}
  abort: {{set: {{system.components.plant.parameters.crash_at: 0.05, system.components.plant.parameters.mode: 1}}}}
""", """  abort: {{set: {{system.components.plant.parameters.crash_at: 0.05, system.components.plant.parameters.mode: 1}}}}
""")


def test_serial_crash_keeps_what_finished(crasher_fmu, tmp_path):
    # serial has no isolation: the abort ends cosim, but the runs before it are consolidated
    pipe = write_pipeline(tmp_path, "crash", SERIAL.format(fmu=crasher_fmu))
    # one run at a time: in an ensemble the runs simulated with the crashing one end with it
    proc = cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--executor", "serial", "--json",
                     "--no-report", "--no-ensemble", timeout=240)
    assert proc.returncode == -6, proc.stderr
    runs = pd.read_parquet(tmp_path / "out" / "crash" / "runs.parquet")
    # variants in order: the three 'fine' runs of the sweep finished before the first abort
    assert len(runs) == 3 and set(runs["variant"]) == {"fine"} and set(runs["status"]) == {"ok"}
    signals = pd.read_parquet(tmp_path / "out" / "crash" / "signals")
    assert set(signals["run_id"]) == set(runs["run_id"])
    again = json.loads(cosim_cli("run", str(pipe), "--out", str(tmp_path / "out"), "--json", "--no-report",
                                 check_rc=3, timeout=240).stdout)
    assert (again["skipped"], again["ran"], again["failed"]) == (3, 3, 3)
