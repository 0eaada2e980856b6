"""Predefined-time adaptive NN backstepping with full-state constraints (paper 001).

For a mechanical system M(q) q̈ + C q̇ + G + τ = u with n coordinates, the
constraint mapping

    x1 = artanh(q / a),  x2 = artanh(q̇ / b),  u = c tanh(x3),  ẋ3 = v

turns |q| < a, |q̇| < b, |u| < c (elementwise) into an unconstrained system
ẋ1 = f1, ẋ2 = f2 + g u, ẋ3 = v with f1 = q̇ / (a (1 − (q/a)²)) and
g = diag(1 / (b (1 − (q̇/b)²))) M(q)⁻¹. Three backstepping steps with
sig^p(z) = |z|^p sign(z), r = 1 − η, s = 1 + η:

    z1 = x1 − y_d,                 α1 = −f1 + ẏ_d − k1 sig^r z1 − k2 sig^s z1 + x2
    z2 = x2 − α1,                  α2 = −sgn(z2) θ̂2 ||Ψ2|| − g u − k3 sig^r z2 − k4 sig^s z2 − k5 z2 − z1 + x3
    z3 = x3 − α2,                  v  = −sgn(z3) θ̂3 ||Ψ3|| − k6 sig^r z3 − k7 sig^s z3 − k8 z3 − z2
    dθ̂_i/dt = |z_i| ||Ψ_i|| − σ sig^r θ̂_i − σ' sig^s θ̂_i

where Ψ2 = S(x1, x2), Ψ3 = S(x1, x2, x3) are Gaussian RBF regressors and
y_d = artanh(q_d / a). x3, θ̂2, θ̂3 are continuous states integrated by the master.
``sgn`` is sign() (paper) or tanh(z / ε) (smooth option).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.models.mechanics import mechanical_model
from cosim.blocks.approximators.rbf import CENTRE_LAYOUTS, GaussianRBF, norm_rate, sig
from cosim.blocks.member_rows import by_rows
from cosim.blocks.registry import register
from cosim.errors import ConfigError

_EDGE = 1.0 - 1e-15  # |q/a| is clipped here so a violated bound gives a huge, finite x1
_GAIN_CAP = 1e12  # z2_gain is shown capped here: at z2 = 0 exactly it is infinite, and the bus stays finite


@dataclass(frozen=True)
class PredefinedTime:
    """The predefined-time bound of the paper's Theorem 1.

    Attributes
    ----------
    k_r : float
        2^((r+1)/2) min(k1, k3, k6, γ1, γ3), 1/s.
    k_s : float
        2^((s+1)/2) 5^((1−s)/2) min(k2, k4, k7, γ2, γ4), 1/s.
    T_d : float
        3π / (2 η min(k_r, k_s)), s (the theorem's formula).
    T_d_paper : float
        3π / (2 k_r), s: the value the paper reports (η and the min dropped).
    """

    k_r: float
    k_s: float
    T_d: float
    T_d_paper: float


def predefined_time_bound(k: np.ndarray, gamma: np.ndarray, eta: float) -> PredefinedTime:
    """T_d from the gains k1..k8 (shape (8,)) and γ1..γ4 (shape (4,)), 0 < η < 1.

    The factor 5 in k_s is the number of terms in the Lyapunov function
    (z1, z2, z3, θ̃2, θ̃3) from Lemma 3.
    """
    k = np.asarray(k, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    if k.shape != (8,) or gamma.shape != (4,) or not 0.0 < eta < 1.0:
        raise ValueError(f"need 8 gains k, 4 gains gamma and 0 < eta < 1, got {k.shape}, {gamma.shape}, {eta}")
    r, s = 1.0 - eta, 1.0 + eta
    k_r = 2.0 ** ((r + 1.0) / 2.0) * min(k[0], k[2], k[5], gamma[0], gamma[2])
    k_s = 2.0 ** ((s + 1.0) / 2.0) * 5.0 ** ((1.0 - s) / 2.0) * min(k[1], k[3], k[6], gamma[1], gamma[3])
    kk = min(k_r, k_s)
    return PredefinedTime(k_r, k_s, 3.0 * np.pi / (2.0 * eta * kk) if kk > 0 else np.inf,
                          3.0 * np.pi / (2.0 * k_r) if k_r > 0 else np.inf)


def constraint_map(xi: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """x = artanh(ξ / bound): (−bound, bound) -> R elementwise (clipped at the edge)."""
    return np.arctanh(np.clip(np.asarray(xi, dtype=float) / bound, -_EDGE, _EDGE))


def constraint_unmap(x: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """ξ = bound tanh(x): the inverse of :func:`constraint_map`."""
    return bound * np.tanh(np.asarray(x, dtype=float))


def _gains_params(default: float, zero_s: bool) -> tuple[Param, ...]:
    out = []
    for i in range(1, 9):
        d = 0.0 if zero_s and i in (2, 4, 7) else default
        out.append(Param(f"k{i}", "float", d, f"backstepping gain k{i}", "1/s"))
    return tuple(out)


def _common_params(mapping: bool, input_mapping: str, zero_s: bool) -> tuple[Param, ...]:
    return (
        Param("n", "int", 2, "number of generalized coordinates"),
        Param("a", "vector", [1.5, 2.0], "position bounds |q_i| < a_i (PLACEHOLDER)", "unit of q"),
        Param("b", "vector", [2.5, 3.0], "velocity bounds |q̇_i| < b_i (PLACEHOLDER)", "unit of q/s"),
        Param("c", "vector", [30.0, 15.0], "input bounds |u_i| < c_i (PLACEHOLDER)", "unit of u"),
        Param("state_mapping", "bool", mapping, "map q, q̇ through artanh(·/a), artanh(·/b)"),
        Param("input_mapping", "str", input_mapping, "u = c tanh(x3) ('tanh') or u = x3 ('identity')",
              choices=("tanh", "identity")),
        *_gains_params(5.0, zero_s),
        Param("eta", "float", 0.5, "η: powers r = 1 − η, s = 1 + η"),
        Param("sigma1", "float", 1.0, "leakage σ1 of θ̂2 (r-power) (PLACEHOLDER)", "1/s"),
        Param("sigma2", "float", 0.0 if zero_s else 1.0, "leakage σ2 of θ̂2 (s-power) (PLACEHOLDER)", "1/s"),
        Param("sigma3", "float", 1.0, "leakage σ3 of θ̂3 (r-power) (PLACEHOLDER)", "1/s"),
        Param("sigma4", "float", 0.0 if zero_s else 1.0, "leakage σ4 of θ̂3 (s-power) (PLACEHOLDER)", "1/s"),
        Param("gamma", "vector", [5.0, 5.0, 5.0, 5.0],
              "γ1..γ4 of Lemma 4, used only in T_d (PLACEHOLDER, paper: ≥ 5 implied)", "1/s"),
        Param("switch", "str", "sign", "robust term sgn(z): 'sign' (paper) or 'tanh' (tanh(z/ε))",
              choices=("sign", "tanh")),
        Param("epsilon", "float", 0.01, "ε of the tanh switch"),
        Param("adaptation", "str", "per_coordinate",
              "θ̂ per coordinate, or 'shared' scalar θ̂ with |z| read as ||z||₁ (RECONSTRUCTED)",
              choices=("per_coordinate", "shared")),
        Param("rbf_per_input", "int", 5, "RBF centres per input (PLACEHOLDER)"),
        Param("rbf_low", "float", -2.0, "lowest centre in every input (PLACEHOLDER)"),
        Param("rbf_high", "float", 2.0, "highest centre in every input (PLACEHOLDER)"),
        Param("rbf_width", "float", 2.0, "width w of every node, S = exp(−||Z−c||²/w²) (PLACEHOLDER)"),
        Param("rbf_layout", "str", "diagonal", "centre layout (see cosim.blocks.approximators.rbf)", choices=CENTRE_LAYOUTS),
        Param("theta0", "float", 0.0, "θ̂2(0) = θ̂3(0) (PLACEHOLDER)"),
        Param("x3_0", "vector", [0.0], "x3(0), shape (n,) or scalar (PLACEHOLDER: 0, i.e. u(0) = 0)"),
        Param("model", "str", "cart_pendulum", "nominal mechanical model for M(q) (cosim.blocks.models.mechanics)"),
        Param("model_parameters", "any", None, "constants of the model, e.g. {M: 10, m: 1, l: 1, g: 10}"),
    )


@register
@by_rows  # per-member model algebra: the one-run law on each row, bitwise
class PredefinedTimeNN(Block):
    """Predefined-time adaptive NN backstepping with constraint mapping (paper 001).

    Inputs ``q``, ``qd`` (measured position and velocity), ``r``, ``rd`` (reference
    q_d and q̇_d), each of size n. Outputs ``u`` (size n), the errors ``z1``, ``z2``,
    ``z3`` (size n), the estimates ``theta`` = [θ̂2, θ̂3] and ``Td`` =
    [T_d (formula), T_d (as reported, 3π/(2 k_r))] in s (0 where undefined). Continuous state
    [x3, θ̂2, θ̂3]. See the module docstring for the equations.
    """

    kind = "controller.predefined_time_nn"
    # a sweep may vary these per member (each row is a copy of its member's instance);
    # the others can change the state size or the ports
    member_params = ("a", "b", "c", *(f"k{i}" for i in range(1, 9)), "eta", "sigma1", "sigma2", "sigma3",
                     "sigma4", "gamma", "switch", "epsilon", "theta0", "x3_0", "model_parameters")
    params = _common_params(True, "tanh", zero_s=False)

    def setup(self) -> None:
        p = self.p
        n = p["n"]
        if n < 1:
            raise ConfigError(f"block '{self.name}': n must be >= 1", key=f"{self.name}.parameters.n")
        self.n = n
        self.a, self.b, self.c = (self._vec(k) for k in ("a", "b", "c"))
        self.x3_0 = self._vec("x3_0")
        for key in ("a", "b", "c"):
            if np.any(getattr(self, key) <= 0):
                raise ConfigError(f"block '{self.name}': {key} must be > 0", key=f"{self.name}.parameters.{key}")
        if not 0.0 < p["eta"] < 1.0:
            raise ConfigError(f"block '{self.name}': eta must be in (0, 1)", key=f"{self.name}.parameters.eta")
        if p["switch"] == "tanh" and p["epsilon"] <= 0:
            raise ConfigError(f"block '{self.name}': epsilon must be > 0", key=f"{self.name}.parameters.epsilon")
        self.r_pow, self.s_pow = 1.0 - p["eta"], 1.0 + p["eta"]
        self.k = np.array([p[f"k{i}"] for i in range(1, 9)])
        self.mech = mechanical_model(p["model"], p["model_parameters"], key=f"{self.name}.parameters.model")
        if self.mech.n != n:
            raise ConfigError(f"block '{self.name}': model {p['model']!r} has {self.mech.n} coordinates, n = {n}",
                              key=f"{self.name}.parameters.n")
        rbf = dict(per_input=p["rbf_per_input"], low=p["rbf_low"], high=p["rbf_high"],
                   width=p["rbf_width"], layout=p["rbf_layout"])
        self.net2 = GaussianRBF.evenly(2 * n, **rbf)
        self.net3 = GaussianRBF.evenly(3 * n, **rbf)
        self.n_theta = 1 if p["adaptation"] == "shared" else n
        self.bound = predefined_time_bound(self.k, p["gamma"], p["eta"])
        self.inputs = tuple(Port(nm, n, doc=d) for nm, d in (
            ("q", "measured position"), ("qd", "measured velocity"),
            ("r", "reference q_d"), ("rd", "reference velocity q̇_d")))
        self.outputs = (Port("u", n, doc="control input"), Port("z1", n, doc="error z1 = x1 − y_d"),
                        Port("z2", n, doc="error z2 = x2 − α1"), Port("z3", n, doc="error z3 = x3 − α2"),
                        Port("theta", 2 * self.n_theta, doc="[θ̂2, θ̂3]"),
                        Port("Td", 2, "s", doc="[T_d formula, T_d as reported]"),
                        Port("violated", 1, doc="1 from the first sample with |q_i| >= a_i or |q̇_i| >= b_i on, else 0"),
                        Port("input_gain", n, doc="∂u/∂x3 = c sech²(x3) (1 for u = x3): the factor of g in ż3's "
                                                  "input gain; 0 once u saturates"),
                        Port("z2_gain", n, "1/s", doc="|∂α2/∂z2| = k3 r |z2|^(r−1) + k4 s |z2|^(s−1) + k5: the "
                                                      "gain with which ż2 (and through it z3) enters α̇2, capped at 1e12"))
        self.n_continuous = n + 2 * self.n_theta
        self.feedthrough = True  # z1..z3 read q; u itself depends on the state x3 only
        self._violated = False

    def _vec(self, key: str) -> np.ndarray:
        v = np.asarray(self.p[key], dtype=float)
        if v.size == 1:
            return np.full(self.n, float(v.reshape(-1)[0]))
        if v.shape != (self.n,):
            raise ConfigError(f"block '{self.name}': {key} needs {self.n} elements, got {v.size}",
                              key=f"{self.name}.parameters.{key}")
        return v

    def exposed(self) -> dict[str, str]:
        return {"u": "u", "z1": "z1", "z2": "z2", "z3": "z3", "theta_hat": "theta", "T_d": "Td"}

    state_fields = ("_violated",)

    def start(self, t0: float) -> None:
        self._violated = False

    def initial_state(self) -> np.ndarray:
        return np.concatenate([self.x3_0, np.full(2 * self.n_theta, self.p["theta0"])])

    def _check_constraints(self, t: float) -> None:
        """Emit ``constraint_violated`` once, at the first sample outside the constraint set.

        The event's value names the state: i + 1 for q_i, n + i + 1 for q̇_i (first one out).
        After it the mapped states are clipped at ``_EDGE`` and every value is meaningless;
        metrics with ``until_event: constraint_violated`` stop there.
        The run is not yet ended here: see the marked line below (Block.end_run, branch h-fmupy).
        """
        if self._violated:
            return
        out = np.concatenate([np.abs(self.u.q) >= self.a, np.abs(self.u.qd) >= self.b])
        if out.any():
            self._violated = True
            self.emit(t, "constraint_violated", float(np.argmax(out) + 1))
            # the paper's claims hold inside the constraint set only: the run ends here
            # (runs.parquet: end_reason constraint_violated, end_time t)
            self.end_run(t, "constraint_violated")

    # ------------------------------------------------------------ the law
    def _switch(self, z: np.ndarray) -> np.ndarray:
        if self.p["switch"] == "tanh":
            return np.tanh(z / self.p["epsilon"])
        return np.sign(z)

    def _input(self, x3: np.ndarray) -> np.ndarray:
        return self.c * np.tanh(x3) if self.p["input_mapping"] == "tanh" else x3.copy()

    def _map(self, q: np.ndarray, qd: np.ndarray, r: np.ndarray, rd: np.ndarray) -> tuple[np.ndarray, ...]:
        """x1, x2, y_d, ẏ_d, f1 and the row scale of g (1 without the state mapping)."""
        if not self.p["state_mapping"]:
            return q, qd, r, rd, qd, np.ones(self.n)
        a, b = self.a, self.b
        qa = np.clip(q / a, -_EDGE, _EDGE)
        qb = np.clip(qd / b, -_EDGE, _EDGE)
        ra = np.clip(r / a, -_EDGE, _EDGE)
        x1, x2, yd = np.arctanh(qa), np.arctanh(qb), np.arctanh(ra)
        yd_dot = rd / (a * (1.0 - ra**2))
        f1 = b * qb / (a * (1.0 - qa**2))  # = (b/a) tanh(x2) / (1 - tanh² x1)
        return x1, x2, yd, yd_dot, f1, 1.0 / (b * (1.0 - qb**2))

    def law(self, xc: np.ndarray) -> dict[str, Any]:
        """Everything of one evaluation of the law at continuous state ``xc`` (inputs as bound)."""
        n, nt, k = self.n, self.n_theta, self.k
        rp, sp, p = self.r_pow, self.s_pow, self.p
        x3 = xc[:n]
        th2, th3 = xc[n:n + nt], xc[n + nt:n + 2 * nt]
        q, qd = self.u.q, self.u.qd
        x1, x2, yd, yd_dot, f1, row = self._map(q, qd, self.u.r, self.u.rd)
        z1 = x1 - yd
        alpha1 = -f1 + yd_dot - k[0] * sig(z1, rp) - k[1] * sig(z1, sp) + x2
        z2 = x2 - alpha1
        g = row[:, None] * np.linalg.inv(self.mech.inertia(q))
        u = self._input(x3)
        psi2 = self.net2.regressor_norm(np.concatenate([x1, x2]))
        # alpha2 = rest + x3, so z3 = x3 - alpha2 = -rest: written without the cancellation,
        # which reads exactly 0 once x3 winds up to ~1e16
        rest = (-self._switch(z2) * th2 * psi2 - g @ u - k[2] * sig(z2, rp) - k[3] * sig(z2, sp)
                - k[4] * z2 - z1)
        z3 = -rest
        psi3 = self.net3.regressor_norm(np.concatenate([x1, x2, x3]))
        v = -self._switch(z3) * th3 * psi3 - k[5] * sig(z3, rp) - k[6] * sig(z3, sp) - k[7] * z3 - z2
        e2 = np.abs(z2).sum(keepdims=True) if nt == 1 else z2
        e3 = np.abs(z3).sum(keepdims=True) if nt == 1 else z3
        dth2 = norm_rate(th2, e2, psi2, p["sigma1"], p["sigma2"], rp, sp)
        dth3 = norm_rate(th3, e3, psi3, p["sigma3"], p["sigma4"], rp, sp)
        return {"u": u, "z1": z1, "z2": z2, "z3": z3, "v": v, "dth2": dth2, "dth3": dth3, "x3": x3}

    def _mechanisms(self, x3: np.ndarray, z2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """∂u/∂x3 and |∂α2/∂z2| (see the ports ``input_gain`` and ``z2_gain``).

        sech²(x) is written as 4 e^(−2|x|) / (1 + e^(−2|x|))², which stays exact where
        1 − tanh²(x) rounds to 0 (|x| > 19) and cannot overflow.
        """
        if self.p["input_mapping"] == "tanh":
            e = np.exp(-2.0 * np.abs(x3))
            gain_u = self.c * 4.0 * e / (1.0 + e) ** 2
        else:
            gain_u = np.ones(self.n)
        k, az = self.k, np.abs(z2)
        with np.errstate(divide="ignore"):  # |z2|^(r−1) is +inf at z2 = 0 exactly
            gain_z2 = k[2] * self.r_pow * az ** (self.r_pow - 1.0) + k[3] * self.s_pow * az ** (self.s_pow - 1.0) + k[4]
        return gain_u, np.minimum(gain_z2, _GAIN_CAP)

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        s = self.law(x)
        return np.concatenate([s["v"], s["dth2"], s["dth3"]])

    def output(self, t: float) -> None:
        s = self.law(self.x)
        self.y.u[:] = s["u"]
        self.y.z1[:] = s["z1"]
        self.y.z2[:] = s["z2"]
        self.y.z3[:] = s["z3"]
        self.y.theta[:] = self.x[self.n:]
        td = np.array([self.bound.T_d, self.bound.T_d_paper])
        self.y.Td[:] = np.where(np.isfinite(td), td, 0.0)  # the bus must stay finite
        self._check_constraints(t)
        self.y.violated[0] = 1.0 if self._violated else 0.0
        self.y.input_gain[:], self.y.z2_gain[:] = self._mechanisms(s["x3"], s["z2"])


@register
class FiniteTimeNN(PredefinedTimeNN):
    """Finite-time adaptive NN backstepping comparator: no constraint mapping, sig^r terms only.

    The same three steps as ``controller.predefined_time_nn`` with x1 = q, x2 = q̇,
    u = x3 (no tanh bound) and k2 = k4 = k7 = σ2 = σ4 = 0 by default
    (RECONSTRUCTED comparator of paper 001: reference [47] cannot be identified).
    ``Td[0]`` is reported as 0 (no s-power terms, so no predefined-time bound).
    """

    kind = "controller.finite_time_nn"
    params = _common_params(False, "identity", zero_s=True)
