"""The architecture of DESIGN.md, checked by import-linter (contracts in pyproject.toml)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONTRACTS = 5


def _lint(cwd: Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which("lint-imports")
    assert exe, "import-linter is a test dependency"
    return subprocess.run([exe, "--no-cache"], cwd=cwd, capture_output=True, text=True, timeout=180, env=env)


def test_import_linter_contracts_kept():
    proc = _lint(ROOT)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert f"{CONTRACTS} kept, 0 broken" in proc.stdout


def test_each_new_contract_catches_its_violation(tmp_path):
    """A copy of the package with one forbidden import per contract breaks exactly those."""
    shutil.copytree(ROOT / "cosim", tmp_path / "cosim", ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    violations = {
        "pipeline/strict.py": "import fmpy",                              # only cosim.fmi imports fmpy
        "blocks/__init__.py": "import cosim.fmi",                         # blocks and fmi independent
        "results/records.py": "import cosim.master",                      # results: table code only
        "cli/progress.py": "from cosim.fmi.archive import fmu_hash",      # cli: public APIs only
    }
    for rel, line in violations.items():
        with open(tmp_path / "cosim" / rel, "a") as fh:
            fh.write(f"\n{line}  # noqa\n")
    proc = _lint(tmp_path, {**os.environ, "PYTHONPATH": str(tmp_path)})
    assert proc.returncode == 1
    assert f"{CONTRACTS - 4} kept, 4 broken" in proc.stdout, proc.stdout[-3000:]
    for broken in ("cosim.pipeline.strict -> fmpy", "cosim.blocks -> cosim.fmi",
                   "cosim.results.records -> cosim.master", "cosim.cli.progress -> cosim.fmi.archive"):
        assert broken in proc.stdout, broken
