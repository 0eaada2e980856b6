import numpy as np
import pytest

from cosim.blocks.registry import block_class
from cosim.errors import ConfigError
from .harness import Harness

PAPER_002_EX1 = dict(shape="cosine", amplitude=8.0, omega=1 / (2 * np.pi), t_on=5.0, t_off=70.0)
PAPER_002_EX2 = dict(shape="sine", amplitude=0.06, omega=1.2 / (5 * np.pi), offset=0.4, t_on=7.0, t_off=60.0)


def make(kind, **params):
    return block_class(kind)("flt", **params)


def profile_at(block, times):
    h = Harness(block)
    out = []
    for t in times:
        block.output(t)
        out.append(h.y["y"].copy())
    return np.array(out).ravel(), h


def test_paper_002_example_1_profile():
    t = np.array([0.0, 4.99, 5.0, 5.01, 20.0, 70.0, 70.01, 80.0])
    y, h = profile_at(make("fault.profile", **PAPER_002_EX1), t)
    expected = np.where((t > 5) & (t <= 70), 8 * np.cos(t / (2 * np.pi)), 0.0)
    np.testing.assert_allclose(y, expected, rtol=0, atol=1e-14)
    assert y[2] == 0.0 and y[3] == pytest.approx(8 * np.cos(5.01 / (2 * np.pi)))
    assert [(e[1], e[2]) for e in h.events] == [("fault_onset", 5.01), ("fault_clear", 70.01)]
    assert h.events[0][3] == pytest.approx(abs(8 * np.cos(5.01 / (2 * np.pi))))


def test_paper_002_example_2_profile():
    t = np.array([3.0, 7.0, 7.5, 30.0, 60.0, 61.0])
    y, h = profile_at(make("fault.profile", **PAPER_002_EX2), t)
    expected = np.where((t > 7) & (t <= 60), 0.4 + 0.06 * np.sin(1.2 * t / (5 * np.pi)), 0.0)
    np.testing.assert_allclose(y, expected, rtol=0, atol=1e-15)
    assert y[3] == pytest.approx(0.4 + 0.06 * np.sin(36 / (5 * np.pi)))
    assert [e[1] for e in h.events] == ["fault_onset", "fault_clear"]


def test_onset_emitted_once_over_a_run():
    h = Harness(make("fault.profile", shape="constant", amplitude=[1.0, 2.0], t_on=0.1), h=0.01)
    y = h.run(50)["y"]
    assert [(e[1], round(e[2], 12)) for e in h.events] == [("fault_onset", 0.11)]
    assert y[10].tolist() == [0.0, 0.0] and y[11].tolist() == [1.0, 2.0]


def test_piecewise_profile():
    b = make("fault.profile", shape="piecewise",
             pieces=[[1.0, 2.0], [3.0, {"shape": "sine", "amplitude": 1.0, "omega": 2.0, "offset": 0.5}], [5.0, 0.0]])
    y, h = profile_at(b, [0.5, 1.0, 2.0, 3.0, 4.0, 6.0])
    np.testing.assert_allclose(y, [0, 0, 2.0, 2.0, 0.5 + np.sin(8.0), 0.0])
    assert [(e[1], e[2]) for e in h.events] == [("fault_onset", 2.0)]


def test_none_profile_never_active():
    y, h = profile_at(make("fault.profile", shape="none", amplitude=3.0), [0.0, 1.0, 100.0])
    assert y.tolist() == [0.0, 0.0, 0.0] and h.events == []


def test_inject_additive_paper_002():
    b = make("fault.inject", mode="additive", **PAPER_002_EX1)
    h = Harness(b)
    for t, u in ((4.0, 1.0), (10.0, 1.0)):
        h.set_inputs(u=[u])
        b.output(t)
    assert h.y["y"][0] == pytest.approx(1.0 + 8 * np.cos(10.0 / (2 * np.pi)))


def test_inject_loss_of_effectiveness():
    b = make("fault.inject", mode="loss_of_effectiveness", amplitude=[0.25, 0.5], t_on=1.0, t_off=2.0)
    h = Harness(b)
    out = []
    for t in (0.5, 1.5, 2.5):
        h.set_inputs(u=[4.0, 4.0])
        b.output(t)
        out.append(h.y["y"].tolist())
    assert out == [[4.0, 4.0], [3.0, 2.0], [4.0, 4.0]]
    assert [e[1] for e in h.events] == ["fault_onset", "fault_clear"]


def test_inject_stuck_at_onset_value_and_given_value():
    b = make("fault.inject", mode="stuck", t_on=0.2, size=1)
    h = Harness(b, h=0.1)
    y = h.run(6, lambda t: {"u": [10 * t]})["y"].ravel()
    np.testing.assert_allclose(y, [0, 1, 2, 3, 3, 3])
    assert h.events[0][1] == "fault_onset" and h.events[0][3] == pytest.approx(3.0)
    b = make("fault.inject", mode="stuck", value=[-1.0, 7.0], t_on=0.0)
    h = Harness(b, h=0.1)
    y = h.run(3, lambda t: {"u": [t, t]})["y"]
    assert y.tolist() == [[0.0, 0.0], [-1.0, 7.0], [-1.0, 7.0]]


@pytest.mark.parametrize(
    "params, bad",
    [
        ({"t_on": 5.0, "t_off": 1.0}, "t_off"),
        ({"shape": "square"}, "shape"),
        ({"shape": "piecewise"}, "pieces"),
        ({"shape": "piecewise", "pieces": [[2.0, 1.0], [1.0, 0.0]]}, "pieces"),
        ({"shape": "piecewise", "pieces": [[2.0, {"shape": "sine", "freq": 1}]]}, "pieces[0]"),
        ({"pieces": [[0.0, 1.0]]}, "pieces"),
        ({"amplitude": [1, 2], "offset": [1, 2, 3]}, "offset"),
        ({"mode": "additive", "value": [1.0]}, "value"),
        ({"mode": "explode"}, "mode"),
    ],
)
def test_bad_parameters(params, bad):
    with pytest.raises(ConfigError) as info:
        make("fault.inject", **params)
    assert "flt" in str(info.value) and f"'{bad}'" in str(info.value)
    assert info.value.key == f"flt.parameters.{bad}"
