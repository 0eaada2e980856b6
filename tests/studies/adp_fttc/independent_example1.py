"""A plain numpy implementation of paper 002, Example 1, written from the spec alone.

It does not import any cosim block: the equations are typed again here. The time
discretisation mirrors the co-simulation so the two can agree to round-off:
communication step H, plant RK4 with internal step dt and the input held over H,
the observer and reference states RK4 over H (``substeps`` pieces) with their
inputs held at the grid value, the trigger and the critic acting at t_k = k T
(outputs first, then the weight update).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

G = np.array([-0.9, -0.4])


def f(x: np.ndarray) -> np.ndarray:
    return np.array([-0.5 * x[0] + x[1] * (1 + 0.5 * x[1] ** 2),
                     -0.8 * (x[0] + x[1]) + 0.5 * x[1] * (1 - 0.3 * x[1] ** 2)])


def phi_ref(t: float) -> np.ndarray:
    return np.array([0.1 * np.sin(2 * t), 0.1 * np.cos(2 * t)])


def phi_osc(d: np.ndarray) -> np.ndarray:
    """Ambiguity 1 default: the autonomous oscillator d' = [2 d2, -2 d1]."""
    return np.array([2.0 * d[1], -2.0 * d[0]])


def basis(c: np.ndarray) -> np.ndarray:
    return np.array([c[0] ** 2, c[1] ** 2, c[2] ** 2, c[3] ** 2, c[0] * c[2], c[1] * c[3]])


def basis_jac(c: np.ndarray) -> np.ndarray:
    return np.array([[2 * c[0], 0, 0, 0], [0, 2 * c[1], 0, 0], [0, 0, 2 * c[2], 0],
                     [0, 0, 0, 2 * c[3]], [c[2], 0, c[0], 0], [0, c[3], 0, c[1]]])


def fault(t: float) -> float:
    return 8.0 * np.cos(t / (2 * np.pi)) if 5.0 < t <= 70.0 else 0.0


def rk4(fun, t: float, y: np.ndarray, h: float, n: int) -> np.ndarray:
    dt = h / n
    for i in range(n):
        ti = t + i * dt
        k1 = fun(ti, y)
        k2 = fun(ti + dt / 2, y + dt / 2 * k1)
        k3 = fun(ti + dt / 2, y + dt / 2 * k2)
        k4 = fun(ti + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


@dataclass
class Options:
    stop: float = 8.0
    H: float = 1e-3          # communication step
    dt: float = 1e-3         # plant internal step
    substeps: int = 1        # RK4 pieces of the observer/reference per H
    T: float = 0.01
    Qbar: tuple = (270.0, 40.0, 0.0, 0.0)
    R: float = 0.01
    omega: float = 1.2
    A: float = 1.66
    lh: float = 0.01
    ups: float = 0.4
    theta: float = 17.52
    W0: tuple = (0.0, 0.004, 0.001, 0.007, 0.009, 0.0)
    compensate: bool = True
    reference: str = "oscillator"   # ambiguity 1: oscillator | time
    hold: str = "both"              # ambiguity 5: both (total input held between events) | mu


@dataclass
class Result:
    t: np.ndarray
    W: np.ndarray            # weights at each grid point (before that point's update)
    x: np.ndarray
    uf_hat: np.ndarray
    u: np.ndarray
    events: list = field(default_factory=list)


def simulate(o: Options) -> Result:
    N = int(round(o.stop / o.H))
    m = int(round(o.T / o.H))
    Qbar = np.diag(o.Qbar)
    x = np.array([0.32, -0.48])
    d = np.array([0.053, -0.041])
    obs = np.array([0.6, -0.6, 0.0])     # xhat, uf_hat
    W = np.array(o.W0, dtype=float)
    chi_s = None
    mu = 0.0
    u = 0.0
    uf = 0.0
    ts, Ws, xs, ufs, us, events = [], [], [], [], [], []
    for k in range(N + 1):
        t = k * o.H
        if k:
            tp = (k - 1) * o.H
            u_held, uf_held, x_held, mu_held = u, uf, x.copy(), mu
            x = rk4(lambda s, y: f(y) + G * (u_held - uf_held), tp, x, o.H, int(round(o.H / o.dt)))
            if o.reference == "time":
                d = rk4(lambda s, y: phi_ref(s), tp, d, o.H, o.substeps)
            else:
                d = rk4(lambda s, y: phi_osc(y), tp, d, o.H, o.substeps)

            def obs_rhs(s, z):
                xh, ufh = z[:2], z[2]
                dxh = f(xh) + G * (u_held - ufh) + o.A * (x_held - xh)
                dufh = o.theta * (G @ (xh - x_held) - 2 * o.R * mu_held)
                return np.array([dxh[0], dxh[1], dufh])

            obs = rk4(obs_rhs, tp, obs, o.H, o.substeps)
        uf = fault(t)
        chi = np.concatenate([x - d, d])
        sample = k % m == 0
        if sample:
            if chi_s is None:
                fire = True
            else:
                ls = chi - chi_s
                fire = o.omega * ls @ ls > o.omega * chi @ chi
            if fire:
                chi_s = chi.copy()
                Gs = np.concatenate([G, np.zeros(2)])
                mu = -0.5 / o.R * Gs @ (basis_jac(chi_s).T @ W)
                events.append(t)
                uf_latched = obs[2]
        uf_applied = uf_latched if o.hold == "both" else obs[2]
        u = mu + uf_applied if o.compensate else mu
        ts.append(t)
        Ws.append(W.copy())
        xs.append(x.copy())
        ufs.append(obs[2])
        us.append(u)
        if sample:
            Gc = np.concatenate([G, np.zeros(2)])
            ph = phi_ref(t) if o.reference == "time" else phi_osc(d)
            F = np.concatenate([f(x) - ph, ph])
            chidot = F + Gc * mu
            delta = basis_jac(chi) @ chidot - o.ups * basis(chi)
            gh = W @ delta + chi @ Qbar @ chi + o.R * mu * mu
            W = W - o.lh * o.T * delta * gh / (1 + delta @ delta) ** 2
    return Result(np.array(ts), np.array(Ws), np.array(xs), np.array(ufs), np.array(us), events)
