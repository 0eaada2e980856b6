"""Fixtures of the pipeline tests: real FMUs, real worker processes, the real CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parent / "data"


def cli_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def cosim_cli(*args: str, timeout: float = 60, check_rc: int | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m cosim.cli.main ARGS`` (stdout/stderr captured, not a terminal)."""
    proc = subprocess.run([sys.executable, "-m", "cosim.cli.main", *args], capture_output=True, text=True,
                          timeout=timeout, env=cli_env(), cwd=REPO)
    if check_rc is not None:
        assert proc.returncode == check_rc, f"rc {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    return proc


@pytest.fixture(scope="session")
def crasher_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The test-only Crasher plant built into an FMU (a source tree of its own: COSIM_FMUS)."""
    from cosim.fmi.build import build_fmu

    tree = tmp_path_factory.mktemp("fmus")
    (tree / "common").symlink_to(REPO / "fmus" / "common")
    (tree / "Crasher").symlink_to(Path(__file__).parent / "fmus" / "Crasher")
    old = os.environ.get("COSIM_FMUS")
    os.environ["COSIM_FMUS"] = str(tree)
    try:
        return build_fmu("Crasher")
    finally:
        if old is None:
            del os.environ["COSIM_FMUS"]
        else:
            os.environ["COSIM_FMUS"] = old


def write_pipeline(folder: Path, name: str, text: str) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path
