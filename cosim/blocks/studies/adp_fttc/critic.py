"""Critic-only ADP controller on the extended tracking state (paper 002, eq. 13-25).

Extended state chi = [eps; d] (eps = x - d, size 2n), dynamics
F(chi) = [f(eps + d) - phi(d, t); phi(d, t)], G(chi) = [g(eps + d); 0].
Value V(chi) = W' phi_b(chi) with a polynomial basis phi_b (exponent vectors).

At a transmission (the held input ``chi_s`` changed) the control is recomputed
and then held until the next one:

    mu_s = -1/2 R^-1 G(chi_s)' dphi_b(chi_s)' W.

At every sample t_k = kT, after the outputs, the weights take one Euler step of the
normalised gradient descent (23)/(25):

    delta = dphi_b(chi) chi' - Upsilon phi_b(chi)
    g_h   = W' delta + chi' Qbar chi + mu_s' R mu_s
    W    <- W - l_h T delta g_h / (1 + delta' delta)^2

``chi_dot`` (spec ambiguity 6) is where chi' comes from: ``nominal`` F(chi) + G(chi) mu_s;
``observer`` the observer's model at its estimate, [f(xhat) + g(xhat) mu_s + A (x - xhat)
- phi; phi] (input ``xhat``); ``finite_difference`` (chi(t_k) - chi(t_k-1)) / T.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks.models.affine import MODEL_NAMES, affine_model
from cosim.blocks.base import Block, Param, Port
from cosim.blocks.approximators.polynomial import PolynomialBasis
from cosim.blocks.reference_ode import FAMILIES, reference_dynamics
from cosim.blocks.member_rows import by_rows
from cosim.blocks.registry import register
from cosim.blocks.params import param_error, square_matrix

PAPER_BASIS = [[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 2], [1, 0, 1, 0], [0, 1, 0, 1]]
"""Paper 002: phi = [chi1^2, chi2^2, chi3^2, chi4^2, chi1 chi3, chi2 chi4]."""


class ExtendedModel:
    """F(chi, t), G(chi) of the extended tracking system from a nominal model and phi."""

    def __init__(self, block: Block) -> None:
        p = block.p
        self.model = affine_model(p["model"], p["model_params"], f"{block.name}.parameters.model_params")
        self.ref = reference_dynamics(p["reference"], p["reference_params"],
                                      f"{block.name}.parameters.reference_params")
        if self.ref.n != self.model.n:
            raise param_error(block, "reference_params", f"phi has size {self.ref.n}, the model {self.model.n}")
        self.n, self.m = self.model.n, self.model.m
        g = self.model.g_constant  # G(chi) = [g; 0] once, when g does not depend on x
        self._G = None if g is None else np.vstack([g, np.zeros((self.n, self.m))])

    def F(self, chi: np.ndarray, t: float) -> np.ndarray:
        n = self.n
        eps, d = chi[:n], chi[n:]
        ph = self.ref.phi(d, t)
        return np.concatenate([self.model.f(eps + d) - ph, ph])

    def G(self, chi: np.ndarray) -> np.ndarray:
        if self._G is not None:
            return self._G
        n = self.n
        return np.vstack([self.model.g(chi[:n] + chi[n:]), np.zeros((n, self.m))])


MODEL_PARAMS = (
    Param("model", "str", "affine2", "nominal model f, g (cosim.blocks.models.affine)", "", choices=MODEL_NAMES),
    Param("model_params", "any", None, "coefficient overrides of the model"),
    Param("reference", "str", "time_harmonic", "phi family of the reference (cosim.blocks.reference_ode)", "",
          choices=FAMILIES),
    Param("reference_params", "any", None, "coefficients of the phi family"),
)


@register
@by_rows  # per-member model algebra: the one-run law on each row, bitwise
class AdpCritic(Block):
    """Critic-NN ADP tracking controller: mu from the last transmitted chi_s, weights by gradient descent."""

    kind = "controller.adp_critic"
    # per member (each row copies its own instance); the others change ports or the sample period
    member_params = ("W0", "Qbar", "R", "discount", "learning_rate", "observer_gain", "model_params",
                     "reference_params")
    params = (
        *MODEL_PARAMS,
        Param("basis", "any", PAPER_BASIS, "monomial exponent vectors, one per neuron (l x 2n)"),
        Param("W0", "vector", None, "initial weights, shape (l,); default zeros"),
        Param("Qbar", "any", [270.0, 40.0, 0.0, 0.0], "state weight on chi: diagonal list or 2n x 2n"),
        Param("R", "any", 0.01, "input weight: scalar, diagonal list or m x m"),
        Param("discount", "float", 0.4, "discount rate Upsilon", "1/s"),
        Param("learning_rate", "float", 0.01, "l_h of eq. (25)", ""),
        Param("period", "float", 0.01, "sampling period T of the weight update", "s"),
        Param("chi_dot", "str", "nominal", "chi' inside delta (ambiguity 6): nominal | observer | finite_difference",
              "", choices=("nominal", "observer", "finite_difference")),
        Param("observer_gain", "any", 1.66, "A of the observer model (chi_dot = observer only)"),
    )
    state_fields: ClassVar[tuple[str, ...]] = ("W", "mu_s", "_chi_s", "_started", "_chi_prev", "_gh")

    def setup(self) -> None:
        p = self.p
        self.ext = ExtendedModel(self)
        n, m = self.ext.n, self.ext.m
        self.basis = PolynomialBasis(p["basis"])
        if self.basis.dim != 2 * n:
            raise param_error(self, "basis", f"exponent vectors have {self.basis.dim} entries, chi has {2 * n}")
        l = self.basis.size
        self.W0 = np.zeros(l) if p["W0"] is None else p["W0"].copy()
        if self.W0.size != l:
            raise param_error(self, "W0", f"has {self.W0.size} entries, the basis {l}")
        self.Qbar = square_matrix(self, "Qbar", p["Qbar"], 2 * n)
        self.R = square_matrix(self, "R", p["R"], m)
        self.Rinv = np.linalg.inv(self.R)
        self.A_obs = square_matrix(self, "observer_gain", p["observer_gain"], n)
        if p["period"] <= 0:
            raise param_error(self, "period", f"must be > 0, got {p['period']}")
        self.period = p["period"]
        ins = [Port("chi", 2 * n, "", "extended state [x - d; d] now"),
               Port("chi_s", 2 * n, "", "last transmitted extended state")]
        if p["chi_dot"] == "observer":
            ins.append(Port("xhat", n, "", "observer estimate of x"))
        self.inputs = tuple(ins)
        self.outputs = (Port("mu", m, "", "control mu(chi_s), held between transmissions"),
                        Port("W", l, "", "critic weights"),
                        Port("g_h", 1, "", "Hamiltonian residual at the last update"))
        self.feedthrough = True
        # n = 2, m = 1, g constant, chi' nominal, the np.dot path: the element-wise parts of
        # the update on Python floats (_update_pair)
        model = self.ext.model
        self._floats_update = ((n, m) == (2, 1) and model.f_pair is not None and self.ext._G is not None
                               and p["chi_dot"] == "nominal" and self.basis.size >= 2
                               and self.Qbar.flags.c_contiguous)
        self.start(0.0)

    def start(self, t0: float) -> None:
        n, m = self.ext.n, self.ext.m
        self.W = self.W0.copy()
        self.mu_s = np.zeros(m)
        self._chi_s = np.zeros(2 * n)
        self._chi_prev = np.zeros(2 * n)
        self._started = False
        self._gh = 0.0

    def control(self, chi_s: np.ndarray) -> np.ndarray:
        """mu = -1/2 R^-1 G(chi_s)' dphi(chi_s)' W, shape (m,)."""
        return -0.5 * self.Rinv @ (self.ext.G(chi_s).T @ (self.basis.gradient(chi_s).T @ self.W))

    def output(self, t: float) -> None:
        chi_s = self.u.chi_s
        # chi_s differs from the last one: as np.array_equal (NaN never equal), on floats
        if not self._started or chi_s.tolist() != self._chi_s.tolist():
            self._chi_s[:] = chi_s
            self.mu_s = self.control(chi_s)
        self.y.mu[:] = self.mu_s
        self.y.W[:] = self.W
        self.y.g_h[0] = self._gh

    def chi_rate(self, t: float, chi: np.ndarray) -> np.ndarray:
        """chi' used in delta (see ``chi_dot``)."""
        mode = self.p["chi_dot"]
        if mode == "finite_difference" and self._started:
            return (chi - self._chi_prev) / self.period
        if mode == "observer":
            n = self.ext.n
            x, d, xhat = chi[:n] + chi[n:], chi[n:], self.u.xhat
            ph = self.ext.ref.phi(d, t)
            dxhat = self.ext.model.f(xhat) + self.ext.model.g(xhat) @ self.mu_s + self.A_obs @ (x - xhat)
            return np.concatenate([dxhat - ph, ph])
        return self.ext.F(chi, t) + self.ext.G(chi) @ self.mu_s

    def update(self, t: float) -> None:
        if self._floats_update:
            self._update_pair(t)
            return
        chi = self.u.chi.copy()
        chi_dot = self.chi_rate(t, chi)
        # np.dot where it makes the BLAS call (dgemv, the dot loop) that @ makes for these
        # shapes (2-D C-contiguous by 1-D, 1-D by 1-D or 2-D, vectors of >= 2 entries: dot
        # takes a 1-entry one for a scalar), without matmul's overhead: bitwise the same values;
        # matmul for a 1-neuron basis or a non-contiguous Qbar
        dot = np.matmul if self.basis.size < 2 or not self.Qbar.flags.c_contiguous else np.dot
        delta = dot(self.basis.gradient(chi), chi_dot) - self.p["discount"] * self.basis.value(chi)
        gh = float(dot(self.W, delta) + dot(dot(chi, self.Qbar), chi) + self.mu_s @ self.R @ self.mu_s)
        self.W = self.W - self.p["learning_rate"] * self.period * delta * gh / (1.0 + dot(delta, delta)) ** 2
        self._gh = gh
        self._chi_prev = chi
        self._started = True

    def _update_pair(self, t: float) -> None:
        """:meth:`update` for n = 2, m = 1, a constant g and chi' nominal: the same values.

        The element-wise operations of the array expressions (chi' = F + G mu_s, delta's
        difference, the weight step) on Python floats, in the same order; phi, the basis,
        the BLAS products (dot) and the matmuls stay the numpy calls the array code makes.
        G mu_s has inner dimension 1: numpy's matmul gives 0.0 + G[i, 0] mu_s[0].
        """
        chi = self.u.chi.copy()
        ext = self.ext
        e0, e1, d0, d1 = chi.tolist()
        p0, p1 = ext.ref.phi(chi[2:], t).tolist()
        f0, f1 = ext.model.f_pair(e0 + d0, e1 + d1)
        mu = self.mu_s.item()
        G = ext._G
        chi_dot = np.array(((f0 - p0) + (0.0 + G[0, 0] * mu), (f1 - p1) + (0.0 + G[1, 0] * mu),
                            p0 + (0.0 + G[2, 0] * mu), p1 + (0.0 + G[3, 0] * mu)))
        discount = self.p["discount"]
        # ndarray.dot: the call np.dot makes (PyArray_MatrixProduct2), without its dispatch
        rate = self.basis.gradient(chi).dot(chi_dot).tolist()
        value = self.basis.value(chi).tolist()
        delta = np.array([a - discount * b for a, b in zip(rate, value)])
        gh = float(self.W.dot(delta) + chi.dot(self.Qbar).dot(chi) + self.mu_s @ self.R @ self.mu_s)
        c = self.p["learning_rate"] * self.period
        q = float((1.0 + delta.dot(delta)) ** 2)
        self.W = np.array([w - ((c * dl) * gh) / q for w, dl in zip(self.W.tolist(), delta.tolist())])
        self._gh = gh
        self._chi_prev = chi
        self._started = True

    def exposed(self) -> dict[str, str]:
        return {"weights": "W", "control": "mu"}
