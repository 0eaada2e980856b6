"""Transmission triggers: periodic, send-on-delta and relative threshold.

A trigger sits between a signal and its consumer: input ``u``, output ``y``, the
value held since the last transmission. Transmitting copies ``u`` into the held
value, counts it and emits a ``"transmit"`` event whose value is the norm of the
transmitted vector. The first ``output`` call after ``start`` always transmits.

Continuous-time conditions are exposed through ``event_indicator`` (< 0 idle,
>= 0 fire) so that the master can locate the crossing; ``output`` checks the same
condition, so an event lands on the grid when it cannot be located. Right after a
transmission the indicator is negative, so a trigger never fires twice at once.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.blocks.sources import is_sample_hit, param_error

_SIZE = Param("size", "int", 1, "size of the transmitted signal", "")
_NORM = Param("norm", "str", "2", "vector norm used by the condition: 2 | inf", "", choices=("2", "inf"))
_PERIOD = Param(
    "period", "float", 0.0, "evaluate the condition only at sample hits of this period; 0 = continuous time", "s"
)


class Trigger(Block):
    """Base of the triggers: holds and transmits ``u``; subclasses decide when."""

    state_fields: ClassVar[tuple[str, ...]] = ("_held", "count", "_started")
    norm_kind: str = "2"

    def setup(self) -> None:
        n = self.p["size"]
        if n < 1:
            raise param_error(self, "size", f"must be >= 1, got {n}")
        self.inputs = (Port("u", n, "", "signal offered for transmission"),)
        self.outputs = (Port("y", n, "", "value held since the last transmission"),)
        self.feedthrough = True
        self._held = np.zeros(n)
        self._diff = np.zeros(n)
        self.count = 0
        self._started = False
        self.norm_kind = self.p.get("norm", "2")
        self._t0 = 0.0
        self.configure()

    def configure(self) -> None:
        """Subclass hook: read the rule's parameters, set period and indicator mode."""

    def start(self, t0: float) -> None:
        self._t0 = t0
        self._held = np.zeros(self.p["size"])
        self.count = 0
        self._started = False

    def norm(self, v: np.ndarray) -> float:
        """The configured norm of a vector (2 or infinity)."""
        if v.shape[0] == 1:
            return abs(float(v[0]))
        if self.norm_kind == "inf":
            return float(np.max(np.abs(v)))
        return float(np.sqrt(np.dot(v, v)))

    def error_norm(self) -> float:
        """||u - y_held|| in the configured norm."""
        np.subtract(self.u.u, self._held, out=self._diff)
        return self.norm(self._diff)

    def transmit(self, t: float) -> None:
        """Hold the current input, count it and emit a 'transmit' event."""
        self._held[:] = self.u.u
        self.count += 1
        self._started = True
        self.emit(t, "transmit", self.norm(self._held))

    def condition(self, t: float) -> float:
        """Indicator of the rule: < 0 idle, >= 0 transmit."""
        raise NotImplementedError

    def output(self, t: float) -> None:
        if self.period is not None and not is_sample_hit(t, self._t0, self.period):
            self.y.y[:] = self._held  # between hits a sampled trigger only holds
            return
        if not self._started or self.condition(t) >= 0.0:
            self.transmit(t)
        self.y.y[:] = self._held


class ThresholdTrigger(Trigger):
    """A trigger whose condition is continuous-time unless a ``period`` is given."""

    has_event_indicator: ClassVar[bool] = True

    def configure(self) -> None:
        period = self.p["period"]
        if not np.isfinite(period) or period < 0:
            raise param_error(self, "period", f"must be >= 0, got {period}")
        if period > 0:
            self.period = period
            # Sampled rule: nothing for the master to locate (instance overrides class).
            self.has_event_indicator = False  # type: ignore[misc]
        self.configure_rule()

    def configure_rule(self) -> None:
        """Read the rule's own parameters."""

    def event_indicator(self, t: float) -> float | None:
        if not self.has_event_indicator:
            return None
        if not self._started:
            return 0.0
        return self.condition(t)


@register
class PeriodicTrigger(Trigger):
    """Periodic transmission: transmit at every sample hit of the period."""

    kind = "trigger.periodic"
    params = (Param("period", "float", doc="transmission period (multiple of the step)", unit="s"), _SIZE)

    def configure(self) -> None:
        period = self.p["period"]
        if not np.isfinite(period) or period <= 0:
            raise param_error(self, "period", f"must be > 0, got {period}")
        self.period = period

    def condition(self, t: float) -> float:
        return 0.0


@register
class SendOnDelta(ThresholdTrigger):
    """Send-on-delta: transmit when ||u - y_held|| >= delta."""

    kind = "trigger.send_on_delta"
    params = (
        Param("delta", "float", doc="threshold on the change since the last transmission", unit=""),
        _NORM,
        _PERIOD,
        _SIZE,
    )

    def configure_rule(self) -> None:
        delta = self.p["delta"]
        if not np.isfinite(delta) or delta <= 0:
            raise param_error(self, "delta", f"must be > 0, got {delta}")
        self._delta = delta

    def condition(self, t: float) -> float:
        return self.error_norm() - self._delta


@register
class RelativeThreshold(ThresholdTrigger):
    """Relative threshold (Xing et al. 2017): transmit when |w - u_held| >= delta |u_held| + m."""

    kind = "trigger.relative_threshold"
    params = (
        Param("delta", "float", doc="relative part of the threshold, 0 < delta < 1", unit=""),
        Param("m", "float", doc="absolute part of the threshold, m > 0 (unit of the signal)", unit=""),
        _NORM,
        _PERIOD,
        _SIZE,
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
