"""The ``report:`` section of a pipeline: figures, tables and the scorecard.

The syntax of a claim's ``measured`` expression and ``test`` is checked here, when
the pipeline is validated (``cosim check``); :mod:`cosim.report.expressions`
evaluates them against the result tables.

Measured expressions are a small language parsed with :mod:`ast`, never ``eval``:
numbers, ``true``/``false``, ``+ - * /``, unary ``-``, comparisons, ``and``/``or``/``not``,
and calls of the functions in :data:`MEASURE_FUNCTIONS`. The first argument of a
function names a metric, a signal (``ctrl.W[0]``, ``"plant.x[0]"``) or ``events``/``runs``;
keyword values may be bare words (``variant=beets``) or strings.
"""

from __future__ import annotations

import ast
import copy
import re
from dataclasses import dataclass
from typing import Any, Literal, Union

from pydantic import Field, field_validator, model_validator

from cosim.errors import ConfigError
from cosim.pipeline.strict import Strict

# ---------------------------------------------------------------- expression syntax

METRIC_AGGREGATES = ("mean", "std", "median", "min", "max", "sum", "q05", "q25", "q75", "q95")
"""``f(metric, variant=...)``: the statistic of a metric over the runs of a variant."""

MEASURE_FUNCTIONS: dict[str, str] = {
    **{f: f"{f} of a metric over the runs of the variant" for f in METRIC_AGGREGATES},
    "final": "last value of a signal (mean over runs); a name without [i] gives the vector",
    "initial": "first value of a signal (mean over runs)",
    "at": "value of a signal at time t= (mean over runs)",
    "peak": "largest |signal| over t_from..t_to and over every run of the variant",
    "count": "count(events, kind=, component=): events per run (mean); count(runs, status=): runs",
    "min_gap": "smallest time between successive events of one run, over every run (Zeno check)",
    "least_passing": ("least_passing(metric, key=\"ctrl.k.0\", at_most=X): smallest swept value of key "
                      "from which on (that value and every larger one) the worst run's metric is <= X"),
    "abs": "absolute value",
    "norm": "2-norm of a vector",
}
"""Function name -> one line: what it measures."""

_KWARGS: dict[str, set[str]] = {
    **{f: {"variant"} for f in METRIC_AGGREGATES},
    "final": {"variant"}, "initial": {"variant"}, "at": {"variant", "t"},
    "peak": {"variant", "t_from", "t_to"},
    "count": {"variant", "kind", "component", "status", "t_from", "t_to"},
    "min_gap": {"variant", "kind", "component"},
    "least_passing": {"variant", "key", "at_most"},
    "abs": set(), "norm": set(),
}
_COMPARE = (ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.Eq, ast.NotEq)
_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div)


