"""The C member-axis kernels (cosim/blocks/csrc/member_math.c) against the one-run math.

Bitwise: element-wise libm against :mod:`math` on inputs over many magnitudes, and the
paper-000 law in C against the one-run ``NussbaumDSC``'s Python law and the numpy member-axis law,
for every option of the law, on many random members.
"""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

from cosim.blocks import block_class, vmath
from cosim.blocks.studies.et_nussbaum import members


def _inputs(rng: np.random.Generator, n: int) -> np.ndarray:
    """Values from 1e-6 to 1e2 in size, both signs, and a few exact zeros."""
    a = rng.normal(size=n) * 10.0 ** rng.uniform(-6, 2, size=n)
    a[:5] = [0.0, -0.0, 1.0, -1.0, 0.5]
    return a


@pytest.mark.parametrize("name", ["exp", "cos", "sin", "tanh", "sinh"])
def test_elementwise_equals_math_bitwise(name):
    rng = np.random.default_rng(3)
    a = _inputs(rng, 20000)
    a = a[np.abs(a) < 700.0]  # math.exp / math.sinh raise beyond
    want = np.array([getattr(math, name)(v) for v in a.tolist()])
    got = getattr(vmath, name)(a.reshape(-1, 4) if a.size % 4 == 0 else a)
    np.testing.assert_array_equal(got.reshape(-1).view(np.int64), want.view(np.int64))


@pytest.mark.parametrize("p", [0.0, 0.6, 0.9, 1.0, 2.5])
def test_power_equals_python_float_power_bitwise(p):
    a = np.abs(_inputs(np.random.default_rng(4), 20000))
    want = np.array([v ** p for v in a.tolist()])
    np.testing.assert_array_equal(vmath.power(a, p).view(np.int64), want.view(np.int64))


def test_overflow_gives_inf_where_math_raises():
    got = vmath.exp(np.array([1000.0, -1000.0]))
    assert got[0] == math.inf and got[1] == 0.0
    with pytest.raises(OverflowError):
        math.exp(1000.0)
    np.testing.assert_array_equal(vmath.sinh(np.array([800.0, -800.0])), [math.inf, -math.inf])


BASE = {"n": 2, "k": [2.0, 20.0], "c": [1.0, 2.0], "gamma": [0.02], "filter_tau": [0.01], "beta": 0.9,
        "lam": 0.1, "iota": 1.2}
OPTIONS = [
    {},
    {"nussbaum": "sq_cos", "smoothing": "none", "control_form": "spec_literal", "nn": [0.0, 1.0]},
    {"n": 3, "compensation": "off", "k": [1.0], "c": [0.5]},
    {"n": 1, "k": [3.0], "c": [1.0]},
]
M = 200


def _blocks(params: dict, per_member: bool):
    cls = block_class("controller.nussbaum_dsc")
    rng = np.random.default_rng(5)
    n = params.get("n", 2)
    per = [dict(params) for _ in range(M)]
    if per_member:
        for m, p in enumerate(per):
            p.update({"k": [1.0 + 0.1 * m] * n, "c": [0.5 + 0.01 * m] * n, "a": [1.0 + 0.001 * m],
                      "gamma": [0.01 * (1 + m % 5)], "kappa": [2.0 + m % 3], "l": [1.0 / (1 + m % 4)]})
    vec = cls("c", **per[0])
    vec.members = M
    u = {"x": rng.normal(size=(M, n)) * 10.0 ** rng.uniform(-3, 0.5, size=(M, 1)), "yd": rng.normal(size=(M, 1))}
    y = {p.name: np.full((M, p.size), np.nan) for p in vec.outputs}
    vec.bind(u, y)
    singles = []
    for m in range(M):
        b = cls("c", **per[m])
        b.c_law = False  # the Python reference law (the one-run block computes in C otherwise)
        b.bind({k: v[m].copy() for k, v in u.items()}, {p.name: np.full(p.size, np.nan) for p in b.outputs})
        singles.append(b)
    if per_member:
        vec.bind_member_parameters(singles)
    x = rng.normal(size=(M, 3 * n)) * 10.0 ** rng.uniform(-3, 0.3, size=(M, 1))
    vec.x = x
    for m, b in enumerate(singles):
        b.x = x[m].copy()
    for b in (vec, *singles):
        b.start(0.0)
        b._filters_set = True if b.members is None else np.ones(M, dtype=bool)
    return vec, singles, x, y


@pytest.mark.parametrize("per_member", [False, True])
@pytest.mark.parametrize("params", OPTIONS, ids=[str(i) for i in range(len(OPTIONS))])
def test_c_law_equals_one_run_and_numpy_law_bitwise(params, per_member):
    vec, singles, x, y = _blocks({**BASE, **params}, per_member)
    d = vec.derivatives(0.0, x)
    d_numpy = members._derivatives_numpy(vec, x)
    np.testing.assert_array_equal(d, d_numpy)
    for m, b in enumerate(singles):
        np.testing.assert_array_equal(d[m], b.derivatives(0.0, x[m].copy()), err_msg=f"member {m}")
    vec.output(0.0)
    got = {k: v.copy() for k, v in y.items()}
    members._output_numpy(vec)
    for k in y:
        np.testing.assert_array_equal(got[k], y[k], err_msg=k)
    for m, b in enumerate(singles):
        b.output(0.0)
        for k in y:
            np.testing.assert_array_equal(got[k][m], b.y[k], err_msg=f"{k} member {m}")


def test_c_law_on_a_subset_of_rows_and_strided_state():
    """A sub-ensemble's rows (the event locator's) and a state that is a column slice of a
    wider array (the master's stacked states) give the same numbers as the whole."""
    vec, _, x, _ = _blocks(BASE, per_member=False)
    wide = np.zeros((M, x.shape[1] + 3))
    wide[:, 2:2 + x.shape[1]] = x
    np.testing.assert_array_equal(vec.derivatives(0.0, wide[:, 2:2 + x.shape[1]]), vec.derivatives(0.0, x))


def test_copies_and_pickles_of_the_block_pack_their_own_constants():
    vec, _, x, _ = _blocks(BASE, per_member=True)
    want = vec.derivatives(0.0, x)
    for other in (copy.deepcopy(vec), pickle.loads(pickle.dumps(vec))):
        assert other.__dict__.get("_member_c") is None
        other.bind({"x": vec.u.x.copy(), "yd": vec.u.yd.copy()}, {p.name: np.zeros((M, p.size)) for p in vec.outputs})
        np.testing.assert_array_equal(other.derivatives(0.0, x), want)
