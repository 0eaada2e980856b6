"""Markdown tables of a report: what was run, the metric comparison, the scorecard."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd

from cosim.errors import ConfigError
from cosim.metrics import METRIC_KINDS, aggregate, format_mean_std
from cosim.pipeline.report_spec import BAND_SEPARATOR, TableConfig
from cosim.report.resultset import ResultSet
from cosim.report.scorecard import ClaimResult


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[object]],
                   align: Sequence[str] | None = None) -> str:
    """A GitHub-flavoured Markdown table; ``|`` in cells is escaped."""
    def cell(x: object) -> str:
        return str(x).replace("|", "\\|").replace("\n", " ")

    align = align or ["l"] + ["r"] * (len(header) - 1)
    marks = {"l": ":--", "r": "--:", "c": ":-:"}
    lines = ["| " + " | ".join(cell(h) for h in header) + " |",
             "|" + "|".join(marks[a] for a in align) + "|"]
    lines += ["| " + " | ".join(cell(x) for x in row) + " |" for row in rows]
    return "\n".join(lines)


def metric_unit(results: ResultSet, metric: str) -> str:
    """Unit of a metric: its kind's unit with ``[x]`` replaced by the signal's unit."""
    cfg = next((m for m in results.spec.metrics if m.name == metric), None)
    if cfg is None or cfg.kind not in METRIC_KINDS:
        return ""
    unit = METRIC_KINDS[cfg.kind].unit
    if "[x]" in unit:
        sig = results.unit(cfg.signal) if isinstance(cfg.signal, str) else ""
        if not sig:
            return ""
        unit = unit.replace("[x]", sig if sig.isalnum() else f"({sig})")
    return "" if unit == "1" else unit


def cell(stat: str, row: pd.Series) -> str:
    """One table cell: mean ± std over the group's runs, a plain value for a single run."""
    n = int(row["count"])
    if n == 0:
        return "nan"
    if stat == "mean_std":
        text = format_mean_std(float(row["mean"]), float(row["std"]), n)
    else:
        text = f"{float(row[stat]):.4g}"
    if int(row["n_nan"]):
        text += f" ({int(row['n_nan'])} nan)"
    return text


@dataclass(frozen=True)
class Comparison:
    """The numbers of one comparison table, before they are formatted.

    Attributes
    ----------
    metrics : metric names, the rows (``unknown`` ones were not computed)
    by : group keys; groups : one tuple of key values per column, in pipeline order
    counts : successful runs in each group
    stats : :func:`cosim.metrics.aggregate` of the metrics over ``by``
    """

    metrics: list[str]
    unknown: frozenset[str]
    by: list[str]
    groups: list[tuple]
    counts: list[int]
    stats: pd.DataFrame

    def row(self, metric: str, group: tuple) -> pd.Series | None:
        """The statistics of ``metric`` in ``group`` (None when the group has no value).

        The first row of ``stats`` whose metric and keys equal (``==``) ``metric`` and
        ``group``: a key that equals nothing (NaN) matches no row.
        """
        key = (metric, *group)
        try:
            i = self._positions.get(key) if all(_equals_itself(x) for x in key) else None
        except TypeError:  # an unhashable key value: compare row by row
            return self._row_by_row(metric, group)
        return None if i is None else self.stats.iloc[i]

    @cached_property
    def _positions(self) -> dict[tuple, int]:
        """(metric, *key values) -> position of the first row of ``stats`` with them."""
        columns = [self.stats["metric"].astype(object).tolist(),
                   *[self.stats[k].astype(object).tolist() for k in self.by]]
        out: dict[tuple, int] = {}
        for i, key in enumerate(zip(*columns)):
            if all(_equals_itself(x) for x in key):
                out.setdefault(key, i)
        return out

    def _row_by_row(self, metric: str, group: tuple) -> pd.Series | None:
        sel = self.stats[self.stats["metric"] == metric]
        for k, v in zip(self.by, group):
            sel = sel[sel[k].astype(object) == v]
        return sel.iloc[0] if len(sel) else None

    def label(self, group: tuple) -> str:
        return ", ".join(f"{v}" if k == "variant" else f"{k}={v}" for k, v in zip(self.by, group))


def _equals_itself(x: object) -> bool:
    """False for a value ``==`` matches with nothing (NaN), True for the others."""
    try:
        return bool(x == x)
    except (TypeError, ValueError):
        return False