def reference_text(node: ast.AST) -> str | None:
    """``ctrl.W[0]`` / ``rms_error`` / ``"plant.x[0]"`` written as an argument -> its text."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = reference_text(node.value)
        return None if base is None else f"{base}.{node.attr}"
    if isinstance(node, ast.Subscript):
        base = reference_text(node.value)
        idx = node.slice
        if base is not None and isinstance(idx, ast.Constant) and isinstance(idx.value, int):
            return f"{base}[{idx.value}]"
    return None


def _check(node: ast.AST, text: str, problems: list[str]) -> None:
    if isinstance(node, ast.Expression):
        _check(node.body, text, problems)
    elif isinstance(node, ast.Constant):
        if not isinstance(node.value, (int, float, bool)):
            problems.append(f"constant {node.value!r} is only allowed as a function argument")
    elif isinstance(node, ast.Name):
        if node.id not in ("true", "false"):
            problems.append(f"bare name '{node.id}': write it as a function argument, e.g. mean({node.id})")
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd, ast.Not)):
        _check(node.operand, text, problems)
    elif isinstance(node, ast.BinOp) and isinstance(node.op, _BINOPS):
        _check(node.left, text, problems)
        _check(node.right, text, problems)
    elif isinstance(node, ast.BoolOp):
        for v in node.values:
            _check(v, text, problems)
    elif isinstance(node, ast.Compare) and all(isinstance(o, _COMPARE) for o in node.ops):
        for v in [node.left, *node.comparators]:
            _check(v, text, problems)
    elif isinstance(node, ast.Call):
        _check_call(node, problems, text)
    else:
        snippet = ast.get_source_segment(text, node) or type(node).__name__
        problems.append(f"'{snippet}' is not allowed (only numbers, + - * /, comparisons, "
                        f"and/or/not and calls of {', '.join(MEASURE_FUNCTIONS)})")


def _check_call(node: ast.Call, problems: list[str], text: str) -> None:
    if not isinstance(node.func, ast.Name) or node.func.id not in MEASURE_FUNCTIONS:
        name = ast.get_source_segment(text, node.func) or "?"
        problems.append(f"unknown function '{name}'; allowed: {', '.join(MEASURE_FUNCTIONS)}")
        return
    fn = node.func.id
    if fn in ("abs", "norm"):
        if len(node.args) != 1 or node.keywords:
            problems.append(f"{fn}() takes exactly one argument")
        for a in node.args:
            _check(a, text, problems)
        return
    if len(node.args) != 1 or reference_text(node.args[0]) is None:
        problems.append(f"{fn}() takes one metric or signal name as its first argument")
    for kw in node.keywords:
        if kw.arg not in _KWARGS[fn]:
            problems.append(f"{fn}() has no option '{kw.arg}'; options: {', '.join(sorted(_KWARGS[fn])) or 'none'}")
        elif not (reference_text(kw.value) is not None
                  or (isinstance(kw.value, ast.Constant) and isinstance(kw.value.value, (int, float)))
                  or (isinstance(kw.value, ast.UnaryOp) and isinstance(kw.value.op, ast.USub)
                      and isinstance(kw.value.operand, ast.Constant))):
            problems.append(f"{fn}({kw.arg}=...) must be a word, a string or a number")


def parse_measured(text: str) -> ast.Expression:
    """Parse and check a measured expression; raise ConfigError listing every problem."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ConfigError(f"measured expression {text!r}: syntax error at column {exc.offset}") from None
    problems: list[str] = []
    _check(tree, text.strip(), problems)
    if problems:
        raise ConfigError(f"measured expression {text!r}: " + "; ".join(problems))
    return tree


# ---------------------------------------------------------------- claim tests

_TEST_RE = re.compile(
    r"^\s*(?:(?P<op><=|>=|<|>|==|!=)\s*(?P<num>paper|[-+0-9.eE]+)"
    r"|within\s*(?P<within>[0-9.eE+-]+\s*%?|tol)?"
    r"|abs\s*(?:<=\s*(?P<abs>[0-9.eE+-]+|tol))?"
    r"|(?P<word>true|info))\s*$")


@dataclass(frozen=True)
class ClaimTest:
    """A parsed claim test.

    Attributes
    ----------
    kind : {"compare", "within", "abs", "true", "info"}
    op : comparison operator for ``compare``
    value : right-hand number for ``compare`` (None: the paper value)
    tolerance : relative (``within``, a fraction) or absolute (``abs``) tolerance
    """

    kind: Literal["compare", "within", "abs", "true", "info"]
    op: str = ""
    value: float | None = None
    tolerance: float | None = None

    def describe(self) -> str:
        if self.kind == "compare":
            return f"{self.op} {'paper' if self.value is None else f'{self.value:g}'}"
        if self.kind == "within":
            return f"within {self.tolerance * 100:g}% of paper"
        if self.kind == "abs":
            return f"|measured − paper| ≤ {self.tolerance:g}"
        return self.kind


