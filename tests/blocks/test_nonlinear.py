import numpy as np
import pytest

from cosim.blocks.registry import block_class
from cosim.errors import ConfigError
from .harness import Harness


def make(kind, **params):
    return block_class(kind)("nl", **params)


def test_saturation_vector_limits():
    h = Harness(make("saturation", lower=[-1.0, 0.0], upper=[1.0, 0.5]))
    assert h.step(u=[-3.0, 0.2])["y"].tolist() == [-1.0, 0.2]
    assert h.step(u=[0.5, 9.0])["y"].tolist() == [0.5, 0.5]


def test_saturation_scalar_limits_with_size():
    b = make("saturation", lower=-2.0, upper=2.0, size=3)
    assert b.inputs[0].size == 3
    assert Harness(b).step(u=[-5.0, 1.0, 5.0])["y"].tolist() == [-2.0, 1.0, 2.0]


def test_sample_hold_samples_at_hit_and_holds():
    b = make("sample_hold", period=0.3)
    assert b.feedthrough and b.period == 0.3
    h = Harness(b, h=0.1)
    y = h.run(7, lambda t: {"u": [t]})["y"].ravel()
    # the output at a hit is the input of that same instant
    np.testing.assert_allclose(y, [0.0, 0.0, 0.0, 0.3, 0.3, 0.3, 0.6])


@pytest.mark.parametrize(
    "kind, params, bad",
    [
        ("saturation", {"lower": 1.0, "upper": -1.0}, "lower"),
        ("saturation", {"lower": [0, 0], "upper": [1, 1, 1]}, "upper"),
        ("saturation", {"lower": [0, 0], "size": 3}, "size"),
        ("sample_hold", {"period": 0.0}, "period"),
        ("sample_hold", {}, "period"),
    ],
)
def test_bad_parameters(kind, params, bad):
    with pytest.raises(ConfigError) as info:
        make(kind, **params)
    assert "'nl'" in str(info.value) and f"'{bad}'" in str(info.value)
