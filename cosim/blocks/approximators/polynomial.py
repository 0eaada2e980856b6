"""Polynomial activation functions phi(chi) given as monomial exponent vectors (data, not code).

``[[2,0,0,0], [0,2,0,0], [1,0,1,0]]`` is phi = [chi1^2, chi2^2, chi1 chi3].
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cosim.errors import ConfigError


class PolynomialBasis:
    """phi_i(chi) = prod_j chi_j ** E[i, j] for an integer exponent matrix E (l x N).

    Parameters
    ----------
    exponents : array_like of int, shape (l, N)
        One row per neuron; non-negative integers.
    """

    def __init__(self, exponents: Any) -> None:
        E = np.asarray(exponents)
        if E.ndim != 2 or E.size == 0:
            raise ConfigError(f"basis must be a non-empty list of exponent vectors, got shape {E.shape}")
        if not np.all(np.equal(np.mod(E, 1), 0)) or np.any(E < 0):
            raise ConfigError("basis exponents must be non-negative integers")
        self.E = E.astype(int)
        self.size, self.dim = self.E.shape
        # d phi_i / d chi_j = E[i, j] chi^(E[i] - e_j): exponents of the derivative monomials
        self._Ed = self.E[:, None, :] - np.eye(self.dim, dtype=int)[None, :, :]
        self._Ed = np.maximum(self._Ed, 0)

    def value(self, chi: np.ndarray) -> np.ndarray:
        """phi(chi), shape (l,)."""
        # np.multiply.reduce: what np.prod calls, without its Python wrappers
        return np.multiply.reduce(np.power(chi[None, :], self.E), axis=1)

    def gradient(self, chi: np.ndarray) -> np.ndarray:
        """Jacobian d phi / d chi, shape (l, N)."""
        return self.E * np.multiply.reduce(np.power(chi[None, None, :], self._Ed), axis=2)

    def labels(self) -> list[str]:
        """Human-readable monomials, e.g. 'chi1^2', 'chi1*chi3'."""
        out = []
        for row in self.E:
            terms = [f"chi{j + 1}" + (f"^{e}" if e > 1 else "") for j, e in enumerate(row) if e]
            out.append("*".join(terms) or "1")
        return out
