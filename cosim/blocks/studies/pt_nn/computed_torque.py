"""Computed-torque PD control on a nominal mechanical model (a well-known reference)."""

from __future__ import annotations

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.models.mechanics import mechanical_model
from cosim.blocks.member_rows import by_rows
from cosim.blocks.registry import register
from cosim.errors import ConfigError


@register
@by_rows  # per-member model algebra: the one-run law on each row, bitwise
class ComputedTorquePD(Block):
    """Computed torque u = M(q)(q̈_d − Kd ė − Kp e) + C(q, q̇) q̇ + G(q), e = q − q_d.

    Inputs ``q``, ``qd`` (measured), ``r``, ``rd``, ``rdd`` (reference q_d, q̇_d, q̈_d),
    each of size n; outputs ``u`` and the errors ``e``, ``ed`` (size n). With the
    exact model the error obeys ë + Kd ė + Kp e = 0 (no disturbance). The optional
    ``u_max`` clips u elementwise (not clipped by default).
    """

    kind = "controller.computed_torque_pd"
    member_params = ("Kp", "Kd", "u_max", "model_parameters")  # per member: each row copies its own
    params = (
        Param("n", "int", 2, "number of generalized coordinates"),
        Param("Kp", "vector", [25.0], "proportional gains, shape (n,) or scalar (PLACEHOLDER)", "1/s²"),
        Param("Kd", "vector", [10.0], "derivative gains, shape (n,) or scalar (PLACEHOLDER)", "1/s"),
        Param("u_max", "vector", None, "optional elementwise bound |u| <= u_max", "unit of u"),
        Param("model", "str", "cart_pendulum", "nominal mechanical model (cosim.blocks.models.mechanics)"),
        Param("model_parameters", "any", None, "constants of the model"),
    )

    def setup(self) -> None:
        n = self.p["n"]
        self.n = n
        self.Kp, self.Kd = self._vec("Kp"), self._vec("Kd")
        self.u_max = None if self.p["u_max"] is None else self._vec("u_max")
        self.mech = mechanical_model(self.p["model"], self.p["model_parameters"],
                                     key=f"{self.name}.parameters.model")
        if self.mech.n != n:
            raise ConfigError(f"block '{self.name}': model has {self.mech.n} coordinates, n = {n}",
                              key=f"{self.name}.parameters.n")
        self.inputs = tuple(Port(nm, n) for nm in ("q", "qd", "r", "rd", "rdd"))
        self.outputs = (Port("u", n, doc="control input"), Port("e", n, doc="q − q_d"),
                        Port("ed", n, doc="q̇ − q̇_d"))
        self.feedthrough = True

    def _vec(self, key: str) -> np.ndarray:
        v = np.asarray(self.p[key], dtype=float).reshape(-1)
        if v.size == 1:
            return np.full(self.n, v[0])
        if v.size != self.n:
            raise ConfigError(f"block '{self.name}': {key} needs {self.n} elements, got {v.size}",
                              key=f"{self.name}.parameters.{key}")
        return v

    def output(self, t: float) -> None:
        q, qd = self.u.q, self.u.qd
        e, ed = q - self.u.r, qd - self.u.rd
        acc = self.u.rdd - self.Kd * ed - self.Kp * e
        u = self.mech.inertia(q) @ acc + self.mech.coriolis(q, qd) @ qd + self.mech.gravity(q)
        if self.u_max is not None:
            u = np.clip(u, -self.u_max, self.u_max)
        self.y.u[:] = u
        self.y.e[:] = e
        self.y.ed[:] = ed
