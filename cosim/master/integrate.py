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
        self._stages: _Stages | None = None  # built at the first advance
        self._held: Callable[[float, float, int], None] | None = None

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
        """Integrate from t over h seconds, in place.

        Where one block holds every state and offers a :meth:`Block.held_integrator`, that
        does it in one call. Otherwise the arithmetic of :func:`integrate` (the same operations in the same order, so
        bitwise equal to it), on stage buffers allocated once: each block writes its
        derivatives straight into its slice of a stage buffer (``derivatives_into``).
        """
        if self._stages is None:
            # one block holding every state may advance it in one call (Block.held_integrator)
            only = self.members[0][0] if len(self.members) == 1 else None
            self._held = only.held_integrator(self.scheme) if only is not None else None
            self._stages = _Stages(self)
        if self._held is not None:
            self._held(t, h, self.substeps)
            return
        self._stages.advance(t, h, self.substeps, self.scheme)


class _Stages:
    """Preallocated RK4 / Euler stage buffers of a :class:`ContinuousStates` and, per stage,
    each block's ``(derivatives_into, x view, derivative view)``."""

    def __init__(self, cont: ContinuousStates) -> None:
        n = cont.n
        self.x = cont.x
        self.k = [np.empty(n) for _ in range(4)]
        self.xs = np.empty(n)      # stage input x + c dt k
        self.tmp = np.empty(n)
        self.acc = np.empty(n)
        self._dt = float("nan")  # the step of the coefficient arrays (_coefficients)
        self._coef: tuple[np.ndarray, ...] = ()
        # the first stage of a step reads the inputs, the later ones may reuse them (held)
        first = [b.one_run_call("derivatives_into") for b, _ in cont.members]
        held = [b.one_run_call("derivatives_held_into") for b, _ in cont.members]
        # Block's default held variant only calls derivatives_into: call that directly
        held = [h if getattr(h, "__func__", None) is not Block.derivatives_held_into else f
                for f, h in zip(first, held)]

        def plan(calls: list[Callable], x: np.ndarray, k: np.ndarray) -> list[tuple[Callable, np.ndarray, np.ndarray]]:
            return [(fn, x[sl], k[sl]) for fn, (_, sl) in zip(calls, cont.members)]

        self.first = [plan(first, self.x, k) for k in self.k]   # stage on x itself
        self.inner = [plan(held, self.xs, k) for k in self.k]   # later stages, on xs

    def _coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """0.5 dt, dt, 2 and dt / 6 as arrays of the state's size (dt in s), kept while dt
        stays: an array-by-array ufunc call with a positional ``out`` costs least."""
        if dt != self._dt:
            n = self.x.shape[0]
            self._dt = dt
            self._coef = (np.full(n, 0.5 * dt), np.full(n, dt), np.full(n, 2.0), np.full(n, dt / 6.0))
        return self._coef

    def advance(self, t: float, h: float, substeps: int, scheme: str) -> None:
        """The ufuncs of :func:`integrate` with every operand an array: c * k as the
        element-wise product of an array filled with c and k (the same IEEE operation)."""
        x, (k1, k2, k3, k4), xs, tmp, acc = self.x, self.k, self.xs, self.tmp, self.acc
        first, inner = self.first, self.inner
        multiply, add = np.multiply, np.add
        dt = h / substeps
        half, full, two, sixth = self._coefficients(dt)
        for i in range(substeps):
            ti = t + i * dt
            for fn, xv, kv in first[0]:
                fn(ti, xv, kv)
            if scheme == "euler":
                multiply(full, k1, tmp)
                add(x, tmp, x)
                continue
            th = ti + 0.5 * dt
            multiply(half, k1, tmp)
            add(x, tmp, xs)
            for fn, xv, kv in inner[1]:
                fn(th, xv, kv)
            multiply(half, k2, tmp)
            add(x, tmp, xs)
            for fn, xv, kv in inner[2]:
                fn(th, xv, kv)
            multiply(full, k3, tmp)
            add(x, tmp, xs)
            for fn, xv, kv in inner[3]:
                fn(ti + dt, xv, kv)
            multiply(two, k2, tmp)
            add(k1, tmp, acc)
            multiply(two, k3, tmp)
            add(acc, tmp, acc)
            add(acc, k4, acc)
            multiply(sixth, acc, acc)
            add(x, acc, x)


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
