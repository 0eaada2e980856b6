"""A separately written closed loop of spec-000 (n = 2) for solve_ivp: plant + controller as one ODE.

Written from the spec's formulas, not from cosim.blocks.studies.et_nussbaum.controller, so that the co-simulation
can be checked against it (u = varpi continuously, no trigger, no actuator nonlinearity).
"""

from __future__ import annotations

import numpy as np

GAINS = dict(k=(2.0, 20.0), c=(1.0, 2.0), a=(1.0, 1.0), gamma=(1.0, 1.0), kappa=(2.0, 2.0), l=(1.0, 1.0),
             tau=0.01, beta=0.9, lam=0.1, sigma=0.1, mu0=0.2, iota=1.2, o=0.1, eps=0.05, width=2.0)
CENTRES = np.linspace(-2.0, 2.0, 9)


def nussbaum(kind: str, xi: float) -> float:
    return np.exp(xi**2) * np.cos(np.pi * xi / 2) if kind == "exp_cos" else xi**2 * np.cos(xi)


def s_squared(zvec: np.ndarray, width: float) -> float:
    d2 = ((zvec[None, :] - CENTRES[:, None]) ** 2).sum(axis=1)
    s = np.exp(-d2 / width**2)
    return float(s @ s)


def controller(state: np.ndarray, t: float, kind: str, g: dict = GAINS) -> dict:
    """Design signals; state = [x1, x2, x2c, q1, q2, theta, xi1, xi2]."""
    x1, x2, x2c, q1, q2, th, xi1, xi2 = state
    k, c, a = np.array(g["k"]), np.array(g["c"]), np.array(g["a"])
    z = np.array([x1 - np.sin(t), x2 - x2c])
    v = z - np.array([q1, q2])
    s2 = np.array([s_squared(np.array([x1, x2, v[i]]), g["width"]) for i in range(2)])
    p = 4 * g["beta"] - 3
    abar = k * v + th / (2 * a**2) * v**3 * s2 + 0.75 * v + c * np.abs(v) ** p * np.tanh(v / g["eps"])
    n1, n2 = nussbaum(kind, xi1), nussbaum(kind, xi2)
    alpha1 = n1 * abar[0]
    wbar = (1 + g["mu0"]) * (abar[1] * np.tanh(v[1] ** 3 * abar[1] / g["o"])
                             + g["iota"] * np.tanh(v[1] ** 3 * g["iota"] / g["o"]))
    return dict(z=z, v=v, s2=s2, abar=abar, alpha1=alpha1, wbar=wbar, varpi=n2 * wbar)


def closed_loop(t: float, state: np.ndarray, kind: str, plant: str = "example1", g: dict = GAINS) -> np.ndarray:
    x1, x2, x2c, q1, q2, th, xi1, xi2 = state
    s = controller(state, t, kind, g)
    v, s2, a = s["v"], s["s2"], np.array(g["a"])
    sig = lambda q: np.sign(q) * abs(q) ** g["beta"]
    if plant == "example1":
        h1 = -5.0 + 0.1 * np.sin(0.8 * t)
        h2 = -2.0 + 0.1 * np.sin(3.0 * t)
        dx1 = h1 * x2 + 0.1 * x1 * x2**2
        dx2 = h2 * s["varpi"] + x1 * x2 - 0.5 * x2
    else:
        raise ValueError(plant)
    return np.array([
        dx1, dx2,
        (s["alpha1"] - x2c) / g["tau"],
        -g["kappa"][0] * q1 - g["l"][0] * sig(q1) + (x2c - s["alpha1"]) + q2,
        -g["kappa"][1] * q2 - g["l"][1] * sig(q2),
        float(np.sum(g["lam"] / (2 * a**2) * v**6 * s2)) - g["sigma"] * th,
        g["gamma"][0] * v[0] ** 3 * s["abar"][0],
        g["gamma"][1] * v[1] ** 3 * s["wbar"],
    ])


def initial_state(x0: tuple[float, float], kind: str) -> np.ndarray:
    """x(0) = x0, x2c(0) = alpha1(0) (the filter starts on its input), the rest 0."""
    s = np.array([x0[0], x0[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    s[2] = controller(s, 0.0, kind)["alpha1"]
    return s
