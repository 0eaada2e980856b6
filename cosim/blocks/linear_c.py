"""The compiled matrix gain of ``csrc/linear_kernels.c``, built on first use.

One kernel serves the one-run path (u of shape (m,)) and the member axis (u of shape
(N, m)), so that every member's output equals the one-run output bitwise by
construction. Built by :func:`cosim.native.extension_module` into the cache folder
(``COSIM_CACHE``, else ``<repo>/.fmu-cache``), keyed by the hash of the source, the
compiler, the flags and the interpreter's extension suffix.

The flags matter: ``-std=c99 -ffp-contract=off`` and no ``-ffast-math``, so that each
``+`` and ``*`` of the C source is one IEEE 754 operation (no fused multiply-add).
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from cosim import native

_SOURCE = Path(__file__).with_name("csrc") / "linear_kernels.c"
CFLAGS = (*native.CFLAGS, "-ffp-contract=off", "-fno-fast-math")
_LIB: ModuleType | None = None


def library() -> ModuleType:
    """The compiled kernel, the extension module ``_linear_kernels`` (built once per source hash).

    Its ``gain(K, u, y)`` writes ``y[i] = K[i, 0] u[0] + ... + K[i, m-1] u[m-1]`` (summed left
    to right) for u, y of shape (m,), (p,), or for every row of u, y of shape (N, m), (N, p);
    K is C-contiguous float64 (p, m); u and y may be strided views of the bus.
    """
    global _LIB
    if _LIB is None:
        _LIB = native.extension_module(_SOURCE, "_linear_kernels", "gain kernel", CFLAGS)
    return _LIB
