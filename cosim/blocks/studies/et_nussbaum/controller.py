"""Adaptive neural dynamic surface control with Nussbaum gains (paper 000).

``controller.nussbaum_dsc`` tracks ``y_d`` with ``x_1`` of an n-state non-strict
feedback plant whose control directions ``h_i(t)`` are unknown in sign and size.
Step i = 1..n of the design (spec-000 items 1-10):

* errors ``z_1 = x_1 - y_d``, ``z_i = x_i - x_{i,c}``; first-order filters
  ``ι_i dx_{i,c}/dt + x_{i,c} = α_{i-1}``, ``x_{i,c}(0) = α_{i-1}(0)``;
* compensation signals (Farrell form with a finite-time term), ``q(0) = 0``:
  ``dq_i/dt = -κ_i q_i - l_i sig^β(q_i) + (x_{i+1,c} - α_i) + q_{i+1}``,
  ``dq_n/dt = -κ_n q_n - l_n sig^β(q_n)``; compensated errors ``v_i = z_i - q_i``;
* RBF networks on all states, ``Z_i = [x_1 .. x_n, v_i]``, one adaptive law
  ``dθ̂/dt = Σ_i λ/(2 a_i²) v_i⁶ S_iᵀS_i - σ θ̂``;
* ``ᾱ_i = k_i v_i + θ̂/(2 a_i²) v_i³ S_iᵀS_i + ¾ v_i + c_i sig^{4β-3}(v_i)``,
  ``α_i = N(ξ_i) ᾱ_i``, ``dξ_i/dt = γ_i v_i³ ᾱ_i``;
* the control ``ϖ`` offered to the event trigger (``control_form``):
  ``nussbaum_gain``: ``ϖ = N(ξ_n) w̄``, ``w̄ = (1+μ0)[ᾱ_n tanh(v_n³ᾱ_n/o) + ι tanh(v_n³ι/o)]``,
  ``dξ_n/dt = γ_n v_n³ w̄``;
  ``spec_literal``: ``ϖ = -(1+μ0)[α_n tanh(v_n³α_n/o) + ι tanh(v_n³ι/o)]`` with
  ``α_n = N(ξ_n)ᾱ_n`` as the spec writes it.  ``x tanh(v³x/o)`` has the sign of
  ``v`` whatever the sign of ``x``, so this form loses the Nussbaum sign and the
  loop is unstable for ``h_n < 0``; it is kept so that a reader can see that.

Continuous state (length 3n): ``[x_{2,c} .. x_{n,c}, q_1 .. q_n, θ̂, ξ_1 .. ξ_n]``,
integrated by the master with the inputs held over a step.

The law is computed in C (:mod:`.members`, the same IEEE operations and libm calls, so
the same doubles, and the same exceptions at the same point), for one run as for a
member axis; :meth:`NussbaumDSC._law` below is the readable reference, used where the
C law does not serve and when ``c_law`` is set False (tests compare the two).
"""

from __future__ import annotations

import math
from typing import Any, Callable, ClassVar

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.studies.et_nussbaum import members
from cosim.blocks.studies.et_nussbaum.nussbaum_functions import NUSSBAUM_FUNCTIONS
from cosim.blocks.approximators.rbf import GaussianRBF
from cosim.blocks.registry import register
from cosim.blocks.params import param_error

CONTROL_FORMS = ("nussbaum_gain", "spec_literal")
SMOOTHINGS = ("tanh", "none")
COMPENSATION = ("on", "off")

_VEC = ("k", "c", "a", "gamma", "kappa", "l", "nn")


def _stage(name: str, default: float, doc: str, unit: str = "") -> Param:
    return Param(name, "vector", [default], doc + " (one value or one per stage)", unit)


