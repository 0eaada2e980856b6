"""`cosim report DIR` from the Parquet files alone, and `cosim reproduce` with its index."""

from __future__ import annotations

import shutil
from pathlib import Path

from click.testing import CliRunner

from cosim.cli.report import report, reproduce

from .conftest import REPO


def test_report_rerenders_without_yaml(ensemble_dir: Path, ensemble_report, tmp_path: Path) -> None:
    copy = tmp_path / "msd-ensemble"
    shutil.copytree(ensemble_dir, copy)
    (copy / "report.md").unlink()
    shutil.rmtree(copy / "figures")
    source = Path(__import__("json").loads((copy / "pipeline.json").read_text())["source"])
    assert not source.exists()  # the fixture deleted the YAML it ran from
    result = CliRunner().invoke(report, [str(copy)])
    assert result.exit_code == 0, result.output
    assert "6/10 claims hold" in result.output
    text = (copy / "report.md").read_text()
    assert "## Scorecard" in text and "fine (n=3)" in text
    assert len(list((copy / "figures").glob("*.png"))) == 10


def test_report_renders_every_pipeline_below_dir(ensemble_dir: Path, single_dir: Path, tmp_path: Path) -> None:
    shutil.copytree(ensemble_dir, tmp_path / "a" / "msd-ensemble")
    shutil.copytree(single_dir, tmp_path / "b" / "msd-lqr")
    result = CliRunner().invoke(report, [str(tmp_path), "--json"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "a" / "msd-ensemble" / "report.md").is_file()
    assert (tmp_path / "b" / "msd-lqr" / "report.md").is_file()
    empty = tmp_path / "empty"
    empty.mkdir()
    result = CliRunner().invoke(report, [str(empty)])
    assert result.exit_code != 0 and "no pipeline result folder" in str(result.exception)


def _pipelines(tmp_path: Path, failing: bool) -> Path:
    folder = tmp_path / "pipelines"
    (folder / "shared").mkdir(parents=True)
    text = (REPO / "pipelines" / "msd-lqr.yaml").read_text().replace("stop: 10.0", "stop: 1.0")
    (folder / "msd-lqr.yaml").write_text(text)
    (folder / "_base.yaml").write_text("name: base-not-run\n")
    (folder / "shared" / "plant.yaml").write_text(text.replace("name: msd-lqr", "name: shared-one"))
    (folder / "system-only.yaml").write_text("system: {components: {}}\n")
    if failing:  # one variant's plant is violently unstable: its run fails at run time (a
        # non-finite value; a bad parameter would now be refused at load time), the other runs
        bad = (REPO / "tests" / "report" / "msd-ensemble.yaml").read_text() \
            .replace("seeds: 3", "seeds: 1").replace("stop: 3.0", "stop: 0.5") \
            .replace("set: {tx.delta: 0.1}", "set: {tx.delta: 0.1, plant.k: -1.0e8}")
        (folder / "msd-ensemble.yaml").write_text(bad)
    return folder


def test_reproduce_indexes_reports(tmp_path: Path) -> None:
    from cosim.report import shipped_pipelines

    folder = _pipelines(tmp_path, failing=False)
    assert [p.name for p in shipped_pipelines(folder)] == ["msd-lqr.yaml"]
    out = tmp_path / "reports"
    result = CliRunner().invoke(reproduce, ["--out", str(out), "--pipelines", str(folder), "--executor", "serial"])
    assert result.exit_code == 0, result.output
    index = (out / "README.md").read_text()
    assert "[msd-lqr](msd-lqr/report.md)" in index and "base-not-run" not in index
    assert (out / "msd-lqr" / "report.md").is_file()


def test_reproduce_exit_code_3_when_a_run_fails(tmp_path: Path) -> None:
    folder = _pipelines(tmp_path, failing=True)
    out = tmp_path / "reports"
    result = CliRunner().invoke(reproduce, ["--out", str(out), "--pipelines", str(folder), "--executor", "serial",
                                            "--only", "msd-ensemble"])
    assert result.exit_code == 3, result.output
    index = (out / "README.md").read_text()
    assert "1 failed" in index and "msd-lqr" not in index
    text = (out / "msd-ensemble" / "report.md").read_text()
    assert "**Runs:** 2 — 1 ok, 1 failed" in text and "failed `" in text
    assert "[MSD over a send-on-delta link](msd-ensemble/report.md)" in index
