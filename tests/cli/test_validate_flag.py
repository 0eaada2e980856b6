"""``validate: false`` on an FMU component, through ``cosim check`` and ``cosim run``.

The FMU is our MassSpringDamper with a unit its UnitDefinitions do not define: FMPy's
validation rejects it, the model runs as before. Each command is a fresh process, as a
user runs it, so the warning is counted as the user sees it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pandas as pd
import pytest

from cosim.fmi import build_fmu

REPO = Path(__file__).resolve().parents[2]


def _broken_copy(dst: Path) -> Path:
    with zipfile.ZipFile(build_fmu("MassSpringDamper")) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                assert '<Real unit="kg" start="1.0"/>' in text
                data = text.replace('<Real unit="kg" start="1.0"/>', '<Real unit="fortnight" start="1.0"/>').encode()
            zout.writestr(item, data)
    return dst


def _pipeline(folder: Path, name: str, fmu: str, validate: bool | None) -> Path:
    text = (REPO / "pipelines" / "msd-lqr.yaml").read_text()
    flag = "" if validate is None else f"\n      validate: {str(validate).lower()}"
    text = text.replace("name: msd-lqr", f"name: {name}").replace("stop: 10.0", "stop: 1.0")
    text = text.replace("      fmu: MassSpringDamper", f"      fmu: {fmu}{flag}")
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path


def _cosim(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "cosim.cli.main", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("validate-flag")
    _broken_copy(folder / "Broken.fmu")
    return folder


def _warnings(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "breaks the standard" in line]


def test_check_and_run_accept_a_nonstandard_fmu_with_validate_false_and_one_warning(folder: Path) -> None:
    path = _pipeline(folder, "lenient", "Broken.fmu", validate=False)
    check = _cosim("check", str(path), cwd=folder)
    assert check.returncode == 0, check.stderr
    assert len(_warnings(check.stderr)) == 1 and "fortnight" in check.stderr
    assert "Traceback" not in check.stderr

    run = _cosim("run", str(path), "--out", "out", "--no-report", cwd=folder)
    assert run.returncode == 0, run.stderr
    warned = _warnings(run.stderr)
    assert len(warned) == 1 and 'unit "fortnight"' in warned[0] and "validate: false" in warned[0]
    assert "Traceback" not in run.stderr

    # the broken unit changes nothing of the model: the run equals that of the standard FMU
    ref_path = _pipeline(folder, "standard", "MassSpringDamper", validate=None)
    ref = _cosim("run", str(ref_path), "--out", "out", "--no-report", cwd=folder)
    assert ref.returncode == 0, ref.stderr
    assert _warnings(ref.stderr) == []
    a = pd.read_parquet(folder / "out" / "lenient" / "signals").drop(columns="run_id")
    b = pd.read_parquet(folder / "out" / "standard" / "signals").drop(columns="run_id")
    assert len(a) == 1001 and a.equals(b)
    assert pd.read_parquet(folder / "out" / "lenient" / "runs.parquet")["status"].tolist() == ["ok"]


@pytest.mark.parametrize("command", ["check", "run"])
@pytest.mark.parametrize("validate", [None, True])
def test_without_validate_false_a_nonstandard_fmu_is_one_line_exit_2(folder: Path, command: str,
                                                                     validate: bool | None) -> None:
    name = f"strict-{command}-{validate}".lower()
    path = _pipeline(folder, name, "Broken.fmu", validate=validate)
    args = ["--out", "out", "--no-report"] if command == "run" else []
    proc = _cosim(command, str(path), *args, cwd=folder)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    line_no = path.read_text().splitlines().index("      fmu: Broken.fmu") + 1
    assert lines[0].startswith(f"error: {path}:{line_no}:7: system.components.plant.fmu: ")
    assert 'unit "fortnight"' in lines[0] and "set validate: false" in lines[0]
    assert not (folder / "out" / name / "runs.parquet").exists()
