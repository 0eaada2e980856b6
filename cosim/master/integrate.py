"""Continuous block states, integrated by the master over one step with inputs held."""

from __future__ import annotations

from typing import Callable

import numpy as np

from cosim.blocks.base import Block
from cosim.errors import ConfigError

SCHEMES = ("rk4", "euler")


class ContinuousStates:
    """All continuous states of all blocks in one vector; each block's ``x`` is a view.

    Parameters
    ----------
    blocks : list of Block
    scheme : str
        ``rk4`` (classical Runge–Kutta) or ``euler`` (explicit).
    substeps : int
        Integration substeps per call of :meth:`advance`.
    """

    def __init__(self, blocks: list[Block], scheme: str = "rk4", substeps: int = 1) -> None:
        if scheme not in SCHEMES:
            raise ConfigError(f"unknown integrator '{scheme}' (choose from {', '.join(SCHEMES)})",
                              key="experiment.integrator")
        if substeps < 1:
            raise ConfigError("substeps must be >= 1", key="experiment.substeps")
        self.scheme = scheme
        self.substeps = substeps
        self.members: list[tuple[Block, slice]] = []
        off = 0
        for b in blocks:
            if b.n_continuous:
                self.members.append((b, slice(off, off + b.n_continuous)))
                off += b.n_continuous
        self.n = off
        self.x = np.zeros(off)
        for b, sl in self.members:
            b.x = self.x[sl]

    def initialize(self) -> None:
        """Take every block's ``initial_state()``."""
        for b, sl in self.members:
            x0 = np.asarray(b.initial_state(), dtype=float).reshape(-1)
            if x0.size != sl.stop - sl.start:
                raise ConfigError(f"block '{b.name}': initial_state has {x0.size} elements, "
                                  f"n_continuous is {sl.stop - sl.start}", key=b.name)
            self.x[sl] = x0

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt of the stacked state (inputs as currently on the bus)."""
        out = np.empty_like(x)
        for b, sl in self.members:
            out[sl] = b.derivatives(t, x[sl])
        return out

    def advance(self, t: float, h: float) -> None:
        """Integrate from t over h seconds, in place."""
        integrate(self.x, self.rhs, t, h, self.substeps, self.scheme)


def integrate(x: np.ndarray, f: Callable[[float, np.ndarray], np.ndarray], t: float, h: float,
              substeps: int, scheme: str) -> None:
    """Advance x (in place, any shape) from t over h s with ``substeps`` steps of ``scheme``.

    The one implementation of the schemes: the one-run path integrates its stacked state,
    the ensemble all members' rows (or one member's row) with the same arithmetic.
    """
    dt = h / substeps
    for i in range(substeps):
        ti = t + i * dt
        if scheme == "euler":
            x += dt * f(ti, x)
        else:
            k1 = f(ti, x)
            k2 = f(ti + 0.5 * dt, x + 0.5 * dt * k1)
            k3 = f(ti + 0.5 * dt, x + 0.5 * dt * k2)
            k4 = f(ti + dt, x + dt * k3)
            x += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
