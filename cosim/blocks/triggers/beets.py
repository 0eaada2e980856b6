"""BEETS: the bandwidth-efficient event-triggered scheme of paper 002 (eq. 9-10).

Sampled every T; with chi_s the last transmitted value and l_s = chi(t_k) - chi_s,
transmit at t_k when

    l_s' Omega l_s  >  chi(t_k)' Omega chi(t_k).

The minimum inter-event time is T by construction. Ambiguity 3 of the spec: with
Omega = 1.2 I the weight cancels, so the rule is ||chi - chi_s|| > ||chi||; the
``select`` option evaluates both sides on a sub-vector only (e.g. the tracking
error eps = chi[0:n]) while still transmitting the whole vector.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks.base import Param, Port
from cosim.blocks.registry import register
from cosim.blocks.params import is_sample_hit, param_error
from cosim.blocks.triggers.base import Trigger


@register
class Beets(Trigger):
    """BEETS trigger: sampled at T, transmit when (chi - chi_s)' Omega (chi - chi_s) > chi' Omega chi."""

    kind = "trigger.beets"
    params = (
        Param("period", "float", doc="sampling period T (multiple of the communication step)", unit="s"),
        Param("size", "int", 1, "size of the transmitted vector chi", ""),
        Param("weight", "any", 1.2, "Omega: scalar (times I) or symmetric matrix over the selected entries", ""),
        Param("select", "any", None,
              "indices of chi the condition looks at (spec ambiguity 3); default all, "
              "[0, .., n-1] = tracking error only", ""),
    )
    state_fields: ClassVar[tuple[str, ...]] = ("_held", "count", "_started", "_sides")

    def configure(self) -> None:
        period = self.p["period"]
        if not np.isfinite(period) or period <= 0:
            raise param_error(self, "period", f"must be > 0, got {period}")
        self.period = period
        n = self.p["size"]
        sel = self.p["select"]
        self._select = np.arange(n) if sel is None else np.asarray(sel, dtype=int).reshape(-1)
        if self._select.size == 0 or self._select.min() < 0 or self._select.max() >= n:
            raise param_error(self, "select", f"must be indices in 0..{n - 1}, got {sel!r}")
        k = self._select.size
        W = np.asarray(self.p["weight"], dtype=float)
        if W.ndim == 0:
            W = W * np.eye(k)
        if W.shape != (k, k) or not np.allclose(W, W.T):
            raise param_error(self, "weight", f"must be a scalar or a symmetric {k}x{k} matrix")
        self._omega = W
        self.outputs = (*self.outputs,
                        Port("lhs", 1, "", "l_s' Omega l_s at the last sample (before the decision)"),
                        Port("rhs", 1, "", "chi' Omega chi at the last sample (the threshold)"))
        self._sides = np.zeros(2)

    def start(self, t0: float) -> None:
        super().start(t0)
        self._sides = np.zeros(self.member_shape(2))

    def sides(self) -> tuple[float, float]:
        """(l_s' Omega l_s, chi' Omega chi) for the current input and held value."""
        chi = self.u.u[self._select]
        ls = chi - self._held[self._select]
        return float(ls @ self._omega @ ls), float(chi @ self._omega @ chi)

    def condition(self, t: float) -> float:
        lhs, rhs = self.sides()
        return lhs - rhs

    def sides_members(self) -> np.ndarray:
        """:meth:`sides` of every member, shape (N, 2). Row by row: a quadratic form of a
        stacked (N, k) array is a matrix product, not bitwise the one-run ``ls @ W @ ls``."""
        chi = self.u.u[:, self._select]
        ls = chi - self._held[:, self._select]
        W = self._omega
        return np.array([(float(a @ W @ a), float(c @ W @ c)) for a, c in zip(ls, chi)]).reshape(-1, 2)

    def condition_members(self, t: float) -> np.ndarray:
        sides = self.sides_members()
        return sides[:, 0] - sides[:, 1]

    def output(self, t: float) -> None:
        if self.members is not None:
            if is_sample_hit(t, self._t0, self.period):
                self._sides[...] = self.sides_members()
                self.transmit_members(t, ~self._started | (self._sides[:, 0] > self._sides[:, 1]))  # type: ignore[operator]
            self.y.y[:] = self._held
            self.y.lhs[:, 0] = self._sides[:, 0]
            self.y.rhs[:, 0] = self._sides[:, 1]
            return
        if is_sample_hit(t, self._t0, self.period):
            lhs, rhs = self.sides()
            self._sides[:] = (lhs, rhs)
            if not self._started or lhs > rhs:
                self.transmit(t)
        self.y.y[:] = self._held
        self.y.lhs[0] = self._sides[0]
        self.y.rhs[0] = self._sides[1]
