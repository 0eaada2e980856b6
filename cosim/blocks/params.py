"""Helpers shared by block implementations: parameter errors, broadcasting, sample hits."""

from __future__ import annotations

import numpy as np

from cosim.blocks.base import Block
from cosim.errors import ConfigError


def param_error(block: Block, param: str, message: str) -> ConfigError:
    """A ConfigError that names the block, its kind and the parameter."""
    return ConfigError(
        f"block '{block.name}' ({block.kind}): parameter '{param}' {message}",
        key=f"{block.name}.parameters.{param}",
    )


def broadcast_vectors(block: Block, **vectors: np.ndarray) -> tuple[int, list[np.ndarray]]:
    """Broadcast 1-D parameters of size 1 or n to a common size n.

    Returns the size and the broadcast copies in the order given; raises a
    ConfigError naming the first parameter whose size does not fit.
    """
    # Defaults bypass Param.convert, so normalise here.
    vectors = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in vectors.items()}
    n = 1
    for name, v in vectors.items():
        if len(v) == 1:
            continue
        if n == 1:
            n, first = len(v), name
        elif len(v) != n:
            raise param_error(block, name, f"has {len(v)} elements but '{first}' has {n}")
    return n, [np.broadcast_to(v, (n,)).astype(float) for v in vectors.values()]


def is_sample_hit(t: float, t0: float, period: float | None) -> bool:
    """Whether t (s) lies on the sample grid t0 + k*period (always true for period None).

    Sampled blocks use it to ignore ``output`` calls between their hits (the master
    may evaluate every-step outputs at a located event time inside a step).
    """
    if period is None:
        return True
    n = (t - t0) / period
    return abs(n - round(n)) <= 1e-9 * max(1.0, abs(n))


def square_matrix(block: Block, name: str, value: object, size: int) -> np.ndarray:
    """A (size x size) matrix from a scalar (times I), a diagonal list or a full matrix."""
    M = np.asarray(value, dtype=float)
    if M.ndim == 0:
        M = M * np.eye(size)
    elif M.ndim == 1:
        M = np.diag(M)
    if M.shape != (size, size):
        raise param_error(block, name, f"must be a scalar, {size} diagonal entries or {size}x{size}, "
                          f"got shape {M.shape}")
    return M
