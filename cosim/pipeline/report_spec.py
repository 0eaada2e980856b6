"""The ``report:`` section of a pipeline: figures, tables and the scorecard."""

from __future__ import annotations

from typing import Any, Union

from pydantic import Field

from cosim.pipeline.strict import Strict


class ClaimConfig(Strict):
    """A scorecard row: a claim of the paper, its value, what we measure and the test."""

    name: str
    paper: Union[str, float, None] = None
    measured: str = Field(description="expression over aggregated metrics, e.g. mean(trigger_count)")
    variant: str | None = None
    test: str | None = Field(None, description="e.g. '< 0.05', 'within 10%', 'true' (qualitative)")
    tolerance: float | None = None
    note: str = ""


class FigureConfig(Strict):
    kind: str
    signals: list[str] = Field(default_factory=list)
    reference: str | None = None
    title: str = ""
    options: dict[str, Any] = Field(default_factory=dict)


class ReportSpec(Strict):
    title: str | None = None
    intro: str = ""
    figures: list[FigureConfig] = Field(default_factory=list)
    tables: list[list[str]] = Field(default_factory=list, description="metric names per table")
    scorecard: list[ClaimConfig] = Field(default_factory=list)
    notes: list[str] = Field(default_factory=list)


