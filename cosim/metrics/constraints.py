"""Constraint violations of a signal against a symmetric bound ``|x| < bound``."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from cosim.metrics.timeseries import MetricInputError


class ConstraintViolations(NamedTuple):
    """Result of :func:`constraint_violations`.

    Attributes
    ----------
    count : int
        Number of samples (rows) at which some channel has ``|x| >= bound``.
    worst_margin : float
        ``min(bound - |x|)`` over all samples and channels, unit of ``x``;
        negative when the bound was exceeded.
    """

    count: int
    worst_margin: float


def constraint_violations(x: ArrayLike, bound: float | ArrayLike) -> ConstraintViolations:
    """Count samples on or past the bound and report the worst margin.

    Parameters
    ----------
    x : array_like, shape (n,) or (n, m)
        Constrained signal, ``n >= 1``.
    bound : float or array_like of shape (m,)
        Positive bound on ``|x|``, one per channel or one for all, unit of ``x``.

    Returns
    -------
    ConstraintViolations
        ``(count, worst_margin)``; a sample exactly on the bound counts as a violation.
    """
    xx = np.asarray(x, dtype=np.float64)
    if xx.ndim not in (1, 2) or xx.shape[0] == 0:
        raise MetricInputError(f"x must have shape (n,) or (n, m) with n >= 1, got {xx.shape}")
    b = np.asarray(bound, dtype=np.float64)
    if b.ndim > 1 or (b.ndim == 1 and (xx.ndim == 1 or b.shape[0] != xx.shape[1])):
        raise MetricInputError(f"bound of shape {b.shape} does not fit x of shape {xx.shape}")
    if np.any(~(b > 0)):
        raise MetricInputError(f"bound must be > 0, got {bound!r}")
    margin = b - np.abs(xx)
    violated = margin <= 0
    rows = violated if xx.ndim == 1 else np.any(violated, axis=1)
    return ConstraintViolations(count=int(np.count_nonzero(rows)), worst_margin=float(np.min(margin)))
