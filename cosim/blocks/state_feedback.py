"""State feedback u = N r − K x, with K designed by LQR or given.

The LQR gain is computed here as python-control's ``control.lqr`` computes it without
slycot (``care(..., method="scipy")``: SciPy's Riccati solver, then ``R \\ B' X``), with
its shape and symmetry checks, so the gain is bitwise the same (tests cross-check it)
while ``import control`` (about 2.5 s: scipy.signal, matplotlib.pyplot) is left out.
"""

from __future__ import annotations

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.params import param_error
from cosim.blocks.registry import register
from cosim.errors import ConfigError


def _checked(block: Block, name: str, value: object, rows: int, cols: int, square: bool = True,
             symmetric: bool = False) -> np.ndarray:
    # python-control's care() checks, in its order and with its words (mateqn._check_shape)
    M = np.array(value, ndmin=2, dtype=float)
    if square and M.shape[0] != M.shape[1]:
        raise param_error(block, name, "must be a square matrix")
    # one-sided like python-control's _is_symmetric, so the same matrices pass
    if symmetric and not ((M - M.T) < np.finfo(M.dtype).eps).all():
        raise param_error(block, name, "must be a symmetric matrix")
    if M.shape != (rows, cols):
        raise param_error(block, name, f"has incompatible dimensions: expected ({rows}, {cols}) "
                                       f"but found {M.shape}")
    return M


def lqr_gain(block: Block, A: object, B: object, Q: object, R: object) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time LQR: the gain K (m x n) and the Riccati solution X (n x n).

    The operations of ``control.lqr(A, B, Q, R)`` without slycot, so K is bitwise equal.

    Parameters
    ----------
    block : the block the matrices are parameters of (for the messages)
    A, B : plant matrices (n x n, n x m)
    Q, R : state and input weights (n x n, m x m), symmetric

    Raises
    ------
    ConfigError
        A matrix is not square, not symmetric or of the wrong size, naming the parameter.
    """
    from scipy.linalg import solve_continuous_are

    A_ = np.array(A, ndmin=2, dtype=float)
    B_ = np.array(B, ndmin=2, dtype=float)
    n, m = A_.shape[0], B_.shape[1]
    A_ = _checked(block, "A", A_, n, n)
    B_ = _checked(block, "B", B_, n, m, square=False)
    Q_ = _checked(block, "Q", Q, n, n, symmetric=True)
    R_ = _checked(block, "R", R, m, m, symmetric=True)
    X = solve_continuous_are(A_, B_, Q_, R_)
    return np.linalg.solve(R_, B_.T @ X), X


@register
class StateFeedback(Block):
    """State feedback u = N r - K x; K from LQR on (A, B, Q, R) or given directly.

    The reference gain N = -(C (A - B K)^-1 B)^-1 makes C x follow a constant r
    without steady-state error (square C (A - BK)^-1 B required). Inputs: ``x``
    (state, size n) and ``r`` (reference, size of C's rows); output ``u``.
    """

    kind = "controller.state_feedback"
    vectorised = True
    #: what the LQR design imports (about 0.5 s), for a worker forked ahead of the run to import
    #: beside the checks (:func:`cosim.pipeline.engine.block_imports`); not at module import,
    #: which every block lookup does
    preload_modules = ("scipy.linalg",)
    params = (
        Param("A", "matrix", None, "continuous-time plant matrix A (n x n), for LQR design"),
        Param("B", "matrix", None, "input matrix B (n x m)"),
        Param("Q", "matrix", None, "LQR state weight (n x n)"),
        Param("R", "matrix", None, "LQR input weight (m x m)"),
        Param("K", "matrix", None, "feedback gain (m x n); overrides the LQR design"),
        Param("C", "matrix", None, "output matrix for the reference gain (p x n); default first state"),
        Param("reference_gain", "bool", True, "use N (else u = -K x and r is ignored)"),
    )

    def setup(self) -> None:
        p = self.p
        A, B = p["A"], p["B"]
        if p["K"] is not None:
            K = np.atleast_2d(p["K"])
        else:
            if any(p[k] is None for k in ("A", "B", "Q", "R")):
                raise ConfigError(f"block '{self.name}': give K, or A, B, Q and R for the LQR design",
                                  key=f"{self.name}.parameters")
            K, _X = lqr_gain(self, A, B, p["Q"], p["R"])
        m, n = K.shape
        C = p["C"] if p["C"] is not None else np.eye(1, n)
        self.K = K
        self.N = np.zeros((m, C.shape[0]))
        if p["reference_gain"]:
            if A is None or B is None:
                raise ConfigError(f"block '{self.name}': the reference gain needs A and B",
                                  key=f"{self.name}.parameters.A")
            dc = C @ np.linalg.solve(A - B @ K, B)
            self.N = -np.linalg.inv(dc)
        self.inputs = (Port("x", n, doc="plant state"), Port("r", C.shape[0], doc="reference"))
        self.outputs = (Port("u", m, doc="control input"),)
        self._tmp = np.zeros(m)

    def output(self, t: float) -> None:
        y = self.y.u
        if y.ndim == 2:  # an ensemble: stacked matrix-vector products equal np.dot bitwise
            np.matmul(self.N, self.u.r[:, :, None], out=y[:, :, None])
            y -= (self.K @ self.u.x[:, :, None])[:, :, 0]
            return
        np.dot(self.N, self.u.r, out=y)
        np.dot(self.K, self.u.x, out=self._tmp)
        y -= self._tmp
