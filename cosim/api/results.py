"""``Results``: one pipeline's result folder for a notebook: tables, signals, scorecard, figures."""

from __future__ import annotations

import html
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from cosim.api.validation import validated
from cosim.errors import ConfigError
from cosim.pipeline.report_spec import FigureConfig, TableConfig
from cosim.report.figures import draw_figure
from cosim.report.resultset import ResultSet
from cosim.report.scorecard import ClaimResult, evaluate_scorecard
from cosim.report.tables import comparison_frame, comparison_table, run_summary
from cosim.results import ResultFolder, SignalsMissing

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from cosim.pipeline import PipelineRun

SCORECARD_COLUMNS = list(ClaimResult.__dataclass_fields__)
_STATS = ("mean", "median", "min", "max", "std", "mean_std")


class Results:
    """The results of one pipeline, read from its result folder.

    Made by :func:`cosim.run` and :func:`cosim.load`; every table is read once and cached.

    Attributes
    ----------
    root : Path
        The result folder (``runs.parquet``, ``signals/``, ...).
    pipeline : str
        The pipeline's name.
    summary : PipelineRun or None
        What :func:`cosim.run` did (runs ran, skipped, failed, wall time); None after
        :func:`cosim.load`.
    """

    def __init__(self, folder: ResultFolder, summary: "PipelineRun | None" = None) -> None:
        self._set = ResultSet.load(folder)
        self.summary = summary

    @property
    def root(self) -> Path:
        return self._set.root

    @property
    def pipeline(self) -> str:
        return self._set.spec.name

    @property
    def spec(self) -> Any:
        """The validated pipeline (:class:`cosim.pipeline.model.PipelineSpec`) the results came from."""
        return self._set.spec

    def __repr__(self) -> str:
        return f"<Results {self.pipeline}: {self._counts()} in {self.root}>"

    # ------------------------------------------------------------ tables
    @property
    def runs(self) -> pd.DataFrame:
        """One row per run: run_id, variant, seed, params (JSON), status, error, wall_s, ..."""
        return self._set.runs

    @property
    def metrics(self) -> pd.DataFrame:
        """Every metric of every run, long: run_id, variant, metric, value."""
        return self._set.metrics

    @property
    def events(self) -> pd.DataFrame:
        """Every recorded event: run_id, time [s], component, kind, value, localized."""
        return self._set.events

    def table(self, metric: str | list[str] | None = None, by: str | list[str] = "variant",
              stat: str = "mean") -> pd.DataFrame:
        """The report's comparison table as numbers: one row per metric, one column per group.

        Parameters
        ----------
        metric : str or list of str, optional
            Metric name(s), in this order; None: every metric, in the pipeline's order.
        by : str or list of str
            Group keys: ``variant``, ``seed`` or sweep parameters (dotted paths). One key
            names the columns by its values; several give a column MultiIndex.
        stat : str
            ``mean`` (``mean_std`` is the same here), ``median``, ``min``, ``max`` or ``std``
            (ddof=1) over the successful runs of each group; NaN values are left out.

        Returns
        -------
        DataFrame
            Index ``metric``; NaN where a group has no value.
        """
        if stat not in _STATS:
            raise ConfigError(f"table: unknown stat '{stat}'; choose from {', '.join(_STATS)}", key="stat")
        metrics = [metric] if isinstance(metric, str) else list(metric or [])
        keys = [by] if isinstance(by, str) else list(by)
        return comparison_frame(self._set, TableConfig(metrics=metrics, by=keys, stat=stat))

    # ------------------------------------------------------------ signals
    def signals(self, run_id: str | None = None, variant: str | None = None,
                seed: int | None = None) -> pd.DataFrame | dict[str, pd.DataFrame]:
        """Recorded signals, indexed by time [s], one column per signal ``comp.port[i]``.

        Parameters
        ----------
        run_id : str, optional
            One run; ``variant`` and ``seed`` must then be left out.
        variant, seed : optional
            Select the runs of a variant and/or a seed (runs without signals, i.e. failed
            ones, are left out).

        Returns
        -------
        DataFrame or dict
            The DataFrame of the one run that ``run_id`` names or that the selection
            matches; a dict run_id -> DataFrame (in run order) when it matches several.

        Raises
        ------
        SignalsMissing (a ConfigError)
            Unknown run, or no run matches the selection.
        """
        if run_id is not None:
            if variant is not None or seed is not None:
                raise ConfigError("signals: give run_id, or variant/seed, not both", key="run_id")
            return self._frame(run_id)
        runs = self.runs
        chosen = runs[[self._set.folder.has_signals(r) for r in runs["run_id"]]] if len(runs) else runs
        if variant is not None:
            if variant not in set(runs["variant"]):
                raise SignalsMissing(f"signals: unknown variant '{variant}'; variants: "
                                     f"{', '.join(self._set.variants)}", key="variant")
            chosen = chosen[chosen["variant"] == variant]
        if seed is not None:
            chosen = chosen[chosen["seed"].astype("Int64") == seed]
        ids = list(chosen["run_id"])
        if not ids:
            what = ", ".join(f"{k}={v}" for k, v in (("variant", variant), ("seed", seed)) if v is not None)
            raise SignalsMissing(f"signals: no run with signals matches {what or 'the results'}")
        if len(ids) == 1:
            return self._frame(ids[0])
        return {rid: self._frame(rid) for rid in ids}

    def _frame(self, run_id: str) -> pd.DataFrame:
        df = self._set.folder.signals(run_id)
        return df.drop(columns=[c for c in ("run_id",) if c in df.columns]).set_index("time")

    # ------------------------------------------------------------ report pieces
    def scorecard(self) -> pd.DataFrame:
        """The pipeline's claims evaluated on these results, one row per claim.

        Columns: name, claim (``measured``/``by_construction``/``info``), paper, ours,
        measured, value, runs (how many entered the value), band (interval over the
        robustness band), test, holds (``yes``/``no``/``unknown``/``info``), reason, note.
        Empty when the pipeline declares no scorecard.
        """
        rows = [c.to_dict() for c in evaluate_scorecard(self._set)]
        return pd.DataFrame(rows, columns=SCORECARD_COLUMNS)

    def figure(self, kind: str, **options: Any) -> "Figure":
        """A matplotlib Figure of one of the report's figure kinds.

        Parameters
        ----------
        kind : str
            ``response``, ``error``, ``input``, ``signals``, ``ensemble``, ``norm``,
            ``inter_event``, ``transmissions``, ``histogram`` or ``xy``.
        **options
            The keys of a ``report.figures`` entry (``signals``, ``reference``,
            ``variants``, ``runs``, ``t_from``, ``metric``, ...).

        Raises
        ------
        ConfigError
            Unknown kind or option, or nothing to draw.
        """
        cfg = validated(FigureConfig, {"kind": kind, **options}, "figure")
        return draw_figure(self._set, cfg)

    # ------------------------------------------------------------ display
    def _counts(self) -> str:
        status = self.runs["status"].value_counts().to_dict() if len(self.runs) else {}
        return f"{len(self.runs)} run(s), {status.get('ok', 0)} ok, {len(self.runs) - status.get('ok', 0)} failed"

    def _repr_markdown_(self) -> str:
        return "\n".join([f"### Results: `{self.pipeline}`", "", run_summary(self._set), "",
                          comparison_table(self._set, TableConfig()), ""])

    def _repr_html_(self) -> str:
        variants = ", ".join(html.escape(v) for v in self._set.variants) or "none"
        parts = [f"<h4>Results: <code>{html.escape(self.pipeline)}</code></h4>",
                 f"<p>{html.escape(self._counts())}; variants: {variants}; "
                 f"folder <code>{html.escape(str(self.root))}</code></p>"]
        table = self.table(stat="mean")
        if len(table):
            parts += ["<p>Metrics, mean over the successful runs of each variant:</p>", table.to_html()]
        return "\n".join(parts)
