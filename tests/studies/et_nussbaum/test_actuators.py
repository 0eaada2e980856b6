"""Actuator models of the paper-000 plants against their definitions.

The plant is driven through a sequence of held inputs v (one communication step
each); the output ``u`` after each step is the actuator output applied over it.
Noise and drift are switched off where only the actuator is under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.fmi import FmuSlave, build_fmu

PLANTS = ("NonStrictStochastic2", "StochasticMassSpringDamper")
NONE, SATURATION, DEADZONE, BACKLASH, HYSTERESIS = range(5)


def drive(model: str, actuator: int, vs: list[float], **params: float) -> np.ndarray:
    """Outputs u after each held step of v, shape (len(vs),)."""
    p = {"actuator": actuator, "noise": 0.0, **params}
    with FmuSlave(build_fmu(model), "plant", p) as s:
        u_in = np.zeros(len(s.input_names))
        y = np.zeros(len(s.output_names))
        s.bind(u_in, y)
        s.setup(0.0)
        iu = s.output_names.index("u")
        iv = s.output_names.index("v_applied")
        out = np.empty(len(vs))
        t = 0.0
        for n, v in enumerate(vs):
            u_in[s.input_names.index("v")] = v
            s.set_inputs()
            s.do_step(t, 0.01)
            t += 0.01
            s.get_outputs()
            assert y[iv] == v
            out[n] = y[iu]
        return out


@pytest.mark.parametrize("model", PLANTS)
def test_none_and_saturation(model):
    vs = [0.3, -2.0, 15.0, -12.5, 9.99]
    np.testing.assert_array_equal(drive(model, NONE, vs), vs)
    np.testing.assert_array_equal(drive(model, SATURATION, vs, sat_max=10.0), [0.3, -2.0, 10.0, -10.0, 9.99])
    np.testing.assert_array_equal(drive(model, SATURATION, vs, sat_max=1.0), [0.3, -1.0, 1.0, -1.0, 1.0])


def test_deadzone_spec_form():
    # spec: (1 - 0.3 sin v)(v - 0.5) for v >= 0.5, 0 inside, (0.8 - 0.2 cos v)(v + 0.5) for v <= -0.5
    vs = [0.0, 0.49, -0.49, 0.5, 2.0, -0.5, -3.0]
    expect = [0.0, 0.0, 0.0, 0.0, (1 - 0.3 * math.sin(2.0)) * 1.5, 0.0, (0.8 - 0.2 * math.cos(-3.0)) * (-2.5)]
    np.testing.assert_allclose(drive("NonStrictStochastic2", DEADZONE, vs), expect, rtol=0, atol=1e-15)


def test_backlash_memory():
    # m = 1, gaps 0.2: u follows v - 0.2 going up, v + 0.2 going down, holds in between
    vs = [0.1, 0.5, 1.0, 0.9, 0.7, 0.5, 0.6, -1.0, -0.9, -0.6]
    expect = [0.0, 0.3, 0.8, 0.8, 0.8, 0.7, 0.7, -0.8, -0.8, -0.8]
    got = drive("NonStrictStochastic2", BACKLASH, vs, bl_m=1.0, bl_br=0.2, bl_bl=0.2)
    np.testing.assert_allclose(got, expect, rtol=0, atol=1e-15)
    # the same input twice gives different outputs depending on the path (memory)
    got2 = drive("StochasticMassSpringDamper", BACKLASH, [0.5, 2.0, 0.5], bl_m=2.0, bl_br=0.1, bl_bl=0.3)
    np.testing.assert_allclose(got2, [0.8, 3.8, 1.6], rtol=0, atol=1e-15)


def _su_sweep(v0: float, v1: float, u0: float, a: float, c: float, b1: float) -> float:
    """Integrate du/dv = a sign(dv) (c v - u) + B1 along v0 -> v1 with fine RK4 (independent of the C closed form)."""
    n = 4000
    h = (v1 - v0) / n
    s = math.copysign(1.0, v1 - v0)
    f = lambda v, u: a * s * (c * v - u) + b1
    v, u = v0, u0
    for _ in range(n):
        k1 = f(v, u)
        k2 = f(v + h / 2, u + h / 2 * k1)
        k3 = f(v + h / 2, u + h / 2 * k2)
        k4 = f(v + h, u + h * k3)
        u += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        v += h
    return u


def test_hysteresis_memory_matches_sweep_ode():
    a, c, b1 = 1.0, 3.1635, 0.345
    vs = [1.0, 2.5, 0.5, -1.5, 0.0, 0.0, 2.5]
    got = drive("NonStrictStochastic2", HYSTERESIS, vs, hy_a=a, hy_c=c, hy_b1=b1)
    u, v = 0.0, 0.0
    for n, v1 in enumerate(vs):
        u = u if v1 == v else _su_sweep(v, v1, u, a, c, b1)
        v = v1
        assert got[n] == pytest.approx(u, abs=1e-10)
    # memory: the output at v = 2.5 depends on the path taken to reach it
    assert abs(got[1] - got[-1]) > 1e-3
    # a held input leaves the output unchanged (rate independence)
    assert got[4] == got[5]


def test_memory_is_part_of_fmu_state():
    """Roll back over a backlash move: the replayed step gives the same output."""
    p = {"actuator": BACKLASH, "noise": 0.0, "bl_br": 0.2, "bl_bl": 0.2}
    with FmuSlave(build_fmu("NonStrictStochastic2"), "plant", p) as s:
        u_in = np.zeros(1)
        y = np.zeros(len(s.output_names))
        s.bind(u_in, y)
        s.setup(0.0)
        iu = s.output_names.index("u")
        u_in[0] = 1.0
        s.set_inputs()
        s.do_step(0.0, 0.01)
        state = s.get_state()
        u_in[0] = 0.5
        s.set_inputs()
        s.do_step(0.01, 0.01)
        s.get_outputs()
        first = y[iu]
        s.set_state(state)
        s.set_inputs()
        s.do_step(0.01, 0.01)
        s.get_outputs()
        assert first == y[iu] == pytest.approx(0.7)
        s.free_state(state)
