"""The compiled held integrators of ``csrc/held_math.c`` and numpy's BLAS functions they call.

A held integrator (:meth:`cosim.blocks.base.Block.held_integrator`) advances one block's
continuous state over a communication step in one call. Where the block's Python law
makes its small matrix products through numpy (``ndarray.dot``: BLAS ``dgemv`` and
``ddot``), the C law calls the very BLAS functions numpy calls, through their addresses
in numpy's own BLAS library, with numpy's arguments (:func:`numpy_blas`); so the doubles
are the same whatever that BLAS does inside (fused multiply-adds, blocking). Where that
library cannot be found and checked, :func:`numpy_blas` is None and the blocks offer no
held integrator (the master's stage loop runs the Python law).

Built by :func:`cosim.native.extension_module` into the cache folder (``COSIM_CACHE``,
else ``<repo>/.fmu-cache``), keyed by the hash of the source, the compiler, the flags and
the interpreter's extension suffix. The flags matter: ``-std=c99 -ffp-contract=off`` and
no ``-ffast-math``, so that each ``+ - * /`` of the C source is the IEEE 754 operation
Python performs on floats.
"""

from __future__ import annotations

import ctypes
import sys
from ctypes import c_double, c_long, c_void_p
from functools import partial
from pathlib import Path
from types import ModuleType
from typing import Callable, NamedTuple

import numpy as np

from cosim import native
from cosim.errors import CosimError

_SOURCE = Path(__file__).with_name("csrc") / "held_math.c"
CFLAGS = (*native.CFLAGS, "-ffp-contract=off", "-fno-fast-math")
_LIB: ModuleType | None = None
NMAX = 64  # HELD_NMAX of csrc/held_math.c: the largest state of ref_linear

#: symbols of numpy's wheel BLAS (scipy-openblas, ILP64: 64-bit integer arguments)
_SYMBOLS = ("scipy_cblas_dgemv64_", "scipy_cblas_ddot64_")


class Blas(NamedTuple):
    """Addresses of numpy's ``cblas_dgemv`` and ``cblas_ddot``."""

    dgemv: int
    ddot: int


_BLAS: list[Blas | None] = []  # found once per process


class RefLinear(ctypes.Structure):
    """``RefLinear`` of csrc/held_math.c: reference.ode, family linear (d' = S d)."""

    _fields_ = [("x", c_void_p), ("S", c_void_p), ("n", c_long), ("gemv", c_void_p), ("euler", c_long)]


class ObsPair(ctypes.Structure):
    """``ObsPair`` of csrc/held_math.c: observer.nn_fault with n = 2, m = 1 and a constant g;
    ``f_pair`` 0 for affine2's f in C, else the address of the model's f_pair (kept alive
    by the caller)."""

    _fields_ = [("x", c_void_p), ("in_x", c_void_p), ("in_u", c_void_p), ("in_mu", c_void_p),
                ("in_ref", c_void_p), ("A", c_void_p), ("g_col", c_void_p), ("g_inc", c_long),
                ("g0", c_double), ("g1", c_double), ("gain", c_double), ("c", c_double), ("r", c_double),
                ("v", c_void_p), ("av", c_void_p), ("e", c_void_p), ("gemv", c_void_p), ("dot", c_void_p),
                ("f_pair", c_void_p), ("euler", c_long)]


def library() -> ModuleType:
    """The compiled integrators, the extension module ``_held_math`` (built once per source hash)."""
    global _LIB
    if _LIB is None:
        lib = native.extension_module(_SOURCE, "_held_math", "held integrators", CFLAGS)
        if lib.sizes() != (ctypes.sizeof(RefLinear), ctypes.sizeof(ObsPair)):
            raise RuntimeError("held_math: the ctypes structures do not match the C ones")
        _LIB = lib
    return _LIB


def numpy_blas() -> Blas | None:
    """numpy's ``cblas_dgemv`` and ``cblas_ddot``, or None where they cannot be vouched for.

    Found in the scipy-openblas library of numpy's wheel (``numpy.libs``), only where
    numpy's build says that is its BLAS (64-bit integers) and the process has it mapped
    (numpy loaded it: Linux), and kept only when products made through them equal
    ``ndarray.dot``'s on random matrices and vectors.
    """
    if not _BLAS:
        _BLAS.append(_find_blas())
    return _BLAS[0]


def _find_blas() -> Blas | None:
    try:
        cfg = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    except Exception:  # an older numpy or another layout: no vouching
        return None
    if cfg.get("name") != "scipy-openblas" or "USE64BITINT" not in str(cfg.get("openblas configuration", "")):
        return None
    libs = Path(np.__file__).resolve().parent.parent / "numpy.libs"
    mapped = _mapped_paths()
    found = [p for p in sorted(libs.glob("libscipy_openblas64_*.so*")) if str(p.resolve()) in mapped]
    if len(found) != 1:
        return None
    try:
        lib = ctypes.CDLL(str(found[0]))
        addr = [ctypes.cast(getattr(lib, s), c_void_p).value for s in _SYMBOLS]
    except (OSError, AttributeError):
        return None
    if not all(addr):
        return None
    blas = Blas(*addr)  # type: ignore[arg-type]
    try:
        library()
    except (CosimError, ImportError, OSError):  # no C compiler here: the Python laws serve
        return None
    return blas if _agrees(blas) else None


def _mapped_paths() -> set[str]:
    """The files mapped into this process (``/proc/self/maps``; empty where there is none)."""
    if not sys.platform.startswith("linux"):
        return set()
    try:
        with open("/proc/self/maps") as fh:
            return {line.split(None, 5)[5].strip() for line in fh if len(line.split(None, 5)) == 6}
    except OSError:
        return set()


def _agrees(blas: Blas, trials: int = 64) -> bool:
    """Products through ``blas`` equal ``ndarray.dot``'s (2 x 2 to 5 x 5, random)."""
    lib = library()
    rng = np.random.default_rng(20261224)
    for i in range(trials):
        n = 2 + i % 4
        A, v = rng.standard_normal((n, n)), rng.standard_normal(n)
        out = np.empty(n)
        lib.gemv(blas.dgemv, n, n, A, v, out)
        if out.tobytes() != A.dot(v).tobytes():
            return False
        if np.float64(lib.dot(blas.ddot, A[0], v)).tobytes() != A[0].dot(v).tobytes():
            return False
    return True


class HeldCall(partial):
    """``advance(t, h, substeps)``: a C integrator of ``_held_math`` bound to its constants
    (a partial: called straight from the master's step, no Python frame), holding the
    arrays and objects the constants point to (``keep``) while it lives. ``raises`` False:
    nothing in it can raise (no Python code is called back), which the master may rely on."""

    keep: tuple
    raises: bool


def held(function: Callable[..., None], const: bytes, keep: tuple, raises: bool = True) -> HeldCall:
    """The held integrator ``function(const, t, h, substeps)`` as a :class:`HeldCall`."""
    call = HeldCall(function, const)
    call.keep = keep
    call.raises = raises
    return call


def contiguous(*arrays: np.ndarray) -> bool:
    """Every array is 1-D, float64 and contiguous (what the C structures point to)."""
    return all(a.dtype == np.float64 and a.ndim == 1 and a.flags.c_contiguous for a in arrays)
