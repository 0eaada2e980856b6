"""Member axis of the generic linear/network/fault blocks and the paper-001/002 study blocks.

The one-call-equals-N-instances checks of every vectorised block (these included) are in
test_vectorised.py; here what is particular to them: stacked matrix products on the
strided rows the ensemble binds, per-member loss seeds, per-member study parameters, and
a member whose law raises failing alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import block_class
from cosim.blocks.linear import _stacked
from cosim.blocks.member_rows import MemberRows

from .test_vectorised import N, _check_member_axis
from .vectorised_cases import STUDY_PARAMS


@pytest.mark.parametrize("p,k", [(1, 1), (1, 3), (2, 2), (3, 2), (4, 4), (6, 5), (9, 7)])
def test_stacked_products_equal_one_run_products_on_strided_rows(p, k):
    rng = np.random.default_rng(p * 10 + k)
    M = rng.normal(size=(p, k)) * 3
    bus = rng.normal(size=(64, 3 * k + 5)) * 10  # the ensemble's (N, bus) values: columns sliced
    X = bus[:, 2:2 + k]
    got = _stacked(M, X)
    assert got.shape == (64, p)
    np.testing.assert_array_equal(got, np.array([M @ X[m] for m in range(64)]))
    out = np.full((64, p), np.nan)
    np.matmul(M, X[:, :, None], out=out[:, :, None])  # the output call of state_space
    np.testing.assert_array_equal(out, got)


def test_network_members_draw_their_own_losses():
    """Members with different seeds share one instance; each loses what its one-run
    instance loses (the same packets, as events), and the members differ."""
    base = STUDY_PARAMS["network.channel"]
    assert block_class("network.channel").member_params == ("seed",)
    per = [{**base, "seed": 100 + 7 * m} for m in range(N)]
    _check_member_axis("network.channel", per)


def test_network_losses_per_member_follow_the_seed():
    cls = block_class("network.channel")
    n, hits = 5, 3000  # past the 1024-packet draw block
    vec = cls("ch", period=0.1, loss=0.3, seed=0)
    vec.members = n
    singles = [cls("ch", period=0.1, loss=0.3, seed=s) for s in range(n)]
    vec.bind_member_parameters(singles)
    u, y = np.zeros((n, 1)), np.zeros((n, 1))
    vec.bind({"u": u}, {"y": y})
    lost: list[list[float]] = [[] for _ in range(n)]
    vec._member_emits = [lambda c, k, t, v, m=m: lost[m].append(v) for m in range(n)]
    vec.start(0.0)
    for i in range(hits):
        u[:, 0] = i
        vec.output(0.1 * i)
        vec.update(0.1 * i)
    for m, b in enumerate(singles):
        b.start(0.0)
        expect = [float(k) for k in range(hits) if b.is_lost(k)]
        assert lost[m] == expect and vec.lost[m] == len(expect)
        assert 0.25 < len(expect) / hits < 0.35
    assert lost[0] != lost[1]


@pytest.mark.parametrize("kind,per", [
    ("controller.adp_critic", lambda m: {"learning_rate": 0.01 * (m + 1), "discount": 0.1 * m,
                                         "R": 0.01 + 0.005 * m}),
    ("observer.nn_fault", lambda m: {"Theta": 10.0 + m, "gain": 1.0 + 0.2 * m, "xhat0": [0.1 * m, -0.6]}),
    ("controller.fault_compensation", lambda m: {"compensate": m % 3 != 0, "hold": ("both", "mu")[m % 2]}),
    ("controller.predefined_time_nn", lambda m: {"k1": 1.0 + m, "k5": 5.0 - 0.5 * m, "theta0": 0.1 * m}),
    ("controller.computed_torque_pd", lambda m: {"Kp": [20.0 + m, 25.0], "Kd": [10.0, 5.0 + m]}),
    ("controller.discounted_lqr", lambda m: {"discount": 0.2 * m, "Q": [270.0 - 10 * m, 40.0]}),
])
def test_study_blocks_with_per_member_parameters(kind, per):
    """A sweep over a study block's declared member_params shares one instance."""
    base = STUDY_PARAMS[kind]
    params = [{**base, **per(m)} for m in range(N)]
    assert set(per(0)) <= set(block_class(kind).member_params)
    _check_member_axis(kind, params)


