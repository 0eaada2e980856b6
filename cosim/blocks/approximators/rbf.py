"""Gaussian radial basis function (RBF) networks and the adaptive laws built on them.

A network of ``m`` nodes on an input ``Z`` of dimension ``d`` has the regressor

    S_j(Z) = exp(-||Z - c_j||² / w_j²),   j = 1..m,

with centres ``c_j`` (rows of an (m, d) array) and widths ``w_j`` (the convention
of Ge & Wang's adaptive NN control: the width divides the squared distance, no
factor 2). An approximation ``F(Z) ≈ Wᵀ S(Z)`` is learnt online either through
the weights (``weight_rate``) or, as in the "minimal learning parameter" designs,
through one scalar ``θ̂ ≈ ||W||`` that multiplies ``||S(Z)||`` (``norm_rate``).

This module is pure numpy: blocks and other studies import it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.errors import ConfigError

CENTRE_LAYOUTS = ("diagonal", "grid")
"""``diagonal``: node j sits at (c_j, ..., c_j) for every input (m = nodes per input);
``grid``: the tensor product of the per-input centres (m = nodes ** d)."""


def sig(z: np.ndarray | float, p: float) -> np.ndarray:
    """Signed power sig^p(z) = |z|^p sign(z), elementwise (dimensionless)."""
    z = np.asarray(z, dtype=float)
    return np.sign(z) * np.abs(z) ** p


def centre_array(n_inputs: int, per_input: int, low: float, high: float,
                 layout: str = "diagonal") -> np.ndarray:
    """Centres spread evenly on [low, high] in every input.

    Parameters
    ----------
    n_inputs : int
        Input dimension d.
    per_input : int
        Centres per input (>= 1; a single centre sits at the midpoint).
    low, high : float
        Range of the centres in every input, unit of the input.
    layout : {"diagonal", "grid"}
        See :data:`CENTRE_LAYOUTS`.

    Returns
    -------
    ndarray, shape (m, n_inputs)
    """
    if n_inputs < 1 or per_input < 1:
        raise ConfigError(f"RBF needs n_inputs >= 1 and per_input >= 1, got {n_inputs}, {per_input}")
    if layout not in CENTRE_LAYOUTS:
        raise ConfigError(f"unknown RBF centre layout {layout!r}; choose from {', '.join(CENTRE_LAYOUTS)}")
    axis = np.linspace(low, high, per_input) if per_input > 1 else np.array([0.5 * (low + high)])
    if layout == "diagonal":
        return np.repeat(axis[:, None], n_inputs, axis=1)
    mesh = np.meshgrid(*([axis] * n_inputs), indexing="ij")
    return np.stack([g.ravel() for g in mesh], axis=1)


@dataclass(frozen=True)
class GaussianRBF:
    """A Gaussian RBF network's regressor S(Z).

    Parameters
    ----------
    centres : ndarray, shape (m, d)
        Node centres, unit of the input.
    widths : ndarray, shape (m,)
        Node widths w_j > 0, unit of the input.
    """

    centres: np.ndarray
    widths: np.ndarray

    def __post_init__(self) -> None:
        c = np.atleast_2d(np.asarray(self.centres, dtype=float))
        w = np.broadcast_to(np.asarray(self.widths, dtype=float), (c.shape[0],)).copy()
        if np.any(~(w > 0)):
            raise ConfigError(f"RBF widths must be > 0, got {self.widths!r}")
        object.__setattr__(self, "centres", c)
        object.__setattr__(self, "widths", w)
        object.__setattr__(self, "_inv_w2", 1.0 / w**2)

    @classmethod
    def evenly(cls, n_inputs: int, per_input: int = 5, low: float = -2.0, high: float = 2.0,
               width: float = 2.0, layout: str = "diagonal") -> "GaussianRBF":
        """Network with :func:`centre_array` centres and one common width."""
        c = centre_array(n_inputs, per_input, low, high, layout)
        return cls(c, np.full(c.shape[0], float(width)))

    @property
    def n_nodes(self) -> int:
        """Number of nodes m."""
        return int(self.centres.shape[0])

    @property
    def n_inputs(self) -> int:
        """Input dimension d."""
        return int(self.centres.shape[1])

    def regressor(self, z: np.ndarray) -> np.ndarray:
        """S(Z), shape (m,), each entry in (0, 1]; ``z`` has shape (d,)."""
        z = np.asarray(z, dtype=float)
        if z.shape != (self.n_inputs,):
            raise ValueError(f"RBF input has shape {z.shape}, expected ({self.n_inputs},)")
        d2 = np.sum((z[None, :] - self.centres) ** 2, axis=1)
        return np.exp(-d2 * self._inv_w2)

    def regressor_norm(self, z: np.ndarray) -> float:
        """||S(Z)||₂ (the only quantity the minimal-learning-parameter laws use)."""
        return float(np.linalg.norm(self.regressor(z)))

    def approximate(self, weights: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Wᵀ S(Z) for weights of shape (m,) or (m, p); returns shape () or (p,)."""
        return np.asarray(weights, dtype=float).T @ self.regressor(z)


def norm_rate(theta: np.ndarray, z: np.ndarray, s_norm: float, sigma_r: float, sigma_s: float,
              r: float, s: float) -> np.ndarray:
    """Predefined-time norm-estimate law dθ̂/dt = |z| ||S|| − σ_r sig^r(θ̂) − σ_s sig^s(θ̂).

    Parameters
    ----------
    theta : ndarray, shape (n,)
        Current estimates θ̂ of ||W|| (one per channel).
    z : ndarray, shape (n,)
        Error of each channel.
    s_norm : float
        ||S(Z)|| of the network.
    sigma_r, sigma_s : float
        Leakage gains of the r- and s-power terms (1/s).
    r, s : float
        Powers 0 < r < 1 < s.

    Returns
    -------
    ndarray, shape (n,)
        dθ̂/dt. The signed powers keep the law defined if θ̂ dips below 0 numerically.
    """
    return np.abs(z) * s_norm - sigma_r * sig(theta, r) - sigma_s * sig(theta, s)


def weight_rate(weights: np.ndarray, regressor: np.ndarray, z: np.ndarray, gamma: float,
                sigma: float) -> np.ndarray:
    """σ-modification weight law dŴ/dt = Γ (S(Z) zᵀ − σ Ŵ).

    Parameters
    ----------
    weights : ndarray, shape (m,) or (m, p)
    regressor : ndarray, shape (m,)
        S(Z).
    z : float or ndarray, shape (p,)
        Error(s) driving the law.
    gamma : float
        Adaptation gain Γ (scalar).
    sigma : float
        Leakage σ >= 0.

    Returns
    -------
    ndarray, shape of ``weights``
    """
    w = np.asarray(weights, dtype=float)
    grad = np.outer(regressor, np.atleast_1d(z)).reshape(w.shape)
    return gamma * (grad - sigma * w)
