"""The held integrators of the paper-002 blocks equal the master's stage loop bitwise.

``reference.ode`` (family linear) and ``observer.nn_fault`` (model affine2) advance their
state over a step in one C call that makes the law's matrix products through numpy's own
BLAS functions (:mod:`cosim.blocks.held_c`). Each is checked against
:func:`~cosim.master.integrate.integrate` on the block's Python law, on random states,
inputs and parameters (signed zeros included), for both schemes and several substeps.
The master's split of a stacked state (held blocks advance themselves, the others go
through the stage loop) is checked the same way, and where a derivative raises it must
raise what the stage loop raises, with the state the stage loop leaves.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import Block, Port, held_c
from cosim.blocks.reference_ode import ReferenceODE
from cosim.blocks.studies.adp_fttc.fault_observer import NnFaultObserver
from cosim.master.integrate import ContinuousStates, integrate

RNG = np.random.default_rng(20261225)

pytestmark = [pytest.mark.skipif(held_c.numpy_blas() is None,
                                 reason="numpy's BLAS is not the scipy-openblas of its wheel"),
              pytest.mark.filterwarnings("ignore::RuntimeWarning")]  # random draws overflow (inf, nan compared too)


def _values(k: int, scale: int = 3) -> np.ndarray:
    v = RNG.standard_normal(k) * 10.0 ** RNG.integers(-scale, scale, k)
    draw = RNG.random(k)
    v[draw < 0.05] = 0.0
    v[(draw >= 0.05) & (draw < 0.10)] = -0.0
    return v


def _observer(**params) -> tuple[NnFaultObserver, np.ndarray]:
    obs = NnFaultObserver("obs", xhat0=[0.6, -0.6], **params)
    bus = np.zeros(12)
    obs.bind({"x": bus[0:2], "u": bus[2:3], "mu": bus[3:4], "d": bus[4:6]},
             {"xhat": bus[6:8], "uf_hat": bus[8:9]})
    return obs, bus


def test_numpy_blas_is_the_one_numpy_calls():
    blas = held_c.numpy_blas()
    lib = held_c.library()
    A = np.array([[0.1, 0.7], [1.0 / 3.0, -2.5]])
    v = np.array([3.0 ** 0.5, 1e-3])
    out = np.empty(2)
    lib.gemv(blas.dgemv, 2, 2, A, v, out)
    assert out.tobytes() == A.dot(v).tobytes()
    assert lib.dot(blas.ddot, A[1], v) == A[1].dot(v)


@pytest.mark.parametrize("scheme", ["rk4", "euler"])
@pytest.mark.parametrize("substeps", [1, 3])
@pytest.mark.parametrize("params", [
    {"gain": 1.66, "Theta": 17.52},
    {"gain": [[2.0, 0.3], [-0.7, 1.1]], "Theta": 5.0, "sign": -1.0, "model_params": {"g": [0.3, -1.7]}},
    {"error_signal": "extended_estimate", "mu_term": False, "R": 0.3, "gain": [1.2, 0.4]},
    {"model": "robot_arm", "gain": [[2.0, 0.3], [-0.7, 1.1]], "Theta": 5.0},
    {"model": "robot_arm", "model_params": {"D": 1.0, "L": 0.7}, "error_signal": "extended_estimate"},
])
def test_observer_held_integrator_equals_integrate(params, scheme, substeps):
    obs, bus = _observer(**params)
    obs.x = np.empty(3)
    held = obs.held_integrator(scheme)
    assert held is not None
    for _ in range(300):
        A = _values(4).reshape(2, 2)
        obs.A[:] = A  # the law and the C constants point to this array
        bus[:6] = _values(6)
        obs.x[:] = _values(3, 1)
        want = obs.x.copy()
        h = float(10.0 ** RNG.uniform(-4, -1))
        integrate(want, obs.derivatives, 0.3, h, substeps, scheme)
        held(0.3, h, substeps)
        assert obs.x.tobytes() == want.tobytes()


def test_observer_offers_no_held_integrator_without_f_pair():
    obs, _ = _observer(model="linear", model_params={"A": [[0.0, 1.0], [-2.0, -0.3]], "B": [0.0, 1.0]})
    obs.x = np.empty(3)
    assert obs.held_integrator("rk4") is None


class _Raising:
    """robot_arm's f_pair, raising ValueError once x1 passes a limit (as f_pair might)."""

    def __init__(self, f_pair, limit: float) -> None:
        self.f_pair, self.limit = f_pair, limit

    def __call__(self, x1: float, x2: float):
        if abs(x1) > self.limit:
            raise ValueError(f"x1 = {x1!r} past {self.limit}")
        return self.f_pair(x1, x2)


@pytest.mark.parametrize("substeps", [1, 3])
def test_observer_held_integrator_raises_what_f_pair_raises(substeps):
    """The model's f_pair called back from C: a raise at any stage is the stage loop's,
    with x as the stage loop leaves it (the substeps before the failing one applied)."""
    obs, bus = _observer(model="robot_arm", gain=[[2.0, 0.3], [-0.7, 1.1]])
    obs.x = np.empty(3)
    obs._law.f_pair = _Raising(obs._law.f_pair, 0.9)
    held = obs.held_integrator("rk4")
    assert held is not None
    bus[:6] = [0.5, -0.25, 1.5, 0.125, 0.05, -0.04]
    raised = 0
    for start in np.linspace(0.6, 0.95, 40):
        obs.x[:] = [start, 2.0, 0.1]
        want = obs.x.copy()
        try:
            integrate(want, obs.derivatives, 0.0, 0.05, substeps, "rk4")
            err = None
        except ValueError as exc:
            err = str(exc)
        if err is None:
            held(0.0, 0.05, substeps)
        else:
            raised += 1
            with pytest.raises(ValueError) as got:
                held(0.0, 0.05, substeps)
            assert str(got.value) == err
        assert obs.x.tobytes() == want.tobytes()
    assert 0 < raised < 40