def parse_test(text: str | None, tolerance: float | None = None) -> ClaimTest:
    """``'< 0.05'``, ``'>= paper'``, ``'within 10%'``, ``'within'`` (uses ``tolerance`` as a
    fraction), ``'abs <= 0.1'``, ``'abs'`` (uses ``tolerance``), ``'true'``, ``'info'``/None."""
    if text is None or not str(text).strip():
        return ClaimTest("info")
    m = _TEST_RE.match(str(text))
    if m is None:
        raise ConfigError(f"claim test {text!r}: expected '< X', '>= paper', 'within 10%', "
                          "'abs <= X', 'true' or 'info'")

    def number(s: str, what: str) -> float:
        try:
            return float(s)
        except ValueError:
            raise ConfigError(f"claim test {text!r}: {what} {s!r} is not a number") from None

    def tol(raw: str | None, what: str) -> float:
        if raw is None or raw.strip() == "tol":
            if tolerance is None:
                raise ConfigError(f"claim test {text!r} needs a tolerance (write it in the test or set tolerance:)")
            return float(tolerance)
        raw = raw.strip()
        if raw.endswith("%"):
            return number(raw[:-1].strip(), what) / 100.0
        return number(raw, what)

    if m["op"]:
        return ClaimTest("compare", m["op"], None if m["num"] == "paper" else number(m["num"], "value"))
    if text.strip().startswith("within"):
        return ClaimTest("within", tolerance=tol(m["within"], "tolerance"))
    if text.strip().startswith("abs"):
        return ClaimTest("abs", tolerance=tol(m["abs"], "tolerance"))
    return ClaimTest(m["word"])  # type: ignore[arg-type]


# ---------------------------------------------------------------- models

ClaimClass = Literal["measured", "by_construction", "info"]
"""``measured``: evidence, counted in "N of M hold"; ``by_construction``: true whatever the
controller does (shown with its ``reason``, never counted); ``info``: only shown."""

BAND_SEPARATOR = "~"
"""A band run of variant ``v`` under perturbation ``p`` is an ordinary run of variant ``v~p``."""


