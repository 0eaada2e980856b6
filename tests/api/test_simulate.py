"""cosim.simulate and cosim.System: one run in-process, checked against scipy."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

import cosim

M, C, K_SPRING = 1.0, 0.5, 2.0
GAIN = [[-3.0, -1.0]]  # F = -3 x - v
H, STOP = 1e-2, 2.0


def _loop() -> dict:
    return {"components": {
        "plant": {"fmu": "MassSpringDamper", "parameters": {"m": M, "c": C, "k": K_SPRING, "x0": 1.0}},
        "k": {"block": "gain", "parameters": {"K": GAIN}}},
        "connections": ["plant.x -> k.u[0]", "plant.v -> k.u[1]", "k.y -> plant.F"]}


def _reference(t: np.ndarray) -> np.ndarray:
    """The same sampled loop: F computed from x(t_k), v(t_k) and held over [t_k, t_k + H]."""
    y = np.array([1.0, 0.0])
    out = [y]
    for t0, t1 in zip(t[:-1], t[1:]):
        force = GAIN[0][0] * y[0] + GAIN[0][1] * y[1]
        sol = solve_ivp(lambda _t, s: [s[1], (force - C * s[1] - K_SPRING * s[0]) / M], (t0, t1), y,
                        method="DOP853", rtol=1e-12, atol=1e-14)
        y = sol.y[:, -1]
        out.append(y)
    return np.array(out)


def test_closed_loop_matches_solve_ivp() -> None:
    df = cosim.simulate(_loop(), stop=STOP, step=H)
    assert isinstance(df, pd.DataFrame) and df.index.name == "time"
    assert list(df.columns) == ["plant.x[0]", "plant.v[0]", "k.y[0]"]
    t = df.index.to_numpy()
    np.testing.assert_allclose(t, np.arange(int(round(STOP / H)) + 1) * H, atol=1e-12)
    ref = _reference(t)
    # the plant integrates with its own RK4 at dt = 1 ms: agreement far below the signal (~1)
    np.testing.assert_allclose(df["plant.x[0]"], ref[:, 0], atol=1e-7)
    np.testing.assert_allclose(df["plant.v[0]"], ref[:, 1], atol=1e-7)
    np.testing.assert_allclose(df["k.y[0]"], -3.0 * ref[:, 0] - ref[:, 1], atol=1e-6)
    assert abs(df["plant.x[0]"].iloc[-1]) < 0.5  # it moved: a loop that does nothing fails above too


def test_system_object_equals_dict_and_record_start_options() -> None:
    loop = _loop()
    system = cosim.System(components=loop["components"], connections=loop["connections"])
    assert system.to_dict() == loop
    full = cosim.simulate(loop, stop=1.0, step=H)
    part = cosim.simulate(system, stop=1.0, step=H, record=["plant.x"], start=0.5, record_every=10)
    assert list(part.columns) == ["plant.x[0]"]
    np.testing.assert_allclose(part.index.to_numpy(), 0.5 + np.arange(6) * 0.1, atol=1e-12)
    # started at 0.5 from the same initial state: the same trajectory shifted by 0.5 s
    np.testing.assert_allclose(part["plant.x[0]"].to_numpy(), full["plant.x[0]"].to_numpy()[:51:10], atol=1e-12)
    euler = cosim.simulate(loop, stop=1.0, step=H, integrator="euler", substeps=2)
    pd.testing.assert_frame_equal(euler, full)  # no continuous block states: the scheme cannot matter


def test_configuration_errors_are_config_errors() -> None:
    with pytest.raises(cosim.ConfigError, match=r"^simulate: system\.components\.plant\.bogus: unknown key"):
        cosim.simulate({"components": {"plant": {"fmu": "MassSpringDamper", "bogus": 1}}}, stop=1.0, step=0.1)
    with pytest.raises(cosim.ConfigError, match="experiment.integrator"):
        cosim.simulate(_loop(), stop=1.0, step=H, integrator="rk45")
    with pytest.raises(cosim.ConfigError, match="experiment.colour: unknown key"):
        cosim.simulate(_loop(), stop=1.0, step=H, colour="red")
    bad = _loop()
    bad["connections"][0] = "plant.q -> k.u[0]"
    with pytest.raises(cosim.ConfigError, match="plant.q"):
        cosim.simulate(bad, stop=1.0, step=H)
    with pytest.raises(cosim.ConfigError, match=r"system\.components\.k\.block: unknown key|system\.components\.k"):
        cosim.System(components={"k": {"block": "gain", "parameters": {}, "extra": 1}})
    with pytest.raises(cosim.ConfigError, match="mapping"):
        cosim.simulate("plant.yaml", stop=1.0, step=H)  # type: ignore[arg-type]


def test_simulation_errors_are_simulation_errors() -> None:
    with pytest.raises(cosim.SimulationError, match="stop > start"):
        cosim.simulate(_loop(), stop=1.0, step=H, start=2.0)
