"""Linear blocks: gain, sum, integrator, state space and transfer function."""

from __future__ import annotations

from typing import Callable, ClassVar

import numpy as np

from cosim.blocks import linear_c, step_kernels
from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.blocks.params import is_sample_hit, param_error


_GAIN: Callable[[np.ndarray, np.ndarray, np.ndarray], None] | None = None


@register
class Gain(Block):
    """Matrix gain y = K u; u has K's columns, y its rows.

    Computed by one compiled kernel for one run and for the member axis
    (:mod:`cosim.blocks.linear_c`): ``y[i]`` is the left-to-right sum of ``K[i, j] u[j]``,
    without fused multiply-adds, so every member equals its one-run output bitwise.
    """

    kind = "gain"
    vectorised = True
    params = (Param("K", "matrix", doc="gain matrix, shape (p, m); a scalar is 1x1", unit=""),)

    def setup(self) -> None:
        K = self.p["K"]
        if K.size == 0:
            raise param_error(self, "K", "is empty")
        self._K = np.ascontiguousarray(K, dtype=float)
        self.inputs = (Port("u", K.shape[1], "", "input, shape (m,)"),)
        self.outputs = (Port("y", K.shape[0], "", "K u, shape (p,)"),)
        self.feedthrough = True

    def bind(self, inputs, outputs, emit=None) -> None:  # noqa: D102 - cache the views
        super().bind(inputs, outputs, emit)
        self._uv, self._yv = self.u.u, self.y.y
        global _GAIN
        if _GAIN is None:  # built on first use; a module global keeps the block picklable
            _GAIN = linear_c.library().gain

    def output(self, t: float) -> None:
        # u (m,) and y (p,), or (N, m) and (N, p) in an ensemble: the same kernel either way
        _GAIN(self._K, self._uv, self._yv)  # type: ignore[misc]


class _TwoTerms:
    """The bound ports of a one-run Sum of two summands: y = s0 u0 +/- u1."""

    __slots__ = ("y", "s0", "u0", "plus", "u1", "size")

    def __init__(self, y: np.ndarray, s0: float, u0: np.ndarray, plus: bool, u1: np.ndarray) -> None:
        self.y, self.s0, self.u0, self.plus, self.u1 = y, s0, u0, plus, u1
        self.size = y.shape[0]


@register
class Sum(Block):
    """Signed sum y = s1 u1 + s2 u2 + ... of equally sized inputs u1..un."""

    kind = "sum"
    vectorised = True
    params = (
        Param("signs", "any", "++", "one sign per input: a string like '+-' or a list of +1/-1", ""),
        Param("size", "int", 1, "size of every input and of the output", ""),
    )

    def setup(self) -> None:
        signs = self.p["signs"]
        if isinstance(signs, str):
            if not signs or set(signs) - {"+", "-"}:
                raise param_error(self, "signs", f"must be made of '+' and '-', got {signs!r}")
            values = [1.0 if c == "+" else -1.0 for c in signs]
        else:
            try:
                values = [float(s) for s in signs]
            except (TypeError, ValueError):
                raise param_error(self, "signs", f"must be a string or a list of +1/-1, got {signs!r}") from None
            if not values or any(v not in (1.0, -1.0) for v in values):
                raise param_error(self, "signs", f"must be a non-empty list of +1/-1, got {signs!r}")
        if self.p["size"] < 1:
            raise param_error(self, "size", f"must be >= 1, got {self.p['size']}")
        n = self.p["size"]
        self._signs = tuple(values)
        self._names = tuple(f"u{i + 1}" for i in range(len(values)))
        self.inputs = tuple(Port(name, n, "", f"summand {name}") for name in self._names)
        self.outputs = (Port("y", n, "", "signed sum"),)
        self.feedthrough = True

    def bind(self, inputs, outputs, emit=None) -> None:  # type: ignore[override]
        super().bind(inputs, outputs, emit)
        self._terms = tuple(zip(self._signs, (inputs[n] for n in self._names)))
        # one run with two summands (1-D ports): the same IEEE operations, element by
        # element on Python floats (u1 * s1, then + or - u2), without two ufunc calls
        y = outputs["y"]
        self._pair: _TwoTerms | None = None
        if y.ndim == 1 and len(self._terms) == 2:
            (s0, u0), (s1, u1) = self._terms
            self._pair = _TwoTerms(y, s0, u0, s1 > 0, u1)

    def one_run_kernel(self, name: str) -> Callable[..., None] | None:
        """``output`` of two summands on 1-D ports as one C call (:func:`step_kernels.sum2`:
        the same float operations, u1 * s1 then + or - u2), where it can be made."""
        pair = getattr(self, "_pair", None)
        if name != "output" or pair is None or self.members is not None:
            return None
        return step_kernels.sum2(pair.y, pair.u0, pair.s0, pair.plus, pair.u1)

    def output(self, t: float) -> None:
        if self._pair is not None:
            pair = self._pair
            y, s0, u0, plus, u1 = pair.y, pair.s0, pair.u0, pair.plus, pair.u1
            if pair.size == 2:
                a0, a1 = u0.tolist()
                b0, b1 = u1.tolist()
                if plus:
                    y[0] = a0 * s0 + b0
                    y[1] = a1 * s0 + b1
                else:
                    y[0] = a0 * s0 - b0
                    y[1] = a1 * s0 - b1
                return
            if pair.size == 1:
                y[0] = u0.item() * s0 + u1.item() if plus else u0.item() * s0 - u1.item()
                return
            if plus:
                for i, (a, b) in enumerate(zip(u0.tolist(), u1.tolist())):
                    y[i] = a * s0 + b
            else:
                for i, (a, b) in enumerate(zip(u0.tolist(), u1.tolist())):
                    y[i] = a * s0 - b
            return
        y = self.y.y
        (s0, u0), *rest = self._terms
        np.multiply(u0, s0, out=y)
        for s, u in rest:
            if s > 0:
                np.add(y, u, out=y)
            else:
                np.subtract(y, u, out=y)


