"""Element-wise math for vectorised blocks that equals the one-run path bitwise.

numpy's ``exp``, ``tanh``, ``sinh`` and ``**`` are not libm's: on this machine they
differ from :mod:`math` by an ulp on a few per cent of the inputs, and a one-run
block computes with :mod:`math`, that is with this process's libm. A vectorised block
therefore evaluates transcendental functions with the same libm functions called on
every element from C (``csrc/member_math.c`` through :mod:`cosim.blocks.member_c`:
a few ns per element, one call per array) and only the arithmetic (+, -, *, /, abs,
which IEEE 754 fixes) with numpy. ``rowdot`` equals ``np.dot`` of each row (checked by
tests/blocks/test_vectorised.py): plain products and sums do not, BLAS fuses them.

Overflow gives ``inf`` (and ``cos``/``sin`` of ``inf`` NaN) where :mod:`math` raises: a
member whose value overflows is then caught by the master's non-finite check and re-run
alone on the one-run path, where the block raises as it always did.
"""

from __future__ import annotations

import numpy as np

from cosim.blocks.member_c import ELEMENTWISE, library



def _apply(name: str, a: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(a, dtype=np.float64)
    out = np.empty_like(arr)
    library().apply(ELEMENTWISE[name], arr, out)  # built on first use, not at import
    return out if out.ndim == np.ndim(a) else out.reshape(np.shape(a))


def exp(a: np.ndarray) -> np.ndarray:
    """``math.exp`` of every element."""
    return _apply("exp", a)


def tanh(a: np.ndarray) -> np.ndarray:
    """``math.tanh`` of every element."""
    return _apply("tanh", a)


def cos(a: np.ndarray) -> np.ndarray:
    """``math.cos`` of every element."""
    return _apply("cos", a)


def sin(a: np.ndarray) -> np.ndarray:
    """``math.sin`` of every element."""
    return _apply("sin", a)


def sinh(a: np.ndarray) -> np.ndarray:
    """``math.sinh`` of every element."""
    return _apply("sinh", a)


def power(a: np.ndarray, p: float) -> np.ndarray:
    """``a ** p`` of every element with Python's float power (libm ``pow``), a >= 0."""
    arr = np.ascontiguousarray(a, dtype=np.float64)
    out = np.empty_like(arr)
    library().power(arr, float(p), out)
    return out if out.ndim == np.ndim(a) else out.reshape(np.shape(a))


def rowdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.dot(a[m], b[m])`` for every row m of two (N, k) arrays, shape (N,)."""
    return (a[:, None, :] @ b[:, :, None])[:, 0, 0]
