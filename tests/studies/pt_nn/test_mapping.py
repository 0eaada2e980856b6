"""Constraint mapping, RBF regressor and the predefined-time bound of paper 001."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks.base import PortViews
from cosim.blocks.studies.pt_nn.predefined_time import (PredefinedTimeNN, constraint_map, constraint_unmap,
                                          predefined_time_bound)
from cosim.blocks.approximators.rbf import GaussianRBF, centre_array, norm_rate, sig


def test_mapping_round_trip() -> None:
    rng = np.random.default_rng(1)
    bound = np.array([1.5, 2.0])
    xi = rng.uniform(-0.999, 0.999, size=(200, 2)) * bound
    x = constraint_map(xi, bound)
    np.testing.assert_allclose(constraint_unmap(x, bound), xi, rtol=0, atol=1e-12)
    # and the other way: any real x maps strictly inside the bound
    xs = rng.uniform(-6.0, 6.0, size=(200, 2))  # tanh loses digits beyond ~8
    inside = constraint_unmap(xs, bound)
    assert np.all(np.abs(inside) < bound)
    np.testing.assert_allclose(constraint_map(inside, bound), xs, rtol=1e-9, atol=1e-9)


def test_f1_is_the_time_derivative_of_x1() -> None:
    """f1 = (b/a) tanh(x2) / (1 - tanh² x1) equals d/dt artanh(q/a) (finite difference)."""
    blk = PredefinedTimeNN("c", n=2)
    q, qd = np.array([0.7, 1.3]), np.array([-1.1, 2.2])
    _, _, _, _, f1, _ = blk._map(q, qd, np.zeros(2), np.zeros(2))
    h = 1e-6
    fd = (constraint_map(q + h * qd, blk.a) - constraint_map(q - h * qd, blk.a)) / (2 * h)
    np.testing.assert_allclose(f1, fd, rtol=1e-7)


def test_paper_bound_values() -> None:
    pt = predefined_time_bound(np.full(8, 5.0), np.full(4, 5.0), 0.5)
    assert pt.k_r == pytest.approx(8.409, abs=5e-4)
    assert pt.k_s == pytest.approx(7.953, abs=5e-4)
    assert pt.T_d == pytest.approx(1.185, abs=5e-4)
    assert pt.T_d_paper == pytest.approx(0.5604, abs=5e-5)
    assert pt.T_d_paper == pytest.approx(3 * np.pi / (2 * pt.k_r), rel=1e-12)


def test_bound_formula_with_other_gains() -> None:
    k = np.array([3.0, 7.0, 4.0, 6.0, 9.0, 2.5, 8.0, 1.0])
    gamma = np.array([10.0, 10.0, 10.0, 10.0])
    eta = 0.3
    r, s = 0.7, 1.3
    kr = 2 ** ((r + 1) / 2) * 2.5
    ks = 2 ** ((s + 1) / 2) * 5 ** ((1 - s) / 2) * 6.0
    pt = predefined_time_bound(k, gamma, eta)
    assert pt.k_r == pytest.approx(kr) and pt.k_s == pytest.approx(ks)
    assert pt.T_d == pytest.approx(3 * np.pi / (2 * eta * min(kr, ks)))
    # a small gamma becomes the minimum
    assert predefined_time_bound(k, np.array([1.0, 10, 10, 10]), eta).k_r == pytest.approx(2 ** 0.85)


def test_block_reports_td_on_its_output() -> None:
    blk = PredefinedTimeNN("c", n=2)
    blk.u = PortViews({n: np.zeros(2) for n in ("q", "qd", "r", "rd")})
    outs = {p.name: np.zeros(p.size) for p in blk.outputs}
    blk.bind(blk.u.__dict__, outs)
    blk.x = blk.initial_state()
    blk.output(0.0)
    np.testing.assert_allclose(outs["Td"], [1.1851, 0.5604], atol=1e-4)


def test_rbf_regressor() -> None:
    assert centre_array(4, 5, -2, 2, "diagonal").shape == (5, 4)
    assert centre_array(2, 5, -2, 2, "grid").shape == (25, 2)
    net = GaussianRBF.evenly(2, per_input=5, width=2.0)
    s = net.regressor(np.array([1.0, 1.0]))
    assert s[3] == pytest.approx(1.0)          # node at (1, 1)
    assert s[0] == pytest.approx(np.exp(-18 / 4))  # node at (-2, -2): distance² 18, w² 4
    assert net.regressor_norm(np.array([50.0, 50.0])) < 1e-100


def test_norm_rate_and_sig() -> None:
    np.testing.assert_allclose(sig(np.array([-4.0, 0.0, 9.0]), 0.5), [-2.0, 0.0, 3.0])
    th = np.array([4.0])
    rate = norm_rate(th, np.array([-2.0]), 0.5, 1.0, 0.5, 0.5, 1.5)
    np.testing.assert_allclose(rate, [2.0 * 0.5 - 2.0 - 0.5 * 8.0])


def test_block_flags_the_first_constraint_violation_once() -> None:
    blk = PredefinedTimeNN("c", n=2, a=[1.0, 2.0], b=[3.0, 3.0])
    inputs = {n: np.zeros(2) for n in ("q", "qd", "r", "rd")}
    outs = {p.name: np.zeros(p.size) for p in blk.outputs}
    events = []
    blk.bind(inputs, outs, emit=lambda name, kind, t, v: events.append((name, kind, t, v)))
    blk._end_requests = ends = []  # what a master hands the block while it runs
    blk.x = blk.initial_state()
    blk.output(0.0)
    assert outs["violated"][0] == 0.0 and events == [] and ends == []
    inputs["qd"][1] = 3.0  # |q̇_2| reaches b_2: the 4th state (n + 2) is the first one out
    blk.output(0.1)
    inputs["q"][0] = 1.5   # later a second state leaves: no second event
    blk.output(0.2)
    assert outs["violated"][0] == 1.0
    assert events == [("c", "constraint_violated", 0.1, 4.0)]
    assert ends == [("c", 0.1, "constraint_violated")]  # the run ends at the first violation


def test_z3_is_computed_without_the_cancellation() -> None:
    blk = PredefinedTimeNN("c", n=2)
    inputs = {"q": np.array([0.3, 0.2]), "qd": np.array([0.1, -0.2]), "r": np.zeros(2), "rd": np.zeros(2)}
    outs = {p.name: np.zeros(p.size) for p in blk.outputs}
    blk.bind(inputs, outs)
    x = blk.initial_state()
    small = blk.law(x)["z3"]
    x[:2] = 1e17  # x3 wound up: x3 - (rest + x3) would read 0 in floating point
    wound = blk.law(x)["z3"]
    assert np.all(np.abs(small) > 1e-3)
    # with u = c tanh(x3) saturated, z3 = -rest stays of the size of the other terms, not 0
    assert np.all(np.abs(wound) > 1e-3) and np.all(np.abs(wound) < 1e6)


def test_mechanism_outputs_are_the_derivatives_they_name() -> None:
    """input_gain = d(c tanh x3)/dx3 and z2_gain = d/dz2 (k3 sig^r + k4 sig^s + k5 z2), by finite differences."""
    blk = PredefinedTimeNN("c", n=2)
    inputs = {"q": np.array([0.3, 0.2]), "qd": np.array([0.1, -0.2]), "r": np.zeros(2), "rd": np.zeros(2)}
    outs = {p.name: np.zeros(p.size) for p in blk.outputs}
    blk.bind(inputs, outs)
    blk.x = blk.initial_state()
    blk.x[:2] = [0.4, -1.3]
    blk.output(0.0)
    h = 1e-6
    fd_u = (blk.c * np.tanh(blk.x[:2] + h) - blk.c * np.tanh(blk.x[:2] - h)) / (2 * h)
    np.testing.assert_allclose(outs["input_gain"], fd_u, rtol=1e-8)
    z2 = outs["z2"]
    k, r, s = blk.k, blk.r_pow, blk.s_pow

    def alpha2_z2_terms(z: np.ndarray) -> np.ndarray:
        return k[2] * sig(z, r) + k[3] * sig(z, s) + k[4] * z

    fd_z2 = (alpha2_z2_terms(z2 + h) - alpha2_z2_terms(z2 - h)) / (2 * h)
    assert np.all(np.abs(z2) > 1e-3)  # away from the singularity at 0
    np.testing.assert_allclose(outs["z2_gain"], fd_z2, rtol=1e-6)
    # wound up: the gain is tiny but not rounded to 0 (1 - tanh² would be), and never negative
    blk.x[:2] = [30.0, -400.0]
    blk.output(0.1)
    assert 0.0 < outs["input_gain"][0] < 1e-20 and 0.0 <= outs["input_gain"][1] < 1e-300
    np.testing.assert_allclose(outs["input_gain"][0], 4 * blk.c[0] * np.exp(-60.0), rtol=1e-12)
