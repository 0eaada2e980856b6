"""trigger.relative_csch's condition over a member axis in C (csrc/member_math.c, scalar signals)
equals the numpy member-axis expression and the one-run condition bitwise."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import block_class
from cosim.blocks import vmath
from cosim.blocks.triggers.relative_csch import csch_members

N = 4000


def _members(params: dict, u: np.ndarray, held: np.ndarray, z: np.ndarray):
    b = block_class("trigger.relative_csch")("trig", **params)
    b.members = u.shape[0]
    b.bind({"u": u, "z": z}, {"y": np.zeros_like(u)})
    b.start(0.0)
    b._held = held.copy()
    return b


def _numpy_condition(b) -> np.ndarray:
    """The member-axis condition as numpy computes it (the path for vector signals)."""
    z0 = vmath.rowdot(b.u.z, b.u.z) / b._z0
    threshold = b._mu0 * b.norm_members(b._held) + b._mu1 * csch_members(b._shift + z0)
    return b.error_norm_members() - threshold


@pytest.mark.parametrize("params", [{"mu0": 0.2, "mu1": 1.0, "n_errors": 2},
                                    {"mu0": 0.7, "mu1": 0.3, "shift": 0.5, "z0": 0.01, "n_errors": 3, "norm": "inf"}])
def test_c_condition_equals_numpy_and_one_run_bitwise(params):
    rng = np.random.default_rng(7)
    n_err = params["n_errors"]
    u = rng.normal(scale=3.0, size=(N, 1))
    held = rng.normal(scale=3.0, size=(N, 1))
    # errors spread over many decades, some large enough that csch underflows to 0 (x > 700)
    z = rng.normal(size=(N, n_err)) * 10.0 ** rng.uniform(-6, 1.5, size=(N, 1))
    z[:5] = [[30.0] + [0.0] * (n_err - 1)]  # x = shift + 900 / z0 > 700
    u[5, 0], held[6, 0], z[7, 0] = np.nan, np.inf, np.nan
    b = _members(params, u, held, z)
    with np.errstate(invalid="ignore"):  # the NaN and inf rows
        got = b.condition_members(0.0)
        want = _numpy_condition(b)
    assert got.shape == (N,)
    np.testing.assert_array_equal(got, want)
    assert (got[:5] == np.abs(u[:5, 0] - held[:5, 0]) - params["mu0"] * np.abs(held[:5, 0])).all()
    single = block_class("trigger.relative_csch")("trig", **params)
    for m in range(0, N, 97):
        uu, zz = u[m].copy(), z[m].copy()
        single.bind({"u": uu, "z": zz}, {"y": np.zeros(1)})
        single.start(0.0)
        single._held = held[m].copy()
        one = single.condition(0.0)
        assert one == got[m] or (np.isnan(one) and np.isnan(got[m])), m


def test_vector_signals_keep_the_numpy_path():
    rng = np.random.default_rng(3)
    params = {"mu0": 0.3, "mu1": 0.5, "size": 2, "n_errors": 3}
    u, held, z = rng.normal(size=(50, 2)), rng.normal(size=(50, 2)), rng.normal(size=(50, 3))
    b = _members(params, u, held, z)
    np.testing.assert_array_equal(b.condition_members(0.0), _numpy_condition(b))


@pytest.mark.parametrize("kind, params", [("trigger.send_on_delta", {"delta": 0.85}),
                                          ("trigger.send_on_delta", {"delta": 0.3, "norm": "inf"}),
                                          ("trigger.relative_threshold", {"delta": 0.2, "m": 0.85})])
def test_threshold_conditions_in_c_equal_numpy_and_one_run_bitwise(kind, params):
    rng = np.random.default_rng(11)
    u = rng.normal(scale=2.0, size=(N, 1)) * 10.0 ** rng.uniform(-8, 3, size=(N, 1))
    held = rng.normal(scale=2.0, size=(N, 1)) * 10.0 ** rng.uniform(-8, 3, size=(N, 1))
    u[0, 0], held[1, 0], u[2, 0], held[2, 0] = np.nan, np.inf, np.inf, np.inf
    b = block_class(kind)("trig", **params)
    b.members = N
    b.bind({"u": u}, {"y": np.zeros_like(u)})
    b.start(0.0)
    b._held = held.copy()
    with np.errstate(invalid="ignore"):
        got = b.condition_members(0.0)
        if kind == "trigger.send_on_delta":
            want = b.error_norm_members() - b._delta
        else:
            want = b.error_norm_members() - (b._delta * b.norm_members(b._held) + b._m)
    np.testing.assert_array_equal(got, want)
    single = block_class(kind)("trig", **params)
    for m in list(range(0, N, 89)) + [0, 1, 2]:
        uu = u[m].copy()
        single.bind({"u": uu}, {"y": np.zeros(1)})
        single.start(0.0)
        single._held = held[m].copy()
        with np.errstate(invalid="ignore"):
            one = single.condition(0.0)
        assert one == got[m] or (np.isnan(one) and np.isnan(got[m])), m


def test_per_member_delta_keeps_the_numpy_path():
    rng = np.random.default_rng(5)
    b = block_class("trigger.send_on_delta")("trig", delta=0.5)
    b.members = 20
    b.bind({"u": rng.normal(size=(20, 1))}, {"y": np.zeros((20, 1))})
    b.start(0.0)
    b._delta = rng.uniform(0.1, 1.0, size=20)
    np.testing.assert_array_equal(b.condition_members(0.0), b.error_norm_members() - b._delta)
