"""Model Exchange FMUs run by cosim (CVode over each communication step), against
the Co-Simulation build of the same plant, the analytic bounce times of a bouncing
ball, and ``fmpy.simulate_fmu`` on the same FMU.

Our plants integrate with RK4 at dt = 1e-3 in their Co-Simulation build (global
error ~1e-12 on these plants), so the difference ME - CS is CVode's error.
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from cosim.blocks import block_class
from cosim.errors import ConfigError, FmiCallError
from cosim.fmi import FmuSlave, ModelExchangeSlave, SolverError, build_fmu
from cosim.master import Master
from cosim.master.experiment import Experiment
from cosim.system import FmuComponent, System

RTOL = 1e-10


def _log(env, name, status, category, message) -> None:
    """A live logger for FMPy (see tests/fmi/test_model_exchange_build.py)."""


def _plant(model: str, params: dict, interface: str, tolerance: float | None = RTOL) -> FmuComponent:
    return FmuComponent("p", build_fmu(model), params, tolerance=tolerance, interface=interface)


def _run(system: System, stop: float, step: float, record: tuple[str, ...]):
    return Master(system, Experiment(stop=stop, step=step, record=record)).run()


# plant -> (parameters/start values, recorded outputs); inputs held at their given values
OPEN_LOOP = {
    "AffineNonlinear2": ({"u": 0.2, "u_f": 0.0}, ("p.x[0]", "p.x[1]")),
    "CartPendulum": ({"u[1]": 0.5, "u[2]": -0.2}, ("p.q[0]", "p.q[1]", "p.qd[0]", "p.qd[1]")),
    "LagWithStop": ({"u": 1.0, "t_stop": 10.0}, ("p.y",)),
    "MassSpringDamper": ({"x0": 1.0, "F": 0.5}, ("p.x", "p.v")),
    "MassSpringDamper3": ({"x0": 1.0, "F": 0.5}, ("p.x", "p.v")),
    "RobotArm": ({"u": 0.3, "u_f": 0.0}, ("p.x[0]", "p.x[1]")),
}


@pytest.mark.parametrize("model", sorted(OPEN_LOOP))
def test_each_plant_run_as_model_exchange_equals_its_cosimulation_build(model):
    params, record = OPEN_LOOP[model]
    cs = _run(System({"p": _plant(model, params, "co_simulation")}, []), 3.0, 0.01, record)
    me_comp = _plant(model, params, "model_exchange")
    assert isinstance(me_comp.slave, ModelExchangeSlave)
    me = _run(System({"p": me_comp}, []), 3.0, 0.01, record)
    np.testing.assert_array_equal(me.time, cs.time)
    # CVode at rtol 1e-10 was measured within 1.2e-7 of RK4 (CartPendulum; the others within
    # 2e-9), relative to 1 + range; 1e-6 leaves a margin of 8, while a wrong state order,
    # stale input or output is off by > 1e-3
    scale = 1.0 + np.ptp(cs.values, axis=0)
    assert np.all(np.abs(me.values - cs.values) <= 1e-6 * scale), np.abs(me.values - cs.values).max(axis=0)
    assert np.ptp(cs.values, axis=0).max() > 1e-2  # trajectories that move


def _closed_loop(interface: str) -> System:
    # a proportional-derivative controller block around the plant: F = -(4 x + 1.5 v) + 1
    gain = block_class("gain")("ctrl", K=[[-4.0, -1.5]])
    bias = block_class("sum")("bias", signs="++")
    ref = block_class("constant")("ref", value=[1.0])
    comps = {"p": _plant("MassSpringDamper", {"x0": 0.5}, interface), "ctrl": gain, "bias": bias, "ref": ref}
    return System(comps, ["p.x -> ctrl.u[0]", "p.v -> ctrl.u[1]", "ctrl.y -> bias.u1", "ref.y -> bias.u2",
                          "bias.y -> p.F"])


def test_closed_loop_with_a_controller_block_model_exchange_equals_cosimulation():
    record = ("p.x", "p.v", "bias.y")
    cs = _run(_closed_loop("co_simulation"), 5.0, 0.01, record)
    me = _run(_closed_loop("model_exchange"), 5.0, 0.01, record)
    # the input changes every step: CVode restarts at each communication point, and the
    # local errors of 500 restarts add up: measured 8e-8
    np.testing.assert_allclose(me.values, cs.values, rtol=0, atol=5e-7)
    # the loop settles where 4 x = 1 - 2 x (spring k = 2): x = 1/6
    assert cs.values[-1, 0] == pytest.approx(1.0 / 6.0, abs=1e-2)
    assert np.ptp(cs.values[:, 2]) > 0.5


def _bounce_times(g: float, e: float, h0: float, n: int) -> np.ndarray:
    """Analytic bounce times (s): t1 = sqrt(2 h0/g), then flights of 2 e^k g t1 / g."""
    t1 = np.sqrt(2.0 * h0 / g)
    return np.concatenate([[t1], t1 + np.cumsum(2.0 * e ** np.arange(1, n) * t1)])


@pytest.mark.parametrize("step", [0.01, 0.07])
def test_bouncing_ball_bounce_times_match_analytic(step):
    ball = _plant("BouncingBall", {"e": 0.7, "h0": 1.5}, "model_exchange")
    res = _run(System({"p": ball}, []), 3.0, step, ("p.h", "p.v", "p.t_bounce"))
    h, v, tb = res.values.T
    times = np.unique(tb[tb > 0])
    expected = _bounce_times(9.81, 0.7, 1.5, 20)
    expected = expected[expected < res.time[-1]]
    assert len(times) == len(expected) >= 9
    # CVode's root at rtol 1e-10: measured 2.5e-9 s at the 9th bounce (errors compound)
    np.testing.assert_allclose(times, expected, rtol=0, atol=1e-8)
    assert h.min() >= -1e-9
    # between bounces h follows free fall from the last bounce: h = v_b (t - t_b) - g/2 (t - t_b)^2
    k = np.searchsorted(expected, res.time, side="right") - 1
    after = k >= 0
    tb_k, vb = expected[k[after]], 0.7 ** (k[after] + 1) * 9.81 * expected[0]
    dt = res.time[after] - tb_k
    # measured 6e-10 m
    np.testing.assert_allclose(h[after], vb * dt - 0.5 * 9.81 * dt**2, rtol=0, atol=1e-8)


@pytest.mark.parametrize("model, start, names", [
    ("BouncingBall", {"e": 0.7, "h0": 1.5}, ("h", "v")),
    ("MassSpringDamper3", {"x0": 1.0, "F": 0.5}, ("x", "v")),
    # FMI 3.0 with Int32 and Boolean outputs and a state event every 3/7 s (level reaches capacity)
    ("ModeCounter3", {"increment": 2}, ("level", "count", "odd")),
])
def test_model_exchange_run_by_cosim_gives_what_fmpy_gives(model, start, names):
    path = build_fmu(model)
    ref = simulate_fmu(str(path), logger=_log, fmi_type="ModelExchange", stop_time=2.0, output_interval=0.01,
                       start_values=start, relative_tolerance=1e-8, output=list(names), record_events=False)
    comp = FmuComponent("p", path, start, tolerance=1e-8, interface="model_exchange")
    res = _run(System({"p": comp}, []), 2.0, 0.01, tuple(f"p.{n}" for n in names))
    np.testing.assert_allclose(res.time, ref["time"], rtol=0, atol=1e-12)
    for j, n in enumerate(names):
        # two CVode runs at rtol 1e-8 (FMPy integrates past the output points, cosim stops
        # at each): measured within 8e-8 of each other
        np.testing.assert_allclose(res.values[:, j], ref[n], rtol=0, atol=1e-6, err_msg=n)


def _rewrite(src: Path, dst: Path, edit) -> Path:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
    return dst


def test_model_exchange_only_fmu_runs_as_model_exchange_by_default(tmp_path):
    me_only = _rewrite(build_fmu("LagWithStop"), tmp_path / "LagME.fmu",
                       lambda x: re.sub(r"<CoSimulation.*?/>", "", x, flags=re.S))
    comp = FmuComponent("p", me_only, {"u": 1.0, "tau": 0.5, "t_stop": 10.0}, tolerance=RTOL)
    assert isinstance(comp.slave, ModelExchangeSlave)
    res = _run(System({"p": comp}, []), 2.0, 0.01, ("p.y",))
    np.testing.assert_allclose(res.values[:, 0], 1.0 - np.exp(-res.time / 0.5), rtol=0, atol=1e-8)
    with pytest.raises(ConfigError, match=r"p\.interface: interface: co_simulation, but FMU 'p' \(LagME.fmu\) "
                                          r"offers FMI 2.0 Model Exchange$"):
        FmuComponent("p", me_only, interface="co_simulation")


def test_cosimulation_only_fmu_asked_for_model_exchange_is_a_config_error():
    with pytest.raises(ConfigError, match=r"^p\.interface: interface: model_exchange, but FMU 'p' "
                                          r"\(StochasticMassSpringDamper-\w+\.fmu\) offers FMI 2.0 Co-Simulation$"):
        FmuComponent("p", build_fmu("StochasticMassSpringDamper"), interface="model_exchange")


def test_time_event_that_terminates_ends_the_run_like_cosimulation():
    params = {"u": 1.0, "tau": 0.5, "t_stop": 0.5}
    cs = _run(System({"p": _plant("LagWithStop", params, "co_simulation")}, []), 3.0, 0.01, ("p.y",))
    me = _run(System({"p": _plant("LagWithStop", params, "model_exchange")}, []), 3.0, 0.01, ("p.y",))
    assert me.end_reason == cs.end_reason == "fmu_terminated"
    assert me.end_time == pytest.approx(cs.end_time, abs=1e-12)
    np.testing.assert_allclose(me.values, cs.values, rtol=0, atol=1e-7)


def test_solver_failure_names_fmu_solver_and_time():
    # rtol 1e-300 is below what double precision can give: CVode refuses at its first step
    comp = _plant("MassSpringDamper", {"x0": 1.0, "F": 0.0}, "model_exchange", tolerance=1e-300)
    with pytest.raises(SolverError, match=r"^FMU 'p': CVode failed at t=0 s in the step from t=0 s: CV_\w+ \(-\d+\)"):
        _run(System({"p": comp}, []), 1.0, 0.01, ("p.x",))


def test_a_failing_fmi_call_inside_the_integration_is_reported_as_that_call():
    # noise on: the plant refuses Model Exchange at initialisation (fmi2ExitInitializationMode)
    with pytest.raises(FmiCallError, match=r"FMU 'p'.*fmi2ExitInitializationMode.*t=0"):
        _run(System({"p": _plant("MassSpringDamper", {"sigma": 0.2, "F": 0.0}, "model_exchange")}, []), 1.0, 0.01, ("p.x",))


def test_rollback_through_fmu_state_replays_the_same_step():
    comp = _plant("BouncingBall", {"e": 0.7, "h0": 1.5}, "model_exchange")
    s = comp.slave
    out = np.zeros(len(s.output_names))
    s.bind(np.zeros(0), out)
    s.setup(0.0, 3.0)
    try:
        for k in range(50):
            s.do_step(k * 0.01, 0.01)
        snap = s.get_state()
        s.do_step(0.5, 0.1)  # across the first bounce (t1 = 0.553 s)
        first = out.copy()
        s.set_state(snap)
        assert s.time == pytest.approx(0.5, abs=1e-12)
        s.do_step(0.5, 0.03)
        s.do_step(0.53, 0.07)
        np.testing.assert_allclose(out, first, rtol=0, atol=1e-8)  # measured 1e-9
        assert first[2] == pytest.approx(_bounce_times(9.81, 0.7, 1.5, 1)[0], abs=1e-8)
        s.free_state(snap)
    finally:
        s.terminate()


def test_cosimulation_slave_is_unchanged_by_default():
    comp = FmuComponent("p", build_fmu("MassSpringDamper"), {"x0": 1.0})
    assert type(comp.slave) is FmuSlave


def test_event_location_rolls_a_model_exchange_plant_back_and_finds_the_crossing():
    from scipy.optimize import brentq

    m, c, k, delta = 1.0, 0.5, 2.0, 0.3
    zw = c / (2 * m)
    wd = np.sqrt(k / m - zw**2)

    def free(t):  # m x'' + c x' + k x = 0, x(0) = 1, x'(0) = 0
        return np.exp(-zw * t) * (np.cos(wd * t) + zw / wd * np.sin(wd * t))

    comps = {"plant": FmuComponent("plant", build_fmu("MassSpringDamper"), {"m": m, "c": c, "k": k, "x0": 1.0},
                                   tolerance=1e-12, interface="model_exchange"),
             "zero": block_class("constant")("zero", value=[0.0]),
             "trig": block_class("trigger.send_on_delta")("trig", delta=delta)}
    res = Master(System(comps, ["zero.y -> plant.F", "plant.x -> trig.u"]),
                 Experiment(stop=1.5, step=0.1, record=("plant.x", "trig.y"))).run()
    times = res.event_times("trig", "transmit")
    t1 = brentq(lambda t: free(t) - (1.0 - delta), 1e-6, 1.5, xtol=1e-15)
    t2 = brentq(lambda t: free(t) - (1.0 - 2 * delta), t1 + 1e-9, 1.5, xtol=1e-15)
    # every bisection probe restarts CVode from a rolled-back state; at rtol 1e-12 the
    # crossings were measured within 6e-10 s (the CS build: 1.3e-9 s), x within 2e-11
    assert abs(times[1] - t1) < 1e-8 and abs(times[2] - t2) < 1e-8, (times, t1, t2)
    assert min(abs(times[1] - j * 0.1) for j in range(16)) > 1e-3  # not a grid point
    assert all(e.localized for e in res.events)
    assert np.abs(res.signal("plant.x[0]") - free(res.time)).max() < 1e-9