@register
class NussbaumDSC(Block):
    """Event-triggered adaptive neural DSC with Nussbaum gains and compensation signals (paper 000)."""

    kind = "controller.nussbaum_dsc"
    params = (
        Param("n", "int", 2, "number of plant states n (stages of the design)"),
        _stage("k", 2.0, "gain k_i of the linear term k_i v_i of ᾱ_i"),
        _stage("c", 1.0, "gain c_i of the finite-time term c_i sig^{4β-3}(v_i)"),
        _stage("a", 1.0, "NN design constant a_i (θ̂/(2a_i²) and λ/(2a_i²))"),
        _stage("gamma", 1.0, "Nussbaum adaptation gain γ_i of dξ_i/dt = γ_i v_i³ ᾱ_i"),
        _stage("kappa", 2.0, "compensation gain κ_{1,i}", "1/s"),
        _stage("l", 1.0, "finite-time compensation gain l_i"),
        _stage("nn", 1.0, "1 = stage i has its RBF term, 0 = none (Example 2: the first subsystem is linear)"),
        Param("filter_tau", "vector", [0.05], "time constants ι_i of the first-order filters for x_{2,c}..x_{n,c}", "s"),
        Param("beta", "float", 0.9, "finite-time power β in (3/4, 1)"),
        Param("lam", "float", 1.0, "adaptation gain λ of θ̂"),
        Param("sigma", "float", 0.1, "σ-modification leakage of θ̂", "1/s"),
        Param("mu0", "float", 0.2, "relative threshold μ0 of the trigger (enters (1+μ0)), 0 < μ0 < 1"),
        Param("iota", "float", 0.5, "robustifying term ι of ϖ, ι > μ1 csch(϶)/(1-μ0)"),
        Param("o", "float", 0.1, "tanh smoothing width o of ϖ"),
        Param("nussbaum", "str", "exp_cos", "Nussbaum function: exp_cos = e^{ξ²}cos(πξ/2), sq_cos = ξ²cos ξ",
              choices=tuple(NUSSBAUM_FUNCTIONS)),
        Param("control_form", "str", "nussbaum_gain", "placement of N(ξ_n) in ϖ (see module doc)",
              choices=CONTROL_FORMS),
        Param("smoothing", "str", "tanh", "tanh: |v|^p tanh(v/eps_s) in place of sig^p(v), p = 4β-3 (Remark 3); none",
              choices=SMOOTHINGS),
        Param("eps_s", "float", 0.05, "width of the tanh smoothing of sig^{4β-3}"),
        Param("compensation", "str", "on", "compensation signals q_i on (spec) or off (plain DSC)",
              choices=COMPENSATION),
        Param("rbf_nodes", "int", 9, "RBF nodes per network (centres on the diagonal)"),
        Param("rbf_low", "float", -2.0, "first RBF centre (every input)"),
        Param("rbf_high", "float", 2.0, "last RBF centre (every input)"),
        Param("rbf_width", "float", 2.0, "RBF width κ_j"),
    )
    member_time: ClassVar[bool] = True  # the law does not depend on t
    state_fields: ClassVar[tuple[str, ...]] = ("_filters_set",)
    vectorised: ClassVar[bool] = True  # the member-axis law is in .members
    # stage gains a sweep varies: per member, (N,) arrays in the member-axis law
    member_params: ClassVar[tuple[str, ...]] = ("k", "c", "a", "gamma", "kappa", "l")
    c_law: bool = True  # False: the one-run block computes with the Python reference law (_law)

    def setup(self) -> None:
        n = self.p["n"]
        if n < 1:
            raise param_error(self, "n", f"must be >= 1, got {n}")
        self.n = n
        for name in _VEC:
            v = self.p[name]
            if v.size not in (1, n):
                raise param_error(self, name, f"needs 1 or {n} values, got {v.size}")
            setattr(self, "_" + name, np.broadcast_to(v, (n,)).astype(float).tolist())
        tau = self.p["filter_tau"]
        if tau.size not in (1, max(n - 1, 1)) or np.any(tau <= 0):
            raise param_error(self, "filter_tau", f"needs 1 or {n - 1} values > 0, got {tau}")
        self._tau = np.broadcast_to(tau, (max(n - 1, 1),)).astype(float)[: n - 1].tolist()
        beta = self.p["beta"]
        if not 0.75 < beta < 1.0:
            raise param_error(self, "beta", f"must lie in (3/4, 1), got {beta}")
        if not 0.0 < self.p["mu0"] < 1.0:
            raise param_error(self, "mu0", f"must lie in (0, 1), got {self.p['mu0']}")
        for name in ("o", "eps_s", "rbf_width", "iota"):
            if not self.p[name] > 0:
                raise param_error(self, name, f"must be > 0, got {self.p[name]}")
        self._p_ft = 4.0 * beta - 3.0
        self._rbf = GaussianRBF.evenly(n + 1, self.p["rbf_nodes"], self.p["rbf_low"],
                                       self.p["rbf_high"], self.p["rbf_width"])
        # S_jᵀS_j = exp(-2 ||Z - c_j||² / w_j²): node j as (c_j, (n+1) c_j², 2 / w_j²)
        self._nodes = [(float(c[0]), (n + 1) * float(c[0]) ** 2, 2.0 / float(w) ** 2)
                       for c, w in zip(self._rbf.centres, self._rbf.widths)]
        self._inv2a2 = [0.5 / a**2 for a in self._a]
        self._beta = beta
        self._smooth = self.p["smoothing"] == "tanh"
        self._mu0, self._iota, self._o, self._eps_s = (self.p[k] for k in ("mu0", "iota", "o", "eps_s"))
        self._lam, self._sigma = self.p["lam"], self.p["sigma"]
        self._nfun = NUSSBAUM_FUNCTIONS[self.p["nussbaum"]]
        self._comp = self.p["compensation"] == "on"
        self._literal = self.p["control_form"] == "spec_literal"
        self.inputs = (Port("x", n, "", "plant state x_1..x_n"), Port("yd", 1, "", "reference y_d"))
        self.outputs = (
            Port("varpi", 1, "", "control ϖ offered to the trigger"),
            Port("z", n, "", "tracking / surface errors z_i"),
            Port("vc", n, "", "compensated errors v_i = z_i - q_i"),
            Port("xi", n, "", "Nussbaum arguments ξ_i"),
            Port("N", n, "", "Nussbaum gains N(ξ_i)"),
            Port("theta", 1, "", "adaptive parameter θ̂"),
            Port("alpha", n, "", "virtual controls α_i (α_n: N(ξ_n) ᾱ_n)"),
            Port("q", n, "", "compensation signals q_i"),
        )
        self.feedthrough = True
        self.n_continuous = 3 * n
        nf = n - 1
        self._sl_xc, self._sl_q = slice(0, nf), slice(nf, nf + n)
        self._i_th, self._sl_xi = nf + n, slice(nf + n + 1, 3 * n)
        self._filters_set = False

    def bind_member_parameters(self, singles: list[Block]) -> None:
        self.__dict__.pop("_member_c", None)  # the C law's constants hold the gains (members.py)
        for attr in ("_k", "_c", "_gamma", "_kappa", "_l", "_inv2a2"):
            setattr(self, attr, [np.array([getattr(s, attr)[i] for s in singles]) for i in range(self.n)])

    def start(self, t0: float) -> None:
        self._filters_set = False if self.members is None else np.zeros(self.members, dtype=bool)

    # ----------------------------------------------------------------- design
    def _ft_term(self, v: float) -> float:
        """sig^{4β-3}(v), or its tanh-smoothed form |v|^p tanh(v/eps_s)."""
        mag = abs(v) ** self._p_ft
        if self._smooth:
            return mag * math.tanh(v / self._eps_s)
        return math.copysign(mag, v) if v != 0.0 else 0.0

    def _s2(self, x: list[float], v: float) -> float:
        """S(Z)ᵀS(Z) at Z = [x_1 .. x_n, v]; diagonal centres (c_j, .., c_j), so
        ||Z - c_j 1||² = ||Z||² - 2 c_j ΣZ + (n+1) c_j² (scalar math: n is small)."""
        zz = v * v
        zs = v
        for xk in x:
            zz += xk * xk
            zs += xk
        total = 0.0
        for c, dc2, k2 in self._nodes:
            total += math.exp(-k2 * (zz - 2.0 * c * zs + dc2))
        return total

    def _law(self, xp: np.ndarray, s: np.ndarray) -> dict[str, Any]:
        """All design signals at plant state ``xp`` and controller state ``s`` (shape (3n,)).

        Lists of floats, one entry per stage i = 1..n (``xc`` has n-1 entries).
        """
        n = self.n
        x = xp.tolist()
        st = s.tolist()
        xc = st[self._sl_xc]
        q = st[self._sl_q] if self._comp else [0.0] * n
        theta = st[self._i_th]
        xi = st[self._sl_xi]
        z = [x[0] - float(self.u.yd[0])] + [x[i] - xc[i - 1] for i in range(1, n)]
        v = [z[i] - q[i] for i in range(n)]
        v3 = [vi * vi * vi for vi in v]
        s2 = [self._s2(x, v[i]) if self._nn[i] else 0.0 for i in range(n)]
        abar = [(self._k[i] + 0.75) * v[i] + theta * self._inv2a2[i] * v3[i] * s2[i]
                + self._c[i] * self._ft_term(v[i]) for i in range(n)]
        nx = [self._nfun(xi_i) for xi_i in xi]
        alpha = [nx[i] * abar[i] for i in range(n)]
        mu0, iota, o = self._mu0, self._iota, self._o
        robust = iota * math.tanh(v3[-1] * iota / o)
        xi_drive = list(abar)
        if self._literal:
            a_n = alpha[-1]
            varpi = -(1.0 + mu0) * (a_n * math.tanh(v3[-1] * a_n / o) + robust)
        else:
            ab = abar[-1]
            wbar = (1.0 + mu0) * (ab * math.tanh(v3[-1] * ab / o) + robust)
            varpi = nx[-1] * wbar
            xi_drive[-1] = wbar
        return {"z": z, "v": v, "v3": v3, "s2": s2, "alpha": alpha, "N": nx, "varpi": varpi,
                "xi_drive": xi_drive, "q": q, "xc": xc, "theta": theta, "xi": xi}

    # ----------------------------------------------------------------- master calls
    def output(self, t: float) -> None:
        if self.members is not None:
            members.output(self)
            return
        if members.output_one_ready(self):  # the C law, its look-ups as at the last call
            return
        const = members.one_run_constants(self, self.x)
        if const is not None:
            members.output_one(self, const)
            return
        if not self._filters_set:
            # x_{i,c}(0) = α_{i-1}(0): the filters start on their input (TEXT).
            for i in range(1, self.n):
                self.x[i - 1] = self._law(self.u.x, self.x)["alpha"][i - 1]
            self._filters_set = True
        law = self._law(self.u.x, self.x)
        y = self.y
        y.varpi[0] = law["varpi"]
        y.z[:] = law["z"]
        y.vc[:] = law["v"]
        y.xi[:] = law["xi"]
        y.N[:] = law["N"]
        y.theta[0] = law["theta"]
        y.alpha[:] = law["alpha"]
        y.q[:] = law["q"]

    def output_keeps_state(self, indicator: float | None = None) -> bool:
        """True once the filters are set (the one-run output changes no state from then on)."""
        return self._filters_set is True

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        if self.members is not None:
            return members.derivatives(self, x)
        const = members.one_run_constants(self, x)
        if const is not None:
            d = np.empty(3 * self.n)
            members.derivatives_into_one(self, const, x, d)
            return d
        return self._derivatives_python(x)

    def derivatives_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        const = members.one_run_constants(self, x) if self.members is None else None
        if const is not None and members.one_row(out):
            members.derivatives_into_one(self, const, x, out)
        else:
            super().derivatives_into(t, x, out)

    def held_integrator(self, scheme: str) -> Callable[[float, float, int], None] | None:
        """One C call advancing the one-run state over a step (:class:`.members.HeldIntegrator`)."""
        if self.members is not None or scheme not in ("rk4", "euler"):
            return None
        const = members.one_run_constants(self, self.x)
        return None if const is None else members.HeldIntegrator(self, const, scheme)

    def _derivatives_python(self, x: np.ndarray) -> np.ndarray:
        """``derivatives`` of the one-run block with the Python reference law."""
        n = self.n
        law = self._law(self.u.x, x)
        alpha, v3, s2, xc = law["alpha"], law["v3"], law["s2"], law["xc"]
        d = [0.0] * (3 * n)
        for i in range(n - 1):
            d[i] = (alpha[i] - xc[i]) / self._tau[i]
        if self._comp:
            q = law["q"]
            off = n - 1
            for i in range(n):
                dq = -self._kappa[i] * q[i] - self._l[i] * math.copysign(abs(q[i]) ** self._beta, q[i])
                if i < n - 1:
                    dq += (xc[i] - alpha[i]) + q[i + 1]
                d[off + i] = dq
        d[self._i_th] = sum(self._lam * self._inv2a2[i] * v3[i] * v3[i] * s2[i] for i in range(n)) \
            - self._sigma * law["theta"]
        drive = law["xi_drive"]
        for i in range(n):
            d[self._i_th + 1 + i] = self._gamma[i] * v3[i] * drive[i]
        return np.array(d)

    def integrate_members(self, x: np.ndarray, h: np.ndarray, substeps: int, scheme: str,
                          rows: int | None = None) -> bool:
        """Member axis: advance ``x`` (N, 3n) over ``h`` ((N, 1), s) in place, inputs held, as
        the master's integrator does with :meth:`derivatives`; False where not served.
        ``rows``: only the first ``rows`` members are advanced (None: all)."""
        return self.members is not None and members.integrate(self, x, h, substeps, scheme, rows)

    def exposed(self) -> dict[str, str]:
        return {"xi": "xi", "N(xi)": "N", "theta_hat": "theta", "varpi": "varpi", "z": "z"}