@register
class Integrator(Block):
    """Continuous integrator dx/dt = u, y = x."""

    kind = "integrator"
    vectorised = True  # y = x and dx/dt = u are the same element-wise on (N, n) arrays
    params = (Param("x0", "vector", 0.0, "initial state, shape (n,); sets the size", ""),)

    def setup(self) -> None:
        self._x0 = np.atleast_1d(np.asarray(self.p["x0"], dtype=float)).copy()
        n = len(self._x0)
        self.inputs = (Port("u", n, "", "rate of change of y"),)
        self.outputs = (Port("y", n, "", "integral of u plus x0"),)
        self.feedthrough = False
        self.n_continuous = n

    def initial_state(self) -> np.ndarray:
        return self._x0.copy()

    def output(self, t: float) -> None:
        self.y.y[:] = self.x

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        return self.u.u.copy()


_SS_COMMON = (
    Param("dt", "float", 0.0, "sample period of a discrete-time system; 0 = continuous time", "s"),
    Param("x0", "vector", None, "initial state, shape (n,); default zeros", ""),
)


@register
class StateSpace(Block):
    """Linear state space dx/dt = A x + B u (or x+ = A x + B u with dt), y = C x + D u."""

    kind = "state_space"
    vectorised = True  # stacked matrix-vector products (see _stacked), one per member row
    params = (
        Param("A", "matrix", doc="state matrix, shape (n, n); [] for a static gain", unit=""),
        Param("B", "matrix", doc="input matrix, shape (n, m)", unit=""),
        Param("C", "matrix", doc="output matrix, shape (p, n)", unit=""),
        Param("D", "matrix", None, "feedthrough matrix, shape (p, m); default zeros", ""),
        *_SS_COMMON,
    )
    state_fields: ClassVar[tuple[str, ...]] = ("_xd",)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
        """(A, B, C, D) from the parameters; D may be None (zeros)."""
        return self.p["A"], self.p["B"], self.p["C"], self.p["D"]

    def setup(self) -> None:
        A, B, C, D = self.matrices()
        n = A.shape[0] if A.size else 0
        A = A.reshape(n, n) if n == 0 else A
        if A.shape != (n, n):
            raise param_error(self, "A", f"must be square, got shape {A.shape}")
        if n == 0:
            if D is None:
                raise param_error(self, "D", "is needed when A is empty (static gain)")
            p, m = D.shape
            B, C = np.zeros((0, m)), np.zeros((p, 0))
        else:
            if B.shape[0] != n:
                raise param_error(self, "B", f"must have {n} rows (as A), got shape {B.shape}")
            if C.shape[1] != n:
                raise param_error(self, "C", f"must have {n} columns (as A), got shape {C.shape}")
            m, p = B.shape[1], C.shape[0]
            if D is None:
                D = np.zeros((p, m))
            elif D.shape != (p, m):
                raise param_error(self, "D", f"must have shape {(p, m)}, got {D.shape}")
        x0 = self.p["x0"]
        if x0 is None:
            x0 = np.zeros(n)
        elif x0.shape != (n,):
            raise param_error(self, "x0", f"must have {n} elements, got {x0.size}")
        dt = self.p["dt"]
        if not np.isfinite(dt) or dt < 0:
            raise param_error(self, "dt", f"must be >= 0, got {dt}")
        self._A, self._B, self._C, self._D = (np.ascontiguousarray(M, dtype=float) for M in (A, B, C, D))
        self._x0 = np.asarray(x0, dtype=float).copy()
        self._has_D = bool(np.any(self._D != 0))
        self.discrete = dt > 0
        self.inputs = (Port("u", m, "", "input, shape (m,)"),)
        self.outputs = (Port("y", p, "", "C x + D u, shape (p,)"),)
        self.feedthrough = self._has_D
        self.period = dt if self.discrete else None
        self.n_continuous = 0 if self.discrete else n
        self._xd = self._x0.copy() if self.discrete else np.zeros(0)
        self._t0 = 0.0

    def start(self, t0: float) -> None:
        self._t0 = t0
        if self.members is not None:
            n = self._x0.size if self.discrete else 0
            self._xd = np.empty(self.member_shape(n))
            self._xd[:] = self._x0[:n]
        elif self.discrete:
            self._xd = self._x0.copy()

    def initial_state(self) -> np.ndarray:
        return np.zeros(0) if self.discrete else self._x0.copy()

    def output(self, t: float) -> None:
        if self.discrete and not is_sample_hit(t, self._t0, self.period):
            return  # between hits the output is held
        y = self.y.y
        x = self._xd if self.discrete else self.x
        if self.members is not None:
            np.matmul(self._C, x[:, :, None], out=y[:, :, None])
            if self._has_D:
                y += _stacked(self._D, self.u.u)
            return
        np.matmul(self._C, x, out=y)
        if self._has_D:
            y += self._D @ self.u.u

    def update(self, t: float) -> None:
        if self.discrete and is_sample_hit(t, self._t0, self.period):
            if self.members is not None:
                self._xd = _stacked(self._A, self._xd) + _stacked(self._B, self.u.u)
            else:
                self._xd = self._A @ self._xd + self._B @ self.u.u

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        if self.members is not None:
            return _stacked(self._A, x) + _stacked(self._B, self.u.u)
        return self._A @ x + self._B @ self.u.u


