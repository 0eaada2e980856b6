"""Our plants with Integer, Enumeration, Boolean and String variables, and the one
that asks to stop, read back through FMPy."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard, fmi2LastSuccessfulTime, fmi2Terminated

from cosim.fmi import build_fmu, extract_fmu
from cosim.fmi.callbacks import fmi2_callbacks

def _log(env, name, status, category, message) -> None:
    """An explicit logger for every FMPy call that may log.

    FMPy's native logger proxy keeps one global pointer to the last Python logger
    registered; cosim's slaves register theirs, so once such a slave is gone an FMU
    logging through FMPy's default callbacks would call freed memory.  Passing a
    logger makes FMPy register a live one for the call."""


RATE, CAPACITY = 0.7, 0.3  # ModeCounter defaults


def _grid(result: np.ndarray) -> np.ndarray:
    """The regular samples, without the extra ones FMPy records before and after an event."""
    keep = np.isclose(result["time"] / 0.01, np.round(result["time"] / 0.01), rtol=0, atol=1e-6)
    _, first = np.unique(np.round(result["time"][keep], 9), return_index=True)
    return result[keep][first]


def _event_free(t: np.ndarray, period: float) -> np.ndarray:
    """Samples farther than 1e-6 s from a multiple of ``period`` (where a count changes)."""
    phase = t / period
    return np.abs(phase - np.round(phase)) * period > 1e-6


def test_mode_counter_variables_have_their_fmi_types():
    md = read_model_description(str(build_fmu("ModeCounter")))
    types = {v.name: v.type for v in md.modelVariables}
    assert types["count"] == types["total"] == types["increment"] == types["offset"] == "Integer"
    assert types["mode"] == "Enumeration" and types["enable"] == types["odd"] == "Boolean"
    assert types["label"] == "String"
    causality = {v.name: v.causality for v in md.modelVariables}
    assert causality["enable"] == causality["offset"] == "input"
    assert causality["mode"] == causality["label"] == causality["increment"] == "parameter"


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("mode, increment", [(1, 1), (2, 3)])
def test_mode_counter_counts_as_the_analytic_floor(fmi_type, mode, increment):
    r = simulate_fmu(str(build_fmu("ModeCounter")), logger=_log, fmi_type=fmi_type, stop_time=2.95, output_interval=0.01,
                     start_values={"mode": mode, "increment": increment, "offset": 5},
                     output=["level", "count", "total", "odd"], relative_tolerance=1e-9)
    assert r.dtype["count"] == np.int32 and r.dtype["total"] == np.int32 and r.dtype["odd"] == np.bool_
    g = _grid(r)
    assert len(g) == 296
    ok = _event_free(g["time"], CAPACITY / RATE)
    sign = 1 if mode == 1 else -1
    expected = sign * increment * np.floor(RATE * g["time"] / CAPACITY)
    np.testing.assert_array_equal(g["count"][ok], expected[ok])
    np.testing.assert_array_equal(g["total"][ok], expected[ok] + 5)
    np.testing.assert_array_equal(g["odd"][ok], expected[ok] % 2 != 0)
    assert g["count"][-1] == sign * increment * 6
    level = RATE * g["time"] - CAPACITY * np.floor(RATE * g["time"] / CAPACITY)
    np.testing.assert_allclose(g["level"][ok], level[ok], rtol=0, atol=1e-7)


def test_mode_counter_boolean_input_disables_and_string_reads_back():
    path = build_fmu("ModeCounter")
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(extract_fmu(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="typed")
    callbacks = fmi2_callbacks(fmu.instanceName)  # kept alive while the FMU may log
    fmu.instantiate(callbacks=callbacks)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setString([vr["label"]], ["pump 7 (ü)"])
        fmu.setBoolean([vr["enable"]], [False])
        fmu.setInteger([vr["offset"]], [-4])
        fmu.exitInitializationMode()
        t = 0.0
        for _ in range(100):  # 1 s disabled: the level must not rise
            fmu.doStep(t, 0.01)
            t += 0.01
        assert fmu.getInteger([vr["count"], vr["total"]]) == [0, -4]
        assert fmu.getBoolean([vr["enable"], vr["odd"]]) == [False, False]
        fmu.setBoolean([vr["enable"]], [True])
        for _ in range(100):  # 1 s enabled: floor(0.7 / 0.3) = 2 counts
            fmu.doStep(t, 0.01)
            t += 0.01
        assert fmu.getInteger([vr["count"], vr["total"]]) == [2, -2]
        assert [s.decode("utf-8") for s in fmu.getString([vr["label"]])] == ["pump 7 (ü)"]  # FMPy gives bytes
        with pytest.raises(FMICallException):
            fmu.setString([vr["label"]], ["x" * 300])  # longer than the 255 bytes a state holds
    finally:
        fmu.terminate()
        fmu.freeInstance()


@pytest.mark.parametrize("t_stop, cs_end", [(1.5, 1.5), (1.234, 1.24)])
def test_stop_requesting_plant_stops_at_its_time(t_stop, cs_end):
    path = str(build_fmu("LagWithStop"))
    cs = simulate_fmu(path, logger=_log, fmi_type="CoSimulation", stop_time=3.0, output_interval=0.01,
                      start_values={"t_stop": t_stop})
    me = simulate_fmu(path, logger=_log, fmi_type="ModelExchange", stop_time=3.0, output_interval=0.01,
                      start_values={"t_stop": t_stop}, relative_tolerance=1e-10)
    # CS: the first communication point at or after t_stop; ME: a time event at t_stop itself.
    assert cs["time"][-1] == pytest.approx(cs_end, abs=1e-12)
    assert me["time"][-1] == pytest.approx(t_stop, abs=1e-12)
    assert len(cs) == round(cs_end / 0.01) + 1
    for r in (cs, me):  # every sample kept, and right: y = 1 - exp(-t / tau)
        np.testing.assert_allclose(r["y"], 1.0 - np.exp(-r["time"] / 0.5), rtol=0, atol=1e-7)


def test_stop_request_is_discard_with_terminated_status():
    path = build_fmu("LagWithStop")
    md = read_model_description(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(extract_fmu(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="stop")
    callbacks = fmi2_callbacks(fmu.instanceName)  # kept alive while the FMU may log
    fmu.instantiate(callbacks=callbacks)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([4], [0.05])  # t_stop
        fmu.exitInitializationMode()
        fmu.doStep(0.0, 0.03)
        assert not fmu.getBooleanStatus(fmi2Terminated)
        with pytest.raises(FMICallException) as info:
            fmu.doStep(0.03, 0.03)
        assert info.value.status == fmi2Discard
        assert fmu.getBooleanStatus(fmi2Terminated)
        assert fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(0.06, abs=1e-15)
    finally:
        fmu.terminate()
        fmu.freeInstance()
