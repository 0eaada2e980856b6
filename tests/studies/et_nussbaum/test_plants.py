"""The paper-000 plants against a separately written solve_ivp of the spec's equations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cosim.fmi import FmuSlave, build_fmu


def run_plant(model: str, params: dict, v: float, steps: int, h: float) -> np.ndarray:
    """States after each of ``steps`` steps of length h with the input held at v, shape (steps, 2)."""
    with FmuSlave(build_fmu(model), "plant", params) as s:
        u = np.zeros(1)
        y = np.zeros(len(s.output_names))
        s.bind(u, y)
        s.setup(0.0)
        u[0] = v
        out = np.empty((steps, 2))
        for n in range(steps):
            s.set_inputs()
            s.do_step(n * h, h)
            s.get_outputs()
            out[n] = y[:2]
        return out


def test_example1_drift_matches_solve_ivp():
    p = {"noise": 0.0, "actuator": 0, "x1_0": 0.5, "x2_0": -0.3}
    v = 0.7  # open loop: the x1 x2 terms escape in finite time, so keep the horizon short
    got = run_plant("NonStrictStochastic2", p, v, 80, 0.01)

    def rhs(t, x):
        h1 = -5.0 + 0.1 * math.sin(0.8 * t)
        h2 = -2.0 + 0.1 * math.sin(3.0 * t)
        return [h1 * x[1] + 0.1 * x[0] * x[1] ** 2, h2 * v + x[0] * x[1] - 0.5 * x[1]]

    ref = solve_ivp(rhs, (0, 0.8), [0.5, -0.3], t_eval=np.arange(1, 81) * 0.01, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(got, ref.y.T, rtol=0, atol=1e-9)


@pytest.mark.parametrize("freq,phase", [(5.0, 0.0), (0.0, 5.0)])
def test_example2_drift_matches_solve_ivp(freq, phase):
    p = {"noise": 0.0, "actuator": 0, "x1_0": 0.2, "x2_0": 0.1, "h1_freq": freq, "h1_phase": phase}
    v = -0.4
    got = run_plant("StochasticMassSpringDamper", p, v, 150, 0.02)

    def rhs(t, x):
        h1 = -2.0 + 0.5 * math.sin(freq * t + phase)
        h2 = -2.0 + 0.1 * math.sin(3.0 * t)
        return [h1 * x[1], (h2 * v - (1.0 * x[0] + 0.5 * x[1])) / 2.0]

    ref = solve_ivp(rhs, (0, 3.0), [0.2, 0.1], t_eval=np.arange(1, 151) * 0.02, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(got, ref.y.T, rtol=0, atol=1e-9)


@pytest.mark.parametrize("model", ["NonStrictStochastic2", "StochasticMassSpringDamper"])
def test_noise_is_seeded_and_state_dependent(model):
    base = {"actuator": 0, "x1_0": 0.5, "x2_0": 0.5}
    a = run_plant(model, {**base, "seed": 3}, 0.2, 100, 0.01)
    b = run_plant(model, {**base, "seed": 3}, 0.2, 100, 0.01)
    c = run_plant(model, {**base, "seed": 4}, 0.2, 100, 0.01)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 1e-3
    # the diffusion vanishes with x1 = 0 held there: x1(0) = x2(0) = 0 and v = 0 stay at the origin
    z = run_plant(model, {"actuator": 0, "x1_0": 0.0, "x2_0": 0.0, "seed": 3}, 0.0, 50, 0.01)
    assert np.all(z == 0.0)
