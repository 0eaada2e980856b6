"""compute_metrics on small result tables, and its configuration errors."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import cosim.metrics as cm
from cosim.errors import ConfigError, ConfigErrors
from cosim.metrics import METRIC_KINDS, MetricSpec, compute_metrics


def _run(run_id: str, amplitude: float) -> pd.DataFrame:
    # A non-uniform grid: fine at first, coarse later.
    t = np.concatenate([np.linspace(0.0, 2.0, 401), np.linspace(2.01, 10.0, 800)])
    return pd.DataFrame({
        "run_id": run_id,
        "time": t,
        "plant.x[0]": amplitude * np.exp(-t),
        "plant.x[1]": amplitude * np.sin(t),
        "ref.y[0]": np.full_like(t, 0.5),
        "ctrl.u[0]": np.floor(t),
    })


@pytest.fixture
def signals() -> pd.DataFrame:
    return pd.concat([_run("a", 1.0), _run("b", 2.0)], ignore_index=True)


@pytest.fixture
def events() -> pd.DataFrame:
    return pd.DataFrame({
        "run_id": ["a", "a", "a", "a", "a", "b"],
        "time": [0.0, 0.5, 2.0, 4.5, 3.0, 1.0],
        "component": ["trig", "trig", "trig", "trig", "fault", "trig"],
        "kind": ["transmit", "transmit", "transmit", "transmit", "fault_onset", "transmit"],
        "value": [0.0, 1.0, 2.0, 3.0, 1.0, 0.0],
        "localized": [True, True, False, True, False, True],
    })


ALL_SPECS = [
    MetricSpec("settle", "settling_time", "plant.x[0]", options={"band": 0.05}),
    MetricSpec("rise", "rise_time", "ctrl.u[0]", options={"final": 9.0, "initial": 0.0}),
    MetricSpec("os", "overshoot", "plant.x[1]", reference=0.0, options={"final": 0.5, "initial": 0.0}),
    MetricSpec("rms_x", "rms", "plant.x[0]", reference="ref.y[0]"),
    MetricSpec("ms_x", "mean_square", "plant.x[0]", reference="ref.y[0]"),
    MetricSpec("iae_x", "iae", "plant.x[0]"),
    MetricSpec("itae_x", "itae", "plant.x[0]", options={"t_from": 1.0}),
    MetricSpec("max_x", "max_abs", ("plant.x[0]", "plant.x[1]")),
    MetricSpec("sse", "steady_state_error", "plant.x[0]", reference=0.5, options={"window": 2.0, "window_unit": "s"}),
    MetricSpec("energy", "effort_energy", "ctrl.u[0]", options={"t_to": 3.0}),
    MetricSpec("umax", "effort_max", "ctrl.u[0]"),
    MetricSpec("utv", "effort_variation", "ctrl.u[0]"),
    MetricSpec("ncons", "constraint_count", "plant.x[1]", options={"bound": 0.9}),
    MetricSpec("margin", "constraint_margin", "plant.x[1]", options={"bound": 0.9}),
    MetricSpec("ntx", "trigger_count", options={"component": "trig"}),
    MetricSpec("nfault", "trigger_count", options={"kind": "fault_onset"}),
    MetricSpec("iet_lo", "iet_min", options={"t_from": 0.2}),
    MetricSpec("first_fault", "first_event", options={"kind": "fault_onset"}),
    MetricSpec("first_tx_late", "first_event", options={"t_from": 1.0}),
    MetricSpec("iet_avg", "iet_mean"),
    MetricSpec("iet_hi", "iet_max"),
    MetricSpec("saving", "communication_saving", options={"period": 0.1, "t_to": 5.0}),
    MetricSpec("nperiodic", "periodic_count", options={"period": 0.1}),
]


def test_every_kind_is_covered_and_documented_in_one_line():
    assert {s.kind for s in ALL_SPECS} == set(METRIC_KINDS)
    for name, kind in METRIC_KINDS.items():
        assert kind.name == name
        assert kind.doc and "\n" not in kind.doc and len(kind.doc) < 100
        assert callable(kind)


def test_compute_metrics_matches_array_functions(signals, events):
    out = compute_metrics(signals, events, ALL_SPECS)
    assert list(out.columns) == ["run_id", "metric", "value"]
    assert out["value"].dtype == np.float64
    assert list(out["run_id"]) == ["a"] * len(ALL_SPECS) + ["b"] * len(ALL_SPECS)
    assert list(out["metric"][: len(ALL_SPECS)]) == [s.name for s in ALL_SPECS]
    got = {(r, m): v for r, m, v in out.itertuples(index=False)}

    run = _run("a", 1.0)
    t, x0, x1, u = (run[c].to_numpy() for c in ["time", "plant.x[0]", "plant.x[1]", "ctrl.u[0]"])
    assert got["a", "settle"] == pytest.approx(cm.settling_time(t, x0, band=0.05))
    assert got["a", "settle"] == pytest.approx(math.log(20), abs=0.01)
    # floor(t) passes 0.9 at t = 1 and 8.1 only at t = 9 (it jumps 8 -> 9).
    assert got["a", "rise"] == pytest.approx(9.0 - 1.0, abs=0.011)
    assert got["a", "os"] == pytest.approx(100.0, abs=1e-3)  # sin peaks at 1, twice 0.5
    assert got["a", "rms_x"] == pytest.approx(cm.rms(t, x0 - 0.5))
    # the mean square by the trapezoid rule, computed here independently
    e2 = (x0 - 0.5) ** 2
    ms = np.sum(0.5 * (e2[1:] + e2[:-1]) * np.diff(t)) / (t[-1] - t[0])
    assert got["a", "ms_x"] == pytest.approx(ms, rel=1e-12)
    assert got["a", "iae_x"] == pytest.approx(1 - math.exp(-10), abs=1e-4)
    late = t >= 1.0
    assert got["a", "itae_x"] == pytest.approx(cm.itae(t[late], x0[late]))
    assert got["a", "max_x"] == pytest.approx(np.max(np.hypot(x0, x1)))
    assert got["a", "sse"] == pytest.approx(-0.5, abs=1e-3)
    # u = floor(t) on [0, 3]: ∫ = 0 + 1 + 4 but the trapezoid smears each jump over one step.
    assert got["a", "energy"] == pytest.approx(5.0, abs=0.05)
    assert got["a", "umax"] == 10.0
    assert got["a", "utv"] == 10.0
    assert got["a", "ncons"] == np.count_nonzero(np.abs(x1) >= 0.9)
    assert got["a", "ncons"] > 0
    assert got["a", "margin"] == pytest.approx(0.9 - np.max(np.abs(x1)))
    assert got["a", "ntx"] == 4
    assert got["a", "nfault"] == 1
    # Transmissions at 0.5, 2.0, 4.5 from t_from = 0.2 on.
    assert got["a", "iet_lo"] == pytest.approx(1.5)
    assert got["a", "iet_avg"] == pytest.approx(1.5)
    assert got["a", "iet_hi"] == pytest.approx(2.5)
    # Four transmissions in [0, 5] against 50 periodic ones.
    assert got["a", "saving"] == pytest.approx(1 - 4 / 50)
    assert got["a", "nperiodic"] == 100

    assert got["b", "settle"] == pytest.approx(got["a", "settle"])
    assert got["b", "iae_x"] == pytest.approx(2 * got["a", "iae_x"])
    assert got["b", "ntx"] == 1
    assert got["b", "nfault"] == 0
    assert math.isnan(got["b", "iet_avg"])
    assert got["b", "saving"] == pytest.approx(1 - 1 / 50)


def test_row_order_of_signals_does_not_matter(signals, events):
    shuffled = signals.sample(frac=1.0, random_state=3)
    a = compute_metrics(signals, events, ALL_SPECS)
    b = compute_metrics(shuffled, events, ALL_SPECS)
    assert set(b["run_id"]) == {"a", "b"}
    key = ["run_id", "metric"]
    pd.testing.assert_frame_equal(
        a.sort_values(key).reset_index(drop=True), b.sort_values(key).reset_index(drop=True))


def test_window_restricts_signal_kinds(signals):
    spec = MetricSpec("rms_mid", "rms", "plant.x[1]", options={"t_from": 1.0, "t_to": 2.0})
    out = compute_metrics(signals, None, [spec])
    run = _run("a", 1.0)
    sel = (run["time"] >= 1.0) & (run["time"] <= 2.0)
    expected = cm.rms(run["time"][sel].to_numpy(), run["plant.x[1]"][sel].to_numpy())
    assert out["value"].iloc[0] == pytest.approx(expected)
    assert out["value"].iloc[0] != pytest.approx(cm.rms(run["time"], run["plant.x[1]"]), rel=1e-3)


def test_missing_column_names_metric_column_and_columns(signals):
    spec = MetricSpec("settle_x", "settling_time", "plant.x[7]")
    with pytest.raises(ConfigError) as err:
        compute_metrics(signals, None, [spec])
    msg = str(err.value)
    assert "settle_x" in msg and "'plant.x[7]'" in msg
    assert "plant.x[0], plant.x[1], ref.y[0], ctrl.u[0]" in msg


def test_missing_reference_column_and_several_problems_reported_together(signals):
    specs = [MetricSpec("a", "rms", "plant.x[0]", reference="ref.q[0]"),
             MetricSpec("a", "iae", "plant.z[0]")]
    with pytest.raises(ConfigErrors) as err:
        compute_metrics(signals, None, specs)
    lines = str(err.value).splitlines()
    assert len(lines) == 3
    assert any("'ref.q[0]'" in line for line in lines)
    assert any("more than once" in line for line in lines)
    assert any("'plant.z[0]'" in line for line in lines)


def test_unknown_kind_suggests_and_lists_kinds():
    with pytest.raises(ConfigError, match="did you mean 'settling_time'") as err:
        MetricSpec("s", "setling_time", "plant.x[0]")
    assert "metric 's'" in str(err.value)
    assert "rise_time" in str(err.value) and "communication_saving" in str(err.value)


def test_option_checks():
    with pytest.raises(ConfigError, match="unknown option.*bandwidth.*allowed: band, reference_scale, t_from, t_to"):
        MetricSpec("s", "settling_time", "x", options={"bandwidth": 0.1})
    with pytest.raises(ConfigError, match="missing required option.*bound"):
        MetricSpec("c", "constraint_count", "x")
    with pytest.raises(ConfigError, match="missing required option.*period"):
        MetricSpec("c", "communication_saving")
    with pytest.raises(ConfigError, match="band must be a number"):
        MetricSpec("s", "settling_time", "x", options={"band": "2%"})
    with pytest.raises(ConfigError, match="takes no signal"):
        MetricSpec("n", "trigger_count", "x")
    with pytest.raises(ConfigError, match="needs a signal"):
        MetricSpec("r", "rms")
    with pytest.raises(ConfigError, match="single signal column"):
        MetricSpec("r", "rise_time", ("a", "b"))
    with pytest.raises(ConfigError, match="reference must be"):
        MetricSpec("r", "rms", ("a", "b"), reference="c")
    spec = MetricSpec("r", "rms", ["a", "b"], reference=["c", "d"], options={"t_to": 2})
    assert spec.signal == ("a", "b") and spec.columns == ["a", "b", "c", "d"]
    assert hash(spec) == hash(MetricSpec("r", "rms", ("a", "b"), reference=("c", "d"), options={"t_to": 2}))


def test_events_kind_without_events_table(signals):
    with pytest.raises(ConfigError, match="'ntx'.*needs the events table"):
        compute_metrics(signals, None, [MetricSpec("ntx", "trigger_count")])
    with pytest.raises(ConfigError, match="events table lacks column.*component"):
        compute_metrics(signals, pd.DataFrame({"run_id": [], "time": [], "kind": []}),
                        [MetricSpec("ntx", "trigger_count")])


def test_empty_window_and_bad_option_value(signals):
    with pytest.raises(ConfigError, match="'late'.*run 'a' has 0 sample.*window \\[20, inf\\]"):
        compute_metrics(signals, None, [MetricSpec("late", "rms", "plant.x[0]", options={"t_from": 20.0})])
    with pytest.raises(ConfigError, match="'neg'.*run 'a'.*band must be > 0"):
        compute_metrics(signals, None, [MetricSpec("neg", "settling_time", "plant.x[0]", options={"band": -1})])


def test_signals_table_needs_run_id_and_time():
    with pytest.raises(ConfigError, match="lacks column.*time"):
        compute_metrics(pd.DataFrame({"run_id": ["a"], "t": [0.0]}), None, [])


def test_metrics_layer_imports_only_errors_from_cosim():
    root = Path(cm.__file__).parent
    for path in root.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                if name.startswith("cosim"):
                    assert name == "cosim.errors" or name.startswith("cosim.metrics"), (path, name)
                else:
                    top = name.split(".")[0]
                    assert top in {"numpy", "scipy", "pandas", "control", "__future__", "collections",
                                   "dataclasses", "typing", "math", "numbers", "difflib", "json"}, (path, name)


def test_until_event_ends_the_window_at_the_first_event_of_that_kind() -> None:
    t = np.linspace(0.0, 2.0, 201)
    e = np.where(t < 1.0, 0.1 * t, 1e15)  # meaningless after the violation at t = 1
    signals = pd.DataFrame({"run_id": ["a"] * t.size + ["b"] * t.size, "time": np.r_[t, t],
                            "e": np.r_[e, 0.1 * t]})
    events = pd.DataFrame({"run_id": ["a", "a"], "time": [0.995, 1.5], "component": ["c", "c"],
                           "kind": ["constraint_violated", "constraint_violated"]})
    spec = MetricSpec(name="peak", kind="max_abs", signal="e", options={"until_event": "constraint_violated"})
    out = compute_metrics(signals, events, [spec]).set_index("run_id")["value"]
    assert out["a"] == pytest.approx(np.abs(e[t <= 0.995]).max()) and out["a"] < 0.1  # up to the event only
    assert out["b"] == pytest.approx(0.2)  # no event: the whole run


def test_a_settling_time_whose_window_an_event_cuts_is_nan_not_a_pass() -> None:
    t = np.linspace(0.0, 2.0, 201)
    # run a: the error decays into the 2 % band before the violation at t = 1.2 and explodes after
    # it; cut at the event it *looks* settled (last sample inside), but "for good" is not known
    e_a = np.where(t <= 1.2 + 1e-9, np.exp(-10.0 * t), 1e15)
    e_b = np.exp(-10.0 * t)  # the same decay, no event: settles for good
    signals = pd.DataFrame({"run_id": ["a"] * t.size + ["b"] * t.size, "time": np.r_[t, t],
                            "e": np.r_[e_a, e_b]})
    events = pd.DataFrame({"run_id": ["a"], "time": [1.2], "component": ["c"], "kind": ["constraint_violated"]})
    opts = {"band": 0.02, "reference_scale": 1.0}
    cut = MetricSpec(name="ts", kind="settling_time", signal="e", options={**opts, "until_event": "constraint_violated"})
    peak = MetricSpec(name="pk", kind="max_abs", signal="e", options={"until_event": "constraint_violated"})
    plain = MetricSpec(name="ts_plain", kind="settling_time", signal="e", options=opts)
    out = compute_metrics(signals, events, [cut, peak, plain]).set_index(["run_id", "metric"])["value"]
    assert np.isnan(out["a", "ts"])
    # independent: |e| < 0.02 from t = ln(50)/10 = 0.391 s on, on the 0.01 s grid
    assert out["b", "ts"] == pytest.approx(np.ceil(np.log(50.0) / 10.0 / 0.01) * 0.01, abs=1e-9)
    assert out["b", "ts_plain"] == out["b", "ts"]
    assert out["a", "pk"] == pytest.approx(1.0)  # other kinds still read the window up to the event
    assert np.isnan(out["a", "ts_plain"])  # without the window the explosion never settles either


def test_a_window_that_opens_after_the_event_is_nan_and_without_the_event_still_an_error() -> None:
    t = np.linspace(0.0, 2.0, 201)
    signals = pd.DataFrame({"run_id": ["a"] * t.size, "time": t, "e": 0.1 * t})
    events = pd.DataFrame({"run_id": ["a"], "time": [0.5], "component": ["c"], "kind": ["constraint_violated"]})
    late = MetricSpec(name="late", kind="max_abs", signal="e", options={"t_from": 1.0, "until_event": "constraint_violated"})
    assert np.isnan(compute_metrics(signals, events, [late])["value"].iloc[0])
    beyond = MetricSpec(name="beyond", kind="max_abs", signal="e", options={"t_from": 5.0})
    with pytest.raises(ConfigError, match="0 sample"):
        compute_metrics(signals, events, [beyond])


def test_first_event_is_the_earliest_event_of_the_kind_in_the_window(signals, events):
    got = compute_metrics(signals, events, ALL_SPECS).set_index(["run_id", "metric"])["value"]
    assert got["a", "first_fault"] == 3.0
    assert np.isnan(got["b", "first_fault"])  # b has no fault event
    # events of a are not sorted in the table (4.5 before 3.0); the earliest transmit from t = 1 is 2.0
    assert got["a", "first_tx_late"] == 2.0 and got["b", "first_tx_late"] == 1.0


def _arrays(frame: pd.DataFrame) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    return frame["time"].to_numpy(), {c: frame[c].to_numpy() for c in frame.columns if c not in ("run_id", "time")}


def test_metrics_of_run_from_arrays_equals_compute_metrics_bit_for_bit(signals, events):
    table = compute_metrics(signals, events, ALL_SPECS)
    for rid, frame in signals.groupby("run_id", sort=False):
        # rows shuffled: the arrays are sorted by time, stably, as the frame is
        frame = frame.sample(frac=1.0, random_state=5)
        t, cols = _arrays(frame)
        got = cm.metrics_of_run(str(rid), t, cols, cm.RunEvents.of(events[events["run_id"] == rid]), ALL_SPECS)
        want = table.loc[table["run_id"] == rid, "value"].to_numpy()
        assert np.array_equal(np.array(got), want, equal_nan=True), rid  # the same code: bitwise
        assert not np.all(np.isnan(want))


def test_metrics_of_run_reads_typed_columns_as_float_and_says_what_is_missing():
    t = np.linspace(0.0, 1.0, 11)
    spec = MetricSpec("umax", "effort_max", "c.n[0]")
    assert cm.metrics_of_run("r", t, {"c.n[0]": np.arange(11, dtype=np.int32)}, None, [spec]) == [10.0]
    with pytest.raises(ConfigError, match=r"column 'c.n\[0\]' is not in the signals table; signals recorded: c.m\[0\]"):
        cm.metrics_of_run("r", t, {"c.m[0]": t}, None, [spec])
    with pytest.raises(ConfigError, match="needs the events table, but none was given"):
        cm.metrics_of_run("r", t, {}, None, [MetricSpec("n", "trigger_count", options={"component": "x"})])
    none = cm.RunEvents.of({"time": [], "component": [], "kind": []})
    assert cm.metrics_of_run("r", t, {}, none, [MetricSpec("n", "trigger_count", options={"component": "x"})]) == [0.0]
