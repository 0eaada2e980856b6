"""Relative threshold with a csch term driven by the tracking errors (paper 000).

The held control is ``v(t) = ϖ(t_k)`` on ``[t_k, t_{k+1})`` with

    t_{k+1} = inf{ t > t_k : |e(t)| >= μ0 |v(t)| + μ1 csch(϶ + Z0(t)) },
    e = ϖ - v,   Z0 = Σ_i z_i² / z0

(spec-000 item 9, RECONSTRUCTED). ``csch`` is decreasing, so the threshold
shrinks as the errors grow (more transmissions when tracking is poor) and
stays above ``μ1 csch(϶ + Z0)`` > 0 on bounded errors, which is what excludes
Zeno behaviour. The condition is continuous-time: the master locates the
crossing inside the communication step (``event_indicator``).
"""

from __future__ import annotations

import math

import numpy as np

from cosim.blocks import vmath
from cosim.blocks.member_c import library
from cosim.blocks.base import Port, Param
from cosim.blocks.registry import register
from cosim.blocks.params import param_error
from cosim.blocks.triggers.base import NORM_PARAM, PERIOD_PARAM, SIZE_PARAM, ThresholdTrigger


def csch(x: float) -> float:
    """Hyperbolic cosecant 1/sinh(x) for x > 0 (0 where sinh overflows)."""
    if x > 700.0:
        return 0.0
    return 1.0 / math.sinh(x)


def csch_members(x: np.ndarray) -> np.ndarray:
    """:func:`csch` of every element (math.sinh, as the one-run path)."""
    big = x > 700.0
    return np.where(big, 0.0, 1.0 / vmath.sinh(np.where(big, 1.0, x)))


@register
class RelativeCschTrigger(ThresholdTrigger):
    """Relative threshold with csch(϶ + Σz²/z0): transmit when |ϖ - v| >= μ0|v| + μ1 csch(϶ + Z0)."""

    kind = "trigger.relative_csch"
    params = (
        Param("mu0", "float", 0.2, "relative part μ0 of the threshold, 0 < μ0 < 1"),
        Param("mu1", "float", 0.5, "scale μ1 > 0 of the csch part (unit of the signal)"),
        Param("shift", "float", 1.0, "offset ϶ > 0 inside csch (TEXT: ϶ = 1)"),
        Param("z0", "float", 1.0, "normalisation z0 > 0 of Z0 = Σ z_i² / z0"),
        Param("n_errors", "int", 2, "size of the error input z"),
        NORM_PARAM,
        PERIOD_PARAM,
        SIZE_PARAM,
    )

    def configure_rule(self) -> None:
        mu0, mu1, shift, z0 = (self.p[k] for k in ("mu0", "mu1", "shift", "z0"))
        if not 0.0 < mu0 < 1.0:
            raise param_error(self, "mu0", f"must lie in (0, 1), got {mu0}")
        for name, val in (("mu1", mu1), ("shift", shift), ("z0", z0)):
            if not (np.isfinite(val) and val > 0):
                raise param_error(self, name, f"must be > 0, got {val}")
        if self.p["n_errors"] < 1:
            raise param_error(self, "n_errors", f"must be >= 1, got {self.p['n_errors']}")
        self._mu0, self._mu1, self._shift, self._z0 = mu0, mu1, shift, z0
        self.inputs = self.inputs + (Port("z", self.p["n_errors"], "", "tracking errors z_i of Z0"),)

    def threshold(self) -> float:
        """μ0 |v| + μ1 csch(϶ + Z0) with the current errors (unit of the signal)."""
        z = self.u.z
        z0 = float(z.dot(z)) / self._z0
        return self._mu0 * self.norm(self._held) + self._mu1 * csch(self._shift + z0)

    def condition(self, t: float) -> float:
        held = self._held
        if held.shape[0] == 1:
            # a scalar signal: error_norm() - threshold(), the same operations on floats
            h = held.item(0)
            z = self.u.z
            x = self._shift + float(z.dot(z)) / self._z0
            return abs(self.u.u.item(0) - h) - (self._mu0 * abs(h)
                                                + self._mu1 * (0.0 if x > 700.0 else 1.0 / math.sinh(x)))
        return self.error_norm() - self.threshold()

    def condition_members(self, t: float) -> np.ndarray:
        if self._held.shape[1] == 1:  # a scalar signal (either norm is |.|): one C pass
            out = np.empty(self._held.shape[0])
            library().csch_condition(self.u.u, self._held, vmath.rowdot(self.u.z, self.u.z), self._mu0,
                                     self._mu1, self._shift, self._z0, out)
            return out
        z0 = vmath.rowdot(self.u.z, self.u.z) / self._z0
        threshold = self._mu0 * self.norm_members(self._held) + self._mu1 * csch_members(self._shift + z0)
        return self.error_norm_members() - threshold
