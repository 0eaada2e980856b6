"""The CartPendulum FMU against an independent scipy solve_ivp of the same equations.

The FMU integrates with fixed-step RK4 (dt = 1 ms); the reference is DOP853 with
rtol 1e-11 written here from the Lagrangian (model 0) or the printed matrices
(model 1), so agreement to 1e-8 checks the equations, the signs of M12 / C12, the
gravity term, the disturbance and the parameter wiring.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cosim.fmi import FmuSlave, build_fmu

PARAMS = {"M": 10.0, "m": 1.0, "l": 1.0, "g": 10.0,
          "x0": 0.3, "theta0": 1.2, "xdot0": -0.4, "thetadot0": 0.7}


def _fmu_run(params: dict, u: np.ndarray, stop: float, h: float = 0.01) -> np.ndarray:
    with FmuSlave(build_fmu("CartPendulum"), "plant", params) as s:
        assert s.input_names == ["u[1]", "u[2]"]
        assert s.output_names[:4] == ["q[1]", "q[2]", "qd[1]", "qd[2]"]
        uu = np.array(u, dtype=float)
        y = np.zeros(len(s.output_names))
        s.bind(uu, y)
        s.setup(0.0)
        s.get_outputs()
        out = [y.copy()]
        for k in range(int(round(stop / h))):
            s.set_inputs()
            s.do_step(k * h, h)
            s.get_outputs()
            out.append(y.copy())
    return np.array(out)


def _rhs(model: int, u: np.ndarray, tau_fn, P: dict):
    Mc, m, l, g = P["M"], P["m"], P["l"], P["g"]

    def f(t, s):
        x, th, xd, thd = s
        if model == 0:  # Lagrangian: T = (M+m)/2 xd^2 - m l sin(th) xd thd + m l^2/2 thd^2
            M12, C12 = -m * l * np.sin(th), -m * l * thd * np.cos(th)
        else:
            M12, C12 = m * l * np.sin(th), m * l * thd * np.sin(th)
        Mq = np.array([[Mc + m, M12], [M12, m * l * l]])
        Cq = np.array([[0.0, C12], [0.0, 0.0]])
        G = np.array([0.0, m * g * l * np.cos(th)])
        qdd = np.linalg.solve(Mq, u - Cq @ np.array([xd, thd]) - G - tau_fn(t))
        return [xd, thd, qdd[0], qdd[1]]
    return f


@pytest.mark.parametrize(("model", "disturbance", "onset", "tol"), [
    (0, 0, 0.0, 1e-8), (1, 0, 0.0, 1e-8), (0, 1, 0.0, 1e-8), (1, 1, 0.0, 1e-8),
    (0, 2, 0.0, 1e-8), (1, 2, 0.0, 1e-8),
    # an onset inside the run is a jump of the drift: fixed-step RK4 is first order
    # across it (k4 of the substep ending at the onset sees the disturbance), ~1e-4
    (0, 2, 0.5, 1e-3), (1, 1, 0.5, 1e-3)])
def test_fmu_matches_solve_ivp(model: int, disturbance: int, onset: float, tol: float) -> None:
    amp = np.array([1.5, -0.8])
    params = {**PARAMS, "model": model, "disturbance": disturbance,
              "dist_amplitude_x": amp[0], "dist_amplitude_theta": amp[1],
              "dist_omega": 2.0, "dist_time": onset}
    u = np.array([3.0, 4.0])

    def tau(t):
        if disturbance == 0 or t < onset:
            return np.zeros(2)
        return amp * (np.sin(2.0 * t) if disturbance == 1 else 1.0)

    stop, h = 2.0, 0.01
    got = _fmu_run(params, u, stop, h)
    ts = np.linspace(0.0, stop, int(round(stop / h)) + 1)
    x0 = [PARAMS["x0"], PARAMS["theta0"], PARAMS["xdot0"], PARAMS["thetadot0"]]
    # the step disturbance is discontinuous at 0.5 s: integrate the two pieces separately
    f = _rhs(model, u, tau, PARAMS)
    s1 = solve_ivp(f, (0.0, 0.5), x0, method="DOP853", rtol=1e-11, atol=1e-13,
                   t_eval=ts[ts <= 0.5 + 1e-12])
    s2 = solve_ivp(f, (0.5, stop), s1.y[:, -1], method="DOP853", rtol=1e-11, atol=1e-13,
                   t_eval=ts[ts > 0.5 + 1e-12])
    ref = np.hstack([s1.y, s2.y]).T
    assert got.shape[0] == ref.shape[0]
    # the state moved substantially: the comparison is not trivially near x0
    assert np.max(np.abs(ref[-1] - ref[0])) > 0.5
    np.testing.assert_allclose(got[:, :4], ref, atol=tol, rtol=0)
    tau_out = np.array([tau(t) for t in ts])
    np.testing.assert_allclose(got[:, 4:6], tau_out, atol=1e-12)


def test_models_differ() -> None:
    """The two model options give different trajectories (the option is wired)."""
    u = np.array([3.0, 4.0])
    a = _fmu_run({**PARAMS, "model": 0}, u, 1.0)
    b = _fmu_run({**PARAMS, "model": 1}, u, 1.0)
    assert np.max(np.abs(a[:, :4] - b[:, :4])) > 1e-2