class ClaimConfig(Strict):
    """A scorecard row: a claim of the paper, its value, what we measure and the test."""

    name: str = Field(description="what the paper claims, in a few words")
    claim: ClaimClass | None = Field(
        None, description="measured (counted as evidence) | by_construction (needs reason) | info; "
                          "default: info when the test is info, else measured")
    reason: str = Field("", description="why a by_construction claim holds whatever the controller does")
    paper: Union[float, list[float], str, None] = Field(
        None, description="the paper's value, and only the paper's (number or vector for numeric tests; "
                          "text is only shown)")
    ours: Union[float, list[float], str, None] = Field(
        None, description="a number of ours shown beside the paper's (baseline, threshold, estimate)")
    measured: str = Field(description="expression over the results, e.g. mean(trigger_count, variant=beets)")
    variant: str | None = Field(None, description="default variant of the functions in measured")
    test: str | None = Field(None, description="'< 0.05', '>= paper', 'within 10%', 'abs <= 0.1', "
                                               "'true' (measured is a boolean), 'info' (default: only shown)")
    tolerance: float | None = Field(None, ge=0, description="for 'within' (fraction) or 'abs' without a number")
    unit: str = ""
    note: str = ""
    nan_fails: bool | None = Field(
        None, description="a non-finite value fails the claim (default for a single value); false: "
                          "unknown instead; true: also an aggregate over runs of which some have no value fails")
    band: dict[str, dict[str, Any]] = Field(
        default_factory=dict,
        description="robustness band: perturbation name -> --set style overrides (dotted path -> value) "
                    "applied on top of every variant the claim measures; each is run as variant "
                    "'<variant>~<name>' and the claim holds only over the whole band")

    @property
    def kind(self) -> ClaimClass:
        """The claim's class (its default resolved)."""
        if self.claim is not None:
            return self.claim
        return "info" if parse_test(self.test, self.tolerance).kind == "info" else "measured"

    @field_validator("measured")
    @classmethod
    def _measured_syntax(cls, v: str) -> str:
        try:
            parse_measured(v)
        except ConfigError as exc:
            raise ValueError(exc.message) from None
        return v

    @field_validator("band")
    @classmethod
    def _band_names(cls, v: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
        for name, sets in v.items():
            if not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
                raise ValueError(f"band perturbation {name!r}: use letters, digits and _ . + - only")
            if not sets:
                raise ValueError(f"band perturbation {name!r} overrides nothing")
        return v

    @model_validator(mode="after")
    def _test_syntax(self) -> "ClaimConfig":
        try:
            t = parse_test(self.test, self.tolerance)
        except ConfigError as exc:
            raise ValueError(exc.message) from None
        needs_paper = t.kind in ("within", "abs") or (t.kind == "compare" and t.value is None)
        if needs_paper and not isinstance(self.paper, (int, float, list)):
            raise ValueError(f"test {self.test!r} compares with the paper value, so paper must be a number or vector")
        if self.kind == "by_construction" and not self.reason.strip():
            raise ValueError("a by_construction claim needs a reason (why it holds whatever the controller does)")
        if self.kind != "info" and t.kind == "info":
            raise ValueError(f"a {self.kind} claim needs a test ('< X', 'within 10%', 'true', ...)")
        if self.band and self.kind == "info":
            raise ValueError("an info claim has no verdict, so it cannot carry a band")
        return self

    def variants_measured(self) -> list[str]:
        """Every variant the expression reads (its ``variant=`` words and the default)."""
        out = [] if self.variant is None else [self.variant]
        for node in ast.walk(parse_measured(self.measured)):
            if isinstance(node, ast.Call):
                for kw in node.keywords:
                    if kw.arg == "variant" and (name := reference_text(kw.value)) is not None:
                        out.append(name)
        return list(dict.fromkeys(out))


def band_variants(variants: dict[str, dict[str, Any]], claims: list[ClaimConfig]) -> dict[str, dict[str, Any]]:
    """The extra variants ``<variant>~<perturbation>`` the claims' bands need, as variant documents.

    Parameters
    ----------
    variants : variant name -> variant document (as in the pipeline, ``set`` etc.); ``{}`` is
        read as the single variant ``base``
    claims : the scorecard

    Returns
    -------
    dict
        name -> variant document: the measured variant's document with the perturbation's
        overrides added to its ``set`` (they are applied after the variant's own).
        Names already declared in ``variants`` are left to the declaration.
    """
    variants = variants or {"base": {}}
    out: dict[str, dict[str, Any]] = {}
    for c in claims:
        if not c.band:
            continue
        measured = c.variants_measured() or list(variants)
        for v in measured:
            if v not in variants:
                raise ConfigError(f"claim {c.name!r}: band of variant '{v}', which the pipeline does not define")
            for p, sets in c.band.items():
                name = f"{v}{BAND_SEPARATOR}{p}"
                if name in variants:
                    continue
                doc = copy.deepcopy(variants[v])
                doc["set"] = {**(doc.get("set") or {}), **copy.deepcopy(sets)}
                doc["description"] = f"robustness band of '{v}': {p}"
                if name in out and out[name] != doc:
                    raise ConfigError(f"band perturbation '{p}' of variant '{v}' is defined differently by two claims")
                out[name] = doc
    return out


FIGURE_KINDS: dict[str, str] = {
    "response": "signals vs reference per variant (ensembles: mean with a quantile band)",
    "error": "tracking error signal - reference with the settling band and settling-time marker",
    "input": "control input drawn as steps (steps-post)",
    "inter_event": "inter-event times as a stem plot over time, minimum marked",
    "transmissions": "cumulative transmissions vs time against periodic sending with period T",
    "norm": "2-norm of a vector signal (e.g. adaptive weights) per variant",
    "signals": "plain time plots, one panel per signal",
    "ensemble": "ensemble mean with a spread band over runs, per variant",
    "histogram": "histogram of a metric across runs, per variant",
    "xy": "one signal against another (e.g. actuator output u(v) against its input v), per variant",
}
"""Figure kind -> what it draws."""

_NEEDS = {"response": ("signals", "reference"), "error": ("signals", "reference"),
          "input": ("signals",), "norm": ("signals",), "ensemble": ("signals",), "xy": ("signals",),
          "histogram": ("metric",), "transmissions": ("period",)}


class FigureConfig(Strict):
    """One PNG figure of the report (``<results>/figures/<name>.png``)."""

    kind: Literal["response", "error", "input", "inter_event", "transmissions", "norm",
                  "signals", "ensemble", "histogram", "xy"]
    name: str | None = Field(None, pattern=r"^[A-Za-z0-9_.-]+$", description="file stem; default NN-kind")
    title: str = ""
    caption: str = ""
    signals: list[str] = Field(default_factory=list,
                               description="columns; 'ctrl.W' (no index) means every ctrl.W[i]")
    reference: Union[str, list[str], float, None] = Field(
        None, description="reference column(s) matching signals, or a constant")
    variants: list[str] | None = Field(None, description="variants drawn (default all, in pipeline order)")
    runs: Literal["mean", "first", "all"] | None = Field(
        None, description="mean over the runs of a variant with a band / first run / every run")
    spread: Literal["quantile", "std", "minmax", "none"] | None = Field(
        None, description="band around the mean (default quantile; std for 'ensemble')")
    quantiles: tuple[float, float] = (0.05, 0.95)
    metric: str | None = Field(None, description="histogram: the metric")
    bins: int = Field(20, ge=1)
    component: str | None = Field(None, description="events of this component (default all)")
    event_kind: str = Field("transmit", description="events of this kind")
    period: float | None = Field(None, gt=0, description="transmissions: period T of the periodic scheme, s")
    band: float = Field(0.02, gt=0, description="error: relative settling band")
    reference_scale: float | None = Field(None, description="error: band scale (default |final reference|)")
    t_from: float | None = Field(None, description="start of the shown window (settling measured from here), s")
    t_to: float | None = None
    ylabel: str | None = None
    unit: str | None = Field(None, description="unit of the plotted signals (default from the FMU)")
    log: bool = Field(False, description="logarithmic y axis")

    @model_validator(mode="after")
    def _required(self) -> "FigureConfig":
        missing = [f for f in _NEEDS.get(self.kind, ()) if getattr(self, f) in (None, [])]
        if missing:
            raise ValueError(f"figure kind {self.kind} needs {', '.join(missing)}")
        return self


class TableConfig(Strict):
    """A comparison table: metrics (rows) per group (columns)."""

    title: str = ""
    metrics: list[str] = Field(default_factory=list, description="metric names; empty = all")
    by: list[str] = Field(default_factory=lambda: ["variant"],
                          description="group keys: variant, seed, or sweep parameters")
    stat: Literal["mean_std", "mean", "median", "min", "max", "std"] = "mean_std"


class ReportSpec(Strict):
    """The ``report:`` section: title, figures, tables and the scorecard."""

    title: str | None = None
    intro: str = ""
    figures: list[FigureConfig] = Field(default_factory=list,
                                        description="empty: one 'signals' figure of the recorded signals")
    tables: list[TableConfig] = Field(default_factory=list,
                                      description="empty: one table of every metric per variant")
    scorecard: list[ClaimConfig] = Field(default_factory=list)
    units: dict[str, str] = Field(default_factory=dict, description="signal or port -> unit, e.g. ctrl.u: N")
    notes: list[str] = Field(default_factory=list)

    @field_validator("tables", mode="before")
    @classmethod
    def _plain_lists(cls, v: Any) -> Any:
        # a bare list of metric names is a table of those metrics
        if isinstance(v, list):
            return [{"metrics": t} if isinstance(t, list) else t for t in v]
        return v
