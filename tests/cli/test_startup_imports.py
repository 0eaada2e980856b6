"""What a command imports decides how fast it starts: the heavy packages only where needed.

No timings here (the machine may be loaded); the modules a fresh process holds after the
command are the measure. ``benchmarks/startup.py`` gives the seconds.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
HEAVY = ("pandas", "pyarrow", "control", "scipy.signal", "matplotlib", "rich")

_PROBE = """
import json, sys
from cosim.cli.main import main
try:
    main(sys.argv[1:], standalone_mode=False)
finally:
    print(json.dumps(sorted(m for m in {heavy} if m in sys.modules)), file=sys.__stdout__)
"""


def _loaded_after(*args: str, cwd: Path) -> tuple[list[str], subprocess.CompletedProcess]:
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-c", _PROBE.format(heavy=HEAVY), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)
    return json.loads(proc.stdout.strip().splitlines()[-1]), proc


def test_check_imports_no_pandas_pyarrow_control_matplotlib_or_rich(tmp_path: Path) -> None:
    loaded, proc = _loaded_after("check", str(REPO / "pipelines" / "msd-lqr.yaml"), cwd=tmp_path)
    assert "ok (msd-lqr: 1 run(s)" in proc.stdout, proc.stderr
    assert loaded == []


def test_one_run_without_report_imports_no_control_matplotlib_or_rich(tmp_path: Path) -> None:
    loaded, proc = _loaded_after("run", str(REPO / "pipelines" / "msd-lqr.yaml"), "--set", "experiment.stop=1.0",
                                 "--no-report", "--out", str(tmp_path), cwd=tmp_path)
    assert "1 ran, 0 already stored, 0 failed" in proc.stdout, proc.stderr
    # the run's worker has pyarrow (and no pandas): it encodes the signals and the
    # consolidated tables, and this process only writes their bytes
    assert loaded == []
    assert (tmp_path / "msd-lqr" / "runs.parquet").is_file()


_WORKER_PROBE = """
import json, os, sys
import cosim.results.store as store
encode = store.ResultStore.encode_consolidated
def probed(self, *a, **k):
    with open(os.environ["PROBE_OUT"], "a") as fh:
        fh.write(json.dumps([os.getpid(), sorted(m for m in {heavy} if m in sys.modules)]) + "\\n")
    return encode(self, *a, **k)
store.ResultStore.encode_consolidated = probed
from cosim.cli.main import main
print(os.getpid())
main(sys.argv[1:], standalone_mode=False)
"""


def test_the_worker_of_one_run_imports_no_pandas(tmp_path: Path) -> None:
    out = tmp_path / "probe.jsonl"
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               PROBE_OUT=str(out))
    proc = subprocess.run([sys.executable, "-c", _WORKER_PROBE.format(heavy=HEAVY), "run",
                           str(REPO / "pipelines" / "msd-lqr.yaml"), "--set", "experiment.stop=1.0", "--no-report",
                           "--out", str(tmp_path)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert "1 ran, 0 already stored, 0 failed" in proc.stdout, proc.stderr
    parent = int(proc.stdout.split()[0])
    calls = [json.loads(line) for line in out.read_text().splitlines()]
    # the worker encoded the tables (this process only wrote their bytes), with pyarrow alone
    assert [pid for pid, _ in calls if pid != parent] and all(pid != parent for pid, _ in calls)
    assert all(loaded == ["pyarrow"] for _, loaded in calls), calls
