"""FMU-requested stop and block-requested end: the run ends early, ``ok``, with its samples.

LagWithStop (FMI 2.0) returns Discard with ``fmi2Terminated`` from the step that reaches
``t_stop``; FMPy's ``simulate_fmu`` stops there and keeps its samples, and so must cosim.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from cosim.blocks.base import Block, Port
from cosim.errors import FmiCallError
from cosim.fmi import FmuSlave, build_fmu
from cosim.master import Master
from cosim.master.experiment import Experiment
from cosim.system import FmuComponent, System

TAU = 0.5


def _log(env, name, status, category, message) -> None:
    """A live logger for FMPy (see tests/fmi/test_typed_plants.py)."""


class _Limit(Block):
    """Ends the run once its input exceeds ``limit`` (what a constraint monitor does)."""

    kind = "test.limit"

    def setup(self) -> None:
        self.inputs = (Port("u", 1, ""),)
        self.outputs = ()
        self.feedthrough = False
        self.limit = 0.5

    def output(self, t: float) -> None:
        if self.u["u"][0] > self.limit:
            self.end_run(t, "constraint_violated")


def _lag(t_stop: float, extra: dict | None = None) -> System:
    comps = {"lag": FmuComponent("lag", build_fmu("LagWithStop"), {"u": 1.0, "tau": TAU, "t_stop": t_stop})}
    comps.update(extra or {})
    conns = ["lag.y -> mon.u"] if extra else []
    return System(comps, conns)


@pytest.mark.parametrize("record_every", [1, 7])
def test_fmu_requested_stop_keeps_samples_and_matches_fmpy(record_every):
    res = Master(_lag(0.5), Experiment(stop=3.0, step=0.01, record=("lag.y",),
                                       record_every=record_every)).run()
    assert res.end_reason == "fmu_terminated"
    # the step [0.49, 0.50] asked to stop: 0.49 is the last point every component completed
    assert res.end_time == pytest.approx(0.49, abs=1e-12)
    assert res.time[-1] == res.end_time
    ref = simulate_fmu(str(build_fmu("LagWithStop")), logger=_log, fmi_type="CoSimulation", stop_time=3.0,
                       output_interval=0.01, start_values={"t_stop": 0.5, "tau": TAU}, output=["y"])
    assert ref["time"][-1] == pytest.approx(0.50, abs=1e-12)  # FMPy adds lastSuccessfulTime
    at = np.searchsorted(ref["time"], res.time - 1e-9)
    np.testing.assert_allclose(ref["time"][at], res.time, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(res.signal("lag.y[0]"), ref["y"][at])
    np.testing.assert_allclose(res.signal("lag.y[0]"), 1 - np.exp(-res.time / TAU), rtol=0, atol=1e-7)
    if record_every == 1:
        assert len(res.time) == 50


def test_run_without_stop_ends_at_stop_time():
    res = Master(_lag(10.0), Experiment(stop=0.2, step=0.01, record=("lag.y",))).run()
    assert (res.end_reason, res.end_time, len(res.time)) == ("stop_time", pytest.approx(0.2), 21)


def test_block_end_run_ends_at_the_point_it_asked():
    res = Master(_lag(10.0, {"mon": _Limit("mon")}), Experiment(stop=3.0, step=0.01, record=("lag.y",))).run()
    first = math.ceil(TAU * math.log(2) / 0.01) * 0.01  # y = 1 - exp(-t/tau) > 0.5
    assert res.end_reason == "constraint_violated"
    assert res.end_time == pytest.approx(first, abs=1e-12)
    y = res.signal("lag.y[0]")
    assert y[-1] > 0.5 > y[-2]


def test_plain_discard_is_a_failure_and_terminate_respects_state_machine():
    """A step after the stop request is refused with Error: reported as it was returned,
    and terminate() then frees the instance without calling fmi2Terminate."""
    slave = FmuSlave(build_fmu("LagWithStop"), "lag", {"u": 1.0, "t_stop": 0.02})
    slave.bind(np.zeros(1), np.zeros(1))
    slave.setup(0.0, 1.0)
    slave.do_step(0.0, 0.01)
    with pytest.raises(FmiCallError) as first:
        slave.do_step(0.01, 0.01)
    stop = slave.after_failure(first.value)
    assert "Discard (status 2)" in str(first.value) and stop is not None
    assert stop.fmu_time == pytest.approx(0.02, abs=1e-15)
    with pytest.raises(FmiCallError, match=r"fmi2DoStep returned Error \(status 3\)") as second:
        slave.do_step(0.02, 0.01)
    assert slave.after_failure(second.value) is None
    assert slave._failed_status == 3
    slave.terminate()
    assert not slave._loaded


PIPELINE = """
name: stop
system:
  components:
    lag: {fmu: LagWithStop, parameters: {u: 1.0, t_stop: 0.25}}
  connections: []
experiment: {start: 0.0, stop: 1.0, step: 0.01, record: [lag.y]}
variants:
  stops: {}
  runs_through: {set: {system.components.lag.parameters.t_stop: 5.0}}
"""


def test_runs_parquet_records_end_time_and_reason(tmp_path):
    import pandas as pd

    from tests.pipeline.helpers import cosim_cli

    pipe = tmp_path / "stop.yaml"
    pipe.write_text(PIPELINE)
    out = tmp_path / "out"
    cosim_cli("run", str(pipe), "--out", str(out), "--executor", "serial", check_rc=0)
    runs = pd.read_parquet(out / "stop" / "runs.parquet").set_index("variant")
    assert list(runs["status"]) == ["ok", "ok"]
    assert runs.loc["stops", "end_reason"] == "fmu_terminated"
    assert runs.loc["stops", "end_time"] == pytest.approx(0.24, abs=1e-12)
    assert runs.loc["runs_through", "end_reason"] == "stop_time"
    assert runs.loc["runs_through", "end_time"] == pytest.approx(1.0)
    signals = pd.read_parquet(out / "stop" / "signals")
    stopped = signals[signals["run_id"] == runs.loc["stops", "run_id"]]
    assert len(stopped) == 25 and stopped["time"].max() == pytest.approx(0.24)
