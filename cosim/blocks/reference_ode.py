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
        """Family linear, one run: d' = S d over a step in one C call (:class:`_LinearHeld`),
        where numpy's BLAS can be called from C (:func:`cosim.blocks.held_c.numpy_blas`)."""
        if self._S is None or self.members is not None or scheme not in ("rk4", "euler"):
            return None
        if not held_c.contiguous(self.x) or self.x.shape[0] > held_c.NMAX:
            return None
        blas = held_c.numpy_blas()
        return None if blas is None else _LinearHeld(self, blas, scheme)

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        return self._phi(x, t)

    def derivatives_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        self._phi_into(x, t, out)

    def one_run_kernel(self, name: str) -> Callable[..., None] | None:
        """``output`` of the linear family as one C call: d copied, then phi = S d by
        numpy's own dgemv call (:func:`step_kernels.copy_gemv`), where it can be made."""
        if name != "output" or self._S is None or self.members is not None:
            return None
        x = getattr(self, "x", None)
        blas = held_c.numpy_blas()
        if not isinstance(x, np.ndarray) or blas is None:
            return None
        return step_kernels.copy_gemv(x, self.y.d, self._S, self.y.phi, blas.dgemv)

    def output(self, t: float) -> None:
        self.y.d[:] = self.x
        self._phi_into(self.x, t, self.y.phi)

    def _phi_into(self, d: np.ndarray, t: float, out: np.ndarray) -> None:
        """``out[...] = phi(d, t)``; one run of the linear family: S d by its BLAS call, in place."""
        if self._S is not None and d.ndim == 1:
            self._S.dot(d, out)
        else:
            out[...] = self._phi(d, t)

    def _phi(self, d: np.ndarray, t: float) -> np.ndarray:
        if d.ndim == 1:
            return self.dyn.phi(d, t)
        # members (N, n): S d_m as a stack of matrix-vector products (equal to S @ d_m
        # bitwise); time_harmonic does not depend on d: one row for every member
        if self.dyn.family == "linear":
            return (self.dyn.jacobian @ d[:, :, None])[:, :, 0]
        return np.broadcast_to(self.dyn.phi(d[0], t), d.shape).copy()


class _LinearHeld:
    """The linear family's state advanced over a step by ``ref_linear`` of
    csrc/held_math.c: the stage loop's arithmetic on d, each S d by numpy's own dgemv call.
    Nothing in it raises. Holds the block's S and state while it lives (made per run)."""

    __slots__ = ("_b", "_x", "_S", "_const", "_euler", "_call")

    def __init__(self, b: ReferenceODE, blas: held_c.Blas, scheme: str) -> None:
        self._b, self._x, self._S = b, b.x, b._S
        assert self._S is not None
        self._const = bytes(held_c.RefLinear(b.x.ctypes.data, self._S.ctypes.data, b.x.shape[0], blas.dgemv))
        self._euler = int(scheme == "euler")
        self._call = held_c.library().ref_linear

    def __call__(self, t: float, h: float, substeps: int) -> None:
        """Advance the block's ``x`` from t over h s (phi does not depend on t)."""
        if self._b.x is not self._x:  # the state array was replaced: the pointer would be stale
            raise RuntimeError(f"block '{self._b.name}': its state was replaced under its held integrator")
        self._call(self._const, h, substeps, self._euler)