def _stacked(M: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``M @ X[m]`` for every row m of X (N, k), shape (N, p).

    A stack of matrix-vector products equals the one-run ``M @ x`` bitwise
    (tests/blocks/test_vectorised_studies.py checks it on strided rows); the matrix
    product ``X @ M.T`` does not.
    """
    return np.matmul(M, X[:, :, None])[:, :, 0]


@register
class TransferFunction(StateSpace):
    """SISO transfer function num(s)/den(s) (num(z)/den(z) with dt), realised by control.tf2ss."""

    kind = "transfer_function"
    #: what matrices() imports (python-control, for tf2ss): imported ahead of the workers' fork
    #: (:func:`cosim.pipeline.engine.block_imports`), not at module import
    preload_modules = ("control",)
    params = (
        Param("num", "vector", doc="numerator coefficients, highest power first", unit=""),
        Param("den", "vector", doc="denominator coefficients, highest power first", unit=""),
        *_SS_COMMON,
    )

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
        num, den = self.p["num"], self.p["den"]
        if len(den) == 0 or not np.any(den != 0):
            raise param_error(self, "den", f"must have a non-zero coefficient, got {den.tolist()}")
        den = np.trim_zeros(den, "f")
        num = np.trim_zeros(num, "f")
        if len(num) == 0:
            num = np.zeros(1)
        if len(num) > len(den):
            raise param_error(
                self, "num", f"has degree {len(num) - 1} > {len(den) - 1} of den (improper)"
            )
        try:
            import control  # imported here: python-control takes ~1 s to import

            ss = control.tf2ss(num.tolist(), den.tolist())
        except Exception as exc:  # python-control raises several types for bad polynomials
            raise param_error(self, "num", f"cannot be realised with den: {exc}") from None
        return (np.asarray(ss.A, float), np.asarray(ss.B, float),
                np.asarray(ss.C, float), np.asarray(ss.D, float))
