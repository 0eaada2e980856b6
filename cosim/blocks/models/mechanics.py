"""Nominal models M(q) q̈ + C(q, q̇) q̇ + G(q) = u of mechanical plants, for controllers.

A controller that needs the inertia matrix (or the whole model, for computed
torque) names a model and its constants as block parameters, e.g.
``model: cart_pendulum`` and ``model_parameters: {M: 10, m: 1, l: 1, g: 10}``;
:func:`mechanical_model` builds it. Add a plant by adding a class with
``n``, ``inertia``, ``coriolis`` and ``gravity`` and an entry in ``MODELS``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from cosim.errors import ConfigError


class MechanicalModel(Protocol):
    """What a controller reads from a mechanical model with n generalized coordinates."""

    n: int

    def inertia(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (n, n), symmetric positive definite."""

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C(q, q̇), shape (n, n)."""

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q), shape (n,)."""


@dataclass(frozen=True)
class CartPendulum:
    """Vehicle with an inverted pendulum hinged at its centre, q = [x (m), θ (rad)].

    θ is measured from the horizontal (π/2 upright); u = [F (N), τ (N·m)].

    Parameters
    ----------
    M, m : float
        Cart and pendulum mass, kg.
    l : float
        Pendulum length, m.
    g : float
        Gravity, m/s².
    form : {"lagrangian", "literal"}
        ``lagrangian``: M12 = −m l sin θ, C12 = −m l θ̇ cos θ (consistent with
        G = m g l cos θ); ``literal``: the matrices as printed in paper 001,
        M12 = m l sin θ, C12 = m l θ̇ sin θ. Same as the FMU's ``model`` 0 / 1.
    """

    M: float = 10.0
    m: float = 1.0
    l: float = 1.0
    g: float = 10.0
    form: str = "lagrangian"
    n: int = 2

    def __post_init__(self) -> None:
        if self.form not in ("lagrangian", "literal"):
            raise ConfigError(f"cart_pendulum form must be 'lagrangian' or 'literal', got {self.form!r}")

    def inertia(self, q: np.ndarray) -> np.ndarray:
        sgn = 1.0 if self.form == "literal" else -1.0
        m12 = sgn * self.m * self.l * np.sin(q[1])
        return np.array([[self.M + self.m, m12], [m12, self.m * self.l**2]])

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        if self.form == "literal":
            c12 = self.m * self.l * qd[1] * np.sin(q[1])
        else:
            c12 = -self.m * self.l * qd[1] * np.cos(q[1])
        return np.array([[0.0, c12], [0.0, 0.0]])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return np.array([0.0, self.m * self.g * self.l * np.cos(q[1])])


MODELS: dict[str, type] = {"cart_pendulum": CartPendulum}
"""Model name -> class taking the model constants as keyword arguments."""


def mechanical_model(name: str, parameters: dict[str, Any] | None = None,
                     key: str | None = None) -> MechanicalModel:
    """Build the named model with its constants; ConfigError names unknown models/constants."""
    cls = MODELS.get(name)
    if cls is None:
        raise ConfigError(f"unknown mechanical model {name!r}; known: {', '.join(MODELS)}", key=key)
    params = dict(parameters or {})
    fields = set(cls.__dataclass_fields__) - {"n"}
    unknown = sorted(set(params) - fields)
    if unknown:
        raise ConfigError(f"mechanical model {name!r} has no constant {', '.join(unknown)}; "
                          f"constants: {', '.join(sorted(fields))}", key=key)
    return cls(**params)
