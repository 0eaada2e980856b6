"""The FMI 3.0 twin, FMU state serialization and a third-party FMU."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

from cosim.errors import FmiCallError
from cosim.fmi import FmuSlave, extract_fmu, validate
from .container import make_container_fmu

HS = [0.01] * 50 + [0.0031, 0.0004, 0.0365] * 5 + [0.1] * 5


def feedback(y: np.ndarray) -> float:
    return -(1.0 * y[0] + 0.5 * y[1])


@pytest.mark.parametrize("params", [{"x0": 1.0}, {"x0": 1.0, "sigma": 0.3, "seed": 9}])
def test_fmi3_twin_matches_fmi2(msd2, msd3, run, params):
    r2, r3 = run(msd2, params), run(msd3, params)
    assert r3.slave.fmi_version == "3.0"
    assert (r3.slave.input_names, r3.slave.output_names) == (r2.slave.input_names, r2.slave.output_names)
    assert r3.slave.units["x"] == "m" and r3.slave.can_rollback and not r3.slave.output_feedthrough
    y2, y3 = r2.steps(HS, feedback), r3.steps(HS, feedback)
    np.testing.assert_allclose(y3, y2, rtol=0, atol=1e-12)


def test_fmi3_rollback_and_errors(msd3, run):
    r = run(msd3, {"sigma": 0.2, "seed": 1, "x0": 0.1}, name="twin")
    r.steps([0.01] * 5)
    h = r.slave.get_state()
    first = r.steps([0.0123, 0.02])
    r.slave.set_state(h)
    r.t -= 0.0323
    assert np.array_equal(r.steps([0.0123, 0.02]), first)
    with pytest.raises(FmiCallError) as info:
        r.slave.do_step(99.0, 0.01)
    assert (info.value.fmu, info.value.function, info.value.status) == ("twin", "fmi3DoStep", 3)


def test_serialized_state_roundtrip(msd2):
    folder = extract_fmu(msd2)
    md = read_model_description(str(folder / "modelDescription.xml"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(folder), modelIdentifier="MassSpringDamper",
                    instanceName="raw")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([6, 7], [0.3, 1.0])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 0.25)
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)
    fmu.doStep(0.25, 0.25)
    expected = fmu.getReal([0, 1])
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    fmu.doStep(0.25, 0.25)
    assert fmu.getReal([0, 1]) == expected
    fmu.freeFMUstate(state)
    fmu.freeFMUstate(restored)
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("fmi_major", [2, 3])
def test_third_party_container_fmu_agrees_with_direct(msd2, run, tmp_path, fmi_major):
    container = make_container_fmu(msd2, tmp_path / f"container{fmi_major}.fmu", fmi_major)
    assert validate(container) == []
    params = {"x0": 1.0, "v0": -0.5}
    direct = run(msd2, params)
    wrapped = run(container, params, name="container")
    assert wrapped.slave.fmi_version == f"{fmi_major}.0"
    assert wrapped.slave.model_name == "Container"
    hs = [1e-3] * 1500
    np.testing.assert_allclose(wrapped.steps(hs, feedback), direct.steps(hs, feedback), rtol=0, atol=1e-12)
