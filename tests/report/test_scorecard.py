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
    "ratio of rms": "info",
    "missing metric": "unknown",
    "runs all ok": "yes",
}


def test_rows_hold_and_fail_as_constructed(ensemble_report) -> None:
    got = {row.name: row.holds for row in ensemble_report.scorecard}
    assert got == EXPECTED
    assert ensemble_report.tally == {"held": 6, "failed": 3, "unknown": 1, "na": 1, "tested": 9, "total": 10,
                                     "by_construction": 0, "info": 1}
    text = ensemble_report.path.read_text()
    assert "**6 of 10 measured claims hold** (3 do not, 1 unknown)." in text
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
    assert row.holds == "unknown" and "3" in row.reason
    assert evaluate_claim(r, ClaimConfig(name="v", measured="mean(rms_error, variant=nope)", test="> 0")).reason \
        .startswith("variant 'nope' has no runs")
    boolean = evaluate_claim(r, ClaimConfig(name="b", measured="mean(rms_error)", test="true"))
    assert boolean.holds == "unknown" and "boolean" in boolean.reason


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


def test_a_nan_measurement_fails_unless_the_claim_says_otherwise() -> None:
    from cosim.report.scorecard import _judge

    test = parse_test("< 1.0")
    assert _judge(test, float("nan"), None)[0] == "no"  # never settled is not a pass
    assert _judge(test, float("nan"), None, True)[0] == "no"
    assert _judge(test, float("nan"), None, False)[0] == "unknown"
    assert _judge(test, 0.5, None)[0] == "yes"
    assert _judge(parse_test("within 10%"), np.array([1.0, np.nan]), [1.0, 1.0])[0] == "no"


def _copy_with(ensemble_dir: Path, tmp_path: Path, fail: str | None = None, nan_metric: str | None = None) -> Path:
    """A copy of the ensemble results in which the first 'fine' run failed (as the store writes a
    failed run: status failed, no metrics) or has no value (NaN) of one metric."""
    out = tmp_path / "copy"
    import shutil

    shutil.copytree(ensemble_dir, out)
    runs = pd.read_parquet(out / "runs.parquet")
    metrics = pd.read_parquet(out / "metrics.parquet")
    rid = runs.loc[runs.variant == "fine", "run_id"].iloc[0]
    if fail:
        runs.loc[runs.run_id == rid, ["status", "error"]] = ["failed", fail]
        metrics = metrics[metrics.run_id != rid]
    if nan_metric:
        metrics.loc[(metrics.run_id == rid) & (metrics.metric == nan_metric), "value"] = np.nan
    runs.to_parquet(out / "runs.parquet")
    metrics.to_parquet(out / "metrics.parquet")
    return out


def test_a_claim_over_runs_with_one_failed_run_is_unknown(ensemble_dir: Path, tmp_path: Path) -> None:
    from cosim.report.resultset import ResultSet
    from cosim.report.scorecard import evaluate_claim

    r = ResultSet.load(_copy_with(ensemble_dir, tmp_path, fail="FMU crashed"))
    worst = evaluate_claim(r, ClaimConfig(name="w", measured="max(rms_error, variant=fine)", test="< 10"))
    # the two survivors pass easily, but the worst case over 3 runs is not known
    assert worst.holds == "unknown" and "1 of 3 runs of fine failed" in worst.reason
    assert worst.runs == "2/3 runs"
    for text in ("final(plant.x[0])", "count(events, kind=transmit)", "peak(ctrl.u[0])"):
        row = evaluate_claim(r, ClaimConfig(name="s", measured=text, variant="fine", test="> -1e9"))
        assert row.holds == "unknown", text
    coarse = evaluate_claim(r, ClaimConfig(name="c", measured="max(rms_error, variant=coarse)", test="< 10"))
    assert coarse.holds == "yes" and coarse.runs == "3/3 runs"
    # counting runs reads every run, failed included
    assert evaluate_claim(r, ClaimConfig(name="f", measured="count(runs, status=failed) == 1",
                                         test="true")).holds == "yes"


def test_an_aggregate_with_a_run_without_value_is_unknown(ensemble_dir: Path, tmp_path: Path) -> None:
    from cosim.report.resultset import ResultSet
    from cosim.report.scorecard import evaluate_claim

    r = ResultSet.load(_copy_with(ensemble_dir, tmp_path, nan_metric="settling_time"))
    claim = dict(name="settles", measured="max(settling_time, variant=fine)", test="< 10")
    row = evaluate_claim(r, ClaimConfig(**claim))
    assert row.holds == "unknown" and "no value in 1 of 3 runs" in row.reason and row.runs == "2/3 runs"
    assert evaluate_claim(r, ClaimConfig(**claim, nan_fails=True)).holds == "no"
    assert evaluate_claim(r, ClaimConfig(**{**claim, "measured": "mean(settling_time, variant=coarse)"})).holds \
        == "yes"