def compare(results: ResultSet, table: TableConfig) -> Comparison | None:
    """Aggregate the metrics of ``table`` per group; None when no metric was computed."""
    metrics = results.metrics
    if metrics.empty:
        return None
    names = table.metrics or list(dict.fromkeys(metrics["metric"]))
    computed = set(metrics["metric"])
    unknown = frozenset(n for n in names if n not in computed)
    by = list(table.by)
    unknown_keys = [b for b in by if b not in results.points.columns]
    if unknown_keys:
        raise ConfigError(f"table by {', '.join(unknown_keys)}: not a group key; keys: "
                          f"{', '.join(c for c in results.points.columns if c != 'run_id')}")
    runs = results.points[["run_id", *[b for b in by if b != "variant"]]]
    frame = metrics.drop(columns=[c for c in by if c in metrics.columns and c != "variant"])
    stats = aggregate(frame, runs, by=by)
    groups = list(dict.fromkeys(tuple(r) for r in stats[by].itertuples(index=False)))
    if "variant" in by:  # band runs <variant>~<perturbation> are read by their claims only
        pos = by.index("variant")
        groups = [g for g in groups if BAND_SEPARATOR not in str(g[pos])]
    if "variant" in by:  # pipeline order
        pos = by.index("variant")
        order = {v: i for i, v in enumerate(results.variants)}
        groups.sort(key=lambda g: order.get(g[pos], len(order)))
    ok = set(results.run_ids())
    counts = [len(set(_ids(results, by, g)) & ok) for g in groups]
    return Comparison(names, unknown, by, groups, counts, stats)


def comparison_table(results: ResultSet, table: TableConfig) -> str:
    """Rows = metrics, columns = groups (variants, or variant × sweep point), as Markdown."""
    cmp = compare(results, table)
    if cmp is None:
        return "_No metrics were computed._"
    header = ["metric", "unit", *[f"{cmp.label(g)} (n={n})" for g, n in zip(cmp.groups, cmp.counts)]]
    rows = []
    for name in cmp.metrics:
        if name in cmp.unknown:
            rows.append([name, "", *["not computed"] * len(cmp.groups)])
            continue
        row: list[object] = [name, metric_unit(results, name)]
        for g in cmp.groups:
            stats = cmp.row(name, g)
            row.append(cell(table.stat, stats) if stats is not None else "–")
        rows.append(row)
    return markdown_table(header, rows, ["l", "l"] + ["r"] * len(cmp.groups))


def comparison_frame(results: ResultSet, table: TableConfig) -> pd.DataFrame:
    """The comparison table as numbers: index = metric, one column per group.

    A column is named by the variant (``by=["variant"]``) or, for several keys, a
    tuple of the key values (a column MultiIndex named ``by``). ``table.stat`` picks
    the statistic (``mean_std`` gives the mean); NaN where a group has no value or a
    metric was not computed. Empty (no rows) when no metric was computed.
    """
    stat = "mean" if table.stat == "mean_std" else table.stat
    cmp = compare(results, table)
    if cmp is None:
        return pd.DataFrame(index=pd.Index([], name="metric"))
    data = {}
    for g in cmp.groups:
        col = []
        for name in cmp.metrics:
            stats = None if name in cmp.unknown else cmp.row(name, g)
            col.append(float(stats[stat]) if stats is not None and int(stats["count"]) else float("nan"))
        data[g[0] if len(cmp.by) == 1 else (g if cmp.by else "all")] = col
    frame = pd.DataFrame(data, index=pd.Index(cmp.metrics, name="metric"))
    if len(cmp.by) > 1:
        frame.columns = pd.MultiIndex.from_tuples(list(data), names=cmp.by)
    else:
        frame.columns.name = cmp.by[0] if cmp.by else None
    return frame


def _ids(results: ResultSet, by: list[str], group: tuple) -> list[str]:
    p = results.points
    mask = np.ones(len(p), dtype=bool)
    for k, v in zip(by, group):
        mask &= (p[k].astype(object) == v).to_numpy()
    return list(p.loc[mask, "run_id"])


def default_tables(results: ResultSet) -> list[TableConfig]:
    """One table per variant; with a sweep of at most 12 points also one per point."""
    tables = [TableConfig(title="Metrics per variant")]
    keys = results.sweep_keys
    if keys and len(results.points[keys].drop_duplicates()) <= 12:
        tables.append(TableConfig(title="Metrics per variant and sweep point", by=["variant", *keys]))
    return tables


