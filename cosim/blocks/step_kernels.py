"""Small per-step operations of the one-run master as C callables (``csrc/step_kernels.c``).

A numpy call on a handful of elements costs half a microsecond or more, which, made a few
times per communication step over tens of thousands of steps, is much of a long run. A
:func:`gather` or :func:`sum2` kernel does the same element copies or the same float
operations (``-ffp-contract=off``: each ``+ - *`` the IEEE 754 operation Python performs)
in one C call of a few tens of nanoseconds, called as ``k()`` or ``k(t)``.

A kernel points into the arrays it was made from and keeps them alive; it is made per
run (never stored on a block, never copied or pickled).

Built by :func:`cosim.native.extension_module` into the cache folder (``COSIM_CACHE``,
else ``<repo>/.fmu-cache``), keyed by the hash of the source, the compiler, the flags and
the interpreter's extension suffix.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import Callable

import numpy as np

from cosim import native
from cosim.errors import CosimError

_SOURCE = Path(__file__).with_name("csrc") / "step_kernels.c"
CFLAGS = (*native.CFLAGS, "-ffp-contract=off", "-fno-fast-math")
_LIB: ModuleType | None = None
_AVAILABLE: list[bool] = []  # whether library() builds and loads, once known
_GATHER, _SCATTER, _SUM2, _COPY, _COPY_GEMV = 0, 1, 2, 3, 4

Kernel = Callable[..., None]


def library() -> ModuleType:
    """The extension module ``_step_kernels`` (built once per source hash)."""
    global _LIB
    if _LIB is None:
        _LIB = native.extension_module(_SOURCE, "_step_kernels", "step kernels", CFLAGS)
    return _LIB


def available() -> bool:
    """Whether the kernels can be built and loaded here (a C compiler is at hand); asked
    once per process (a failed build is not tried again)."""
    if not _AVAILABLE:
        try:
            library()
            _AVAILABLE.append(True)
        except (CosimError, ImportError, OSError):
            _AVAILABLE.append(False)
    return _AVAILABLE[0]


def _flat(a: np.ndarray) -> bool:
    return isinstance(a, np.ndarray) and a.dtype == np.float64 and a.ndim == 1 and a.flags.c_contiguous


def gather(src: np.ndarray, index: np.ndarray, dst: np.ndarray, pos: np.ndarray | None = None) -> Kernel | None:
    """``dst[:] = src[index]`` (``pos`` None) or ``dst[pos] = src[index]`` as one C call, or
    None where an array is not a contiguous 1-D float64 one or an index is out of range."""
    if not (_flat(src) and _flat(dst)) or np.shares_memory(src, dst) or not available():
        return None
    idx = np.ascontiguousarray(index, dtype=np.intp)
    n = idx.shape[0]
    if idx.ndim != 1 or (n and (idx.min() < 0 or idx.max() >= src.shape[0])):
        return None
    if pos is None:
        if n != dst.shape[0]:
            return None
        return library().Kernel(_GATHER, n, dst.ctypes.data, src.ctypes.data, 0, idx.ctypes.data, 0, 0.0, 0,
                                (src, dst, idx))
    p = np.ascontiguousarray(pos, dtype=np.intp)
    if p.shape != idx.shape or (n and (p.min() < 0 or p.max() >= dst.shape[0])):
        return None
    return library().Kernel(_SCATTER, n, dst.ctypes.data, src.ctypes.data, 0, idx.ctypes.data, p.ctypes.data,
                            0.0, 0, (src, dst, idx, p))


def sum2(y: np.ndarray, a: np.ndarray, s: float, plus: bool, b: np.ndarray) -> Kernel | None:
    """``y[i] = a[i] * s + b[i]`` (``plus``) or ``a[i] * s - b[i]`` as one C call, or None
    where an array is not a contiguous 1-D float64 one or the sizes differ."""
    if not (_flat(y) and _flat(a) and _flat(b)) or not y.shape == a.shape == b.shape or not available():
        return None
    if np.shares_memory(y, a) or np.shares_memory(y, b):  # Python reads every summand first
        return None
    return library().Kernel(_SUM2, y.shape[0], y.ctypes.data, a.ctypes.data, b.ctypes.data, 0, 0, float(s),
                            int(plus), (y, a, b))


def _adjacent(views: tuple[np.ndarray, ...]) -> bool:
    """Contiguous 1-D float64 views, each starting where the one before ends."""
    if not views or not all(_flat(v) for v in views):
        return False
    return all(b.ctypes.data == a.ctypes.data + a.nbytes for a, b in zip(views, views[1:]))


def copy(src: np.ndarray, *views: np.ndarray) -> Kernel | None:
    """Copy ``src`` into ``views`` laid end to end (``views[0][:] = src[:k0]``, then the next
    ...) as one C call, or None where they are not adjacent contiguous float64 memory of
    ``src``'s size, or overlap ``src``."""
    if not (_flat(src) and _adjacent(views)) or sum(v.shape[0] for v in views) != src.shape[0]:
        return None
    if any(np.shares_memory(src, v) for v in views) or not available():
        return None
    return library().Kernel(_COPY, src.shape[0], views[0].ctypes.data, src.ctypes.data, 0, 0, 0, 0.0, 0,
                            (src, *views))


def copy_gemv(src: np.ndarray, dst: np.ndarray, A: np.ndarray, out: np.ndarray, dgemv: int) -> Kernel | None:
    """``dst[:] = src``, then ``A.dot(src, out)`` with numpy's own dgemv (its address
    ``dgemv``, :func:`cosim.blocks.held_c.numpy_blas`) called as numpy calls it, as one C
    call; or None where the arrays do not fit (A C-contiguous (m, n) float64, n > 1)."""
    if not (_flat(src) and _flat(dst) and _flat(out)) or dst.shape != src.shape:
        return None
    n = src.shape[0]
    if not (isinstance(A, np.ndarray) and A.dtype == np.float64 and A.ndim == 2 and A.flags.c_contiguous
            and A.shape == (out.shape[0], n) and n > 1):
        return None
    if np.shares_memory(src, dst) or np.shares_memory(out, src) or np.shares_memory(out, dst) \
            or np.shares_memory(out, A) or not available():
        return None
    return library().Kernel(_COPY_GEMV, n, dst.ctypes.data, src.ctypes.data, 0, 0, 0, 0.0, 0, (src, dst, A, out),
                            dgemv, A.ctypes.data, out.ctypes.data, out.shape[0])


def is_kernel(fn: object) -> bool:
    """Whether ``fn`` is one of these kernels (it raises nothing and emits nothing)."""
    return _LIB is not None and isinstance(fn, _LIB.Kernel)


def sequence(kernels: tuple[Kernel, ...]) -> Kernel:
    """One kernel running ``kernels`` (all :func:`is_kernel`) one after the other."""
    return library().sequence(tuple(kernels))