def test_counts_exclude_by_construction_and_info(ensemble_dir: Path) -> None:
    from cosim.report.resultset import ResultSet
    from cosim.report.scorecard import evaluate_claim, tally

    r = ResultSet.load(ensemble_dir)
    rows = [evaluate_claim(r, ClaimConfig(name="m", measured="mean(rms_error)", test="< 0.5")),
            evaluate_claim(r, ClaimConfig(name="m2", measured="mean(rms_error)", test="< 1e-9")),
            evaluate_claim(r, ClaimConfig(name="b", claim="by_construction", reason="|u| <= c as u = c tanh(.)",
                                          measured="peak(ctrl.u[0])", test="< 1e9")),
            evaluate_claim(r, ClaimConfig(name="i", measured="mean(effort)"))]
    assert [x.holds for x in rows] == ["yes", "no", "yes", "info"]
    assert rows[2].claim == "by_construction" and "tanh" in rows[2].reason
    t = tally(rows)
    assert (t["held"], t["failed"], t["total"], t["by_construction"], t["info"]) == (1, 1, 2, 1, 1)
    with pytest.raises(ValueError, match="needs a reason"):
        ClaimConfig(name="b", claim="by_construction", measured="mean(a)", test="> 0")
    with pytest.raises(ValueError, match="needs a test"):
        ClaimConfig(name="b", claim="measured", measured="mean(a)")


def test_the_paper_column_holds_only_the_paper_value(ensemble_dir: Path) -> None:
    from cosim.report.resultset import ResultSet
    from cosim.report.scorecard import evaluate_claim
    from cosim.report.tables import info_table

    r = ResultSet.load(ensemble_dir)
    row = evaluate_claim(r, ClaimConfig(name="periodic count", ours=60, measured="mean(trigger_count)"))
    assert row.paper == "" and row.ours == "60"
    assert "| periodic count | – | 60 |" in info_table([row])


def test_band_verdict_holds_only_over_the_whole_interval() -> None:
    from cosim.report.scorecard import _band_verdict

    less = parse_test("< 1.0")
    assert _band_verdict(less, [0.5, 0.7, 0.9], None, None)[0] == "yes"
    assert _band_verdict(less, [0.5, 1.2, 0.9], None, None)[0] == "no"  # one perturbed run breaks it
    within = parse_test("within 10%")
    # paper 100 lies in [80, 95] widened by 10 % of 100 -> holds; in [80, 85] widened -> does not
    assert _band_verdict(within, [80.0, 95.0], 100.0, None)[0] == "yes"
    assert _band_verdict(within, [80.0, 85.0], 100.0, None)[0] == "no"
    assert _band_verdict(within, [80.0, float("nan")], 100.0, None)[0] == "no"
    ab = parse_test("abs <= 0.05")
    assert _band_verdict(ab, [np.array([0.1, 0.2]), np.array([0.3, 0.2])], [0.33, 0.24], None)[0] == "yes"
    assert _band_verdict(ab, [np.array([0.1, 0.2]), np.array([0.3, 0.2])], [0.36, 0.24], None)[0] == "no"


def test_band_variants_are_the_measured_variants_with_the_overrides() -> None:
    from cosim.pipeline.report_spec import band_variants

    claim = ClaimConfig(name="count", paper=10.0, measured="mean(trigger_count, variant=fine)", test="within 10%",
                        band={"x0+": {"plant.x0": 1e-6}, "H2": {"experiment.step": 2e-3}})
    made = band_variants({"fine": {"set": {"tx.delta": 0.02}}, "coarse": {}}, [claim])
    assert sorted(made) == ["fine~H2", "fine~x0+"]
    assert made["fine~x0+"]["set"] == {"tx.delta": 0.02, "plant.x0": 1e-6}
    with pytest.raises(ConfigError, match="does not define"):
        band_variants({"coarse": {}}, [claim])
    with pytest.raises(ValueError, match="letters"):
        ClaimConfig(name="c", measured="mean(a)", test="> 0", band={"x 0": {"a.b": 1}})


