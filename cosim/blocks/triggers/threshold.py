"""Generic transmission triggers: periodic, send-on-delta and relative threshold.

The protocol they share (hold, transmit, condition, event indicator) is described once,
in :mod:`cosim.blocks.triggers.base`.
"""

from __future__ import annotations

import numpy as np

from cosim.blocks.base import Block, Param
from cosim.blocks.member_c import library
from cosim.blocks.params import param_error
from cosim.blocks.registry import register
from cosim.blocks.triggers.base import NORM_PARAM, PERIOD_PARAM, SIZE_PARAM, ThresholdTrigger, Trigger

@register
class PeriodicTrigger(Trigger):
    """Periodic transmission: transmit at every sample hit of the period."""

    kind = "trigger.periodic"
    params = (Param("period", "float", doc="transmission period (multiple of the step)", unit="s"), SIZE_PARAM)

    def configure(self) -> None:
        period = self.p["period"]
        if not np.isfinite(period) or period <= 0:
            raise param_error(self, "period", f"must be > 0, got {period}")
        self.period = period

    def condition(self, t: float) -> float:
        return 0.0

    def condition_members(self, t: float) -> np.ndarray:
        return np.zeros(self._held.shape[0])


@register
class SendOnDelta(ThresholdTrigger):
    """Send-on-delta: transmit when ||u - y_held|| >= delta."""

    kind = "trigger.send_on_delta"
    params = (
        Param("delta", "float", doc="threshold on the change since the last transmission", unit=""),
        NORM_PARAM,
        PERIOD_PARAM,
        SIZE_PARAM,
    )

    member_params = ("delta",)

    def configure_rule(self) -> None:
        delta = self.p["delta"]
        if not np.isfinite(delta) or delta <= 0:
            raise param_error(self, "delta", f"must be > 0, got {delta}")
        self._delta = delta

    def bind_member_parameters(self, singles: list[Block]) -> None:
        self._delta = np.array([s._delta for s in singles])  # type: ignore[attr-defined]

    def condition(self, t: float) -> float:
        return self.error_norm() - self._delta

    def condition_members(self, t: float) -> np.ndarray:
        if self._held.shape[1] == 1 and not isinstance(self._delta, np.ndarray):  # scalar signal: one C pass
            out = np.empty(self._held.shape[0])
            library().threshold_condition(0, self.u.u, self._held, self._delta, 0.0, out)
            return out
        return self.error_norm_members() - self._delta


@register
class RelativeThreshold(ThresholdTrigger):
    """Relative threshold (Xing et al. 2017): transmit when |w - u_held| >= delta |u_held| + m."""

    kind = "trigger.relative_threshold"
    params = (
        Param("delta", "float", doc="relative part of the threshold, 0 < delta < 1", unit=""),
        Param("m", "float", doc="absolute part of the threshold, m > 0 (unit of the signal)", unit=""),
        NORM_PARAM,
        PERIOD_PARAM,
        SIZE_PARAM,
    )

    def configure_rule(self) -> None:
        delta, m = self.p["delta"], self.p["m"]
        if not (0.0 < delta < 1.0):
            raise param_error(self, "delta", f"must lie in (0, 1), got {delta}")
        if not np.isfinite(m) or m <= 0:
            raise param_error(self, "m", f"must be > 0, got {m}")
        self._delta, self._m = delta, m

    def condition(self, t: float) -> float:
        return self.error_norm() - (self._delta * self.norm(self._held) + self._m)

    def condition_members(self, t: float) -> np.ndarray:
        if self._held.shape[1] == 1:  # scalar signal (either norm is |.|): one C pass
            out = np.empty(self._held.shape[0])
            library().threshold_condition(1, self.u.u, self._held, self._delta, self._m, out)
            return out
        return self.error_norm_members() - (self._delta * self.norm_members(self._held) + self._m)
