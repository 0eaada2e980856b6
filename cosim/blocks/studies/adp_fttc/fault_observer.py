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

from typing import Callable, ClassVar

import numpy as np

from cosim.blocks import held_c, step_kernels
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
        self._law = _ObserverLaw(self)

    def bind(self, inputs, outputs, emit=None) -> None:  # type: ignore[override]
        super().bind(inputs, outputs, emit)
        self._law.bind(self.u)
        # output targets, element by element: (output view, position) per state element
        self._targets = tuple((view, i) for view in (outputs.get("xhat"), outputs.get("uf_hat"))
                              if view is not None and view.ndim == 1 for i in range(view.shape[0]))

    def initial_state(self) -> np.ndarray:
        return np.concatenate([self.p["xhat0"], self.uf0])

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        out = np.empty(self.n_continuous)
        self._law.rates_into(x, out)
        return out

    def derivatives_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        self._law.rates_into(x, out)

    def derivatives_held_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        self._law.rates_held_into(x, out)

    def held_integrator(self, scheme: str) -> Callable[[float, float, int], None] | None:
        """Models affine2 and robot_arm (n = 2, m = 1), one run: the state over a step in
        one C call (:func:`_held_pair`), where numpy's BLAS can be called from C."""
        law = self._law
        if (self.members is not None or scheme not in ("rk4", "euler") or not law.pair
                or self.model.name not in _HELD_MODELS):
            return None
        arrays = (self.x, law.x_in, law.u_in, law.mu_in, law.e_ref, law.v, law.av, law.e)
        if not (held_c.contiguous(*arrays) and tuple(a.shape[0] for a in arrays) == (3, 2, 1, 1, 2, 2, 2, 2)
                and law.g_col.strides[0] > 0 and law.g_col.strides[0] % 8 == 0):
            return None  # not bound (or not as the C law reads them)
        blas = held_c.numpy_blas()
        return None if blas is None else _held_pair(self, blas, scheme)

    def one_run_kernel(self, name: str) -> Callable[..., None] | None:
        """``output`` (the state copied into xhat and uf_hat) as one C copy where the two
        output views lie end to end (:func:`step_kernels.copy`)."""
        if name != "output" or self.members is not None or not isinstance(getattr(self, "x", None), np.ndarray):
            return None
        y = getattr(self, "y", None)
        xhat, ufh = getattr(y, "xhat", None), getattr(y, "uf_hat", None)
        if xhat is None or ufh is None:
            return None
        return step_kernels.copy(self.x, xhat, ufh)

    def output(self, t: float) -> None:
        targets = self._targets
        if len(targets) == self.n_continuous:
            for (view, i), v in zip(targets, self.x.tolist()):
                view[i] = v
            return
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
        self._compensate = self.p["compensate"]
        self._hold_mu = self.p["hold"] == "mu"
        self._scalar = False  # set by bind: m = 1 on 1-D ports
        self.start(0.0)

    def bind(self, inputs, outputs, emit=None) -> None:  # type: ignore[override]
        super().bind(inputs, outputs, emit)
        y = outputs.get("u")
        self._scalar = self.p["size"] == 1 and y is not None and y.ndim == 1 and self.members is None

    def start(self, t0: float) -> None:
        m = self.p["size"]
        self._mu_last = np.zeros(m)
        self._uf_held = np.zeros(m)
        self._started = False

    def output(self, t: float) -> None:
        mu, ufh = self.u.mu, self.u.uf_hat
        if self._scalar:  # m = 1, one run: the same operations on Python floats
            y = self.y.u
            m0 = mu.item()
            if not self._compensate:
                y[0] = m0
            elif self._hold_mu:
                y[0] = m0 + ufh.item()
            else:
                # mu differs from the last one: as != on floats (NaN never equal)
                if not self._started or m0 != self._mu_last.item():
                    self._mu_last = mu.copy()
                    self._uf_held = ufh.copy()
                    self._started = True
                y[0] = m0 + self._uf_held.item()
            return
        if not self._compensate:
            self.y.u[:] = mu
            return
        if self._hold_mu:
            np.add(mu, ufh, self.y.u)
            return
        # mu differs from the last one: as np.array_equal (NaN never equal), on floats
        if not self._started or mu.tolist() != self._mu_last.tolist():
            self._mu_last = mu.copy()
            self._uf_held = ufh.copy()
            self._started = True
        np.add(mu, self._uf_held, self.y.u)


