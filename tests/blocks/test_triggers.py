import numpy as np
import pytest

from cosim.blocks.registry import block_class
from cosim.errors import ConfigError
from .harness import Harness


def make(kind, **params):
    return block_class(kind)("trig", **params)


def transmits(h):
    return [e for e in h.events if e[1] == "transmit"]


def test_periodic_count_over_horizon():
    b = make("trigger.periodic", period=0.05, size=2)
    h = Harness(b, h=0.01)
    y = h.run(100, lambda t: {"u": [t, -t]})["y"]  # t in [0, 0.99]
    assert b.count == 20 and len(transmits(h)) == 20
    np.testing.assert_allclose([e[2] for e in transmits(h)], np.arange(20) * 0.05, atol=1e-12)
    np.testing.assert_allclose(y[7], [0.05, -0.05])  # held from the hit at 0.05
    assert transmits(h)[1][3] == pytest.approx(np.hypot(0.05, 0.05))


def test_send_on_delta_fires_exactly_at_crossing():
    b = make("trigger.send_on_delta", delta=0.5)
    assert b.has_event_indicator and b.period is None
    h = Harness(b)
    h.set_inputs(u=[1.0])
    assert b.event_indicator(0.0) >= 0  # the first call always transmits
    b.output(0.0)
    assert h.y["y"].tolist() == [1.0] and b.count == 1
    assert b.event_indicator(0.0) == pytest.approx(-0.5)
    # u = 1 + t: the indicator |u - 1| - 0.5 changes sign at t = 0.5
    ind = []
    for t in np.linspace(0.0, 0.49, 50):
        h.set_inputs(u=[1.0 + t])
        ind.append(b.event_indicator(t))
        b.output(t)
    assert max(ind) < 0 and b.count == 1 and h.y["y"].tolist() == [1.0]
    h.set_inputs(u=[1.5])
    assert b.event_indicator(0.5) == pytest.approx(0.0) and b.event_indicator(0.5) >= 0
    b.output(0.5)
    assert b.count == 2 and h.y["y"].tolist() == [1.5]
    assert b.event_indicator(0.5) < 0  # never twice at one instant
    b.output(0.5)
    assert b.count == 2
    assert [(e[1], e[2], e[3]) for e in h.events] == [("transmit", 0.0, 1.0), ("transmit", 0.5, 1.5)]


def test_send_on_delta_vector_norms():
    for norm, expected in (("2", 5.0 - 4.0), ("inf", 4.0 - 4.0)):
        b = make("trigger.send_on_delta", delta=4.0, size=2, norm=norm)
        h = Harness(b)
        h.step(u=[0.0, 0.0])
        h.set_inputs(u=[3.0, 4.0])
        assert b.event_indicator(0.1) == pytest.approx(expected)


def test_send_on_delta_sampled():
    b = make("trigger.send_on_delta", delta=0.25, period=0.1)
    assert b.period == 0.1 and not b.has_event_indicator and b.event_indicator(0.0) is None
    h = Harness(b, h=0.05)
    y = h.run(10, lambda t: {"u": [t]})["y"].ravel()
    # hits at 0, .1, .2, ...; transmits at 0 and at 0.3 (|0.3 - 0| >= 0.25), then 0.3+
    np.testing.assert_allclose([e[2] for e in transmits(h)], [0.0, 0.3], atol=1e-12)
    assert y[5] == pytest.approx(0.0) and y[6] == pytest.approx(0.3)


def test_relative_threshold_rule():
    delta, m = 0.2, 0.1
    b = make("trigger.relative_threshold", delta=delta, m=m)
    h = Harness(b)
    h.step(u=[2.0])
    assert h.y["y"].tolist() == [2.0]
    # threshold delta*|u_held| + m = 0.5: w = 2.45 idle, w = 2.5 fires, w = 1.5 fires
    h.set_inputs(u=[2.45])
    assert b.event_indicator(0.01) == pytest.approx(abs(2.45 - 2.0) - (delta * 2.0 + m))
    b.output(0.01)
    assert b.count == 1
    h.set_inputs(u=[2.5])
    assert b.event_indicator(0.02) >= 0
    b.output(0.02)
    assert b.count == 2 and h.y["y"].tolist() == [2.5]
    assert b.event_indicator(0.02) == pytest.approx(-(delta * 2.5 + m))
    h.set_inputs(u=[2.5 - (delta * 2.5 + m) - 1e-9])
    b.output(0.03)
    assert b.count == 3


def test_relative_threshold_vector_inf_norm():
    b = make("trigger.relative_threshold", delta=0.5, m=0.1, size=2, norm="inf")
    h = Harness(b)
    h.step(u=[1.0, -2.0])
    h.set_inputs(u=[1.5, -2.2])
    assert b.event_indicator(0.1) == pytest.approx(0.5 - (0.5 * 2.0 + 0.1))


@pytest.mark.parametrize(
    "kind, params, bad",
    [
        ("trigger.periodic", {"period": 0.0}, "period"),
        ("trigger.send_on_delta", {"delta": 0.0}, "delta"),
        ("trigger.send_on_delta", {"delta": 1.0, "period": -1.0}, "period"),
        ("trigger.send_on_delta", {"delta": 1.0, "norm": "1"}, "norm"),
        ("trigger.relative_threshold", {"delta": 1.0, "m": 0.1}, "delta"),
        ("trigger.relative_threshold", {"delta": 0.5, "m": 0.0}, "m"),
        ("trigger.relative_threshold", {"delta": 0.5, "m": 0.1, "size": 0}, "size"),
    ],
)
def test_bad_parameters(kind, params, bad):
    with pytest.raises(ConfigError) as info:
        make(kind, **params)
    assert "trig" in str(info.value) and f"'{bad}'" in str(info.value)


@pytest.mark.parametrize(
    "kind, params",
    [("trigger.periodic", {"period": 0.1}), ("trigger.send_on_delta", {"delta": 0.1, "period": 0.1})],
)
def test_sampled_trigger_ignores_calls_between_hits(kind, params):
    # the master may evaluate every-step outputs at a located event time inside a step
    b = make(kind, **params)
    h = Harness(b)
    h.set_inputs(u=[1.0])
    b.output(0.0)
    h.set_inputs(u=[5.0])
    b.output(0.037)
    assert b.count == 1 and h.y["y"].tolist() == [1.0]
    b.output(0.1)
    assert b.count == 2 and h.y["y"].tolist() == [5.0]
