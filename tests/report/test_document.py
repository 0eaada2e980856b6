"""report.md: what was run, the comparison table (checked against pandas), defaults."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from cosim.metrics import format_mean_std


def _table(text: str, first_header: str) -> tuple[list[str], dict[str, list[str]]]:
    """The Markdown table whose header starts with ``first_header``: header, rows by first cell."""
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(f"| {first_header} |"))
    split = lambda ln: [c.strip() for c in ln.strip().strip("|").split(" | ")]  # noqa: E731
    header = split(lines[start])
    rows = {}
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        cells = split(ln)
        rows[cells[0]] = cells
    return header, rows


def test_comparison_table_matches_pandas_groupby(ensemble_dir: Path, ensemble_report) -> None:
    text = ensemble_report.path.read_text()
    header, rows = _table(text, "metric")
    metrics = pd.read_parquet(ensemble_dir / "metrics.parquet")
    stats = metrics.groupby(["variant", "metric"])["value"].agg(["mean", "std", "count"])
    columns = {h.split(" (n=")[0]: i for i, h in enumerate(header)}
    assert set(columns) >= {"fine", "coarse"}
    assert header[columns["fine"]] == "fine (n=3)"
    checked = 0
    for (variant, metric), s in stats.iterrows():
        assert s["count"] == 3
        expected = format_mean_std(s["mean"], s["std"], int(s["count"]))
        assert rows[metric][columns[variant]] == expected, (variant, metric)
        checked += 1
    assert checked == 12
    assert " ± " in rows["rms_error"][columns["fine"]]
    assert rows["rms_error"][1] == "m" and rows["settling_time"][1] == "s" and rows["max_u"][1] == "N"


def test_what_was_run(ensemble_report) -> None:
    text = ensemble_report.path.read_text()
    assert text.startswith("# MSD over a send-on-delta link\n")
    for expected in ["## What was run", "`msd-ensemble`", "`fine`: delta = 0.02", "`coarse`: delta = 0.1",
                     "**Seeds:** 3 (0, 1, 2)", "**Runs:** 6 — 6 ok, 0 failed", "**cosim version:**",
                     "**FMU hashes:** plant `", "**Wall time:**", "Built by the report tests.", "- A note."]:
        assert expected in text, expected
    # variants in the order of the pipeline file, not alphabetical
    assert text.index("`fine`") < text.index("`coarse`")


def test_single_run_shows_plain_values_and_default_figure(single_dir: Path) -> None:
    from cosim.report import render_report

    report = render_report(single_dir)
    text = report.path.read_text()
    _header, rows = _table(text, "metric")
    metrics = pd.read_parquet(single_dir / "metrics.parquet").set_index("metric")["value"]
    assert "±" not in text.split("## Comparison")[1].split("## Figures")[0]
    assert rows["rms_error"][2] == f"{metrics['rms_error']:.4g}"
    assert rows["settling_time"][2] == f"{metrics['settling_time']:.4g}"
    assert "## Scorecard" not in text  # msd-lqr declares no claims
    assert [p.name for p in report.figures] == ["signals.png"]
    assert "![Recorded signals" in text and (single_dir / "figures" / "signals.png").stat().st_size > 1000


def test_stale_figures_are_removed(ensemble_dir: Path, ensemble_report) -> None:
    from cosim.report import render_report

    stale = ensemble_dir / "figures" / "old.png"
    stale.write_bytes(b"x")
    render_report(ensemble_dir)
    assert not stale.exists()
    assert (ensemble_dir / "figures" / "response.png").is_file()


def _with_tables(ensemble_dir: Path, tmp_path: Path, tables: list[dict]) -> Path:
    """A copy of the ensemble results whose pipeline.json declares ``tables``."""
    import json
    import shutil

    root = tmp_path / "ensemble"
    shutil.copytree(ensemble_dir, root)
    doc = json.loads((root / "pipeline.json").read_text())
    doc["spec"]["report"]["tables"] = tables
    (root / "pipeline.json").write_text(json.dumps(doc))
    return root


def test_footnote_follows_each_tables_statistic(ensemble_dir: Path, tmp_path: Path) -> None:
    from cosim.report import render_report
    from cosim.report.document import stat_note

    root = _with_tables(ensemble_dir, tmp_path, [{"title": "Worst", "stat": "max"},
                                                 {"title": "Average", "stat": "mean"}])
    text = render_report(root).path.read_text()
    section = text.split("## Comparison")[1].split("## Figures")[0]
    assert "±" not in section  # neither the cells nor a note claim a standard deviation
    worst, average = section.split("### Average")
    assert stat_note("max") in worst and stat_note("mean") not in worst
    assert stat_note("mean") in average and stat_note("max") not in average
    assert "the maximum" in stat_note("max") and "the mean" in stat_note("mean")
    # the cells are what the note says: the maximum over the variant's runs
    metrics = pd.read_parquet(root / "metrics.parquet")
    worst_case = metrics.groupby(["variant", "metric"])["value"].max()
    header, rows = _table(worst, "metric")
    col = next(i for i, h in enumerate(header) if h.startswith("fine "))
    assert rows["rms_error"][col] == f"{worst_case['fine', 'rms_error']:.4g}"
    assert worst_case["fine", "rms_error"] > metrics.groupby(["variant", "metric"])["value"].mean()["fine", "rms_error"]


def test_one_shared_footnote_for_tables_of_one_statistic(ensemble_report) -> None:
    from cosim.report.document import stat_note

    section = ensemble_report.path.read_text().split("## Comparison")[1].split("## Figures")[0]
    assert section.count(stat_note("mean_std")) == 1 and " ± " in section
