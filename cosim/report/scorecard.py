"""The scorecard: each claim of the pipeline with its measured value and whether it holds.

Rules (DESIGN.md, Scorecards): only ``measured`` claims count as evidence; ``by_construction``
claims are evaluated and shown apart with their reason; unknown is not a pass (a value over
runs of which some failed is unknown, a NaN measurement fails); a claim with a robustness band
holds only over the whole band.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np

from cosim.errors import CosimError
from cosim.pipeline.report_spec import BAND_SEPARATOR, ClaimClass, ClaimConfig, ClaimTest, parse_test
from cosim.report.expressions import Evaluator, Value
from cosim.report.resultset import ResultSet

Holds = Literal["yes", "no", "unknown", "info"]


@dataclass(frozen=True)
class ClaimResult:
    """One evaluated scorecard row.

    Attributes
    ----------
    name, paper, ours, test, note : from the claim (``test`` in words; ``paper`` the paper's value only)
    claim : measured / by_construction / info
    measured : the nominal measured value formatted for the report ('' if unavailable)
    value : the raw nominal value (float, bool, list) or None
    runs : how many runs entered the value, e.g. ``20/20 runs`` ('' when it reads no runs)
    band : the interval of the value over the nominal and perturbed runs, e.g.
        ``[355, 380] over x0+, x0-`` ('' without a band)
    holds : ``yes`` / ``no`` / ``unknown`` (no verdict could be reached) / ``info``
    reason : why the row is unknown or fails on NaN, or why a by_construction claim holds
    """

    name: str
    claim: ClaimClass
    paper: str
    ours: str
    measured: str
    value: Any
    runs: str
    band: str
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


def _judge(t: ClaimTest, v: Value, paper: Any, nan_fails: bool | None = None) -> tuple[Holds, str]:
    """Verdict on one value; a non-finite value fails unless ``nan_fails`` is False."""
    if t.kind == "info":
        return "info", ""
    if t.kind == "true":
        if not isinstance(v, (bool, np.bool_)):
            return "unknown", f"test 'true' needs a boolean expression, measured {format_value(v)}"
        return ("yes" if v else "no"), ""
    measured = np.atleast_1d(np.asarray(v, dtype=np.float64))
    if not np.all(np.isfinite(measured)):
        if nan_fails is False:
            return "unknown", f"measured value is {format_value(v)}"
        return "no", f"measured value is {format_value(v)} (no value is not a pass)"
    if t.kind == "compare":
        rhs = np.atleast_1d(np.asarray(paper if t.value is None else t.value, dtype=np.float64))
        ops = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal,
               "==": np.equal, "!=": np.not_equal}
        ok = bool(np.all(ops[t.op](measured, rhs)))
        return ("yes" if ok else "no"), ""
    ref = np.atleast_1d(np.asarray(paper, dtype=np.float64))
    if ref.size != measured.size and ref.size != 1:
        return "unknown", f"measured has {measured.size} value(s), the paper {ref.size}"
    return ("yes" if _near(t, measured, measured, ref) else "no"), ""


def _near(t: ClaimTest, lo: np.ndarray, hi: np.ndarray, ref: np.ndarray) -> bool:
    """Whether the paper's value lies within the box [lo, hi] widened by the test's tolerance.

    ``within``: relative, in the 2-norm for vectors (distance from the paper's value to the box
    <= tolerance * |paper|); ``abs``: every element. With lo == hi this is the plain test.
    """
    ref = ref * np.ones_like(lo)
    gap = ref - np.clip(ref, lo, hi)
    if t.kind == "within":
        return bool(np.linalg.norm(gap) <= t.tolerance * np.linalg.norm(ref))
    return bool(np.all(np.abs(gap) <= t.tolerance))


def _band_verdict(t: ClaimTest, samples: list[Value], paper: Any, nan_fails: bool | None) -> tuple[Holds, str]:
    """A band holds only over its whole interval; a ``within``/``abs`` claim holds when the
    paper's value lies within the interval widened by the tolerance."""
    verdicts = [_judge(t, s, paper, nan_fails) for s in samples]
    unknown = next((r for h, r in verdicts if h == "unknown"), None)
    if unknown is not None:
        return "unknown", unknown
    if t.kind in ("within", "abs"):
        # one sample off the paper's value does not fail a band: the widened interval decides
        stack = np.stack([np.atleast_1d(np.asarray(s, dtype=np.float64)) for s in samples])
        if not np.all(np.isfinite(stack)):
            return "no", "a band run has no value (no value is not a pass)"
        ok = _near(t, stack.min(axis=0), stack.max(axis=0), np.atleast_1d(np.asarray(paper, dtype=np.float64)))
        return ("yes" if ok else "no"), ""
    failed = next((r or "fails in a band run" for h, r in verdicts if h == "no"), None)
    return ("no", failed) if failed is not None else ("yes", "")


def _interval(samples: list[Value], unit: str) -> str:
    if all(isinstance(s, (bool, np.bool_)) for s in samples):
        return "{" + ", ".join(sorted({format_value(s) for s in samples})) + "}"
    stack = np.stack([np.atleast_1d(np.asarray(s, dtype=np.float64)) for s in samples])
    lo, hi = stack.min(axis=0), stack.max(axis=0)
    text = ", ".join(f"{a:.4g}…{b:.4g}" if a != b else f"{a:.4g}" for a, b in zip(lo, hi))
    return (f"[{text}]" if lo.size > 1 else text) + (f" {unit}" if unit else "")


def _runs_text(entered: dict[str, tuple[int, int]]) -> str:
    if not entered:
        return ""
    return " + ".join(f"{a}/{b}" for a, b in entered.values()) + " runs"


def _measure(results: ResultSet, claim: ClaimConfig, perturbation: str | None) -> tuple[Value, str]:
    ev = Evaluator(results, claim.variant, perturbation, nan_fails=bool(claim.nan_fails))
    try:
        value = ev(claim.measured)
    finally:
        runs = _runs_text(ev.entered)
    return value, runs


def evaluate_claim(results: ResultSet, claim: ClaimConfig) -> ClaimResult:
    """Evaluate one claim; a value that cannot be measured gives an ``unknown`` row with the reason."""
    test = parse_test(claim.test, claim.tolerance)
    kind = claim.kind

    def shown(v: Any) -> str:
        return "" if v is None else format_value(np.asarray(v) if isinstance(v, list) else v, claim.unit)

    def row(measured: str, value: Any, runs: str, band: str, holds: Holds, reason: str) -> ClaimResult:
        if kind == "info":
            holds = "info"
        if kind == "by_construction":
            reason = "; ".join(x for x in (claim.reason, reason) if x)
        return ClaimResult(claim.name, kind, shown(claim.paper), shown(claim.ours), measured, value, runs,
                           band, test.describe(), holds, reason, claim.note)

    ev = Evaluator(results, claim.variant, None, nan_fails=bool(claim.nan_fails))
    try:
        value = ev(claim.measured)
    except CosimError as exc:
        return row("", None, _runs_text(ev.entered), "", "unknown", str(exc))
    except (ArithmeticError, ValueError, TypeError) as exc:
        return row("", None, _runs_text(ev.entered), "", "unknown", f"{type(exc).__name__}: {exc}")
    runs = _runs_text(ev.entered)
    holds, reason = _judge(test, value, claim.paper, claim.nan_fails)
    band = ""
    if claim.band:
        samples = [value]
        for p in claim.band:
            try:
                samples.append(_measure(results, claim, p)[0])
            except (CosimError, ArithmeticError, ValueError, TypeError) as exc:
                return row(format_value(value, claim.unit), _jsonable(value), runs, f"band {p}: {exc}",
                           "unknown", f"band {BAND_SEPARATOR}{p}: {exc}")
        band = f"{_interval(samples, claim.unit)} over nominal, {', '.join(claim.band)}"
        holds, reason = _band_verdict(test, samples, claim.paper, claim.nan_fails)
    return row(format_value(value, claim.unit), _jsonable(value), runs, band, holds, reason)


def evaluate_scorecard(results: ResultSet) -> list[ClaimResult]:
    """Every claim of ``report.scorecard``, in order."""
    return [evaluate_claim(results, c) for c in results.spec.report.scorecard]


def tally(rows: list[ClaimResult]) -> dict[str, int]:
    """Counts over the ``measured`` claims only: ``held``, ``failed``, ``unknown``, ``total``;
    ``na`` is ``unknown`` (older name), ``tested`` = held + failed; ``by_construction`` and
    ``info`` count the rows shown apart."""
    measured = [r for r in rows if r.claim == "measured"]
    held = sum(r.holds == "yes" for r in measured)
    failed = sum(r.holds == "no" for r in measured)
    unknown = len(measured) - held - failed
    return {"held": held, "failed": failed, "unknown": unknown, "na": unknown, "tested": held + failed,
            "total": len(measured), "by_construction": sum(r.claim == "by_construction" for r in rows),
            "info": sum(r.claim == "info" for r in rows)}
