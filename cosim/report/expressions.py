"""Evaluate a claim's ``measured`` expression against a result set.

The syntax (checked by :func:`cosim.pipeline.report_spec.parse_measured`) is a
whitelist of :mod:`ast` nodes; evaluation walks that tree and never calls ``eval``.
Values are floats, booleans or 1-D arrays (``final(ctrl.W)``).
"""

from __future__ import annotations

import ast
import operator
from typing import Any, Callable

import numpy as np
import pandas as pd

from cosim.errors import CosimError
from cosim.pipeline.report_spec import BAND_SEPARATOR, METRIC_AGGREGATES, parse_measured, reference_text
from cosim.report.resultset import ResultSet

Value = Any  # float | bool | np.ndarray


class Unavailable(CosimError):
    """The expression cannot be evaluated on these results (missing metric, no runs, ...)."""


class Unknown(Unavailable):
    """A value over runs of which some failed or have no value: not computed over the survivors."""


_BIN: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}
_CMP: dict[type, Callable[[Any, Any], Any]] = {
    ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
    ast.Eq: operator.eq, ast.NotEq: operator.ne}


def _stat(fn: str, values: np.ndarray) -> float:
    """A statistic over runs; ``values`` holds one finite value per run (the caller checks)."""
    if fn == "std":
        return float(np.std(values, ddof=1)) if values.size > 1 else float("nan")
    if fn.startswith("q"):
        return float(np.quantile(values, int(fn[1:]) / 100.0))
    return float(getattr(np, fn)(values))


def _truth(v: Value) -> bool:
    if isinstance(v, np.ndarray):
        return bool(np.all(v))
    return bool(v)