def test_a_member_whose_law_raises_fails_alone():
    """Member 2 leaves the constraint set (the law ends its run): its outputs become NaN,
    which the master's non-finite check fails alone; the other rows stay exact."""
    cls = block_class("controller.predefined_time_nn")
    params = {**STUDY_PARAMS["controller.predefined_time_nn"], "a": [1.5, 2.0], "b": [2.5, 3.0]}
    assert issubclass(cls, MemberRows) and cls.vectorised
    n = 4
    vec = cls("ctrl", **params)
    vec.members = n
    rng = np.random.default_rng(5)
    u = {p.name: 0.2 * rng.normal(size=(n, p.size)) for p in vec.inputs}
    u["q"][2, 0] = 1.7  # |q_0| >= a_0 = 1.5
    y = {p.name: np.zeros((n, p.size)) for p in vec.outputs}
    vec.bind(u, y)
    vec.x = np.zeros((n, vec.n_continuous))
    vec._member_emits = [lambda *a: None] * n
    vec.start(0.0)
    vec.output(0.0)
    for m in range(n):
        one = cls("ctrl", **params)
        one.bind({k: v[m].copy() for k, v in u.items()}, {p.name: np.zeros(p.size) for p in one.outputs})
        one.x = vec.x[m].copy()
        one.start(0.0)
        if m == 2:
            with pytest.raises(RuntimeError, match="end_run"):
                one.output(0.0)
            assert all(np.isnan(y[p.name][m]).all() for p in one.outputs)
        else:
            one.output(0.0)
            for p in one.outputs:
                np.testing.assert_array_equal(y[p.name][m], one.y[p.name])
    vec.output(0.001)  # stays failed
    assert np.isnan(y["u"][2]).all() and np.isfinite(y["u"][[0, 1, 3]]).all()
    d = vec.derivatives(0.001, vec.x.copy())
    assert np.isnan(d[2]).all() and np.isfinite(d[[0, 1, 3]]).all()


def test_fault_inject_onset_per_member_after_a_rollback():
    """A member rolled back to before the onset sees the onset again, the others do not."""
    cls = block_class("fault.inject")
    vec = cls("f", mode="stuck", shape="constant", amplitude=1.0, t_on=0.1, size=1)
    vec.members = 3
    u, y = np.array([[1.0], [2.0], [3.0]]), np.zeros((3, 1))
    vec.bind({"u": u}, {"y": y})
    events: list[list] = [[], [], []]
    vec._member_emits = [lambda c, k, t, v, m=m: events[m].append((k, t, v)) for m in range(3)]
    vec.start(0.0)
    vec.output(0.05)
    before = vec.member_state(1)
    vec.output(0.2)
    assert [e[0] for e in events[0]] == ["fault_onset"] and events[1] == [("fault_onset", 0.2, 2.0)]
    u[:, 0] = [10.0, 20.0, 30.0]
    vec.set_member_state(1, before)
    vec.output(0.2)
    np.testing.assert_array_equal(y[:, 0], [1.0, 20.0, 3.0])  # stuck at the onset input
    assert events[1] == [("fault_onset", 0.2, 2.0), ("fault_onset", 0.2, 20.0)] and len(events[0]) == 1


def test_every_built_in_block_is_vectorised():
    from cosim.blocks.registry import all_blocks

    builtin = [i for i in all_blocks() if i.cls.__module__.startswith("cosim.blocks.")]
    assert len(builtin) >= 29
    assert [i.kind for i in builtin if not getattr(i.cls, "vectorised", False)] == []
    # the study blocks served by rows keep their one-run class name and documentation
    cls = block_class("controller.adp_critic")
    assert cls.__name__ == "AdpCritic" and cls.describe().startswith("Critic-NN ADP")
