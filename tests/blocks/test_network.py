import numpy as np
import pytest

from cosim.blocks.registry import block_class
from cosim.errors import ConfigError
from .harness import Harness


def make(**params):
    return block_class("network.channel")("net", **params)


def lost_packets(h):
    return [int(e[3]) for e in h.events if e[1] == "packet_lost"]


def test_delay_in_periods_and_quantisation():
    b = make(period=0.1, delay=2, quantization=0.5, initial=-1.0)
    assert not b.feedthrough
    h = Harness(b, h=0.05)
    y = h.run(10, lambda t: {"u": [10 * t + 0.2]})["y"].ravel()
    # packets at hits 0, .1, .2, ... carry q(0.2)=0, q(1.2)=1, q(2.2)=2, ...; two periods late
    np.testing.assert_allclose(y, [-1, -1, -1, -1, 0, 0, 1, 1, 2, 2])


def test_no_delay_is_feedthrough():
    b = make(period=0.1)
    assert b.feedthrough
    y = Harness(b, h=0.1).run(3, lambda t: {"u": [t + 1]})["y"].ravel()
    np.testing.assert_allclose(y, [1.0, 1.1, 1.2])


def test_loss_holds_last_value_and_is_reproducible():
    runs = []
    for _ in range(2):
        h = Harness(make(period=0.01, loss=0.3, seed=42), h=0.01)
        y = h.run(200, lambda t: {"u": [t]})["y"].ravel()
        runs.append((y, lost_packets(h)))
    (y, lost), (y2, lost2) = runs
    np.testing.assert_array_equal(y, y2)
    assert lost == lost2 and 0 < len(lost) < 200
    for k in lost:
        if k > 0:
            assert y[k] == y[k - 1]  # held
    for k in set(range(200)) - set(lost):
        assert y[k] == pytest.approx(0.01 * k)
    h = Harness(make(period=0.01, loss=0.3, seed=43), h=0.01)
    h.run(200, lambda t: {"u": [t]})
    assert lost_packets(h) != lost


def test_loss_fraction_within_four_sigma():
    p, n = 0.2, 10_000
    b = make(period=1.0, loss=p, seed=7)
    lost = sum(b.is_lost(k) for k in range(n))
    assert abs(lost - p * n) < 4 * np.sqrt(n * p * (1 - p))


def test_loss_draw_depends_only_on_seed_and_index():
    a, b = make(period=1.0, loss=0.5, seed=3), make(period=1.0, loss=0.5, seed=3)
    forward = [a.is_lost(k) for k in range(3000)]
    backward = [b.is_lost(k) for k in reversed(range(3000))][::-1]
    assert forward == backward


def test_loss_with_delay_holds():
    h = Harness(make(period=0.1, delay=1, loss=1.0), h=0.1)
    y = h.run(5, lambda t: {"u": [5.0]})["y"].ravel()
    assert y.tolist() == [0.0] * 5 and lost_packets(h) == [0, 1, 2, 3]


@pytest.mark.parametrize(
    "params, bad",
    [
        ({"period": 0.0}, "period"),
        ({"period": 0.1, "delay": -1}, "delay"),
        ({"period": 0.1, "delay": 1.5}, "delay"),
        ({"period": 0.1, "loss": 1.5}, "loss"),
        ({"period": 0.1, "seed": -3}, "seed"),
        ({"period": 0.1, "quantization": -0.1}, "quantization"),
        ({"period": 0.1, "size": 2, "initial": [1, 2, 3]}, "initial"),
    ],
)
def test_bad_parameters(params, bad):
    with pytest.raises(ConfigError) as info:
        make(**params)
    assert "net" in str(info.value) and f"'{bad}'" in str(info.value)
    assert info.value.key == f"net.parameters.{bad}"


def test_calls_between_hits_hold_and_do_not_consume_packets():
    b = make(period=0.1, delay=1)
    h = Harness(b, h=0.1)
    h.step(u=[1.0])
    h.set_inputs(u=[2.0])
    b.output(0.05)
    b.update(0.05)
    assert h.y["y"].tolist() == [0.0] and b._k == 1
    assert h.step(u=[3.0])["y"].tolist() == [1.0]  # packet 0, not the off-grid 2.0