class _ObserverLaw:
    """The right-hand side of (27) and (29), evaluated without per-call allocation.

    The values are bitwise those of the array expressions

        dxhat   = f(xhat) + g @ (u - uf_hat) + A @ (x - xhat)
        duf_hat = (sign Theta) (g' @ e - c (R @ mu)).

    For the models with a constant g, n = 2 and m = 1 (:meth:`rates_pair`) the element-wise
    parts are done on Python floats (the same IEEE operations), the products whose inner
    dimension is 1 as numpy's own loop does them (``0.0 + a * b``), and the others by the
    BLAS call numpy's matmul makes (``A.dot(v)``: dgemv; ``g[:, 0].dot(e)``: the dot loop).
    Otherwise :meth:`rates_arrays` evaluates the expressions themselves.
    """

    def __init__(self, block: NnFaultObserver) -> None:
        p, model = block.p, block.model
        self.n, self.m = model.n, model.m
        self.model = model
        self.A, self.R, self.c = block.A, block.R, block._c
        self.gain = p["sign"] * p["Theta"]
        self.extended = p["error_signal"] == "extended_estimate"
        g = model.g_constant
        self.pair = (g is not None and model.f_pair is not None and (self.n, self.m) == (2, 1)
                     and self.A.flags.c_contiguous and self.R.shape == (1, 1))
        # dx/dt of the state x = [xhat; uf_hat] into out, shape (n + m,); the held variant
        # reuses the inputs read by the last rates_into call (a later stage of the same step)
        self.rates_into = self.rates_pair if self.pair else self.rates_arrays
        self.rates_held_into = self.rates_pair_held if self.pair else self.rates_arrays
        self.held = (0.0,) * 6
        if self.pair:
            self.f_pair = model.f_pair
            self.g0, self.g1 = float(g[0, 0]), float(g[1, 0])
            self.g_col = g[:, 0]           # g' @ e as numpy's matmul does it: the dot loop on g's column
            self.r = float(self.R[0, 0])
            self.v, self.av, self.e = np.empty(2), np.empty(2), np.empty(2)
        self.u_in = self.x_in = self.mu_in = self.e_ref = np.zeros(0)

    def bind(self, u) -> None:
        """Take the observer's input views (``u``, ``x``, ``mu`` and the reference of e)."""
        if not u.names():  # not bound yet (a detached copy)
            return
        self.u_in, self.x_in, self.mu_in = u.u, u.x, u.mu
        self.e_ref = u.d if self.extended else u.x
        # the views' element readers and the BLAS products, looked up once (again at every
        # bind: a deep copy keeps bound builtin methods as they are, on the original arrays)
        self.u_item, self.x_list, self.mu_item = u.u.item, u.x.tolist, u.mu.item
        self.e_list = self.e_ref.tolist
        if self.pair:
            self.A_dot, self.g_dot = self.A.dot, self.g_col.dot

    def rates_arrays(self, x: np.ndarray, out: np.ndarray) -> None:
        """Any model: the array expressions of the class docstring."""
        n, model = self.n, self.model
        xhat, ufh = x[:n], x[n:]
        g = model.g(xhat)
        out[:n] = model.f(xhat) + g @ (self.u_in - ufh) + self.A @ (self.x_in - xhat)
        e = xhat - self.e_ref
        out[n:] = self.gain * (g.T @ e - self.c * (self.R @ self.mu_in))

    def rates_pair(self, x: np.ndarray, out: np.ndarray) -> None:
        """n = 2, m = 1, g constant: Python floats where the operation is element-wise.

        Reads the inputs (kept for :meth:`rates_pair_held`), then evaluates the law.
        """
        x0, x1 = self.x_list()
        r0, r1 = self.e_list()
        self.held = (self.u_item(), x0, x1, r0, r1, self.c * (0.0 + self.r * self.mu_item()))  # c (R @ mu)
        self.rates_pair_held(x, out)

    def rates_pair_held(self, x: np.ndarray, out: np.ndarray) -> None:
        """:meth:`rates_pair` with the inputs it read last (a later stage of the same step)."""
        u, x0, x1, r0, r1, crm = self.held
        xh0, xh1, ufh = x.tolist()
        f0, f1 = self.f_pair(xh0, xh1)
        w = u - ufh
        v, av, e = self.v, self.av, self.e
        v[0] = x0 - xh0
        v[1] = x1 - xh1
        self.A_dot(v, av)                 # A @ (x - xhat): dgemv, as matmul calls it
        a0, a1 = av.tolist()
        out[0] = f0 + (0.0 + self.g0 * w) + a0
        out[1] = f1 + (0.0 + self.g1 * w) + a1
        e[0] = xh0 - r0
        e[1] = xh1 - r1
        ge = self.g_dot(e)                # g' @ e
        out[2] = self.gain * (ge - crm)


#: models whose f_pair the C law serves: affine2's f is in C itself, the others' f_pair is
#: called back (each returns Python floats or numpy.float64)
_HELD_MODELS = ("affine2", "robot_arm")


def _held_pair(b: NnFaultObserver, blas: held_c.Blas, scheme: str) -> held_c.HeldCall:
    """The observer's state advanced over a step by ``obs_pair`` of csrc/held_math.c: the
    stage loop's arithmetic with :meth:`_ObserverLaw.rates_pair` (inputs read once, at the
    start of the step), f by affine2's f_pair in C or the model's own f_pair called back
    (raising what it raises, with x as the stage loop leaves it), and A @ v and g' @ e by
    numpy's own dgemv and ddot calls on the law's work vectors. Made per run, at the first
    step (the constants point into the block's state view and input views)."""
    law = b._law
    f_pair = None if b.model.name == "affine2" else law.f_pair
    arrays = (law.x_in, law.u_in, law.mu_in, law.e_ref, law.A, law.g_col, law.v, law.av, law.e)
    addr = [a.ctypes.data for a in arrays]
    const = bytes(held_c.ObsPair(
        b.x.ctypes.data, *addr[:4], addr[4], addr[5], law.g_col.strides[0] // 8,
        law.g0, law.g1, float(law.gain), float(law.c), law.r, *addr[6:], blas.dgemv, blas.ddot,
        0 if f_pair is None else id(f_pair), int(scheme == "euler")))
    # affine2's f is in C: nothing calls back into Python, nothing raises
    return held_c.held(held_c.library().obs_pair, const, (b.x, *arrays, f_pair), raises=f_pair is not None)
