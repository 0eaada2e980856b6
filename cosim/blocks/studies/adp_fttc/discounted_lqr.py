"""Discounted LQR baseline on the linearised tracking-error dynamics (paper 002 comparison).

Linearise the nominal model at the origin, A = df/dx(0), B = g(0). The discounted
cost int e^{-Upsilon t} (eps' Q eps + mu' R mu) dt is the undiscounted one of
(A - Upsilon/2 I, B), so K = lqr(A - Upsilon/2 I, B, Q, R) (python-control) and
mu = -K eps_s, from the transmitted chi_s = [eps_s; d_s].
"""

from __future__ import annotations

import numpy as np

from cosim.blocks.params import square_matrix
from cosim.blocks.models.affine import MODEL_NAMES, affine_model
from cosim.blocks.base import Block, Param, Port
from cosim.blocks.member_rows import by_rows
from cosim.blocks.registry import register


@register
@by_rows  # per-member model algebra: the one-run law on each row, bitwise
class DiscountedLqr(Block):
    """mu = -K eps_s with K the discounted LQR gain of the linearised model (python-control)."""

    kind = "controller.discounted_lqr"
    member_params = ("Q", "R", "discount", "model_params")  # per member: each row copies its own
    #: what setup() imports (python-control, seconds): imported ahead of the workers' fork
    #: (:func:`cosim.pipeline.engine.block_imports`), not at module import
    preload_modules = ("control",)
    params = (
        Param("model", "str", "affine2", "nominal model f, g (cosim.blocks.models.affine)", "", choices=MODEL_NAMES),
        Param("model_params", "any", None, "coefficient overrides of the model"),
        Param("Q", "any", [270.0, 40.0], "weight on eps: diagonal list or n x n"),
        Param("R", "any", 0.01, "input weight: scalar, diagonal list or m x m"),
        Param("discount", "float", 0.4, "discount rate Upsilon", "1/s"),
    )

    def setup(self) -> None:
        import control

        p = self.p
        model = affine_model(p["model"], p["model_params"], f"{self.name}.parameters.model_params")
        n, m = model.n, model.m
        x0 = np.zeros(n)
        A = model.jacobian(x0) - 0.5 * p["discount"] * np.eye(n)
        B = model.g(x0)
        K, P, _E = control.lqr(A, B, square_matrix(self, "Q", p["Q"], n), square_matrix(self, "R", p["R"], m))
        self.K, self.P = np.asarray(K), np.asarray(P)
        self.n = n
        self.inputs = (Port("chi_s", 2 * n, "", "transmitted extended state [eps; d]"),)
        self.outputs = (Port("mu", m, "", "control -K eps_s"),)
        self.feedthrough = True

    def output(self, t: float) -> None:
        np.dot(self.K, -self.u.chi_s[: self.n], out=self.y.mu)
