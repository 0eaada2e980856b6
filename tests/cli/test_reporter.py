"""``cosim run``'s report process: forked early, it renders what this process would.

The report's modules load in a process forked before the pipeline is loaded; it renders the
result folder it is sent. These tests hold it to rendering in this process: the same
report, the same error where rendering fails, a fallback when the process is gone, and no
process left behind.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from cosim.cli.reporter import Reporter
from cosim.pipeline import run_pipeline
from cosim.pipeline.executors import SerialExecutor

REPO = Path(__file__).resolve().parents[2]
MSD_LQR = REPO / "pipelines" / "msd-lqr.yaml"

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork")


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("rep")
    return run_pipeline(MSD_LQR, out, ["experiment.stop=1.0"], executor=SerialExecutor()).out_dir


def _gone(pid: int, seconds: float = 5.0) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
                return True
        except psutil.NoSuchProcess:
            return True
        time.sleep(0.05)
    return False


def test_the_report_process_renders_what_this_process_renders(results: Path) -> None:
    from cosim.report import write_report

    here = write_report(results).read_text()
    (results / "report.md").unlink()
    r = Reporter()
    r.start()
    pid = r._process.pid
    assert r.imports_here == ()
    r.write(results)
    assert (results / "report.md").read_text() == here
    assert _gone(pid)


def test_a_report_process_that_died_is_replaced_by_this_process(results: Path) -> None:
    (results / "report.md").unlink()
    r = Reporter()
    r.start()
    r._process.kill()
    r._process.join(5.0)
    r.write(results)  # rendered here
    assert (results / "report.md").is_file()


def test_a_failing_render_raises_here_as_it_would(tmp_path: Path) -> None:
    from cosim.report import write_report

    with pytest.raises(Exception) as here:
        write_report(tmp_path)
    r = Reporter()
    r.start()
    with pytest.raises(type(here.value), match=str(here.value)[:40] or None):
        r.write(tmp_path)


def test_closed_unused_it_leaves_no_process() -> None:
    r = Reporter()
    r.start()
    pid = r._process.pid
    r.close()
    assert _gone(pid)


_PROBE = """
import json, sys
from cosim.cli.main import main
try:
    main(sys.argv[1:], standalone_mode=False)
finally:
    print(json.dumps(sorted(m for m in ("pandas", "matplotlib", "pyarrow") if m in sys.modules)), file=sys.__stdout__)
"""


def test_with_the_report_this_process_imports_neither_pandas_nor_matplotlib(tmp_path: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-c", _PROBE, "run", str(MSD_LQR), "--set", "experiment.stop=1.0",
                           "--out", str(tmp_path)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert "1 ran, 0 already stored, 0 failed" in proc.stdout, proc.stderr
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == []
    assert "## " in (tmp_path / "msd-lqr" / "report.md").read_text()
    assert list((tmp_path / "msd-lqr" / "figures").iterdir())


def test_not_started_it_renders_here(results: Path) -> None:
    (results / "report.md").unlink()
    r = Reporter()
    assert r.imports_here == ("cosim.report",)
    r.write(results)
    assert (results / "report.md").is_file()
