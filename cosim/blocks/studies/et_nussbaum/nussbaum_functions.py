"""Nussbaum-type functions N(ξ): sup and inf of (1/ξ)∫₀^ξ N(s) ds are +∞ and -∞.

The paper uses "a product of an increasing function and a trigonometric one"
(spec-000 item 8; the exact choice was lost). Both candidates are even in ξ
times a cosine, so N(0) decides the first sign the controller tries:
``exp_cos`` starts at N(0) = 1, ``sq_cos`` at N(0) = 0.
"""

from __future__ import annotations

import math
from typing import Callable

NussbaumFn = Callable[[float], float]


def exp_cos(xi: float) -> float:
    """N(ξ) = exp(ξ²) cos(πξ/2) (dimensionless; overflows beyond |ξ| ≈ 26)."""
    return math.exp(xi * xi) * math.cos(0.5 * math.pi * xi)


def sq_cos(xi: float) -> float:
    """N(ξ) = ξ² cos(ξ) (dimensionless; polynomial growth, numerically safer)."""
    return xi * xi * math.cos(xi)


NUSSBAUM_FUNCTIONS: dict[str, NussbaumFn] = {"exp_cos": exp_cos, "sq_cos": sq_cos}
