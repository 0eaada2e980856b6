"""The co-simulated sampled-data loop against python-control, exactly and in the limit."""

from __future__ import annotations

import control
import numpy as np
import pytest

from cosim.master import Experiment, simulate

from .helpers import msd_matrices, msd_state_feedback

K = (3.0, 1.5)


def test_sampled_data_loop_equals_zoh_discretisation(msd_fmu):
    # u is computed from x(t_k) and held over [t_k, t_k + H]: exactly the ZOH loop
    H = 0.05
    res = simulate(msd_state_feedback(msd_fmu, K), Experiment(0.0, 5.0, H, ("plant.x", "plant.v")))
    A, B = msd_matrices()
    sysd = control.c2d(control.ss(A, B, np.eye(2), 0), H, method="zoh")
    Ad, Bd = np.asarray(sysd.A), np.asarray(sysd.B)
    Kr = np.array([K])
    x = np.array([1.0, 0.0])
    ref = [x]
    for _ in range(len(res.time) - 1):
        x = Ad @ x + (Bd @ (-Kr @ x)).ravel()
        ref.append(x)
    ref = np.array(ref)
    err = np.abs(res.values - ref).max()
    assert err < 1e-8, err
    # and it is not trivially equal to something else: the loop moved
    assert np.ptp(res.signal("plant.x[0]")) > 0.5


def _continuous_reference(t):
    A, B = msd_matrices()
    Acl = A - B @ np.array([K])
    sys = control.ss(Acl, np.zeros((2, 1)), np.eye(2), 0)
    resp = control.initial_response(sys, T=t, X0=[1.0, 0.0])
    return np.asarray(resp.states).T


@pytest.mark.parametrize("scheme", ["rk4"])
def test_converges_to_continuous_loop_first_order(msd_fmu, scheme):
    errors = []
    steps = [0.04, 0.02, 0.01, 0.005]
    for H in steps:
        res = simulate(msd_state_feedback(msd_fmu, K),
                       Experiment(0.0, 4.0, H, ("plant.x", "plant.v"), integrator=scheme))
        ref = _continuous_reference(res.time)
        errors.append(np.abs(res.values - ref).max())
    errors = np.array(errors)
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(errors[1:] < errors[:-1])
    assert rates.min() > 0.9, (errors, rates)     # first order or better
    assert errors[-1] < 2e-2
