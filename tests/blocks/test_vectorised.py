"""Every vectorised block: one call on (N, size) ports equals N single evaluations."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import block_class
from cosim.blocks.registry import all_blocks

from .vectorised_cases import STUDY_BITWISE, STUDY_PARAMS, STUDY_VARIANTS

N = 7

# parameters for the blocks that need some (others take their defaults)
PARAMS = {
    "gain": {"K": [[1.0, -2.0, 0.5], [3.0, 4.0, -1.5]]},
    "sum": {"signs": "+-+", "size": 2},
    "constant": {"value": [1.0, -2.0]},
    "step": {"initial": [0.0, 1.0], "final": [2.0, -1.0], "time": 0.4},
    "sine": {"amplitude": [1.0, 2.0], "omega": 3.0, "phase": [0.1, 0.2], "offset": [0.5, -0.5]},
    "table": {"times": [0.0, 0.5, 1.0], "values": [[0.0, 1.0], [1.0, 3.0], [-1.0, 2.0]]},
    "saturation": {"lower": [-0.5, -1.0], "upper": [0.5, 1.0]},
}


def _vectorised_kinds() -> list[str]:
    return sorted(info.kind for info in all_blocks() if getattr(info.cls, "vectorised", False))


def _bind(b, n: int | None, rng):
    shape = (lambda size: (n, size)) if n else (lambda size: (size,))
    u = {p.name: rng.normal(size=shape(p.size)) for p in b.inputs}
    y = {p.name: np.full(shape(p.size), np.nan) for p in b.outputs}
    b.bind(u, y)
    return u, y


def test_the_benchmark_and_study_blocks_are_vectorised():
    assert {"gain", "sum", "constant", "step", "sine", "saturation", "trigger.periodic",
            "trigger.send_on_delta", "trigger.relative_threshold", "trigger.relative_csch",
            "controller.nussbaum_dsc", "controller.state_feedback"} <= set(_vectorised_kinds())


def _stateless_kinds() -> list[str]:
    from cosim.blocks.base import Block

    return [k for k in _vectorised_kinds() if not block_class(k).state_fields
            and block_class(k).derivatives is Block.derivatives]


@pytest.mark.parametrize("kind", _stateless_kinds())
def test_one_call_equals_n_single_evaluations(kind):
    cls = block_class(kind)
    params = PARAMS.get(kind, {})
    rng = np.random.default_rng(1)
    vec = cls("b", **params)
    vec.members = N  # as the ensemble master sets it
    u, y = _bind(vec, N, rng)
    singles = []
    for m in range(N):
        b = cls("b", **params)
        b.bind({k: v[m].copy() for k, v in u.items()}, {p.name: np.full(p.size, np.nan) for p in b.outputs})
        singles.append(b)
    for b in (vec, *singles):
        b.start(0.0)
    for t in (0.0, 0.3, 0.45, 0.7, 1.2):
        for k in u:  # fresh random inputs at each time, the same for both paths
            u[k][...] = rng.normal(size=u[k].shape)
            for m, b in enumerate(singles):
                b.u[k][...] = u[k][m]
        vec.output(t)
        for m, b in enumerate(singles):
            b.output(t)
            for p in b.outputs:
                np.testing.assert_allclose(y[p.name][m], b.y[p.name], rtol=1e-12, atol=1e-15,
                                           err_msg=f"{kind}.{p.name} member {m} at t={t}")
        snap = vec.snapshot()
        vec.update(t)
        for b in singles:
            b.update(t)
        vec.restore(snap)  # stateless in time: restore of one member is restore of all
        vec.update(t)


# ---------------------------------------------------------------- member axis (state, events)
PARAMS.update({
    "trigger.periodic": {"period": 0.1},
    "trigger.beets": {"period": 0.05, "size": 3, "weight": 1.2},
    "trigger.send_on_delta": {"delta": 0.8},
    "trigger.relative_threshold": {"delta": 0.2, "m": 0.5},
    "trigger.relative_csch": {"mu0": 0.2, "mu1": 1.0, "n_errors": 2},
    "fault.profile": {"shape": "sine", "amplitude": [1.0, 2.0], "omega": 3.0, "t_on": 0.12, "t_off": 0.35},
    "reference.ode": {"d0": [0.1, 0.2]},
    "controller.state_feedback": {"K": [[1.0, 2.0, -0.5]], "A": [[0, 1, 0], [0, 0, 1], [-1, -2, -3]],
                                  "B": [[0], [0], [1]]},
    "controller.nussbaum_dsc": {"n": 2, "k": [2.0, 20.0], "c": [1.0, 2.0], "gamma": [0.02],
                                "filter_tau": [0.01], "beta": 0.9, "lam": 0.1, "iota": 1.2},
})
# variants that take other branches of the same code
VARIANTS = [
    ("trigger.beets", {"period": 0.05, "size": 3, "select": [0, 1], "weight": [[2.0, 0.5], [0.5, 1.0]]}),
    ("reference.ode", {"family": "linear", "family_params": {"S": [[0.0, 1.0], [-2.0, -0.5]]}, "d0": [1.0, 0.0]}),
    ("trigger.send_on_delta", {"delta": 0.8, "size": 3}),
    ("trigger.send_on_delta", {"delta": 0.8, "size": 3, "norm": "inf"}),
    ("trigger.send_on_delta", {"delta": 0.8, "period": 0.1}),
    ("trigger.relative_csch", {"mu0": 0.3, "mu1": 0.5, "size": 2, "n_errors": 3}),
    ("controller.nussbaum_dsc", {"n": 2, "nussbaum": "sq_cos", "smoothing": "none",
                                 "control_form": "spec_literal", "nn": [0.0, 1.0]}),
    ("controller.nussbaum_dsc", {"n": 3, "compensation": "off"}),
]
# built-in blocks whose member axis must equal the one-run path bitwise
BITWISE = {"trigger.beets", "gain", "controller.state_feedback", "fault.profile", "reference.ode", "trigger.periodic", "trigger.send_on_delta", "trigger.relative_threshold",
           "trigger.relative_csch", "controller.nussbaum_dsc"}

PARAMS.update(STUDY_PARAMS)
VARIANTS += STUDY_VARIANTS
BITWISE |= STUDY_BITWISE


def _cases() -> list[tuple[str, dict]]:
    return [(k, PARAMS.get(k, {})) for k in _vectorised_kinds()] + VARIANTS


def _same(a, b, kind: str, what: str) -> None:
    if kind in BITWISE:
        np.testing.assert_array_equal(a, b, err_msg=f"{kind} {what}")
    else:
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15, err_msg=f"{kind} {what}")


def _same_state(a, b, kind: str, what: str) -> None:
    assert len(a) == len(b), what
    for va, vb in zip(a, b):
        assert type(va) is type(vb) or isinstance(va, np.ndarray), (what, type(va), type(vb))
        _same(np.asarray(va, dtype=float), np.asarray(vb, dtype=float), kind, what)


@pytest.mark.parametrize("kind,params", _cases(), ids=[f"{k}-{i}" for i, (k, _) in enumerate(_cases())])
def test_member_axis_equals_one_run_instances(kind, params):
    """Outputs, updates, derivatives, event indicator, events and the state of every member
    (also after one member alone is rolled back) equal N one-run instances."""
    _check_member_axis(kind, [params] * N)


def test_per_member_parameters_of_the_nussbaum_controller():
    """Members that differ in the declared member_params (a k1 sweep, ...) share one instance."""
    base = PARAMS["controller.nussbaum_dsc"]
    assert set(block_class("controller.nussbaum_dsc").member_params) >= {"k", "c"}
    per = [{**base, "k": [1.0 + m, 20.0 - m], "c": [1.0, 0.5 * m], "gamma": [0.01 * (m + 1)],
            "a": [1.0 + 0.1 * m], "kappa": [2.0 + m], "l": [1.0 / (m + 1)]} for m in range(N)]
    _check_member_axis("controller.nussbaum_dsc", per)


def _check_member_axis(kind: str, per_member: list[dict]) -> None:
    cls = block_class(kind)
    rng = np.random.default_rng(2)
    vec = cls("b", **per_member[0])
    vec.members = N
    u, y = _bind(vec, N, rng)
    ev_vec: list[list] = [[] for _ in range(N)]
    vec._member_emits = [lambda c, k, t, v, m=m: ev_vec[m].append((c, k, t, v)) for m in range(N)]
    nx = vec.n_continuous
    X = 0.3 * rng.normal(size=(N, nx))
    vec.x = X
    singles, ev_one = [], [[] for _ in range(N)]
    for m in range(N):
        b = cls("b", **per_member[m])
        b.bind({k: v[m].copy() for k, v in u.items()}, {p.name: np.full(p.size, np.nan) for p in b.outputs},
               emit=lambda c, k, t, v, m=m: ev_one[m].append((c, k, t, v)))
        b.x = X[m].copy()
        singles.append(b)
    if any(p != per_member[0] for p in per_member):
        vec.bind_member_parameters(singles)
    for b in (vec, *singles):
        b.start(0.0)
    for step, t in enumerate((0.0, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6)):
        for k in u:  # fresh random inputs at each time, the same for both paths
            u[k][...] = rng.normal(size=u[k].shape) * (0.3 if step % 2 else 1.0)
            for m, b in enumerate(singles):
                b.u[k][...] = u[k][m]
        if nx:
            xs = 0.3 * rng.normal(size=(N, nx))
            d = vec.derivatives(t, xs)
            assert d.shape == (N, nx)
            for m, b in enumerate(singles):
                _same(d[m], b.derivatives(t, xs[m].copy()), kind, f"derivatives member {m} t={t}")
        ind = vec.event_indicator(t)
        ones = [b.event_indicator(t) for b in singles]
        if ind is None:
            assert all(v is None for v in ones)
        else:
            _same(ind, np.array(ones, dtype=float), kind, f"event_indicator t={t}")
        vec.output(t)
        for m, b in enumerate(singles):
            b.output(t)
            for p in b.outputs:
                _same(y[p.name][m], b.y[p.name], kind, f"{p.name} member {m} t={t}")
            if nx:
                _same(X[m], b.x, kind, f"x member {m} t={t}")
        assert ev_vec == ev_one, (kind, t)
        before = [b.snapshot() for b in singles]
        for m, b in enumerate(singles):
            _same_state(vec.member_state(m), before[m], kind, f"state member {m} t={t}")
        vec.update(t)
        for b in singles:
            b.update(t)
        j = step % N  # roll member j alone back to before the update, then redo it
        vec.set_member_state(j, before[j])
        singles[j].restore(before[j])
        for m, b in enumerate(singles):
            _same_state(vec.member_state(m), b.snapshot(), kind, f"state after rollback of {j}, member {m}")
        # then every member back, and the update redone in one call (an update need not be
        # idempotent: the critic's weights take one gradient step per call)
        for m, b in enumerate(singles):
            vec.set_member_state(m, before[m])
            b.restore(before[m])
        snap = vec.snapshot()
        vec.update(t)
        vec.restore(snap)  # a rolled-back step of every member
        vec.update(t)
        for b in singles:
            b.update(t)
    for m, b in enumerate(singles):
        _same_state(vec.member_state(m), b.snapshot(), kind, f"final state member {m}")
    if kind == "fault.profile":
        assert [e[1] for e in ev_one[0]] == ["fault_onset", "fault_clear"]
    if kind.startswith("trigger."):
        assert any(ev_one) and not all(len(e) == len(ev_one[0]) for e in ev_one) or kind == "trigger.periodic"


def test_vmath_equals_math_and_dot():
    from cosim.blocks import vmath
    import math

    rng = np.random.default_rng(3)
    a = rng.normal(size=(500, 3)) * 3
    for f, g in ((vmath.exp, math.exp), (vmath.tanh, math.tanh), (vmath.sinh, math.sinh),
                 (vmath.cos, math.cos), (vmath.sin, math.sin)):
        np.testing.assert_array_equal(f(a), np.vectorize(g)(a))
    np.testing.assert_array_equal(vmath.power(np.abs(a), 0.6), np.vectorize(lambda v: abs(v) ** 0.6)(a))
    np.testing.assert_array_equal(vmath.rowdot(a, a[::-1]), [np.dot(r, s) for r, s in zip(a, a[::-1])])
    assert vmath.exp(np.array([1000.0, 1.0]))[0] == np.inf  # math.exp raises; the master catches inf
