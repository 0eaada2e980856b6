"""Assemble ``report.md`` (+ ``figures/*.png``, ``scorecard.json``) from one result folder."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from cosim.errors import CosimError
from cosim.pipeline.report_spec import FigureConfig
from cosim.report.figures import figure_title, render_figure
from cosim.report.resultset import ResultSet
from cosim.report.scorecard import ClaimResult, evaluate_scorecard, tally
from cosim.report.tables import comparison_table, default_tables, run_summary, scorecard_section
from cosim.results import write_json

FIGURES_DIR = "figures"


@dataclass
class Report:
    """What :func:`render_report` wrote.

    Attributes
    ----------
    path : the report.md
    pipeline : pipeline name; title : the report's title
    scorecard : evaluated claims
    figures : PNG paths written
    problems : figures or tables that could not be drawn, with the reason
    runs, failed : number of runs and failed runs
    """

    path: Path
    pipeline: str
    title: str
    scorecard: list[ClaimResult] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    runs: int = 0
    failed: int = 0

    @property
    def tally(self) -> dict[str, int]:
        return tally(self.scorecard)


_STAT_WORDS = {"mean_std": "mean ± standard deviation", "mean": "the mean", "median": "the median",
               "min": "the minimum", "max": "the maximum", "std": "the standard deviation"}


def stat_note(stat: str) -> str:
    """The footnote saying what the cells of a comparison table with statistic ``stat`` are."""
    if stat == "mean_std":
        return ("Values are mean ± standard deviation over the runs of each column "
                "(n = successful runs); a single run shows its value.")
    return f"Values are {_STAT_WORDS[stat]} over the runs of each column (n = successful runs)."


def default_figures(results: ResultSet) -> list[FigureConfig]:
    """One ``signals`` figure of the recorded signals (at most 8) for the first run of each variant."""
    ids = results.run_ids()
    if not ids:
        return []
    return [FigureConfig(kind="signals", name="signals", title="Recorded signals (first run of each variant)",
                         signals=results.columns(ids[0])[:8], runs="first")]


def _figure_section(results: ResultSet, report: Report) -> list[str]:
    configs = results.spec.report.figures or default_figures(results)
    out_dir = results.root / FIGURES_DIR
    lines: list[str] = []
    written: set[Path] = set()
    for i, cfg in enumerate(configs, start=1):
        name = cfg.name or f"{i:02d}-{cfg.kind}"
        path = out_dir / f"{name}.png"
        title = figure_title(cfg)
        try:
            render_figure(results, cfg, path)
        except (CosimError, ValueError, KeyError, IndexError) as exc:
            msg = f"figure {i} ({cfg.kind}) could not be drawn: {exc}"
            report.problems.append(msg)
            lines += [f"### {title}", "", f"_{msg}_", ""]
            continue
        written.add(path)
        report.figures.append(path)
        lines += [f"### {title}", "", f"![{title}]({FIGURES_DIR}/{path.name})", ""]
        if cfg.caption:
            lines += [cfg.caption.strip(), ""]
    if out_dir.is_dir():  # figures of an earlier render that the spec no longer declares
        for stale in out_dir.glob("*.png"):
            if stale not in written:
                stale.unlink(missing_ok=True)
    return lines


def render_report(result_dir: str | Path) -> Report:
    """Write ``report.md``, ``figures/`` and ``scorecard.json`` into ``result_dir``.

    Reads only the result folder (Parquet tables and ``pipeline.json``), never the YAML.
    """
    results = ResultSet.load(result_dir)
    spec, rs = results.spec, results.spec.report
    title = rs.title or spec.name
    report = Report(results.root / "report.md", spec.name, title, runs=len(results.runs),
                    failed=int((results.runs["status"] != "ok").sum()))
    lines = [f"# {title}", ""]
    if spec.description.strip():
        lines += [spec.description.strip(), ""]
    if rs.intro.strip():
        lines += [rs.intro.strip(), ""]
    lines += ["## What was run", "", run_summary(results), ""]

    if rs.scorecard:
        report.scorecard = evaluate_scorecard(results)
        lines += scorecard_section(report.scorecard, report.tally)

    lines += ["## Comparison", ""]
    tables = rs.tables or default_tables(results)
    # one note under all tables when they share their statistic, else one under each
    shared = len({t.stat for t in tables}) == 1
    several = len(results.ok_runs()) > 1
    for table in tables:
        if table.title:
            lines += [f"### {table.title}", ""]
        try:
            lines += [comparison_table(results, table), ""]
        except CosimError as exc:
            report.problems.append(f"table {table.title or table.metrics}: {exc}")
            lines += [f"_table could not be built: {exc}_", ""]
            continue
        if several and not shared:
            lines += [stat_note(table.stat), ""]
    if several and shared and tables:
        lines += [stat_note(tables[0].stat), ""]

    lines += ["## Figures", "", *_figure_section(results, report)]
    if rs.notes:
        lines += ["## Notes", "", *[f"- {n.strip()}" for n in rs.notes], ""]
    lines += ["---", f"_Rendered by `cosim report` from the Parquet files in this folder._", ""]

    write_json({"pipeline": spec.name, "tally": report.tally,
                "claims": [c.to_dict() for c in report.scorecard]}, results.root / "scorecard.json")
    tmp = report.path.with_name(".report.md.tmp")
    tmp.write_text("\n".join(lines), encoding="utf-8")
    tmp.replace(report.path)
    return report


def write_report(result_dir: Path) -> Path:
    """Render the report of one pipeline result folder; return the path of ``report.md``."""
    return render_report(result_dir).path
