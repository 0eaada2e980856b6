import numpy as np
import pytest

from cosim.blocks.registry import block_class
from cosim.errors import ConfigError
from .harness import Harness


def make(kind, **params):
    return block_class(kind)("src", **params)


def outputs_at(block, times):
    h = Harness(block)
    out = []
    for t in times:
        block.output(t)
        out.append(h.y["y"].copy())
    return np.array(out)


def test_constant_vector():
    b = make("constant", value=[1.5, -2.0])
    assert b.outputs[0].size == 2 and b.inputs == () and not b.feedthrough
    np.testing.assert_array_equal(outputs_at(b, [0.0, 3.0]), [[1.5, -2.0]] * 2)


def test_step_switches_at_step_time():
    b = make("step", initial=[0.0, 1.0], final=2.0, time=1.0)
    y = outputs_at(b, [0.0, 0.999, 1.0, 5.0])
    np.testing.assert_array_equal(y, [[0, 1], [0, 1], [2, 2], [2, 2]])


def test_sine_values():
    b = make("sine", amplitude=[2.0, 1.0], omega=3.0, phase=0.5, offset=1.0)
    t = np.array([0.0, 0.3, 1.7])
    expected = 1.0 + np.array([2.0, 1.0]) * np.sin(3.0 * t[:, None] + 0.5)
    np.testing.assert_allclose(outputs_at(b, t), expected, rtol=0, atol=1e-15)


def test_table_linear_previous_and_hold():
    times, values = [0.0, 1.0, 3.0], [[0.0, 10.0], [2.0, 20.0], [-2.0, 20.0]]
    lin = make("table", times=times, values=values)
    np.testing.assert_allclose(
        outputs_at(lin, [-1.0, 0.5, 1.0, 2.0, 3.0, 9.0]),
        [[0, 10], [1, 15], [2, 20], [0, 20], [-2, 20], [-2, 20]],
    )
    prev = make("table", times=times, values=values, interpolation="previous")
    np.testing.assert_allclose(
        outputs_at(prev, [-1.0, 0.5, 1.0, 2.9, 9.0]),
        [[0, 10], [0, 10], [2, 20], [2, 20], [-2, 20]],
    )


def test_table_flat_values_and_jump():
    b = make("table", times=[0.0, 1.0, 1.0, 2.0], values=[0.0, 1.0, 5.0, 6.0])
    assert b.outputs[0].size == 1
    np.testing.assert_allclose(outputs_at(b, [0.5, 1.0, 1.5]).ravel(), [0.5, 5.0, 5.5])


@pytest.mark.parametrize(
    "kind, params, bad",
    [
        ("step", {"initial": [0, 1], "final": [1, 2, 3]}, "final"),
        ("table", {"times": [0, 2, 1], "values": [1, 2, 3]}, "times"),
        ("table", {"times": [0, 1], "values": [[1, 2, 3]]}, "values"),
        ("table", {"times": [0, 1], "values": [1, 2], "interpolation": "cubic"}, "interpolation"),
        ("sine", {"omega": "fast"}, "omega"),
        ("constant", {}, "value"),
        ("constant", {"value": 1, "colour": 2}, "colour"),
    ],
)
def test_bad_parameters_name_block_and_parameter(kind, params, bad):
    with pytest.raises(ConfigError) as info:
        make(kind, **params)
    assert "src" in str(info.value) and bad in str(info.value)
    assert info.value.key == f"src.parameters.{bad}"


def _sine_expression(b, t: np.ndarray) -> np.ndarray:
    """The expression the sine's member-time path replaces: np.sin(omega t + phase), then
    * amplitude, + offset (in place), on member times t of shape (K, 1)."""
    want = np.sin(b._omega * t + b._phase)
    want *= b._amp
    want += b._offset
    return want


@pytest.mark.parametrize("params", [
    {"amplitude": [2.0, -1.0, 0.5], "omega": 3.0, "phase": [0.5, -1.0, 2.0], "offset": [1.0, 0.0, -3.0]},
    {"amplitude": 1.5, "omega": 40.0, "phase": 0.3, "offset": -0.2},
])
def test_sine_member_times_equal_the_numpy_expression_bitwise(params):
    """Member axis, (K, 1) member times: the output equals ``np.sin(omega t + phase) * amp + offset``
    as numpy evaluates it, bit for bit, into a strided bus column, with NaN / inf times and for
    several K on the same block (its scratch is kept per K)."""
    b = make("sine", **params)
    n = b.outputs[0].size
    rng = np.random.default_rng(3)
    for k in (5, 9, 5):
        b.members = k
        bus = np.full((k, n + 3), 7.0)
        y = bus[:, 1:1 + n]
        b.bind({}, {"y": y})
        t = rng.uniform(-50.0, 50.0, size=(k, 1))
        t[0, 0], t[1, 0], t[2, 0] = np.nan, np.inf, -np.inf
        with np.errstate(invalid="ignore"):
            want = _sine_expression(b, t)
            b.output(t)
        np.testing.assert_array_equal(y.view(np.int64), want.view(np.int64))
        np.testing.assert_array_equal(bus[:, 0], 7.0)  # the neighbouring columns untouched
        np.testing.assert_array_equal(bus[:, 1 + n:], 7.0)
    assert set(b._member_scratch) == {5, 9}  # the scratch path served


def test_sine_member_times_keep_the_operand_order_of_nan_payloads():
    """omega * t multiplies (omega, t) in that order: with NaN omega and NaN times the result's
    payload is omega's, on the member-time path as in the expression it replaces."""
    b = make("sine", amplitude=1.0, omega=1.0)
    nan_a = np.array([0x7FF8000000000001], dtype=np.uint64).view(np.float64)[0]
    nan_b = np.array([0x7FF8000000000002], dtype=np.uint64).view(np.float64)[0]
    b._omega = float(nan_a)
    b.members = 3
    y = np.zeros((3, 1))
    b.bind({}, {"y": y})
    t = np.array([[nan_b], [1.0], [np.inf]])
    with np.errstate(invalid="ignore"):
        want = _sine_expression(b, t)
        b.output(t)
    np.testing.assert_array_equal(y.view(np.uint64), want.view(np.uint64))
