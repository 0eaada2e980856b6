"""Reference trajectories d(t) defined by d' = phi(d, t), and the block that integrates them.

Families (``family`` parameter, coefficients in ``family_params``):

    time_harmonic : phi_i(d, t) = amplitude_i sin(omega t + phase_i)   (d enters not at all)
                    paper 002 reads "0.1 sin(2T), 0.1 cos(2T)" with T as time t:
                    amplitude [0.1, 0.1], omega 2, phase [0, pi/2]
    linear        : phi(d, t) = S d  (e.g. the autonomous oscillator S = [[0, w], [-w, 0]])

The size n comes from the amplitude (time_harmonic) or from S (linear).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from cosim.blocks import held_c, step_kernels
from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.errors import ConfigError

FAMILIES = ("time_harmonic", "linear")


@dataclass(frozen=True)
class ReferenceDynamics:
    """phi(d, t) of size n; ``jacobian`` is d phi / d d (n, n), constant for both families."""

    family: str
    n: int
    phi: Callable[[np.ndarray, float], np.ndarray]
    jacobian: np.ndarray


def reference_dynamics(family: str, params: dict[str, Any] | None = None,
                       where: str = "family_params") -> ReferenceDynamics:
    """Build phi for a named family.

    Raises
    ------
    ConfigError
        Unknown family or key, or sizes that do not fit.
    """
    params = dict(params or {})
    if family == "time_harmonic":
        allowed = {"amplitude", "omega", "phase"}
        if set(params) - allowed:
            raise ConfigError(f"time_harmonic has unknown keys {sorted(set(params) - allowed)}; "
                              f"allowed {sorted(allowed)}", key=where)
        amp = np.atleast_1d(np.asarray(params.get("amplitude", [0.1, 0.1]), dtype=float))
        n = amp.size
        phase = np.broadcast_to(np.atleast_1d(np.asarray(
            params.get("phase", [0.0, np.pi / 2] if n == 2 else 0.0), dtype=float)), (n,)).copy()
        omega = float(params.get("omega", 2.0))

        def phi(d: np.ndarray, t: float) -> np.ndarray:
            return amp * np.sin(omega * t + phase)

        return ReferenceDynamics(family, n, phi, np.zeros((n, n)))
    if family == "linear":
        if set(params) - {"S"} or "S" not in params:
            raise ConfigError("family 'linear' needs exactly the key S (n x n matrix)", key=where)
        S = np.atleast_2d(np.asarray(params["S"], dtype=float))
        if S.shape[0] != S.shape[1]:
            raise ConfigError(f"S must be square, got {S.shape}", key=where)
        return ReferenceDynamics(family, S.shape[0], lambda d, t: S @ d, S)
    raise ConfigError(f"unknown reference family {family!r}; known: {', '.join(FAMILIES)}", key=where)


@register
class ReferenceODE(Block):
    """Reference d(t) from d' = phi(d, t) (named family); outputs d and phi = d'."""

    kind = "reference.ode"
    vectorised = True
    params = (
        Param("family", "str", "time_harmonic", "phi family: time_harmonic | linear", "", choices=FAMILIES),
        Param("family_params", "any", None, "coefficients of the family (see the module docstring)"),
        Param("d0", "vector", doc="initial value d(t0), shape (n,)"),
    )

    def setup(self) -> None:
        self.dyn = reference_dynamics(self.p["family"], self.p["family_params"],
                                      f"{self.name}.parameters.family_params")
        n = self.dyn.n
        if self.p["d0"].size != n:
            raise ConfigError(f"block '{self.name}': d0 has {self.p['d0'].size} elements, phi has {n}",
                              key=f"{self.name}.parameters.d0")
        self.inputs = ()
        self.outputs = (Port("d", n, "", "reference d(t)"), Port("phi", n, "", "d'(t) = phi(d, t)"))
        self.feedthrough = False
        self.n_continuous = n

        # one run, family linear: phi = S d written straight into its target by the BLAS
        # call (dgemv) that S @ d makes for a C-contiguous S, bitwise the same (n >= 2:
        # ndarray.dot takes a 1 x 1 S for a scalar, matmul does not)
        S = self.dyn.jacobian
        self._S = S if self.dyn.family == "linear" and S.flags.c_contiguous and n >= 2 else None

    def initial_state(self) -> np.ndarray:
        return self.p["d0"].copy()

    def held_integrator(self, scheme: str) -> Callable[[float, float, int], None] | None:
        """One run: family linear, d' = S d over a step in one C call (``ref_linear``),
        where numpy's BLAS can be called from C (:func:`cosim.blocks.held_c.numpy_blas`);
        family time_harmonic, phi(t) once per distinct stage time (:class:`_HarmonicHeld`)."""
        if self.members is not None or scheme not in ("rk4", "euler"):
            return None
        if self.dyn.family == "time_harmonic":
            x = getattr(self, "x", None)
            ok = isinstance(x, np.ndarray) and x.ndim == 1 and x.shape[0] == self.dyn.n
            return _HarmonicHeld(self, scheme) if ok else None
        if self._S is None:
            return None
        if not held_c.contiguous(self.x) or self.x.shape[0] > held_c.NMAX:
            return None
        blas = held_c.numpy_blas()
        if blas is None:
            return None
        # ref_linear of csrc/held_math.c: the stage loop's arithmetic on d, each S d by
        # numpy's own dgemv call; nothing in it raises
        const = bytes(held_c.RefLinear(self.x.ctypes.data, self._S.ctypes.data, self.x.shape[0], blas.dgemv,
                                       int(scheme == "euler")))
        return held_c.held(held_c.library().ref_linear, const, (self.x, self._S), raises=False)

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        return self._phi(x, t)

    def derivatives_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        self._phi_into(x, t, out)

    def one_run_kernel(self, name: str) -> Callable[..., None] | None:
        """``output`` of the linear family as one C call: d copied, then phi = S d by
        numpy's own dgemv call (:func:`step_kernels.copy_gemv`), where it can be made."""
        if name != "output" or self._S is None or self.members is not None:
            return None
        x, y = getattr(self, "x", None), getattr(self, "y", None)
        if not isinstance(x, np.ndarray) or y is None or "d" not in y.names():
            return None  # not bound
        blas = held_c.numpy_blas()
        return None if blas is None else step_kernels.copy_gemv(x, y.d, self._S, y.phi, blas.dgemv)

    def output(self, t: float) -> None:
        self.y.d[:] = self.x
        self._phi_into(self.x, t, self.y.phi)

    def _phi_into(self, d: np.ndarray, t: float, out: np.ndarray) -> None:
        """``out[...] = phi(d, t)``; one run of the linear family: S d by its BLAS call, in
        place; of the time_harmonic family: phi at t, kept for the next call at the same t."""
        if self._S is not None and d.ndim == 1:
            self._S.dot(d, out)
        elif self.dyn.family == "time_harmonic" and d.ndim == 1:
            out[...] = self.harmonic_at(t)
        else:
            out[...] = self._phi(d, t)

    def harmonic_at(self, t: float) -> np.ndarray:
        """phi(t) of the time_harmonic family (one run), shape (n,); not to be written to.

        The last value is kept with its t: the output at a grid point and the first stage
        of the step from it ask for the same t. phi is a function of t alone, so a value
        kept for an equal t is the value (t = 0 is never kept: -0.0 equals 0.0)."""
        phi = self.dyn.phi
        memo = self.__dict__.get("_harmonic_memo")
        if memo is None:
            memo = self.__dict__["_harmonic_memo"] = _Memo()
        elif memo.t == t and t != 0.0 and memo.phi is phi:
            return memo.value
        memo.value = value = phi(self.__dict__.get("x"), t)  # d does not enter (time_harmonic)
        memo.t, memo.phi = t, phi
        return value

    def _phi(self, d: np.ndarray, t: float) -> np.ndarray:
        if d.ndim == 1:
            return self.dyn.phi(d, t)
        # members (N, n): S d_m as a stack of matrix-vector products (equal to S @ d_m
        # bitwise); time_harmonic does not depend on d: one row for every member
        if self.dyn.family == "linear":
            return (self.dyn.jacobian @ d[:, :, None])[:, :, 0]
        return np.broadcast_to(self.dyn.phi(d[0], t), d.shape).copy()


