"""The stochastic MassSpringDamper: counter-based noise, replay and statistics."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from cosim.fmi import FmuSlave

NOISY = {"sigma": 0.4, "x0": 0.5}


def test_same_seed_bitwise_different_seeds_differ(msd2, run):
    hs = [0.01] * 200
    a = run(msd2, {**NOISY, "seed": 11}).steps(hs)
    b = run(msd2, {**NOISY, "seed": 11}).steps(hs)
    c = run(msd2, {**NOISY, "seed": 12}).steps(hs)
    assert np.array_equal(a, b)
    assert np.max(np.abs(a - c)) > 1e-2


def test_rollback_and_repeat_replays_the_same_increments(msd2, run):
    r = run(msd2, {**NOISY, "seed": 3})
    r.steps([0.01] * 10)
    t0 = r.t
    handle = r.slave.get_state()
    first = r.steps([0.0437, 0.0002, 0.05])
    for _ in range(3):
        r.slave.set_state(handle)
        r.t = t0
        assert np.array_equal(r.steps([0.0437, 0.0002, 0.05]), first)
    # bisection-style: roll back and stop at a point inside a substep, then go on
    r.slave.set_state(handle)
    r.t = t0
    r.steps([0.0123456789])
    r.steps([0.0437 - 0.0123456789 + 0.0002 + 0.05])
    r.slave.free_state(handle)


def test_split_substeps_sum_to_the_same_wiener_increment(msd2, run):
    # with c = k = 0, F = 0: v(t) = v0 + sigma * W(t) exactly, whatever the split
    params = {"sigma": 0.7, "c": 0.0, "k": 0.0, "seed": 5}
    whole = run(msd2, params).steps([0.1] * 3)[:, 1]
    rng = np.random.default_rng(0)
    cuts = np.sort(rng.uniform(0.0, 0.3, size=40))
    hs = np.diff(np.concatenate([[0.0], cuts, [0.3]]))
    split = run(msd2, params).steps(list(hs))[:, 1]
    assert split[-1] == pytest.approx(whole[-1], abs=1e-13)
    # and the bridge is not trivial: a mid-substep value differs from linear interpolation
    r = run(msd2, params)
    r.steps([0.0005])
    v_mid = r.y[1]
    v_end = r.steps([0.0005])[0, 1]
    assert v_end == pytest.approx(run(msd2, params).steps([0.001])[0, 1], abs=1e-15)
    assert abs(v_mid - 0.5 * v_end) > 1e-6


def test_ensemble_stationary_variance_matches_lyapunov(msd2):
    m, c, k, sigma = 1.0, 2.0, 2.0, 0.5  # decay rate 1/s: stationary after a few s
    n_seeds, t_end = 600, 8.0
    a = np.array([[0.0, 1.0], [-k / m, -c / m]])
    bbt = np.array([[0.0, 0.0], [0.0, sigma**2]])
    p = solve_continuous_lyapunov(a, -bbt)
    finals = np.empty((n_seeds, 2))
    for seed in range(n_seeds):
        with FmuSlave(msd2, f"p{seed}", {"m": m, "c": c, "k": k, "sigma": sigma, "seed": seed}) as s:
            u, y = np.zeros(1), np.zeros(2)
            s.bind(u, y)
            s.setup(0.0)
            s.do_step(0.0, t_end)  # 8000 internal substeps inside the FMU
            s.get_outputs()
            finals[seed] = y
    var = finals.var(axis=0, ddof=1)
    se = np.diag(p) * np.sqrt(2.0 / (n_seeds - 1))
    print("ensemble variance", var, "lyapunov", np.diag(p), "se", se)
    assert np.all(np.abs(var - np.diag(p)) < 3 * se), (var, np.diag(p), se)
    assert np.all(np.abs(finals.mean(axis=0)) < 3 * np.sqrt(np.diag(p) / n_seeds))
