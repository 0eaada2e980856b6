"""The paper-002 plant FMUs (AffineNonlinear2, RobotArm) against scipy's solve_ivp.

The FMUs integrate with fixed-step RK4 (dt = 1 ms); solve_ivp (DOP853, rtol 1e-11)
is an independent reference, so agreement to 1e-9 checks the equations, the
parameter wiring and the sign convention u - u_f.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cosim.fmi import FmuSlave, build_fmu


def _simulate(model: str, params: dict, u: float, uf: float, stop: float, h: float = 0.01) -> np.ndarray:
    with FmuSlave(build_fmu(model), "plant", params) as s:
        assert s.input_names == ["u", "u_f"] and s.output_names == ["x[1]", "x[2]"]
        uu = np.array([u, uf])
        y = np.zeros(2)
        s.bind(uu, y)
        s.setup(0.0)
        s.get_outputs()
        out = [y.copy()]
        n = int(round(stop / h))
        for k in range(n):
            s.set_inputs()
            s.do_step(k * h, h)
            s.get_outputs()
            out.append(y.copy())
    return np.array(out)


def _reference(rhs, x0, stop: float, h: float = 0.01) -> np.ndarray:
    ts = np.linspace(0.0, stop, int(round(stop / h)) + 1)
    sol = solve_ivp(rhs, (0.0, stop), x0, method="DOP853", t_eval=ts, rtol=1e-11, atol=1e-13)
    return sol.y.T


@pytest.mark.parametrize("u, uf", [(0.0, 0.0), (0.7, 0.2), (0.3, 1.1)])
def test_affine_nonlinear2_matches_solve_ivp(u, uf):
    v = u - uf

    def rhs(t, x):
        x1, x2 = x
        return [-0.5 * x1 + x2 * (1 + 0.5 * x2**2) - 0.9 * v,
                -0.8 * (x1 + x2) + 0.5 * x2 * (1 - 0.3 * x2**2) - 0.4 * v]

    got = _simulate("AffineNonlinear2", {}, u, uf, 3.0)
    np.testing.assert_allclose(got[0], [0.32, -0.48])
    np.testing.assert_allclose(got, _reference(rhs, [0.32, -0.48], 3.0), rtol=0, atol=1e-9)


def test_robot_arm_matches_solve_ivp_and_physical_parameters():
    params = {"x0[1]": 0.3, "x0[2]": 0.1, "J": 5.0}
    u, uf = 2.0, 0.5

    def rhs(t, x):
        return [x[1], (-2.0 * x[1] - 10.0 * 9.81 * 0.5 * np.sin(x[0]) + (u - uf)) / 5.0]

    got = _simulate("RobotArm", params, u, uf, 4.0)
    np.testing.assert_allclose(got, _reference(rhs, [0.3, 0.1], 4.0), rtol=0, atol=1e-9)


def test_robot_arm_defaults_are_the_papers_coefficients():
    # x' = [x2; -0.2 x2 - 4.905 sin x1] + [0; 0.1](u - u_f), x(0) = [0.52, -0.28]
    def rhs(t, x):
        return [x[1], -0.2 * x[1] - 4.905 * np.sin(x[0]) + 0.1 * (1.0 - 0.4)]

    got = _simulate("RobotArm", {}, 1.0, 0.4, 2.0)
    np.testing.assert_allclose(got, _reference(rhs, [0.52, -0.28], 2.0), rtol=0, atol=1e-9)
