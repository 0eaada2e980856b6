"""FmuSlave on the deterministic MassSpringDamper (FMI 2.0)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.linalg import expm

from cosim.errors import ConfigError, FmiCallError, FmuEarlyReturn, FmuError, FmuTerminated
from cosim.fmi import FmuSlave

M, C, K = 1.0, 0.5, 2.0
A = np.array([[0.0, 1.0], [-K / M, -C / M]])


def test_interface(msd2):
    with FmuSlave(msd2, "plant") as s:
        assert s.fmi_version == "2.0" and s.model_name == "MassSpringDamper"
        assert s.input_names == ["F"] and s.output_names == ["x", "v"]
        assert s.units["x"] == "m" and s.units["v"] == "m/s" and s.units["F"] == "N"
        assert s.units["seed"] == ""
        assert s.start_values == {"F": 0.0}
        assert s.can_rollback and not s.output_feedthrough
        assert s.default_step == pytest.approx(1e-3)


def test_matches_fmpy_simulate_fmu(msd2, run):
    params = {"x0": 0.3, "v0": -0.2, "k": 3.0}
    ref = simulate_fmu(str(msd2), stop_time=2.0, output_interval=1e-3,
                       start_values={**params, "F": 1.5}, output=["x", "v"])
    r = run(msd2, params)
    r.u[0] = 1.5
    ys = r.steps([1e-3] * 2000)
    assert np.max(np.abs(ys[:, 0] - ref["x"][1:])) < 1e-13
    assert np.max(np.abs(ys[:, 1] - ref["v"][1:])) < 1e-13


def test_free_response_matches_matrix_exponential(msd2, run):
    x0 = np.array([1.0, 0.5])
    r = run(msd2, {"x0": x0[0], "v0": x0[1]})
    ys = r.steps([0.01] * 500)
    for n in (99, 299, 499):
        exact = expm(A * 0.01 * (n + 1)) @ x0
        np.testing.assert_allclose(ys[n], exact, rtol=0, atol=1e-9)


def test_forced_response_matches_matrix_exponential(msd2, run):
    # constant F: augmented state [x, v, F] with dF/dt = 0
    r = run(msd2, {"x0": -0.2})
    r.u[0] = 2.5
    ys = r.steps([0.25] * 12)
    aug = np.zeros((3, 3))
    aug[:2, :2] = A
    aug[1, 2] = 1.0 / M
    exact = expm(aug * 3.0) @ np.array([-0.2, 0.0, 2.5])
    np.testing.assert_allclose(ys[-1], exact[:2], rtol=0, atol=1e-9)


def test_uneven_split_equals_one_step(msd2, run):
    params = {"x0": 1.0, "v0": -0.3}
    one = run(msd2, params).steps([0.05] * 4)[-1]
    pieces = [0.0123, 0.0004567, 1e-9, 0.0372433 - 1e-9, 0.05, 0.05 - 2.5e-7, 2.5e-7, 0.05]
    assert sum(pieces) == pytest.approx(0.2, abs=1e-15)
    split = run(msd2, params).steps(pieces)[-1]
    np.testing.assert_allclose(split, one, rtol=0, atol=1e-12)


def test_rollback_replays_bitwise_and_reuses_handle(msd2, run):
    r = run(msd2, {"x0": 1.0})
    r.steps([0.01] * 10)
    t = r.t
    handle = r.slave.get_state()
    first = r.steps([0.003, 0.0171, 0.01])
    assert r.slave.get_state(into=handle) is handle  # overwrites, no new allocation
    after = r.steps([0.01])
    r.slave.set_state(handle)
    r.t = t + 0.003 + 0.0171 + 0.01
    assert np.array_equal(r.steps([0.01]), after)
    r.slave.do_step(r.t, 0.0)  # zero step allowed
    r.slave.set_state(handle)
    assert r.slave.time == pytest.approx(t + 0.0301)
    r.slave.free_state(handle)
    r.slave.free_state(handle)  # second free is a no-op
    assert first.shape == (3, 2)


def test_bad_communication_point_raises_fmi_call_error(msd2, run):
    r = run(msd2, name="msd_a")
    r.steps([0.01])
    with pytest.raises(FmiCallError) as info:
        r.slave.do_step(0.5, 0.01)
    err = info.value
    assert (err.fmu, err.function, err.time, err.status) == ("msd_a", "fmi2DoStep", 0.5, 3)
    assert "msd_a" in str(err) and "fmi2DoStep" in str(err) and "t=0.5" in str(err)


def test_negative_step_raises(msd2, run):
    r = run(msd2)
    with pytest.raises(FmiCallError, match="fmi2DoStep"):
        r.slave.do_step(0.0, -1e-3)


def test_parameters_of_every_type_and_errors(msd2):
    with pytest.raises(ConfigError, match="no parameter 'mass'.*valid: .*k, m, seed, sigma"):
        FmuSlave(msd2, "p", {"mass": 2.0})
    with pytest.raises(ConfigError, match="'seed' .*integer"):
        FmuSlave(msd2, "p", {"seed": 1.5})
    with pytest.raises(ConfigError, match="'m' .*number"):
        FmuSlave(msd2, "p", {"m": "heavy"})
    with FmuSlave(msd2, "p", {"m": 2, "seed": 7.0, "F": 1.0}) as s:
        s.add_readouts(["m", "seed"])  # read back through the FMU's getters
        u, y = np.zeros(1), np.zeros(4)
        s.bind(u, y)
        s.setup(0.0)
        assert y[2:].tolist() == [2.0, 7.0]


def test_bind_checks_buffers_and_accepts_views(msd2):
    with FmuSlave(msd2, "p", {"x0": 1.0}) as s:
        with pytest.raises(FmuError, match="length 2"):
            s.bind(np.zeros(1), np.zeros(3))
        with pytest.raises(FmuError, match="float64"):
            s.bind(np.zeros(1, dtype=np.float32), np.zeros(2))
        with pytest.raises(FmuError, match="bind"):
            s.setup(0.0)
        buf = np.zeros(6)
        s.bind(buf[1:2], buf[3:5])
        s.setup(0.0)
        buf[1] = 3.0  # F > k x0: the mass accelerates forwards
        s.set_inputs()
        s.do_step(0.0, 0.1)
        s.get_outputs()
        assert buf[3] != 1.0 and buf[4] > 0 and buf[0] == buf[2] == buf[5] == 0.0


def test_terminate_is_idempotent_and_safe_after_errors(msd2):
    s = FmuSlave(msd2, "p")
    s.terminate()  # never instantiated
    s.terminate()
    s = FmuSlave(msd2, "p")
    s.bind(np.zeros(1), np.zeros(2))
    s.setup(0.0)
    h = s.get_state()
    assert isinstance(h, ctypes.c_void_p) and h.value
    try:
        with pytest.raises(FmiCallError):
            s.do_step(1.0, 0.1)
    finally:
        s.terminate()
    s.terminate()


def test_missing_file(tmp_path):
    with pytest.raises(FmuError, match="not found"):
        FmuSlave(tmp_path / "nope.fmu", "p")


def test_output_feedthrough_from_model_structure(plant_sandbox):
    from cosim.fmi import build_fmu

    xml = plant_sandbox / "MassSpringDamper" / "modelDescription.xml"
    text = xml.read_text()
    # missing dependencies attribute = depends on everything, inputs included
    xml.write_text(text.replace('<Unknown index="1" dependencies=""/>', '<Unknown index="1"/>', 1))
    with FmuSlave(build_fmu("MassSpringDamper"), "p") as s:
        assert s.output_feedthrough
    xml.write_text(text.replace('<Unknown index="1" dependencies=""/>', '<Unknown index="1" dependencies="3"/>', 1))
    with FmuSlave(build_fmu("MassSpringDamper"), "p") as s:
        assert s.output_feedthrough


def _fmi3_stopping_at(sandbox, t_stop: float, flag: str):
    """MassSpringDamper3 rebuilt with a doStep that returns OK and sets ``flag`` once t >= t_stop."""
    from cosim.fmi import build_fmu

    src = sandbox / "common" / "fmi3_plant.c"
    text = src.read_text()
    # the end of fmi3DoStep (the runtime sets terminateSimulation itself since h-fmuc)
    ok = ("    *terminateSimulation = plant_stop_requested(&inst->s, plant_time(&inst->s)) ? fmi3True : fmi3False;\n"
          "    return fmi3OK;")
    assert text.count(ok) == 1
    src.write_text(text.replace(ok, ok.replace("    return fmi3OK;",
                                               f"    if (*lastSuccessfulTime >= {t_stop!r} - 1e-12) *{flag} = fmi3True;\n"
                                               "    return fmi3OK;")))
    return build_fmu("MassSpringDamper3")


@pytest.mark.parametrize("flag, error", [("terminateSimulation", FmuTerminated),
                                         ("earlyReturn", FmuEarlyReturn)])
def test_fmi3_stop_requests_raise_their_own_error(plant_sandbox, run, flag, error):
    fmu = _fmi3_stopping_at(plant_sandbox, 0.05, flag)
    r = run(fmu, {"x0": 1.0}, name="plant")
    r.steps([0.01] * 4)
    with pytest.raises(error) as info:
        r.steps([0.01])
    err = info.value
    assert not isinstance(err, FmiCallError)  # the FMU returned OK
    assert (err.fmu, err.function) == ("plant", "fmi3DoStep")
    assert err.time == pytest.approx(0.04, abs=1e-12)      # last successful communication point
    assert err.fmu_time == pytest.approx(0.05, abs=1e-12)  # the FMU's lastSuccessfulTime
    assert r.slave.time == pytest.approx(0.04, abs=1e-12)  # the step did not count
    if error is FmuTerminated:
        assert str(err) == ("FMU 'plant' asked to terminate the simulation at t=0.05 s "
                            "(fmi3DoStep terminateSimulation, in the step from t=0.04 s)")
    else:
        assert "returned early at t=0.05 s" in str(err) and "returned Error" not in str(err)


def test_master_reports_fmu_termination_with_the_step_it_happened_in(plant_sandbox):
    from cosim.blocks import block_class
    from cosim.master import Experiment, simulate
    from cosim.system import FmuComponent, System

    fmu = _fmi3_stopping_at(plant_sandbox, 0.3, "terminateSimulation")
    for with_state in (False, True):  # grid stepping in C; advance() beside a continuous state
        comps = {"plant": FmuComponent("plant", fmu, {"x0": 1.0})}
        comps["ctrl"] = block_class("gain")("ctrl", K=[[-1.0, -0.5]])
        conns = ["plant.x -> ctrl.u[0]", "plant.v -> ctrl.u[1]", "ctrl.y -> plant.F"]
        if with_state:
            comps["int"] = block_class("integrator")("int", x0=[0.0])
            conns.append("plant.x -> int.u")
        # the request ends the run ok at the start of the step that asked (issue 14)
        res = simulate(System(comps, conns), Experiment(start=0.0, stop=1.0, step=0.1, record=("plant.x",)))
        assert res.end_reason == "fmu_terminated"
        assert res.end_time == pytest.approx(0.2, abs=1e-12) and res.time[-1] == res.end_time


def test_fast_path_is_a_frozen_record_of_the_bound_buffers(msd2, run):
    import dataclasses

    r = run(msd2, {"x0": 1.0})
    fp = r.slave.fast_path()
    assert (fp.instance_name, fp.version, fp.step_name) == ("plant", 2, "fmi2DoStep")
    assert fp.inputs is r.slave._inputs and np.shares_memory(fp.outputs, r.y)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fp.version = 3  # type: ignore[misc]
    r.slave.bind(np.zeros(1), np.zeros(2))
    with pytest.raises(FmuError, match="fast_path"):
        FmuSlave(msd2, "fresh").fast_path()