def test_a_band_claim_reads_its_band_runs_back(tmp_path: Path) -> None:
    """The band runs are ordinary variants `<variant>~<perturbation>` of the pipeline: written into
    the YAML from band_variants (what the run expansion generates), run, and read back."""
    from ruamel.yaml import YAML

    from cosim.pipeline import load_pipeline, run_pipeline
    from cosim.pipeline.report_spec import band_variants
    from cosim.report import render_report

    y = YAML(typ="safe")
    doc = y.load((Path(__file__).parent / "msd-ensemble.yaml").read_text())
    doc.update(seeds=None, variants={"fine": {"description": "delta 0.02"}})
    doc["experiment"]["stop"] = 1.5
    doc["report"]["figures"] = []
    band = {"x0+": {"plant.x0": 1e-6}, "x0-": {"plant.x0": -1e-6}, "delta_x2": {"tx.delta": 0.04}}
    doc["report"]["scorecard"] = [
        {"name": "count", "paper": 10.0, "measured": "mean(trigger_count, variant=fine)", "test": "within 10%",
         "band": band},
        {"name": "rms", "measured": "mean(rms_error, variant=fine)", "test": "< 1.0", "band": band}]
    first = tmp_path / "first.yaml"
    with first.open("w") as fh:
        y.dump(doc, fh)
    spec, _ = load_pipeline(first)
    doc["variants"].update(band_variants({k: v.model_dump(exclude_unset=True) for k, v in spec.variants.items()},
                                         spec.report.scorecard))
    path = tmp_path / "band.yaml"
    with path.open("w") as fh:
        y.dump(doc, fh)
    summary = run_pipeline(path, tmp_path / "out")
    assert summary.exit_code == 0 and summary.total == 4
    report = render_report(summary.out_dir)
    metrics = pd.read_parquet(summary.out_dir / "metrics.parquet")
    runs = pd.read_parquet(summary.out_dir / "runs.parquet")
    counts = metrics[metrics.metric == "trigger_count"].merge(runs[["run_id", "variant"]], on="run_id",
                                                              suffixes=("", "_r"))
    by = dict(zip(counts["variant_r"], counts["value"]))
    assert by["fine~delta_x2"] < by["fine"]  # a coarser threshold sends less: the band is real
    lo, hi = min(by.values()), max(by.values())
    row = report.scorecard[0]
    assert row.band.startswith(f"{lo:.4g}…{hi:.4g}")
    expected = "yes" if lo - 1.0 <= 10.0 <= hi + 1.0 else "no"
    assert row.holds == expected
    text = report.path.read_text()
    assert "fine~x0+" in text  # listed as band runs, not as a table column
    assert "fine~x0+ (n=" not in text


def test_least_passing_reads_the_smallest_swept_value_from_which_on_the_worst_run_passes(
        ensemble_dir: Path, tmp_path: Path) -> None:
    from cosim.report.resultset import ResultSet
    from cosim.report.scorecard import evaluate_claim

    out = tmp_path / "sweep"
    import shutil

    shutil.copytree(ensemble_dir, out)
    runs = pd.read_parquet(out / "runs.parquet")
    metrics = pd.read_parquet(out / "metrics.parquet")
    ids = list(runs["run_id"])
    # a sweep of k over the runs: worst value per k = 0.3, 0.05, 0.2, 0.08, 0.02 ... (not monotone)
    ks = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0][: len(ids)]
    assert len(ids) == 6
    vals = [0.3, 0.05, 0.2, 0.08, 0.09, 0.02]
    runs["params"] = [json.dumps({"point": {"ctrl.k.0": k}, "seed": 0}) for k in ks]
    extra = pd.DataFrame({"run_id": ids, "variant": list(runs["variant"]), "metric": "peak_z", "value": vals})
    runs.to_parquet(out / "runs.parquet")
    pd.concat([metrics, extra], ignore_index=True).to_parquet(out / "metrics.parquet")
    r = ResultSet.load(out)

    def value(limit: float) -> float:
        row = evaluate_claim(r, ClaimConfig(name="k", measured=f"least_passing(peak_z, key=\"ctrl.k.0\", at_most={limit})",
                                            test="<= 6"))
        return row.value

    # 0.1: k = 3 fails (0.2), every k >= 4 passes; k = 2 passes too but is below a failing k
    assert value(0.1) == 4.0
    assert value(0.25) == 2.0
    assert value(0.5) == 1.0
    assert np.isnan(value(0.01))
    # a failed run in the sweep: unknown, never judged on the survivors
    runs.loc[0, "status"] = "failed"
    runs.to_parquet(out / "runs.parquet")
    row = evaluate_claim(ResultSet.load(out), ClaimConfig(
        name="k", measured="least_passing(peak_z, key=\"ctrl.k.0\", at_most=0.1)", test="<= 6"))
    assert row.holds == "unknown"
