"""NN fault observer (paper 002, eq. 27-29) and the compensated input u = mu + uf_hat (eq. 28).

Observer, in x-coordinates (the d-part of chi_hat is d itself):

    xhat'  = f(xhat) + g(xhat) (u - uf_hat) + A (x - xhat)
    uf_hat' = sign * Theta (g(xhat)' e - 2 R mu)                      (29)

Spec ambiguity 4: the printed law "chi_hat' G'" does not conform. ``error_signal``
chooses e: ``observer_error`` e = xhat - x (RECONSTRUCTED default; the text defines
eps_hat = xhat - x) or ``extended_estimate`` e = xhat - d (the conventional
chi_hat = [xhat - d; d], whose G' chi_hat is g' (xhat - d)). ``sign`` multiplies the
whole bracket of (29): +1 as printed; -1 is the sign the paper's Lyapunov cancellation
needs (the cancellation uses the whole law, the -2 R mu term included). ``mu_term`` drops
the -2 R mu part when false.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks.params import square_matrix
from cosim.blocks.models.affine import MODEL_NAMES, affine_model
from cosim.blocks.base import Block, Param, Port
from cosim.blocks.member_rows import by_rows
from cosim.blocks.registry import register
from cosim.blocks.params import param_error


@register
@by_rows  # per-member model algebra: the one-run law on each row, bitwise
class NnFaultObserver(Block):
    """Fault observer (27) with gain A and fault-estimate law (29); states xhat and uf_hat."""

    kind = "observer.nn_fault"
    # per member: each row copies its own instance
    member_params = ("model_params", "gain", "Theta", "R", "xhat0", "uf0", "error_signal", "sign", "mu_term")
    params = (
        Param("model", "str", "affine2", "nominal model f, g (cosim.blocks.models.affine)", "", choices=MODEL_NAMES),
        Param("model_params", "any", None, "coefficient overrides of the model"),
        Param("gain", "any", 1.66, "observer gain A: scalar (times I), diagonal list or n x n", "1/s"),
        Param("Theta", "float", 17.52, "learning rate of the fault estimate", ""),
        Param("R", "any", 0.01, "input weight R of the -2 R mu term", ""),
        Param("xhat0", "vector", doc="initial estimate xhat(t0), shape (n,)"),
        Param("uf0", "vector", None, "initial fault estimate, shape (m,); default zeros"),
        Param("error_signal", "str", "observer_error", "e in (29): observer_error (xhat - x) | "
              "extended_estimate (xhat - d)", "", choices=("observer_error", "extended_estimate")),
        Param("sign", "float", 1.0, "sign of the whole bracket of law (29): +1 as printed, -1 as the proof needs", "",
              choices=(1.0, -1.0)),
        Param("mu_term", "bool", True, "include -2 R mu in (29)"),
    )

    def setup(self) -> None:
        p = self.p
        self.model = affine_model(p["model"], p["model_params"], f"{self.name}.parameters.model_params")
        n, m = self.model.n, self.model.m
        self.A = square_matrix(self, "gain", p["gain"], n)
        self.R = square_matrix(self, "R", p["R"], m)
        if p["xhat0"].size != n:
            raise param_error(self, "xhat0", f"has {p['xhat0'].size} entries, the model {n}")
        self.uf0 = np.zeros(m) if p["uf0"] is None else p["uf0"].copy()
        if self.uf0.size != m:
            raise param_error(self, "uf0", f"has {self.uf0.size} entries, the model has {m} inputs")
        self.inputs = (Port("x", n, "", "measured plant state"), Port("u", m, "", "applied input"),
                       Port("mu", m, "", "optimal-control part mu of the input"),
                       Port("d", n, "", "reference d (used by error_signal extended_estimate)"))
        self.outputs = (Port("xhat", n, "", "state estimate"), Port("uf_hat", m, "", "fault estimate"))
        self.feedthrough = False
        self.n_continuous = n + m
        self._c = 2.0 if p["mu_term"] else 0.0

    def initial_state(self) -> np.ndarray:
        return np.concatenate([self.p["xhat0"], self.uf0])

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        n = self.model.n
        xhat, ufh = x[:n], x[n:]
        g = self.model.g(xhat)
        dxhat = self.model.f(xhat) + g @ (self.u.u - ufh) + self.A @ (self.u.x - xhat)
        e = xhat - (self.u.d if self.p["error_signal"] == "extended_estimate" else self.u.x)
        dufh = (self.p["sign"] * self.p["Theta"]) * (g.T @ e - self._c * (self.R @ self.u.mu))
        return np.concatenate([dxhat, dufh])

    def output(self, t: float) -> None:
        n = self.model.n
        self.y.xhat[:] = self.x[:n]
        self.y.uf_hat[:] = self.x[n:]


@register
@by_rows  # per-member model algebra: the one-run law on each row, bitwise
class FaultCompensation(Block):
    """Applied input u = mu + uf_hat (eq. 28); ``hold`` both parts between transmissions or mu only."""

    kind = "controller.fault_compensation"
    member_params = ("compensate", "hold")  # per member: each row copies its own instance
    params = (
        Param("size", "int", 1, "input size m", ""),
        Param("compensate", "bool", True, "add the fault estimate (false: u = mu)"),
        Param("hold", "str", "both", "spec ambiguity 5: both (the total input held between events, as the "
              "text says: uf_hat latched when mu changes, i.e. at transmissions) | mu (uf_hat applied "
              "continuously)", "", choices=("both", "mu")),
    )
    state_fields: ClassVar[tuple[str, ...]] = ("_mu_last", "_uf_held", "_started")

    def setup(self) -> None:
        m = self.p["size"]
        if m < 1:
            raise param_error(self, "size", f"must be >= 1, got {m}")
        self.inputs = (Port("mu", m, "", "held control"), Port("uf_hat", m, "", "fault estimate"))
        self.outputs = (Port("u", m, "", "applied input"),)
        self.feedthrough = True
        self.start(0.0)

    def start(self, t0: float) -> None:
        m = self.p["size"]
        self._mu_last = np.zeros(m)
        self._uf_held = np.zeros(m)
        self._started = False

    def output(self, t: float) -> None:
        mu, ufh = self.u.mu, self.u.uf_hat
        if not self.p["compensate"]:
            self.y.u[:] = mu
            return
        if self.p["hold"] == "mu":
            np.add(mu, ufh, out=self.y.u)
            return
        if not self._started or not np.array_equal(mu, self._mu_last):
            self._mu_last = mu.copy()
            self._uf_held = ufh.copy()
            self._started = True
        np.add(mu, self._uf_held, out=self.y.u)
