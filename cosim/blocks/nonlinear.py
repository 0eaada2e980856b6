"""Static nonlinearities and sampling: saturation, sample-and-hold."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.blocks.params import broadcast_vectors, is_sample_hit, param_error


@register
class Saturation(Block):
    """Saturation y = min(max(u, lower), upper), element-wise."""

    kind = "saturation"
    vectorised = True
    params = (
        Param("lower", "vector", -np.inf, "lower limit, shape (n,) or scalar", ""),
        Param("upper", "vector", np.inf, "upper limit, shape (n,) or scalar", ""),
        Param("size", "int", 0, "signal size; 0 = from the limits (1 if both are scalars)", ""),
    )

    def setup(self) -> None:
        n, (lo, hi) = broadcast_vectors(self, lower=self.p["lower"], upper=self.p["upper"])
        size = self.p["size"]
        if size < 0:
            raise param_error(self, "size", f"must be >= 0, got {size}")
        if size:
            if n not in (1, size):
                raise param_error(self, "size", f"is {size} but the limits have {n} elements")
            n = size
            lo, hi = np.broadcast_to(lo, (n,)), np.broadcast_to(hi, (n,))
        if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
            raise param_error(self, "lower", f"must be <= upper (lower={lo.tolist()}, upper={hi.tolist()})")
        self._lo, self._hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
        self.inputs = (Port("u", n, "", "input"),)
        self.outputs = (Port("y", n, "", "input clipped to [lower, upper]"),)
        self.feedthrough = True

    def output(self, t: float) -> None:
        np.clip(self.u.u, self._lo, self._hi, out=self.y.y)


@register
class SampleHold(Block):
    """Sample-and-hold: y = u sampled at each hit of the period, held in between."""

    kind = "sample_hold"
    vectorised = True  # the held value is per member: _held has the member axis
    params = (
        Param("period", "float", doc="sample period (a multiple of the communication step)", unit="s"),
        Param("size", "int", 1, "signal size", ""),
    )
    state_fields: ClassVar[tuple[str, ...]] = ("_held",)

    def setup(self) -> None:
        period, n = self.p["period"], self.p["size"]
        if not np.isfinite(period) or period <= 0:
            raise param_error(self, "period", f"must be > 0, got {period}")
        if n < 1:
            raise param_error(self, "size", f"must be >= 1, got {n}")
        self.inputs = (Port("u", n, "", "signal to sample"),)
        self.outputs = (Port("y", n, "", "value of u at the last sample hit"),)
        # At a hit the output is the input of that same instant: direct feedthrough.
        self.feedthrough = True
        self.period = period
        self._held = np.zeros(n)
        self._t0 = 0.0

    def start(self, t0: float) -> None:
        self._t0 = t0
        self._held = np.zeros(self.member_shape(self.p["size"]))

    def output(self, t: float) -> None:
        if is_sample_hit(t, self._t0, self.period):
            self._held[:] = self.u.u
        self.y.y[:] = self._held
