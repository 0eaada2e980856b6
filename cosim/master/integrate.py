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
        self._held: Callable[[float, float, int], None] | None = None  # one block's, the whole step
        self._split: _Split | None = None  # some blocks' held integrators and a stage loop
        self._step: Callable[[float, float], None] | None = None  # one step (t, h), planned at the first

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

        Blocks that offer a :meth:`Block.held_integrator` advance their own state in one
        call each; the others go through the arithmetic of :func:`integrate` (the same
        operations in the same order, so bitwise equal to it) on stage buffers allocated
        once, each block writing its derivatives straight into its slice of a stage buffer
        (``derivatives_into``). Every element gets the same operations either way: the
        inputs are held over the step and one block's derivatives do not read another's
        state. Where one block holds every state its held integrator is the whole step.
        """
        step = self._step
        if step is None:
            step = self._plan()
        step(t, h)

    def _plan(self) -> Callable[[float, float], None]:
        """Ask every block for its held integrator (at the first advance: the blocks are
        bound and started by then), lay out the stage loop for the stacked state and
        return the step ``(t, h)`` that :meth:`advance` calls from then on."""
        self._stages = stages = _Stages(self.x, self.members)
        helds = [b.held_integrator(self.scheme) for b, _ in self.members]
        m, scheme = self.substeps, self.scheme
        if len(helds) == 1 and helds[0] is not None:
            held = self._held = helds[0]
            self._step = lambda t, h: held(t, h, m)
        elif any(fn is not None for fn in helds):
            self._split = split = _Split(self, helds, stages)
            self._step = split.advance
            if split.rest is None and not any(getattr(fn, "raises", True) for fn in split.held):
                # every block advances itself and none of them can raise: nothing to put back
                self._step = _each(tuple(split.held), m)
        else:
            self._step = lambda t, h: stages.advance(t, h, m, scheme)
        return self._step


def _each(calls: tuple[Callable[[float, float, int], None], ...], substeps: int) -> Callable[[float, float], None]:
    """A step made by ``calls``, each advancing its own block's state (none can raise)."""
    def step(t: float, h: float) -> None:
        for fn in calls:
            fn(t, h, substeps)
    return step


class _Split:
    """One step of a stacked state where some blocks advance themselves (held integrators)
    and the others go through a stage loop over their own states.

    Errors stay those of the stage loop over the whole state (the reference): x is kept at
    the start of the step, and where anything raises it is put back and the step is done
    again by the reference, which then raises what it raises first (or, should it not
    raise, gives the step's values). Derivatives are called again then, as after an event
    location's rollback: they depend on the state and the held inputs only.
    """

    def __init__(self, cont: ContinuousStates, helds: list[Callable[[float, float, int], None] | None],
                 reference: "_Stages") -> None:
        self.x = cont.x
        self.substeps, self.scheme = cont.substeps, cont.scheme
        self.reference = reference
        self.saved = np.empty(cont.n)
        self.held = [fn for fn in helds if fn is not None]
        rest = [(b, sl) for (b, sl), fn in zip(cont.members, helds) if fn is None]
        self.rest: _Stages | None = None
        self.index: np.ndarray | None = None  # positions of the stage-loop states in x, when not one range
        self.rest_x = np.empty(0)
        if not rest:
            return
        pos = np.concatenate([np.arange(sl.start, sl.stop) for _, sl in rest])
        lo = int(pos[0])
        if np.array_equal(pos, np.arange(lo, lo + pos.size)):
            self.rest_x = cont.x[lo:lo + pos.size]  # one range of x: its view
            members = [(b, slice(sl.start - lo, sl.stop - lo)) for b, sl in rest]
        else:
            self.index = pos
            self.rest_x = np.empty(pos.size)  # gathered per step, scattered back
            members, off = [], 0
            for b, sl in rest:
                members.append((b, slice(off, off + sl.stop - sl.start)))
                off += sl.stop - sl.start
        self.rest = _Stages(self.rest_x, members)

    def advance(self, t: float, h: float) -> None:
        """One step from t over h s (see the class docstring)."""
        x, saved = self.x, self.saved
        substeps, scheme = self.substeps, self.scheme
        np.copyto(saved, x)
        try:
            for fn in self.held:
                fn(t, h, substeps)
            rest = self.rest
            if rest is not None:
                index = self.index
                if index is None:
                    rest.advance(t, h, substeps, scheme)
                else:
                    np.take(x, index, out=self.rest_x)
                    rest.advance(t, h, substeps, scheme)
                    x[index] = self.rest_x
        except Exception:
            np.copyto(x, saved)
            self.reference.advance(t, h, substeps, scheme)


class _Stages:
    """Preallocated RK4 / Euler stage buffers of a state ``x`` stacked from ``members``
    (block, slice of x) and, per stage, each block's ``(derivatives_into, x view,
    derivative view)``."""

    def __init__(self, x: np.ndarray, members: list[tuple[Block, slice]]) -> None:
        n = x.shape[0]
        self.x = x
        self.k = [np.empty(n) for _ in range(4)]
        self.xs = np.empty(n)      # stage input x + c dt k
        self.tmp = np.empty(n)
        self.acc = np.empty(n)
        self._dt = float("nan")  # the step of the coefficient arrays (_coefficients)
        self._coef: tuple[np.ndarray, ...] = ()
        # the first stage of a step reads the inputs, the later ones may reuse them (held)
        first = [b.one_run_call("derivatives_into") for b, _ in members]
        held = [b.one_run_call("derivatives_held_into") for b, _ in members]
        # Block's default held variant only calls derivatives_into: call that directly
        held = [h if getattr(h, "__func__", None) is not Block.derivatives_held_into else f
                for f, h in zip(first, held)]

        def plan(calls: list[Callable], x: np.ndarray, k: np.ndarray) -> list[tuple[Callable, np.ndarray, np.ndarray]]:
            return [(fn, x[sl], k[sl]) for fn, (_, sl) in zip(calls, members)]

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
