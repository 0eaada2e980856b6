"""Reports: Markdown + PNG figures + scorecard from a pipeline's result tables.

Public API
----------
write_report(result_dir) -> Path        report.md of one result folder
render_report(result_dir) -> Report     the same, with the scorecard and figures written
render_all(path) -> list[Report]        every result folder at or under ``path``
reproduce(...)                          run every shipped pipeline, write reports/README.md
"""

from cosim.report.document import Report, render_report, write_report
from cosim.report.reproduce import find_result_dirs, render_all, reproduce, shipped_pipelines, write_index
from cosim.report.scorecard import ClaimResult, evaluate_claim, evaluate_scorecard

__all__ = ["ClaimResult", "Report", "evaluate_claim", "evaluate_scorecard", "find_result_dirs",
           "render_all", "render_report", "reproduce", "shipped_pipelines", "write_index", "write_report"]
