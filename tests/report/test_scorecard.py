"""Scorecard: claims that must hold and must fail, the expression language and its safety."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.errors import ConfigError
from cosim.pipeline.report_spec import ClaimConfig, parse_measured, parse_test

EXPECTED = {
    "fine sends more than coarse": "yes",
    "coarse sends more than fine": "no",
    "rms error small": "yes",
    "rms error tiny": "no",
    "final position near 1": "yes",
    "final position near 2": "no",
    "events counted": "yes",
    "no Zeno": "yes",
    "ratio of rms": "n/a",
    "missing metric": "n/a",
    "runs all ok": "yes",
}


def test_rows_hold_and_fail_as_constructed(ensemble_report) -> None:
    got = {row.name: row.holds for row in ensemble_report.scorecard}
    assert got == EXPECTED
    assert ensemble_report.tally == {"held": 6, "failed": 3, "na": 2, "tested": 9, "total": 11}
    text = ensemble_report.path.read_text()
    assert "**6 of 11 claims hold** (3 do not, 2 n/a)." in text
    missing = next(r for r in ensemble_report.scorecard if r.name == "missing metric")
    assert "metric 'not_a_metric' not in the results" in missing.reason and missing.reason in text
    stored = json.loads((ensemble_report.path.parent / "scorecard.json").read_text())
    assert stored["tally"]["held"] == 6 and len(stored["claims"]) == 11


def _evaluate(ensemble_dir: Path, text: str, variant: str | None = None):
    from cosim.report.expressions import Evaluator
    from cosim.report.resultset import ResultSet

    return Evaluator(ResultSet.load(ensemble_dir), variant)(text)


def test_measured_values_against_the_tables(ensemble_dir: Path) -> None:
    metrics = pd.read_parquet(ensemble_dir / "metrics.parquet")
    events = pd.read_parquet(ensemble_dir / "events.parquet")
    runs = pd.read_parquet(ensemble_dir / "runs.parquet")
    fine = metrics[(metrics.variant == "fine") & (metrics.metric == "rms_error")]["value"]
    coarse = metrics[(metrics.variant == "coarse") & (metrics.metric == "rms_error")]["value"]
    assert _evaluate(ensemble_dir, "mean(rms_error, variant=fine)") == pytest.approx(fine.mean(), rel=1e-12)
    assert _evaluate(ensemble_dir, "std(rms_error)", "fine") == pytest.approx(fine.std(ddof=1), rel=1e-12)
    assert _evaluate(ensemble_dir, "max(rms_error)") == pytest.approx(max(fine.max(), coarse.max()))
    assert _evaluate(ensemble_dir, "mean(rms_error, variant=coarse) / mean(rms_error, variant=fine) - 1") == \
        pytest.approx(coarse.mean() / fine.mean() - 1, rel=1e-12)
    fine_ids = runs.loc[runs.variant == "fine", "run_id"]
    per_run = events[events.run_id.isin(fine_ids) & (events.kind == "transmit")].groupby("run_id").size()
    assert _evaluate(ensemble_dir, "count(events, kind=transmit)", "fine") == pytest.approx(per_run.mean())
    assert _evaluate(ensemble_dir, "count(runs)") == 6.0
    gaps = [np.diff(np.sort(g["time"].to_numpy())).min() for _, g in events[events.component == "tx"].groupby("run_id")]
    assert _evaluate(ensemble_dir, "min_gap(events, component=tx)") == pytest.approx(min(gaps), rel=1e-12)
    last = [pd.read_parquet(ensemble_dir / "signals" / f"{rid}.parquet")["plant.x[0]"].iloc[-1] for rid in fine_ids]
    assert _evaluate(ensemble_dir, "final(plant.x[0])", "fine") == pytest.approx(np.mean(last), rel=1e-12)
    assert _evaluate(ensemble_dir, 'final("plant.x[0]", variant=fine)') == pytest.approx(np.mean(last), rel=1e-12)
    vec = _evaluate(ensemble_dir, "final(tx.y)", "fine")
    assert isinstance(vec, np.ndarray) and vec.shape == (2,)
    assert _evaluate(ensemble_dir, "norm(final(tx.y))", "fine") == pytest.approx(np.linalg.norm(vec))
    assert _evaluate(ensemble_dir, "at(ref.y[0], t=0.1) == 0 and at(ref.y[0], t=1) == 1") is True
    assert _evaluate(ensemble_dir, "peak(ctrl.u[0], t_from=1.0) < peak(ctrl.u[0])") is True
    assert _evaluate(ensemble_dir, "not (1 < 2 < 3)") is False


def test_vector_claim_against_a_paper_vector(ensemble_dir: Path) -> None:
    from cosim.report.resultset import ResultSet
    from cosim.report.scorecard import evaluate_claim

    r = ResultSet.load(ensemble_dir)
    final = np.mean([pd.read_parquet(ensemble_dir / "signals" / f"{rid}.parquet")[["tx.y[0]", "tx.y[1]"]]
                     .to_numpy()[-1] for rid in r.run_ids("fine")], axis=0)
    near = ClaimConfig(name="w", paper=list(final * 1.05), measured="final(tx.y)", variant="fine", test="within 10%")
    far = ClaimConfig(name="w", paper=list(final * 1.5), measured="final(tx.y)", variant="fine", test="within 10%")
    wrong_size = ClaimConfig(name="w", paper=[1.0, 2.0, 3.0], measured="final(tx.y)", variant="fine",
                             test="abs <= 1")
    assert evaluate_claim(r, near).holds == "yes"
    assert evaluate_claim(r, far).holds == "no"
    row = evaluate_claim(r, wrong_size)
    assert row.holds == "n/a" and "3" in row.reason
    assert evaluate_claim(r, ClaimConfig(name="v", measured="mean(rms_error, variant=nope)", test="> 0")).reason \
        .startswith("variant 'nope' has no runs")
    boolean = evaluate_claim(r, ClaimConfig(name="b", measured="mean(rms_error)", test="true"))
    assert boolean.holds == "n/a" and "boolean" in boolean.reason


@pytest.mark.parametrize("text", [
    "__import__('os')", "__import__('os').system('true')", "open('/etc/passwd')", "mean(x).__class__",
    "(lambda: 1)()", "[1, 2][0]", "x", "'text'", "mean(rms_error) if true else 0", "eval('1')",
    "mean(rms_error, variant=__import__('os'))", "mean(rms_error ** 2)", "2 ** 10", "{1: 2}",
    "mean(rms_error, bogus=1)", "mean()", "f'{1}'", "mean(rms_error",
])
def test_unsafe_or_malformed_expressions_are_config_errors(text: str) -> None:
    with pytest.raises(ConfigError, match="measured expression"):
        parse_measured(text)


def test_claim_config_validates_measured_and_test() -> None:
    with pytest.raises(ValueError, match="unknown function '__import__'"):
        ClaimConfig(name="x", measured="__import__('os')", test="true")
    with pytest.raises(ValueError, match="expected '< X'"):
        ClaimConfig(name="x", measured="mean(a)", test="roughly")
    with pytest.raises(ValueError, match="paper must be a number"):
        ClaimConfig(name="x", measured="mean(a)", test="within 5%")
    with pytest.raises(ValueError, match="needs a tolerance"):
        ClaimConfig(name="x", paper=1.0, measured="mean(a)", test="abs")
    assert ClaimConfig(name="x", paper=1.0, measured="mean(a)", test="abs", tolerance=0.5)


@pytest.mark.parametrize("text, kind, op, value, tol", [
    ("< 0.05", "compare", "<", 0.05, None), (">= paper", "compare", ">=", None, None),
    ("> 0", "compare", ">", 0.0, None), ("within 10%", "within", "", None, 0.1),
    ("within 0.2", "within", "", None, 0.2), ("within", "within", "", None, 0.3),
    ("abs <= 0.01", "abs", "", None, 0.01), ("abs <= tol", "abs", "", None, 0.3),
    ("true", "true", "", None, None), ("info", "info", "", None, None), (None, "info", "", None, None),
])
def test_parse_test(text, kind, op, value, tol) -> None:
    t = parse_test(text, tolerance=0.3)
    assert (t.kind, t.op, t.value) == (kind, op, value)
    assert t.tolerance == (pytest.approx(tol) if tol is not None else None)


def test_pipeline_loader_reports_claim_errors_with_position(tmp_path: Path) -> None:
    from cosim.pipeline import load_pipeline

    src = (Path(__file__).parent / "msd-ensemble.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(src.replace("measured: mean(not_a_metric)", "measured: \"__import__('os')\""))
    with pytest.raises(ConfigError) as info:
        load_pipeline(bad)
    line = next(i for i, ln in enumerate(bad.read_text().splitlines(), 1) if "__import__" in ln)
    assert f"bad.yaml:{line}:" in str(info.value) and "report.scorecard[9].measured" in str(info.value)
    assert "unknown function '__import__'" in str(info.value)


def test_nan_fails_turns_a_never_measured_value_into_a_failed_claim() -> None:
    from cosim.pipeline.report_spec import ClaimConfig
    from cosim.report.scorecard import _judge, parse_test

    claim = ClaimConfig(name="converges within T_d", measured="max(settling)", test="< 1.0", nan_fails=True)
    test = parse_test(claim.test)
    assert _judge(test, float("nan"), None, claim.nan_fails)[0] == "no"
    assert _judge(test, float("nan"), None, False)[0] == "n/a"
    assert _judge(test, 0.5, None, True)[0] == "yes"
