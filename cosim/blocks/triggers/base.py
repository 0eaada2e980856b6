"""The trigger protocol: hold, transmit, condition; the base of every trigger rule.

A trigger sits between a signal and its consumer: input ``u``, output ``y``, the
value held since the last transmission. Transmitting copies ``u`` into the held
value, counts it and emits a ``"transmit"`` event whose value is the norm of the
transmitted vector. The first ``output`` call after ``start`` always transmits.

Continuous-time conditions are exposed through ``event_indicator`` (< 0 idle,
>= 0 fire) so that the master can locate the crossing; ``output`` checks the same
condition, so an event lands on the grid when it cannot be located. Right after a
transmission the indicator is negative, so a trigger never fires twice at once.

Every trigger is vectorised (see :attr:`cosim.blocks.base.Block.vectorised`): with
``members`` set, the held value, the count and the started flag have a member axis,
a rule's ``condition_members`` gives every member's indicator at once, and the
members whose condition holds transmit (a masked hold), each emitting its own event.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks import vmath
from cosim.blocks.params import is_sample_hit, param_error

SIZE_PARAM = Param("size", "int", 1, "size of the transmitted signal", "")
NORM_PARAM = Param("norm", "str", "2", "vector norm used by the condition: 2 | inf", "", choices=("2", "inf"))
PERIOD_PARAM = Param(
    "period", "float", 0.0, "evaluate the condition only at sample hits of this period; 0 = continuous time", "s"
)


class Trigger(Block):
    """Base of the triggers: holds and transmits ``u``; subclasses decide when."""

    state_fields: ClassVar[tuple[str, ...]] = ("_held", "count", "_started")
    norm_kind: str = "2"
    vectorised: ClassVar[bool] = True
    member_time: ClassVar[bool] = True  # t is only used for the events of a transmission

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
        self._held = np.zeros(self.member_shape(self.p["size"]))
        if self.members is None:
            self.count = 0
            self._started = False
        else:
            self.count = np.zeros(self.members, dtype=np.int64)  # type: ignore[assignment]
            self._started = np.zeros(self.members, dtype=bool)  # type: ignore[assignment]

    def norm(self, v: np.ndarray) -> float:
        """The configured norm of a vector (2 or infinity)."""
        if v.shape[0] == 1:
            return abs(v.item(0))  # float(v[0])
        if self.norm_kind == "inf":
            return float(np.max(np.abs(v)))
        return float(np.sqrt(np.dot(v, v)))

    def error_norm(self) -> float:
        """||u - y_held|| in the configured norm."""
        held = self._held
        if held.shape[0] == 1:  # |u - y_held| of a scalar: the same subtraction on floats
            return abs(self.u.u.item(0) - held.item(0))
        np.subtract(self.u.u, held, out=self._diff)
        return self.norm(self._diff)

    def transmit(self, t: float) -> None:
        """Hold the current input, count it and emit a 'transmit' event."""
        self._held[:] = self.u.u
        self.count += 1
        self._started = True
        self.emit(t, "transmit", self.norm(self._held))

    def condition(self, t: float) -> float:
        """Indicator of the rule: < 0 idle, >= 0 transmit. A function of the inputs and the
        state that changes neither (``output`` and ``event_indicator`` both evaluate it)."""
        raise NotImplementedError

    def output(self, t: float) -> None:
        if self.period is not None and not is_sample_hit(t, self._t0, self.period):
            self.y.y[:] = self._held  # between hits a sampled trigger only holds
            return
        if self.members is not None:
            self._output_members(t)
        elif not self._started or self.condition(t) >= 0.0:
            self.transmit(t)
        self.y.y[:] = self._held

    # ----------------------------------------------------------- member axis
    def norm_members(self, v: np.ndarray) -> np.ndarray:
        """:meth:`norm` of every row of an (N, size) array, shape (N,)."""
        if v.shape[1] == 1:
            return np.abs(v[:, 0])
        if self.norm_kind == "inf":
            return np.max(np.abs(v), axis=1)
        return np.sqrt(vmath.rowdot(v, v))

    def error_norm_members(self) -> np.ndarray:
        """:meth:`error_norm` of every member, shape (N,)."""
        return self.norm_members(self.u.u - self._held)

    def condition_members(self, t: float) -> np.ndarray:
        """:meth:`condition` of every member, shape (N,)."""
        raise NotImplementedError

    def _output_members(self, t: float) -> None:
        fire = ~self._started  # type: ignore[operator]
        if not fire.all():
            fire |= self.condition_members(t) >= 0.0
        self.transmit_members(t, fire)

    def transmit_members(self, t: float, fire: np.ndarray) -> None:
        """:meth:`transmit` for the members where ``fire`` (shape (N,), bool) is True."""
        idx = fire.nonzero()[0]  # np.flatnonzero of the (N,) mask
        if not idx.size:
            return
        held = self.u.u[idx]
        self._held[idx] = held
        self.count[idx] += 1  # type: ignore[index]
        self._started[idx] = True  # type: ignore[index]
        # what emit_member(m, member_t(t, m), ...) gives, without two calls per event
        members = idx.tolist()
        times = [float(t)] * len(members) if type(t) is not np.ndarray or t.ndim == 0 else t[idx, 0].tolist()
        emits, name = self._member_emits, self.name
        for m, tm, value in zip(members, times, self.norm_members(held).tolist()):
            emits[m](name, "transmit", tm, value)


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

    def output_keeps_state(self, indicator: float | None = None) -> bool:
        """True right after ``event_indicator(t)`` returned a value < 0 (the trigger is
        started and its condition does not hold): ``output(t)`` then only holds. False
        otherwise, and for a subclass with its own ``output``, ``event_indicator`` or
        ``transmit`` (it answers for itself)."""
        return (indicator is not None and indicator < 0.0 and self.members is None
                and _holds_below_zero(type(self)))

    def output_is_idle(self, indicator: float | None = None) -> bool:
        """True where :meth:`output_keeps_state` is and the output port already holds the
        held value bit for bit: ``output(t)`` would then only write ``y`` over itself."""
        return (type(self).output_keeps_state is ThresholdTrigger.output_keeps_state
                and self.output_keeps_state(indicator) and self.y.y.tobytes() == self._held.tobytes())

    def event_indicator(self, t: float) -> float | None:
        if not self.has_event_indicator:
            return None
        if self.members is not None:
            out = self.condition_members(t)
            out[~self._started] = 0.0  # type: ignore[operator]
            return out  # type: ignore[return-value]
        if not self._started:
            return 0.0
        return self.condition(t)


_HOLDS: dict[type, bool] = {}


def _holds_below_zero(cls: type) -> bool:
    """Whether ``cls`` transmits as :class:`ThresholdTrigger` does: only where its started
    flag is False or its condition holds, which is what a negative indicator rules out."""
    known = _HOLDS.get(cls)
    if known is None:
        known = _HOLDS[cls] = (cls.output is Trigger.output and cls.transmit is Trigger.transmit
                               and cls.event_indicator is ThresholdTrigger.event_indicator)
    return known
