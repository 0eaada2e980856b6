"""Control effort of an input signal ``u``: energy, peak and total variation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cosim.metrics.timeseries import as_signal, as_time, trapezoid


@dataclass(frozen=True)
class ControlEffort:
    """The three effort figures of one input signal.

    Attributes
    ----------
    energy : float
        ``∫ |u|² dt`` (sum over channels), unit of ``u`` squared times s.
    max_abs : float
        ``max |u|`` over all samples and channels, unit of ``u``.
    total_variation : float
        ``Σ_k Σ_j |u[k+1, j] - u[k, j]|``, unit of ``u``.
    """

    energy: float
    max_abs: float
    total_variation: float


def effort_energy(t: ArrayLike, u: ArrayLike) -> float:
    """``∫ |u|² dt`` by the trapezoid rule; ``u`` shape (n,) or (n, m), channels summed."""
    tt = as_time(t, min_samples=2)
    uu = as_signal(tt, u, name="u")
    sq = uu * uu if uu.ndim == 1 else np.sum(uu * uu, axis=1)
    return trapezoid(tt, sq)


def effort_max(t: ArrayLike, u: ArrayLike) -> float:
    """``max |u|`` over all samples and channels; unit of ``u``."""
    tt = as_time(t)
    return float(np.max(np.abs(as_signal(tt, u, name="u"))))


def effort_variation(t: ArrayLike, u: ArrayLike) -> float:
    """Total variation ``Σ |Δu|`` between consecutive samples, summed over channels."""
    tt = as_time(t)
    return float(np.sum(np.abs(np.diff(as_signal(tt, u, name="u"), axis=0))))


def control_effort(t: ArrayLike, u: ArrayLike) -> ControlEffort:
    """All three effort figures of ``u`` (shape (n,) or (n, m)) over time ``t`` (s, shape (n,))."""
    return ControlEffort(
        energy=effort_energy(t, u),
        max_abs=effort_max(t, u),
        total_variation=effort_variation(t, u),
    )
