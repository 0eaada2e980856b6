"""The compiled member-axis kernels of ``csrc/member_math.c``, built on first use.

A small CPython extension module (a call costs well under a microsecond; ctypes
costs several, which on (N,) arrays of a hundred members is the whole saving).

Built by :func:`cosim.native.extension_module` as the stepper's call module is, into the same cache
folder (``COSIM_CACHE``, else ``<repo>/.fmu-cache``), keyed by the hash of the source,
the compiler, the flags and the interpreter's extension suffix, written atomically.

The flags matter: ``-std=c99 -ffp-contract=off`` and no ``-ffast-math``, so that each
``+ - * /`` of the C source is the IEEE 754 operation Python performs on floats, and
the transcendental functions are the libm ones Python's :mod:`math` calls.
"""

from __future__ import annotations

import ctypes
from ctypes import c_double, c_int, c_void_p
from pathlib import Path
from types import ModuleType

import numpy as np

from cosim import native

_SOURCE = Path(__file__).with_name("csrc") / "member_math.c"
CFLAGS = (*native.CFLAGS, "-ffp-contract=off", "-fno-fast-math")
_LIB: ModuleType | None = None
# function codes of cm_apply
ELEMENTWISE = {"exp": 0, "cos": 1, "sin": 2, "tanh": 3, "sinh": 4}


class NbConst(ctypes.Structure):
    """``NbConst`` of csrc/member_math.c: the controller.nussbaum_dsc constants, by pointer."""

    _fields_ = [("n", c_int), ("nodes", c_int), ("comp", c_int), ("literal", c_int), ("smooth", c_int),
                ("nussbaum", c_int),
                ("p_ft", c_double), ("eps_s", c_double), ("mu0", c_double), ("iota", c_double),
                ("o", c_double), ("beta", c_double), ("lam", c_double), ("sigma", c_double),
                ("c2", c_void_p), ("dc2", c_void_p), ("neg_k2", c_void_p), ("nn", c_void_p), ("tau", c_void_p),
                ("k", c_void_p), ("c", c_void_p), ("gamma", c_void_p), ("kappa", c_void_p), ("l", c_void_p),
                ("inv2a2", c_void_p)]


NB_MAX = 16  # NB_MAX of csrc/member_math.c: more stages than this use the numpy law


def library() -> ModuleType:
    """The compiled kernels, the extension module ``_member_math`` (built once per source hash)."""
    global _LIB
    if _LIB is None:
        _LIB = native.extension_module(_SOURCE, "_member_math", "member-axis kernels", CFLAGS)
    return _LIB


def rows(a: np.ndarray) -> tuple[int, int]:
    """(address, row stride in doubles) of a 2-D float64 array whose rows are contiguous."""
    return a.ctypes.data, a.strides[0] // 8


def row_contiguous(a: np.ndarray) -> np.ndarray:
    """``a`` as float64 with contiguous rows (a copy only where it has to be)."""
    if a.dtype != np.float64 or a.ndim != 2 or (a.shape[1] > 1 and a.strides[1] != 8) or a.strides[0] % 8:
        return np.ascontiguousarray(a, dtype=np.float64).reshape(a.shape[0], -1)
    return a
