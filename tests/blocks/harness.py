"""A minimal stand-in for the master, for block unit tests only.

Binds numpy arrays to a block's ports, calls start/output/update at the sample
hits and integrates continuous states with solve_ivp over each step, inputs held.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from scipy.integrate import solve_ivp

from cosim.blocks.base import Block

Event = tuple[str, str, float, float]


class Harness:
    """Drive one block over a time grid with communication step ``h`` (s)."""

    def __init__(self, block: Block, h: float = 0.01, t0: float = 0.0, ode: str = "solve_ivp") -> None:
        self.block, self.h, self.t0 = block, h, t0
        self.ode = ode  # "solve_ivp" (tight tolerances) or "rk4" (fixed steps, cheap for stiff blocks)
        self.u = {p.name: np.zeros(p.size) for p in block.inputs}
        self.y = {p.name: np.zeros(p.size) for p in block.outputs}
        self.events: list[Event] = []
        block.bind(self.u, self.y, emit=lambda name, kind, t, v: self.events.append((name, kind, t, v)))
        block.start(t0)
        self.x = np.asarray(block.initial_state(), dtype=float).copy()
        block.x = self.x
        self.k = 0

    @property
    def t(self) -> float:
        return self.t0 + self.k * self.h

    def hit(self, t: float) -> bool:
        period = self.block.period
        if period is None:
            return True
        n = (t - self.t0) / period
        return abs(n - round(n)) < 1e-9

    def set_inputs(self, **values: Any) -> None:
        for name, v in values.items():
            self.u[name][:] = v

    def step(self, **inputs: Any) -> dict[str, np.ndarray]:
        """One communication step at the current time: inputs, output, update, integrate.

        Returns copies of the outputs produced at the step's start time.
        """
        t = self.t
        self.set_inputs(**inputs)
        if self.hit(t):
            self.block.output(t)
            out = {k: v.copy() for k, v in self.y.items()}
            self.block.update(t)
        else:
            out = {k: v.copy() for k, v in self.y.items()}
        if self.block.n_continuous and self.ode == "rk4":
            f, dt = self.block.derivatives, self.h / 10
            for i in range(10):
                ti, x = t + i * dt, self.x.copy()
                k1 = f(ti, x)
                k2 = f(ti + dt / 2, x + dt / 2 * k1)
                k3 = f(ti + dt / 2, x + dt / 2 * k2)
                k4 = f(ti + dt, x + dt * k3)
                self.x[:] = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        elif self.block.n_continuous:
            sol = solve_ivp(self.block.derivatives, (t, t + self.h), self.x, rtol=1e-10, atol=1e-12)
            self.x[:] = sol.y[:, -1]
        self.k += 1
        return out

    def run(self, n: int, inputs: Callable[[float], dict[str, Any]] | None = None) -> dict[str, np.ndarray]:
        """n steps; ``inputs(t)`` gives the inputs at each step. Returns stacked outputs."""
        rows = [self.step(**(inputs(self.t) if inputs else {})) for _ in range(n)]
        return {k: np.array([r[k] for r in rows]) for k in self.y}

    def snapshot(self) -> tuple:
        return (self.block.snapshot(), self.x.copy(), self.k, {k: v.copy() for k, v in self.y.items()},
                len(self.events))

    def restore(self, snap: tuple) -> None:
        state, x, k, y, n_events = snap
        self.block.restore(state)
        self.x[:] = x
        self.k = k
        for name, v in y.items():
            self.y[name][:] = v
        del self.events[n_events:]
