"""Nominal affine models x' = f(x) + g(x) u used by model-based blocks (critic, observer, LQR).

A model is named in a pipeline (``model: affine2``) with optional coefficient
overrides (``model_params: {g: [-0.9, -0.4]}``):

    affine2   : paper 002 Example 1, n = 2, m = 1,
                f = [-0.5 x1 + x2 (1 + 0.5 x2^2); -0.8 (x1 + x2) + 0.5 x2 (1 - 0.3 x2^2)],
                g = [g1; g2] (default [-0.9; -0.4])
    robot_arm : paper 002 Example 2 (single-link arm), n = 2, m = 1,
                f = [x2; -(D/J) x2 - (M g0 L / J) sin x1], g = [0; 1/J]
    linear    : f = A x, g = B (any n, m)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from cosim.errors import ConfigError

MODEL_NAMES = ("affine2", "robot_arm", "linear")


@dataclass(frozen=True)
class AffineModel:
    """x' = f(x) + g(x) u with n states and m inputs.

    Attributes
    ----------
    name : str
    n, m : int
    f : callable
        x (n,) -> (n,).
    g : callable
        x (n,) -> (n, m).
    g_constant : ndarray or None
        The (n, m) array ``g`` returns whatever x when g does not depend on x (all three
        models), else None: a block may take it once instead of calling ``g`` per step.
    f_pair : callable or None
        n = 2 only: ``f_pair(x1, x2) -> (f1, f2)`` on Python floats, the very operations of
        ``f`` (``f(x) == np.array(f_pair(x[0], x[1]))`` bitwise), without an array.
    """

    name: str
    n: int
    m: int
    f: Callable[[np.ndarray], np.ndarray]
    g: Callable[[np.ndarray], np.ndarray]
    g_constant: np.ndarray | None = None
    f_pair: Callable[[float, float], tuple[float, float]] | None = None

    def jacobian(self, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
        """df/dx at x by central differences, shape (n, n)."""
        J = np.empty((self.n, self.n))
        for j in range(self.n):
            e = np.zeros(self.n)
            e[j] = h
            J[:, j] = (self.f(x + e) - self.f(x - e)) / (2 * h)
        return J


def _pair(x: np.ndarray) -> tuple[float, float]:
    """x[0], x[1] of a 2-state as Python floats (a (2,) array, or any indexable pair)."""
    if type(x) is np.ndarray and x.shape == (2,):
        return x.tolist()  # type: ignore[return-value]
    return x[0], x[1]


def _take(params: dict[str, Any], defaults: dict[str, Any], where: str) -> dict[str, Any]:
    unknown = sorted(set(params) - set(defaults))
    if unknown:
        raise ConfigError(f"model_params has unknown keys {unknown}; allowed {sorted(defaults)}", key=where)
    return {**defaults, **params}


def affine_model(name: str, params: dict[str, Any] | None = None, where: str = "model") -> AffineModel:
    """The named nominal model with ``params`` overriding its coefficients.

    Raises
    ------
    ConfigError
        Unknown name or coefficient, or inconsistent matrix shapes.
    """
    params = dict(params or {})
    if name == "affine2":
        p = _take(params, {"g": [-0.9, -0.4]}, where)
        gvec = np.asarray(p["g"], dtype=float).reshape(2, 1)

        def f_pair(x1: float, x2: float) -> tuple[float, float]:
            # Python floats: the same IEEE operations as on numpy scalars, without their overhead
            return (-0.5 * x1 + x2 * (1.0 + 0.5 * x2 * x2),
                    -0.8 * (x1 + x2) + 0.5 * x2 * (1.0 - 0.3 * x2 * x2))

        def f(x: np.ndarray) -> np.ndarray:
            return np.array(f_pair(*_pair(x)))

        return AffineModel(name, 2, 1, f, lambda x: gvec, gvec, f_pair)
    if name == "robot_arm":
        p = _take(params, {"D": 2.0, "M": 10.0, "J": 10.0, "g0": 9.81, "L": 0.5}, where)
        a, b = p["D"] / p["J"], p["M"] * p["g0"] * p["L"] / p["J"]
        gmat = np.array([[0.0], [1.0 / p["J"]]])

        def f_pair(x1: float, x2: float) -> tuple[float, float]:
            # np.sin (not math.sin): numpy's sine, on a float as on an array element
            return (x2, -a * x2 - b * np.sin(x1))

        def f(x: np.ndarray) -> np.ndarray:
            return np.array(f_pair(*_pair(x)))

        return AffineModel(name, 2, 1, f, lambda x: gmat, gmat, f_pair)
    if name == "linear":
        p = _take(params, {"A": None, "B": None}, where)
        if p["A"] is None or p["B"] is None:
            raise ConfigError("model 'linear' needs model_params A and B", key=where)
        A = np.atleast_2d(np.asarray(p["A"], dtype=float))
        B = np.asarray(p["B"], dtype=float).reshape(A.shape[0], -1)
        if A.shape[0] != A.shape[1]:
            raise ConfigError(f"model 'linear': A must be square, got {A.shape}", key=where)
        return AffineModel(name, A.shape[0], B.shape[1], lambda x: A @ x, lambda x: B, B)
    raise ConfigError(f"unknown model {name!r}; known: {', '.join(MODEL_NAMES)}", key=where)
