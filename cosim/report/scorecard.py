"""The scorecard: each claim of the pipeline with its measured value and whether it holds."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np

from cosim.errors import CosimError
from cosim.pipeline.report_spec import ClaimConfig, ClaimTest, parse_test
from cosim.report.expressions import Evaluator, Value
from cosim.report.resultset import ResultSet

Holds = Literal["yes", "no", "n/a"]


@dataclass(frozen=True)
class ClaimResult:
    """One evaluated scorecard row.

    Attributes
    ----------
    name, paper, test, note : from the claim (``test`` in words)
    measured : the measured value formatted for the report ('' if unavailable)
    value : the raw measured value (float, bool, list) or None
    holds : ``yes`` / ``no`` / ``n/a`` (info rows, or the value could not be measured)
    reason : why the row is n/a, or ''
    """

    name: str
    paper: str
    measured: str
    value: Any
    test: str
    holds: Holds
    reason: str
    note: str

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def format_value(v: Value, unit: str = "") -> str:
    """A measured value for a table cell (4 significant digits, vectors in brackets)."""
    if isinstance(v, (bool, np.bool_)):
        text = "true" if v else "false"
    elif isinstance(v, np.ndarray) or isinstance(v, list):
        text = "[" + ", ".join(f"{float(x):.4g}" for x in np.ravel(v)) + "]"
    elif isinstance(v, (int, float, np.floating, np.integer)):
        text = f"{float(v):.4g}"
    else:
        text = str(v)
    return f"{text} {unit}".strip()


def _jsonable(v: Value) -> Any:
    if isinstance(v, np.ndarray):
        return [float(x) for x in v.ravel()]
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.floating, np.integer, int, float)):
        return float(v)
    return v


def _judge(t: ClaimTest, v: Value, paper: Any, nan_fails: bool = False) -> tuple[Holds, str]:
    if t.kind == "info":
        return "n/a", ""
    if t.kind == "true":
        if not isinstance(v, (bool, np.bool_)):
            return "n/a", f"test 'true' needs a boolean expression, measured {format_value(v)}"
        return ("yes" if v else "no"), ""
    measured = np.atleast_1d(np.asarray(v, dtype=np.float64))
    if not np.all(np.isfinite(measured)):
        if nan_fails:  # e.g. "converges within T_d" when it never converges
            return "no", f"measured value is {format_value(v)} (counted as not holding)"
        return "n/a", f"measured value is {format_value(v)}"
    if t.kind == "compare":
        rhs = np.atleast_1d(np.asarray(paper if t.value is None else t.value, dtype=np.float64))
        ops = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal,
               "==": np.equal, "!=": np.not_equal}
        ok = bool(np.all(ops[t.op](measured, rhs)))
        return ("yes" if ok else "no"), ""
    ref = np.atleast_1d(np.asarray(paper, dtype=np.float64))
    if ref.size != measured.size and ref.size != 1:
        return "n/a", f"measured has {measured.size} value(s), the paper {ref.size}"
    if t.kind == "within":  # relative, in the 2-norm for vectors
        ok = np.linalg.norm(measured - ref) <= t.tolerance * np.linalg.norm(ref * np.ones_like(measured))
    else:  # abs: every element
        ok = bool(np.all(np.abs(measured - ref) <= t.tolerance))
    return ("yes" if ok else "no"), ""


def evaluate_claim(results: ResultSet, claim: ClaimConfig) -> ClaimResult:
    """Evaluate one claim; a value that cannot be measured gives an ``n/a`` row with the reason."""
    test = parse_test(claim.test, claim.tolerance)
    paper = "" if claim.paper is None else format_value(
        np.asarray(claim.paper) if isinstance(claim.paper, list) else claim.paper, claim.unit)
    try:
        value = Evaluator(results, claim.variant)(claim.measured)
    except CosimError as exc:
        return ClaimResult(claim.name, paper, "", None, test.describe(), "n/a", str(exc), claim.note)
    except (ArithmeticError, ValueError, TypeError) as exc:
        return ClaimResult(claim.name, paper, "", None, test.describe(), "n/a",
                           f"{type(exc).__name__}: {exc}", claim.note)
    holds, reason = _judge(test, value, claim.paper, claim.nan_fails)
    return ClaimResult(claim.name, paper, format_value(value, claim.unit), _jsonable(value),
                       test.describe(), holds, reason, claim.note)


def evaluate_scorecard(results: ResultSet) -> list[ClaimResult]:
    """Every claim of ``report.scorecard``, in order."""
    return [evaluate_claim(results, c) for c in results.spec.report.scorecard]


def tally(rows: list[ClaimResult]) -> dict[str, int]:
    """Counts: ``held``, ``failed``, ``na`` and ``tested`` (rows with a verdict) and ``total``."""
    held = sum(r.holds == "yes" for r in rows)
    failed = sum(r.holds == "no" for r in rows)
    return {"held": held, "failed": failed, "na": len(rows) - held - failed,
            "tested": held + failed, "total": len(rows)}
