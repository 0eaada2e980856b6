"""Parameters of the generic-library and study blocks for the member-axis tests.

Imported by tests/blocks/test_vectorised.py (which runs every vectorised block through
the same checks) and by tests/blocks/test_vectorised_studies.py.
"""

from __future__ import annotations

_PT_NN = {"n": 2, "a": [6.0, 6.0], "b": [7.0, 7.0], "c": [30.0, 15.0], "eta": 0.5, "switch": "sign",
          "model": "cart_pendulum", "model_parameters": {"M": 10.0, "m": 1.0, "l": 1.0, "g": 10.0,
                                                         "form": "lagrangian"}}
_ADP = {"model": "affine2", "reference": "linear", "reference_params": {"S": [[0.0, 2.0], [-2.0, 0.0]]},
        "W0": [0.0, 0.004, 0.001, 0.007, 0.009, 0.0], "period": 0.05}

STUDY_PARAMS = {
    "integrator": {"x0": [0.5, -1.0]},
    "state_space": {"A": [[0.0, 1.0], [-2.0, -0.5]], "B": [[0.0, 1.0], [1.0, 0.3]],
                    "C": [[1.0, 0.0], [0.5, 1.0], [0.25, -3.0]], "D": [[0.1, 0.0], [0.0, 0.0], [1.0, 2.0]],
                    "x0": [0.2, -0.1]},
    "transfer_function": {"num": [1.0, 2.0], "den": [1.0, 3.0, 2.0]},
    "sample_hold": {"period": 0.1, "size": 2},
    "network.channel": {"period": 0.05, "delay": 2, "loss": 0.4, "seed": 3, "quantization": 0.1, "size": 2},
    "fault.inject": {"mode": "additive", "shape": "sine", "amplitude": [1.0, 2.0], "omega": 3.0,
                     "t_on": 0.12, "t_off": 0.35},
    "controller.adp_critic": _ADP,
    "controller.discounted_lqr": {},
    "observer.nn_fault": {"xhat0": [0.6, -0.6]},
    "controller.fault_compensation": {"size": 2},
    "controller.predefined_time_nn": _PT_NN,
    "controller.finite_time_nn": {"n": 2, "a": [6.0, 6.0], "b": [7.0, 7.0], "model": "cart_pendulum",
                                  "model_parameters": _PT_NN["model_parameters"]},
    "controller.computed_torque_pd": {"n": 2, "Kp": [25.0, 25.0], "Kd": [10.0, 10.0], "model": "cart_pendulum",
                                      "model_parameters": _PT_NN["model_parameters"]},
}

STUDY_VARIANTS = [
    ("state_space", {**STUDY_PARAMS["state_space"], "dt": 0.1}),
    ("state_space", {"A": [], "B": [], "C": [], "D": [[1.0, -2.0], [0.5, 3.0]]}),
    ("state_space", {"A": [[-1.0]], "B": [[2.0]], "C": [[1.5]]}),
    ("transfer_function", {"num": [2.0, 0.5, 1.0], "den": [1.0, 0.4, 0.9], "dt": 0.05, "x0": [1.0, -1.0]}),
    ("network.channel", {"period": 0.1, "loss": 0.5, "seed": 11, "size": 3}),
    ("network.channel", {"period": 0.05, "delay": 1, "size": 1, "initial": 2.0}),
    ("fault.inject", {"mode": "loss_of_effectiveness", "shape": "constant", "amplitude": 0.4, "t_on": 0.05,
                      "t_off": 0.45, "size": 2}),
    ("fault.inject", {"mode": "stuck", "shape": "constant", "amplitude": 1.0, "t_on": 0.12, "size": 2}),
    ("fault.inject", {"mode": "stuck", "value": [3.0, -1.0], "shape": "constant", "amplitude": 1.0, "t_on": 0.12}),
    ("controller.adp_critic", {**_ADP, "chi_dot": "finite_difference"}),
    ("controller.adp_critic", {**_ADP, "chi_dot": "observer"}),
    ("observer.nn_fault", {"xhat0": [0.6, -0.6], "error_signal": "extended_estimate", "sign": -1.0,
                           "mu_term": False}),
    ("controller.fault_compensation", {"size": 1, "hold": "mu"}),
    ("controller.predefined_time_nn", {**_PT_NN, "switch": "tanh", "epsilon": 0.01}),
]

STUDY_BITWISE = set(STUDY_PARAMS)