class Evaluator:
    """Evaluates measured expressions; ``variant`` is the default of ``variant=``.

    Parameters
    ----------
    results : the result set
    variant : default variant of the functions (None: every nominal variant)
    perturbation : read the band runs ``<variant>~<perturbation>`` instead of the nominal ones
    nan_fails : an aggregate over several runs of which some have no value (NaN) is NaN (so the
        claim fails) when True; otherwise it is :class:`Unknown`

    After a call, ``entered`` maps each variant read to (runs that entered, runs of the variant).
    """

    def __init__(self, results: ResultSet, variant: str | None = None, perturbation: str | None = None,
                 nan_fails: bool = False) -> None:
        self.r = results
        self.variant = variant
        self.perturbation = perturbation
        self.nan_fails = nan_fails
        self.entered: dict[str, tuple[int, int]] = {}

    def __call__(self, text: str) -> Value:
        return self._eval(parse_measured(text).body)

    # ------------------------------------------------------------ tree walk
    def _eval(self, node: ast.AST) -> Value:
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name):  # true / false
            return node.id == "true"
        if isinstance(node, ast.UnaryOp):
            v = self._eval(node.operand)
            if isinstance(node.op, ast.Not):
                return not _truth(v)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp):
            left, right = self._eval(node.left), self._eval(node.right)
            with np.errstate(divide="ignore", invalid="ignore"):
                if isinstance(node.op, ast.Div) and np.isscalar(right) and right == 0:
                    return float("nan") if left == 0 else float(np.sign(left)) * float("inf")
                return _BIN[type(node.op)](left, right)
        if isinstance(node, ast.BoolOp):
            values = [_truth(self._eval(v)) for v in node.values]
            return all(values) if isinstance(node.op, ast.And) else any(values)
        if isinstance(node, ast.Compare):
            left = self._eval(node.left)
            for op, comp in zip(node.ops, node.comparators):
                right = self._eval(comp)
                if not _truth(_CMP[type(op)](left, right)):
                    return False
                left = right
            return True
        if isinstance(node, ast.Call):
            return self._call(node)
        raise Unavailable(f"cannot evaluate {type(node).__name__}")  # parse_measured rejects these

    def _kwargs(self, node: ast.Call) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for kw in node.keywords:
            v = kw.value
            if isinstance(v, ast.UnaryOp):
                out[kw.arg] = -v.operand.value  # type: ignore[attr-defined]
            elif isinstance(v, ast.Constant) and not isinstance(v.value, str):
                out[kw.arg] = v.value
            else:
                out[kw.arg] = reference_text(v)
        return out

    def _call(self, node: ast.Call) -> Value:
        fn = node.func.id  # type: ignore[attr-defined]
        if fn == "abs":
            return abs(self._eval(node.args[0]))
        if fn == "norm":
            return float(np.linalg.norm(np.atleast_1d(self._eval(node.args[0]))))
        what = reference_text(node.args[0]) or ""
        kw = self._kwargs(node)
        variant = kw.pop("variant", None) or self.variant
        if fn in METRIC_AGGREGATES:
            return self._metric(fn, what, variant)
        if fn == "count":
            return self._count(what, variant, kw)
        if fn == "least_passing":
            return self._least_passing(what, variant, kw)
        if fn == "min_gap":
            return self._min_gap(variant, kw.get("component"), kw.get("kind"))
        return self._signal(fn, what, variant, kw)

    # ------------------------------------------------------------ functions
    def _runs(self, variant: str | None) -> tuple[str, pd.DataFrame]:
        """(label, every run of the selection, failed ones included) of a variant or of all."""
        runs = self.r.runs
        names = runs["variant"].astype(str)
        if variant is None:
            if self.perturbation is None:  # band runs never enter a nominal value
                sel = runs[~names.str.contains(BAND_SEPARATOR, regex=False)]
            else:
                sel = runs[names.str.endswith(BAND_SEPARATOR + self.perturbation)]
            label = "all" if self.perturbation is None else f"*{BAND_SEPARATOR}{self.perturbation}"
        else:
            label = variant if self.perturbation is None else f"{variant}{BAND_SEPARATOR}{self.perturbation}"
            sel = runs[names == label]
            if sel.empty:
                known = [v for v in self.r.variants if BAND_SEPARATOR not in v or self.perturbation]
                raise Unavailable(f"variant '{label}' has no runs; variants: {', '.join(known)}")
        if sel.empty:
            raise Unavailable(f"no runs{'' if self.perturbation is None else f' of band {self.perturbation!r}'}")
        return label, sel

    def _ok_ids(self, variant: str | None) -> list[str]:
        """Ids of the selected runs; Unknown when some of them failed."""
        label, runs = self._runs(variant)
        failed = int((runs["status"] != "ok").sum())
        self.entered[label] = (len(runs) - failed, len(runs))
        if failed:
            raise Unknown(f"{failed} of {len(runs)} runs of {label} failed")
        return list(runs["run_id"])

    def _metric(self, fn: str, metric: str, variant: str | None) -> float:
        if metric not in self.r.metric_names:
            known = sorted(self.r.metric_names)
            raise Unavailable(f"metric '{metric}' not in the results; metrics: {', '.join(known) or 'none'}")
        label, runs = self._runs(variant)
        per_run = self.r.metric_per_run(metric)
        values = per_run.reindex(runs["run_id"]).to_numpy(np.float64)
        finite = np.isfinite(values)
        self.entered[label] = (int(finite.sum()), len(values))
        failed = int((runs["status"] != "ok").sum())
        if failed:
            raise Unknown(f"{failed} of {len(values)} runs of {label} failed; {metric} is not taken "
                          "over the survivors")
        if finite.all():
            return _stat(fn, values)
        if values.size == 1 or self.nan_fails:
            return float("nan")  # a measurement without a value (never settled, ...)
        raise Unknown(f"{metric} has no value in {int((~finite).sum())} of {values.size} runs of {label}")

    def _count(self, what: str, variant: str | None, kw: dict[str, Any]) -> float:
        if what == "runs":
            label, runs = self._runs(variant)
            self.entered[label] = (len(runs), len(runs))
            status = kw.get("status")
            return float(len(runs if status is None else runs[runs["status"] == status]))
        if what != "events":
            raise Unavailable(f"count() counts 'events' or 'runs', not '{what}'")
        counts = []
        for rid in self._ok_ids(variant):
            t = self.r.event_times(rid, kw.get("component"), kw.get("kind"))
            if kw.get("t_from") is not None:
                t = t[t >= kw["t_from"]]
            if kw.get("t_to") is not None:
                t = t[t <= kw["t_to"]]
            counts.append(t.size)
        return float(np.mean(counts))

    def _least_passing(self, metric: str, variant: str | None, kw: dict[str, Any]) -> float:
        """Smallest swept ``key`` value from which on the worst run's ``metric`` is <= ``at_most``.

        "From which on": that point and every larger swept value pass, so a claim reads
        "holds for key >= value". NaN when the largest swept value fails too; Unknown when a
        run of the variant failed or has no value (a sweep point is never judged on survivors).
        """
        key, limit = kw.get("key"), kw.get("at_most")
        if key is None or limit is None:
            raise Unavailable("least_passing() needs key= and at_most=")
        points = self.r.points
        if key not in points.columns:
            raise Unavailable(f"'{key}' is not a sweep key; keys: {', '.join(self.r.sweep_keys) or 'none'}")
        if metric not in self.r.metric_names:
            raise Unavailable(f"metric '{metric}' not in the results")
        label, runs = self._runs(variant)
        per_run = self.r.metric_per_run(metric)
        values = per_run.reindex(runs["run_id"]).to_numpy(np.float64)
        finite = np.isfinite(values) & (runs["status"].to_numpy() == "ok")
        self.entered[label] = (int(finite.sum()), len(values))
        if not finite.all():
            raise Unknown(f"{int((~finite).sum())} of {len(values)} runs of {label} failed or have no "
                          f"{metric}; the sweep is not judged on the survivors")
        at = points.set_index("run_id")[key].reindex(runs["run_id"]).astype(np.float64).to_numpy()
        swept = np.unique(at)
        worst = np.array([values[at == x].max() for x in swept])
        passing = worst <= float(limit)
        if not passing[-1]:
            return float("nan")
        first_fail = np.flatnonzero(~passing)
        return float(swept[0] if first_fail.size == 0 else swept[first_fail[-1] + 1])

    def _min_gap(self, variant: str | None, component: str | None, kind: str | None) -> float:
        gaps = [np.diff(t) for rid in self._ok_ids(variant)
                if (t := self.r.event_times(rid, component, kind)).size > 1]
        if not gaps:
            raise Unavailable("fewer than two events in every run")
        return float(np.min(np.concatenate(gaps)))

    def _signal(self, fn: str, signal: str, variant: str | None, kw: dict[str, Any]) -> Value:
        ids = self._ok_ids(variant)
        try:
            cols = self.r.expand([signal], ids[0])
        except CosimError as exc:
            raise Unavailable(str(exc)) from None
        t, v = self.r.stacked(ids, cols)  # (runs, n, m)
        if fn == "peak":
            mask = np.ones_like(t, dtype=bool)
            if kw.get("t_from") is not None:
                mask &= t >= kw["t_from"]
            if kw.get("t_to") is not None:
                mask &= t <= kw["t_to"]
            if not mask.any():
                raise Unavailable(f"no samples of {signal} in the window")
            return float(np.max(np.abs(v[:, mask, :])))  # a NaN sample makes the peak NaN
        if fn == "final":
            per_run = v[:, -1, :]
        elif fn == "initial":
            per_run = v[:, 0, :]
        else:  # at
            if kw.get("t") is None:
                raise Unavailable("at() needs t=")
            per_run = np.stack([[np.interp(kw["t"], t, run[:, j]) for j in range(run.shape[1])] for run in v])
        mean = np.mean(per_run, axis=0)
        return float(mean[0]) if mean.size == 1 else mean
