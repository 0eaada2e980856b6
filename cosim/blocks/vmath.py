"""Element-wise math for vectorised blocks that equals the one-run path bitwise.

numpy's ``exp``, ``tanh``, ``sinh`` and ``**`` are not libm's: on this machine they
differ from :mod:`math` by an ulp on a few per cent of the inputs, and a one-run
block computes with :mod:`math`. A vectorised block therefore evaluates
transcendental functions with :mod:`math` over the flattened array (``map`` keeps
that at tens of ns per element) and only the arithmetic (+, -, *, /, abs, which
IEEE 754 fixes) with numpy. ``rowdot`` equals ``np.dot`` of each row (checked by
tests/blocks/test_vectorised.py): plain products and sums do not, BLAS fuses them.

Overflow gives ``inf`` where :mod:`math` raises: a member whose value overflows is
then caught by the master's non-finite check and re-run alone on the one-run path,
where the block raises as it always did.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

_INF = float("inf")


def _apply(fn: Callable[[float], float], a: np.ndarray) -> np.ndarray:
    flat = a.ravel().tolist()
    try:
        out = list(map(fn, flat))
    except OverflowError:  # rare: element by element, inf for the overflowing ones
        out = [_safe(fn, v) for v in flat]
    return np.array(out, dtype=float).reshape(a.shape)


def _safe(fn: Callable[[float], float], v: float) -> float:
    try:
        return fn(v)
    except OverflowError:
        return math.copysign(_INF, v) if fn is math.sinh else _INF


def exp(a: np.ndarray) -> np.ndarray:
    """``math.exp`` of every element."""
    return _apply(math.exp, a)


def tanh(a: np.ndarray) -> np.ndarray:
    """``math.tanh`` of every element."""
    return _apply(math.tanh, a)


def cos(a: np.ndarray) -> np.ndarray:
    """``math.cos`` of every element."""
    return _apply(math.cos, a)


def sin(a: np.ndarray) -> np.ndarray:
    """``math.sin`` of every element."""
    return _apply(math.sin, a)


def sinh(a: np.ndarray) -> np.ndarray:
    """``math.sinh`` of every element."""
    return _apply(math.sinh, a)


def power(a: np.ndarray, p: float) -> np.ndarray:
    """``a ** p`` of every element with Python's float power (libm ``pow``), a >= 0."""
    flat = a.ravel().tolist()
    try:
        out = [v ** p for v in flat]
    except OverflowError:
        out = [_safe(lambda x: x ** p, v) for v in flat]
    return np.array(out, dtype=float).reshape(a.shape)


def rowdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.dot(a[m], b[m])`` for every row m of two (N, k) arrays, shape (N,)."""
    return (a[:, None, :] @ b[:, :, None])[:, 0, 0]
