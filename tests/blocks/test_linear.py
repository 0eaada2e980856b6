import control
import numpy as np
import pytest

from cosim.blocks.registry import block_class
from cosim.errors import ConfigError
from .harness import Harness


def make(kind, **params):
    return block_class(kind)("lin", **params)


def test_gain_matrix():
    b = make("gain", K=[[1.0, 2.0, 0.0], [0.0, -1.0, 3.0]])
    assert [p.size for p in b.inputs] == [3] and [p.size for p in b.outputs] == [2]
    h = Harness(b)
    assert h.step(u=[1.0, 2.0, 3.0])["y"].tolist() == [5.0, 7.0]


def test_scalar_gain():
    h = Harness(make("gain", K=2.5))
    assert h.step(u=[4.0])["y"].tolist() == [10.0]


@pytest.mark.parametrize("signs", ["+-+", [1, -1, 1]])
def test_sum_signs(signs):
    b = make("sum", signs=signs, size=2)
    assert [p.name for p in b.inputs] == ["u1", "u2", "u3"]
    h = Harness(b)
    y = h.step(u1=[1.0, 2.0], u2=[10.0, 20.0], u3=[100.0, 200.0])["y"]
    assert y.tolist() == [91.0, 182.0]


def test_integrator_ramp():
    b = make("integrator", x0=[1.0, 0.0])
    h = Harness(b, h=0.1)
    y = h.run(11, lambda t: {"u": [2.0, -1.0]})["y"]
    np.testing.assert_allclose(y[-1], [1.0 + 2.0 * 1.0, -1.0], atol=1e-9)
    assert not b.feedthrough and b.n_continuous == 2


def _held_input_response(block, h, n, u_of_t):
    harness = Harness(block, h=h)
    return harness.run(n, lambda t: {"u": u_of_t(t)})["y"]


def test_state_space_matches_forced_response():
    A = [[0.0, 1.0], [-4.0, -0.8]]
    B = [[0.0], [1.0]]
    C = [[1.0, 0.0], [0.0, 0.5]]
    D = [[0.0], [0.2]]
    x0 = [0.3, -0.1]
    b = make("state_space", A=A, B=B, C=C, D=D, x0=x0)
    assert b.feedthrough and b.n_continuous == 2 and b.period is None
    h, n = 0.05, 101
    u_of_t = lambda t: [np.sin(1.3 * t)]  # noqa: E731
    y = _held_input_response(b, h, n, u_of_t)
    t = np.arange(n) * h
    # The harness holds u over each step (zero-order hold), so the exact reference is
    # the ZOH discretisation of the system driven by the sampled input.
    sysd = control.sample_system(control.ss(A, B, C, D), h, method="zoh")
    u_samples = np.array([u_of_t(s)[0] for s in t])
    ref = control.forced_response(sysd, T=t, U=u_samples, X0=x0)
    np.testing.assert_allclose(y, ref.outputs.T, atol=1e-8)
    # and the sampled step-input case exactly (held constant input): no interpolation error
    b2 = make("state_space", A=A, B=B, C=C, D=D, x0=x0)
    y2 = _held_input_response(b2, h, n, lambda t: [1.0])
    ref2 = control.forced_response(control.ss(A, B, C, D), T=t, U=np.ones(n), X0=x0)
    np.testing.assert_allclose(y2, ref2.outputs.T, atol=1e-8)


def test_discrete_state_space_recursion():
    A, B, C, D = [[0.5]], [[1.0]], [[2.0]], [[1.0]]
    b = make("state_space", A=A, B=B, C=C, D=D, dt=0.1, x0=[1.0])
    assert b.period == 0.1 and b.n_continuous == 0
    h = Harness(b, h=0.05)
    y = h.run(6, lambda t: {"u": [1.0]})["y"].ravel()
    # hits at 0, 0.1, 0.2: x = 1, 1.5, 1.75; y = 2x + u; held between hits
    np.testing.assert_allclose(y, [3.0, 3.0, 4.0, 4.0, 4.5, 4.5])


def test_transfer_function_equals_its_state_space():
    num, den = [2.0, 1.0], [1.0, 3.0, 2.0]
    tf = make("transfer_function", num=num, den=den)
    ss = control.tf2ss(num, den)
    ref = make("state_space", A=ss.A, B=ss.B, C=ss.C, D=ss.D)
    u = lambda t: [1.0 if t < 0.5 else -0.5]  # noqa: E731
    y_tf = _held_input_response(tf, 0.02, 100, u)
    y_ss = _held_input_response(ref, 0.02, 100, u)
    np.testing.assert_array_equal(y_tf, y_ss)
    # and both equal the analytic step response of (2s+1)/((s+1)(s+2)): 1/2 + e^-t - 3/2 e^-2t
    y_step = _held_input_response(make("transfer_function", num=num, den=den), 0.02, 100, lambda t: [1.0])
    t = np.arange(100) * 0.02
    np.testing.assert_allclose(y_step.ravel(), 0.5 + np.exp(-t) - 1.5 * np.exp(-2 * t), atol=1e-8)


def test_transfer_function_static_gain_and_biproper():
    b = make("transfer_function", num=[3.0], den=[2.0])
    assert b.n_continuous == 0 and b.feedthrough
    assert Harness(b).step(u=[4.0])["y"].tolist() == [6.0]
    b = make("transfer_function", num=[1.0, 0.0], den=[1.0, 1.0])  # s/(s+1): D = 1
    assert b.feedthrough and b.n_continuous == 1


@pytest.mark.parametrize(
    "kind, params, bad",
    [
        ("gain", {"K": []}, "K"),
        ("sum", {"signs": "+x"}, "signs"),
        ("sum", {"signs": [1, 2]}, "signs"),
        ("sum", {"signs": "+-", "size": 0}, "size"),
        ("state_space", {"A": [[1, 0]], "B": [[1]], "C": [[1]]}, "A"),
        ("state_space", {"A": [[1]], "B": [[1], [1]], "C": [[1]]}, "B"),
        ("state_space", {"A": [[1]], "B": [[1]], "C": [[1, 1]]}, "C"),
        ("state_space", {"A": [[1]], "B": [[1]], "C": [[1]], "D": [[1, 1]]}, "D"),
        ("state_space", {"A": [[1]], "B": [[1]], "C": [[1]], "x0": [1, 2]}, "x0"),
        ("state_space", {"A": [[1]], "B": [[1]], "C": [[1]], "dt": -1}, "dt"),
        ("transfer_function", {"num": [1, 2, 3], "den": [1, 1]}, "num"),
        ("transfer_function", {"num": [1], "den": [0, 0]}, "den"),
    ],
)
def test_bad_parameters_name_block_and_parameter(kind, params, bad):
    with pytest.raises(ConfigError) as info:
        make(kind, **params)
    assert "'lin'" in str(info.value) and f"'{bad}'" in str(info.value)
    assert info.value.key == f"lin.parameters.{bad}"