def run_summary(results: ResultSet) -> str:
    """The 'what was run' list: pipeline, variants, sweep, seeds, runs, versions, hashes, time."""
    spec, runs = results.spec, results.runs
    lines = [f"- **Pipeline:** `{spec.name}`" + (f" (from `{_shown_path(results.source)}`)" if results.source else "")]
    if spec.variants:
        names = results.variants + [v for v in spec.variants if v not in results.variants]
        bands = [n for n in names if BAND_SEPARATOR in n]
        names = [n for n in names if BAND_SEPARATOR not in n]
        lines.append("- **Variants:** " + "; ".join(
            f"`{name}`" + (f": {spec.variants[name].description.strip()}"
                           if name in spec.variants and spec.variants[name].description else "")
            for name in names))
        if bands:
            lines.append(f"- **Robustness-band runs** (variant{BAND_SEPARATOR}perturbation, read only by "
                         f"the claims that declare them): " + ", ".join(f"`{b}`" for b in bands))
    else:
        lines.append("- **Variants:** `base` only")
    if spec.sweep is not None:
        parts = [f"grid {k} ∈ {v}" for k, v in spec.sweep.grid.items()]
        parts += [f"zip {k} ∈ {v}" for k, v in spec.sweep.zip.items()]
        if spec.sweep.random is not None:
            rnd = spec.sweep.random
            parts.append(f"random {rnd.samples} samples (seed {rnd.seed}) of {', '.join(rnd.parameters)}")
        lines.append("- **Sweep:** " + "; ".join(parts))
    if spec.seeds is not None:
        seeds = list(range(spec.seeds)) if isinstance(spec.seeds, int) else spec.seeds
        shown = ", ".join(map(str, seeds[:8])) + (", …" if len(seeds) > 8 else "")
        lines.append(f"- **Seeds:** {len(seeds)} ({shown})")
    status = runs["status"].value_counts().to_dict()
    lines.append(f"- **Runs:** {len(runs)} — {status.get('ok', 0)} ok, {status.get('failed', 0)} failed")
    for _, f in runs[runs["status"] != "ok"].head(10).iterrows():
        lines.append(f"  - failed `{f['run_id']}` ({f['variant']}, seed {f['seed']}): {f['error']}")
    versions = sorted(set(runs["cosim_version"].dropna().astype(str)))
    lines.append(f"- **cosim version:** {', '.join(versions) or 'unknown'}")
    hashes: dict[str, set[str]] = {}
    for h in runs["fmu_hashes"].dropna():
        for comp, digest in (json.loads(h) if isinstance(h, str) else h).items():
            hashes.setdefault(comp, set()).add(digest)
    if hashes:
        lines.append("- **FMU hashes:** " + ", ".join(
            f"{c} `{' / '.join(sorted(d))}`" for c, d in sorted(hashes.items())))
    wall = runs["wall_s"].astype(float)
    if len(wall):
        lines.append(f"- **Wall time:** {wall.sum():.3g} s over all runs (max {wall.max():.3g} s per run); "
                     f"{runs['started'].min()} → {runs['finished'].max()}")
    exp = spec.experiment
    if exp is not None:
        lines.append(f"- **Experiment:** t = {exp.start:g} … {exp.stop:g} s, step H = {exp.step:g} s, "
                     f"integrator {exp.integrator}")
    return "\n".join(lines)


_HOLDS = {"yes": "✅ yes", "no": "❌ no", "unknown": "❔ unknown", "info": "–"}


def scorecard_table(rows: list[ClaimResult]) -> str:
    """The measured claims: paper's value, ours, measured (with runs and band), test, verdict."""
    with_band = any(r.band for r in rows)
    header = ["claim", "paper", "ours", "measured", "runs", *(["band"] if with_band else []),
              "test", "holds", "note"]
    body = []
    for r in rows:
        note = "; ".join(x for x in (r.reason, r.note) if x)
        body.append([r.name, r.paper or "–", r.ours or "–", r.measured or "–", r.runs or "–",
                     *([r.band or "–"] if with_band else []), r.test, _HOLDS[r.holds], note])
    return markdown_table(header, body, ["l", "r", "r", "r", "r", *(["r"] if with_band else []), "l", "l", "l"])


def construction_table(rows: list[ClaimResult]) -> str:
    """Claims that hold whatever the controller does: shown with the reason, never counted."""
    body = [[r.name, r.paper or "–", r.measured or "–", r.test, _HOLDS[r.holds], r.reason,
             r.note or "–"] for r in rows]
    return markdown_table(["claim", "paper", "measured", "test", "holds", "why by construction", "note"],
                          body, ["l", "r", "r", "l", "l", "l", "l"])


def info_table(rows: list[ClaimResult]) -> str:
    """Rows shown for information (baselines, values without a test)."""
    body = [[r.name, r.paper or "–", r.ours or "–", r.measured or r.reason or "–", r.runs or "–",
             r.note or "–"] for r in rows]
    return markdown_table(["quantity", "paper", "ours", "measured", "runs", "note"], body,
                          ["l", "r", "r", "r", "r", "l"])


def scorecard_section(rows: list[ClaimResult], t: dict[str, int]) -> list[str]:
    """The Markdown lines of the ``## Scorecard`` section: the count over measured claims, then
    the measured, by-construction and info tables."""
    lines = ["## Scorecard", "",
             f"**{t['held']} of {t['total']} measured claims hold** ({t['failed']} do not, "
             f"{t['unknown']} unknown). Claims that hold by construction ({t['by_construction']}) and "
             f"rows for information ({t['info']}) are shown apart and not counted.", ""]
    measured = [r for r in rows if r.claim == "measured"]
    if measured:
        lines += [scorecard_table(measured), ""]
    built = [r for r in rows if r.claim == "by_construction"]
    if built:
        lines += ["### Claims that hold by construction (not evidence)", "", construction_table(built), ""]
    info = [r for r in rows if r.claim == "info"]
    if info:
        lines += ["### For information", "", info_table(info), ""]
    return lines


def _shown_path(source: str) -> str:
    """The pipeline file relative to the working folder when it lies below it (no machine paths)."""
    from pathlib import Path

    try:
        return str(Path(source).relative_to(Path.cwd()))
    except ValueError:
        return source