class _Memo:
    """The last phi(t) of :meth:`ReferenceODE.harmonic_at` and its t (a cache, not state:
    phi is a function of t alone)."""

    __slots__ = ("t", "value", "phi")

    def __init__(self) -> None:
        self.t = float("nan")
        self.value = np.zeros(0)
        self.phi: Callable[[np.ndarray, float], np.ndarray] | None = None  # the phi it was computed by


class _HarmonicHeld:
    """The time_harmonic family's state advanced over a step: phi(t) does not depend on d,
    so the stage loop's k2 and k3 (both phi at the half step) are one value, evaluated
    once (:meth:`ReferenceODE.harmonic_at`, which also keeps the value at the end of the
    step for the output there); phi is the family's own numpy expression, the stage
    combinations are the stage loop's operations on Python floats, element by element.
    Raises what phi raises."""

    __slots__ = ("_b", "_euler")

    def __init__(self, b: ReferenceODE, scheme: str) -> None:
        self._b = b
        self._euler = scheme == "euler"

    def __call__(self, t: float, h: float, substeps: int) -> None:
        """Advance the block's ``x`` from t over h s."""
        b = self._b
        x, phi = b.x, b.harmonic_at
        dt = h / substeps
        half, sixth = 0.5 * dt, dt / 6.0
        for i in range(substeps):
            ti = t + i * dt
            k1 = phi(ti).tolist()
            if self._euler:
                for j, (xj, a) in enumerate(zip(x.tolist(), k1)):
                    x[j] = xj + dt * a
                continue
            k2 = phi(ti + half).tolist()  # k3 too: phi at the same time
            k4 = phi(ti + dt).tolist()
            for j, (xj, a, b, d) in enumerate(zip(x.tolist(), k1, k2, k4)):
                x[j] = xj + sixth * (((a + 2.0 * b) + 2.0 * b) + d)
