"""State feedback u = N r − K x, with K designed by LQR (python-control) or given."""

from __future__ import annotations

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.errors import ConfigError


@register
class StateFeedback(Block):
    """State feedback u = N r - K x; K from LQR on (A, B, Q, R) or given directly.

    The reference gain N = -(C (A - B K)^-1 B)^-1 makes C x follow a constant r
    without steady-state error (square C (A - BK)^-1 B required). Inputs: ``x``
    (state, size n) and ``r`` (reference, size of C's rows); output ``u``.
    """

    kind = "controller.state_feedback"
    vectorised = True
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
            import control

            K, _S, _E = control.lqr(A, B, p["Q"], p["R"])
            K = np.asarray(K)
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