@pytest.mark.parametrize("scheme", ["rk4", "euler"])
@pytest.mark.parametrize("n", [2, 3, 5])
def test_reference_held_integrator_equals_integrate(n, scheme):
    S = _values(n * n).reshape(n, n)
    ref = ReferenceODE("ref", family="linear", family_params={"S": S.tolist()}, d0=np.zeros(n))
    bus = np.zeros(2 * n)
    ref.bind({}, {"d": bus[:n], "phi": bus[n:]})
    ref.x = np.empty(n)
    held = ref.held_integrator(scheme)
    assert held is not None
    for substeps in (1, 2):
        for _ in range(200):
            ref.dyn.jacobian[:] = _values(n * n, 1).reshape(n, n)
            ref.x[:] = _values(n)
            want = ref.x.copy()
            h = float(10.0 ** RNG.uniform(-4, -1))
            integrate(want, ref.derivatives, 1.0, h, substeps, scheme)
            held(1.0, h, substeps)
            assert ref.x.tobytes() == want.tobytes()


@pytest.mark.parametrize("scheme", ["rk4", "euler"])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_harmonic_reference_held_integrator_equals_integrate(n, scheme):
    amp = _values(n, 1).tolist()
    ref = ReferenceODE("ref", family="time_harmonic", d0=np.zeros(n),
                       family_params={"amplitude": amp, "omega": 2.7, "phase": _values(n, 1).tolist()})
    ref.x = np.empty(n)
    held = ref.held_integrator(scheme)
    assert held is not None
    for substeps in (1, 3):
        for _ in range(200):
            ref.x[:] = _values(n)
            want = ref.x.copy()
            t, h = float(RNG.uniform(0, 100)), float(10.0 ** RNG.uniform(-4, -1))
            integrate(want, ref.derivatives, t, h, substeps, scheme)
            held(t, h, substeps)
            assert ref.x.tobytes() == want.tobytes()


class Wobble(Block):
    """dx/dt = [x2, -x1 sin(t)]: a block without a held integrator; it raises ValueError
    where its state passes ``limit`` (at whichever stage that is)."""

    kind = "test.wobble"

    def setup(self) -> None:
        self.outputs = (Port("y", 2),)
        self.n_continuous = 2
        self.limit = np.inf

    def initial_state(self) -> np.ndarray:
        return np.array([0.7, -0.2])

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        if abs(x[0]) > self.limit:
            raise ValueError(f"wobble past {self.limit} at t={t!r}, x={x.tolist()}")
        return np.array([x[1], -x[0] * np.sin(t)])


def _system(order: str, limit: float = np.inf, plain: bool = False):
    """Blocks named by letters: w Wobble, r reference (held), o observer (held)."""
    blocks, buses = [], []
    for i, c in enumerate(order):
        if c == "w":
            b = Wobble(f"w{i}")
            b.limit = limit
        elif c == "r":
            b = ReferenceODE(f"r{i}", family="linear", family_params={"S": [[0.1, 2.0], [-2.0, 0.3]]},
                             d0=[0.053, -0.041])
            bus = np.zeros(4)
            b.bind({}, {"d": bus[:2], "phi": bus[2:]})
        else:
            b, bus = _observer(gain=[[2.0, 0.3], [-0.7, 1.1]])
            bus[:6] = [0.5, -0.25, 1.5, 0.125, 0.05, -0.04]
            buses.append(bus)
        if plain:
            b.held_integrator = lambda scheme: None  # the reference: the stage loop only
        blocks.append(b)
    cont = ContinuousStates(blocks, "rk4", 2)
    cont.initialize()
    return cont, buses


@pytest.mark.parametrize("order", ["rw", "wr", "rwo", "wro", "row", "or", "ro"])
def test_split_step_equals_the_stage_loop(order):
    cont, _ = _system(order)
    ref, _ = _system(order, plain=True)
    t = 0.0
    for _ in range(200):
        cont.advance(t, 1e-2)
        ref.advance(t, 1e-2)
        assert cont.x.tobytes() == ref.x.tobytes()
        t += 1e-2
    assert cont._split is not None and len(cont._split.held) == order.count("r") + order.count("o")
    assert ref._split is None


@pytest.mark.parametrize("order", ["rw", "wr", "rwo"])
def test_split_step_raises_what_the_stage_loop_raises(order):
    cont, _ = _system(order, limit=0.72)
    ref, _ = _system(order, limit=0.72, plain=True)
    t = 0.0
    for _ in range(500):
        try:
            ref.advance(t, 1e-2)
        except ValueError as exc:
            want = str(exc)
            break
        cont.advance(t, 1e-2)
        assert cont.x.tobytes() == ref.x.tobytes()
        t += 1e-2
    else:
        pytest.fail("the wobble never passed its limit")
    with pytest.raises(ValueError) as got:
        cont.advance(t, 1e-2)
    assert str(got.value) == want
    assert cont.x.tobytes() == ref.x.tobytes()  # the state as the stage loop leaves it


def test_observer_offers_no_held_integrator_unbound():
    obs = NnFaultObserver("obs", xhat0=[0.6, -0.6])
    obs.x = np.empty(3)
    assert obs.held_integrator("rk4") is None  # no input views to point to
