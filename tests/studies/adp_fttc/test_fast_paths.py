"""The allocation-free one-run paths of the paper-002 blocks equal their array expressions bitwise.

The observer law on floats and BLAS calls, the reference's S d, the two-summand Sum and
the fault waves are checked against the numpy expressions they replace, on random values
that include signed zeros, over many draws: a different operation or order (an FMA, a
different BLAS kernel, a lost -0.0) shows up as a differing bit.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks.faults import Wave
from cosim.blocks.linear import Sum
from cosim.blocks.reference_ode import ReferenceODE
from cosim.blocks.studies.adp_fttc.fault_observer import NnFaultObserver

RNG = np.random.default_rng(20261224)


def _values(k: int) -> np.ndarray:
    v = RNG.standard_normal(k) * 10.0 ** RNG.integers(-6, 6, k)
    draw = RNG.random(k)
    v[draw < 0.05] = 0.0
    v[(draw >= 0.05) & (draw < 0.10)] = -0.0
    return v


def _reference_observer(obs: NnFaultObserver, x: np.ndarray) -> np.ndarray:
    """The law as the block wrote it before (allocating array expressions)."""
    n, model, p = obs.model.n, obs.model, obs.p
    xhat, ufh = x[:n], x[n:]
    g = model.g(xhat)
    dxhat = model.f(xhat) + g @ (obs.u.u - ufh) + obs.A @ (obs.u.x - xhat)
    e = xhat - (obs.u.d if p["error_signal"] == "extended_estimate" else obs.u.x)
    dufh = (p["sign"] * p["Theta"]) * (g.T @ e - obs._c * (obs.R @ obs.u.mu))
    return np.concatenate([dxhat, dufh])


@pytest.mark.parametrize("params", [
    {"model": "affine2", "gain": 1.66, "Theta": 17.52},
    {"model": "robot_arm", "gain": [[2.0, 0.3], [-0.7, 1.1]], "Theta": 5.0, "sign": -1.0},
    {"model": "affine2", "error_signal": "extended_estimate", "mu_term": False, "R": 0.3},
])
def test_observer_law_equals_the_array_expressions(params):
    obs = NnFaultObserver("obs", xhat0=[0.6, -0.6], **params)
    bus = np.zeros(12)
    obs.bind({"x": bus[0:2], "u": bus[2:3], "mu": bus[3:4], "d": bus[4:6]},
             {"xhat": bus[6:8], "uf_hat": bus[8:9]})
    assert obs._law.pair  # the float path is the one under test
    out = np.empty(3)
    for _ in range(3000):
        bus[:6] = _values(6)
        x = _values(3)
        want = _reference_observer(obs, x)
        obs.derivatives_into(0.0, x, out)
        assert out.tobytes() == want.tobytes()
        x2 = _values(3)  # a later stage: same inputs, another state
        obs.derivatives_held_into(0.0, x2, out)
        assert out.tobytes() == _reference_observer(obs, x2).tobytes()
        assert obs.derivatives(0.0, x2).tobytes() == out.tobytes()


def test_reference_linear_rate_equals_matmul():
    ref = ReferenceODE("ref", family="linear", family_params={"S": [[0.3, 2.0], [-2.0, 0.1]]}, d0=[0.1, 0.2])
    bus = np.zeros(4)
    ref.bind({}, {"d": bus[0:2], "phi": bus[2:4]})
    out = np.empty(2)
    S = ref.dyn.jacobian
    for _ in range(3000):
        S[:] = _values(4).reshape(2, 2)
        d = _values(2)
        ref.derivatives_into(0.0, d, out)
        assert out.tobytes() == (S @ d).tobytes()
        ref.x = d
        ref.output(0.0)
        assert bus[2:4].tobytes() == (S @ d).tobytes()


@pytest.mark.parametrize("size", [1, 2, 3])
@pytest.mark.parametrize("signs", ["+-", "++", "-+", "--"])
def test_two_summand_sum_equals_the_ufuncs(size, signs):
    fast, slow = Sum("a", signs=signs, size=size), Sum("b", signs=signs, size=size)
    bus_f, bus_s = np.zeros(3 * size), np.zeros(3 * size)
    for block, bus in ((fast, bus_f), (slow, bus_s)):
        block.bind({"u1": bus[:size], "u2": bus[size:2 * size]}, {"y": bus[2 * size:]})
    slow._pair = None  # the ufunc path
    for _ in range(1000):
        bus_f[:] = bus_s[:] = _values(3 * size)
        fast.output(0.0)
        slow.output(0.0)
        assert bus_f.tobytes() == bus_s.tobytes()


@pytest.mark.parametrize("shape", ["constant", "sine", "cosine"])
@pytest.mark.parametrize("sizes", [(1, 1, 1), (1, 1, 3), (3, 1, 3), (1, 3, 3), (2, 2, 2)])
def test_wave_equals_the_array_expressions(shape, sizes):
    na, no, n = sizes
    for _ in range(300):
        wave = Wave(shape, _values(na), float(RNG.standard_normal()), float(RNG.standard_normal()), _values(no))
        t = float(RNG.random() * 100.0)
        fast, slow = np.empty(n), np.empty(n)
        wave.evaluate(t, fast)
        wave._evaluate_arrays(t, slow)
        assert fast.tobytes() == slow.tobytes()


def _update_arrays(c, t: float) -> None:
    """AdpCritic.update as the array expressions (the code before its float path)."""
    chi = c.u.chi.copy()
    chi_dot = c.chi_rate(t, chi)
    dot = np.dot
    delta = dot(c.basis.gradient(chi), chi_dot) - c.p["discount"] * c.basis.value(chi)
    gh = float(dot(c.W, delta) + dot(dot(chi, c.Qbar), chi) + c.mu_s @ c.R @ c.mu_s)
    c.W = c.W - c.p["learning_rate"] * c.period * delta * gh / (1.0 + dot(delta, delta)) ** 2
    c._gh = gh


@pytest.mark.parametrize("params", [
    {"model": "affine2", "reference": "linear", "reference_params": {"S": [[0.0, 2.0], [-2.0, 0.0]]}},
    {"model": "robot_arm", "reference": "time_harmonic", "Qbar": [[3.0, 0.1, 0.0, 0.2], [0.1, 2.0, 0.0, 0.0],
                                                                   [0.0, 0.0, 1.0, 0.0], [0.2, 0.0, 0.0, 0.5]]},
])
def test_critic_update_on_floats_equals_the_array_expressions(params):
    from cosim.blocks.studies.adp_fttc.critic import AdpCritic

    a = AdpCritic("ctrl", W0=[0.0, 0.004, 0.001, 0.007, 0.009, 0.0], **params)
    b = AdpCritic("ctrl", W0=[0.0, 0.004, 0.001, 0.007, 0.009, 0.0], **params)
    assert a._floats_update
    bus = np.zeros(19)
    for blk in (a, b):
        blk.bind({"chi": bus[0:4], "chi_s": bus[4:8]}, {"mu": bus[8:9], "W": bus[9:15], "g_h": bus[15:16]})
    for _ in range(2000):
        bus[:8] = _values(8)
        W, mu = _values(6), _values(1)
        a.W, b.W = W.copy(), W.copy()
        a.mu_s, b.mu_s = mu.copy(), mu.copy()
        t = float(RNG.uniform(0.0, 70.0))
        with np.errstate(all="ignore"):
            a.update(t)
            _update_arrays(b, t)
        assert a.W.tobytes() == b.W.tobytes()
        assert np.float64(a._gh).tobytes() == np.float64(b._gh).tobytes()


@pytest.mark.parametrize("params", [{}, {"hold": "mu"}, {"compensate": False}])
def test_compensation_on_floats_equals_the_array_path(params):
    from cosim.blocks.studies.adp_fttc.fault_observer import FaultCompensation

    fast, slow = FaultCompensation("comp", **params), FaultCompensation("comp", **params)
    bus = np.zeros(6)
    fast.bind({"mu": bus[0:1], "uf_hat": bus[1:2]}, {"u": bus[2:3]})
    slow.bind({"mu": bus[0:1], "uf_hat": bus[1:2]}, {"u": bus[3:4]})
    assert fast._scalar
    slow._scalar = False  # the array code
    mu = 0.25
    for i in range(3000):
        if i % 4 == 0:  # mu changes now and then (a transmission), sometimes to a NaN or a signed zero
            mu = float(_values(1)[0]) if i % 12 else float("nan")
        bus[0], bus[1] = mu, _values(1)[0]
        fast.output(0.0)
        slow.output(0.0)
        assert bus[2:3].tobytes() == bus[3:4].tobytes()
        assert fast._uf_held.tobytes() == slow._uf_held.tobytes()


@pytest.mark.parametrize("params", [
    {"shape": "cosine", "amplitude": [8.0], "omega": 0.15915494309189535, "t_on": 5.0, "t_off": 70.0},
    {"shape": "sine", "amplitude": [0.06], "omega": 0.07639437268410976, "offset": [0.4], "t_on": 7.0,
     "t_off": 60.0, "phase": -0.3},
    {"shape": "constant", "amplitude": 2.5, "offset": -1.0, "t_on": 1.0},
])
def test_fault_profile_inline_equals_the_profile(params):
    from cosim.blocks.faults import FaultProfileSource

    fast, slow = FaultProfileSource("f", **params), FaultProfileSource("f", **params)
    assert fast.profile._one is not None
    object.__setattr__(slow.profile, "_one", None)  # FaultProfile.evaluate_pieces
    bus = np.zeros(2)
    events = {id(fast): [], id(slow): []}
    for b, i in ((fast, 0), (slow, 1)):
        b.bind({}, {"y": bus[i:i + 1]}, emit=lambda c, k, t, v, b=b: events[id(b)].append((k, t, v)))
        b.start(0.0)
    ts = np.concatenate([np.linspace(0.0, 80.0, 4001), [params["t_on"], params.get("t_off", np.inf), 1e300]])
    for t in np.sort(ts).tolist():
        fast.output(t)
        slow.output(t)
        assert bus[0:1].tobytes() == bus[1:2].tobytes(), t
    assert events[id(fast)] == events[id(slow)] and events[id(fast)]
