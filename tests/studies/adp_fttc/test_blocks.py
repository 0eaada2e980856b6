"""Unit tests of the paper-002 blocks: basis gradient, BEETS rule, observer, critic, LQR."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks.studies.adp_fttc.critic import PAPER_BASIS, AdpCritic
from cosim.blocks.triggers.beets import Beets
from cosim.blocks.studies.adp_fttc.discounted_lqr import DiscountedLqr
from cosim.blocks.studies.adp_fttc.fault_observer import FaultCompensation, NnFaultObserver
from cosim.blocks.approximators.polynomial import PolynomialBasis
from cosim.blocks.reference_ode import ReferenceODE
from cosim.errors import ConfigError
from tests.blocks.harness import Harness


@pytest.mark.parametrize("exponents", [PAPER_BASIS, [[3, 1, 0], [0, 2, 2], [1, 1, 1], [0, 0, 4]]])
def test_basis_gradient_matches_finite_differences(exponents):
    basis = PolynomialBasis(exponents)
    rng = np.random.default_rng(3)
    for _ in range(5):
        chi = rng.normal(size=basis.dim)
        fd = np.empty((basis.size, basis.dim))
        for j in range(basis.dim):
            e = np.zeros(basis.dim)
            e[j] = 1e-6
            fd[:, j] = (basis.value(chi + e) - basis.value(chi - e)) / 2e-6
        np.testing.assert_allclose(basis.gradient(chi), fd, rtol=1e-7, atol=1e-8)


def test_paper_basis_values_and_labels():
    basis = PolynomialBasis(PAPER_BASIS)
    c = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(basis.value(c), [1, 4, 9, 16, 3, 8])
    assert basis.labels() == ["chi1^2", "chi2^2", "chi3^2", "chi4^2", "chi1*chi3", "chi2*chi4"]
    with pytest.raises(ConfigError):
        PolynomialBasis([[1.5, 0]])


def test_beets_rule_fires_only_when_the_deviation_exceeds_the_state():
    trig = Beets("trig", period=0.01, size=2, weight=1.2)
    h = Harness(trig, h=0.005)
    out = h.step(u=[1.0, 0.0])          # first sample always transmits
    assert h.events[-1][1] == "transmit" and np.allclose(out["y"], [1.0, 0.0])
    h.step(u=[0.0, 0.1])                 # between samples: nothing happens
    out = h.step(u=[0.6, 0.0])           # ||l|| = 0.4 < ||chi|| = 0.6: hold
    assert len(h.events) == 1 and np.allclose(out["y"], [1.0, 0.0])
    assert out["lhs"][0] == pytest.approx(1.2 * 0.16) and out["rhs"][0] == pytest.approx(1.2 * 0.36)
    h.step(u=[0.0, 0.0])
    out = h.step(u=[0.4, 0.0])           # ||l|| = 0.6 > 0.4: transmit
    assert len(h.events) == 2 and np.allclose(out["y"], [0.4, 0.0])


def test_beets_select_looks_at_the_error_part_only():
    trig = Beets("trig", period=0.01, size=4, select=[0, 1])
    h = Harness(trig, h=0.01)
    h.step(u=[1.0, 0.0, 5.0, 5.0])
    out = h.step(u=[0.4, 0.0, 5.0, 5.0])  # full chi would hold (d is large); eps part fires
    assert len(h.events) == 2 and np.allclose(out["y"], [0.4, 0.0, 5.0, 5.0])
    with pytest.raises(ConfigError):
        Beets("t", period=0.01, size=4, select=[4])


def test_observer_recovers_a_constant_fault_without_mu_term():
    # plant x' = f(x) + g (u - uf) with uf = 0.7; observer with the true initial state
    obs = NnFaultObserver("obs", model="affine2", xhat0=[0.1, -0.1], mu_term=False)
    h = Harness(obs, h=0.01)
    from cosim.blocks.models.affine import affine_model
    model = affine_model("affine2")
    x, uf, u = np.array([0.1, -0.1]), 0.7, 0.0
    for _ in range(1500):
        out = h.step(x=x, u=[u], mu=[0.0], d=[0.0, 0.0])
        u = -0.5 * x[0]  # some bounded feedback keeps the plant near the origin
        for _ in range(10):
            x = x + 1e-3 * (model.f(x) + model.g(x)[:, 0] * (u - uf))
    assert out["uf_hat"][0] == pytest.approx(uf, abs=0.02)
    assert np.max(np.abs(out["xhat"] - x)) < 0.01


def test_critic_control_is_minus_half_rinv_g_grad_w_and_is_held():
    W0 = [0.2, 0.1, 0.0, 0.0, 0.05, 0.02]
    ctrl = AdpCritic("ctrl", W0=W0, period=0.01)
    h = Harness(ctrl, h=0.01)
    chi_s = np.array([0.1, -0.2, 0.05, 0.03])
    out = h.step(chi=chi_s, chi_s=chi_s)
    gradV = np.array([2 * 0.2 * 0.1 + 0.05 * 0.05, 2 * 0.1 * -0.2 + 0.02 * 0.03])
    expected = -0.5 / 0.01 * (np.array([-0.9, -0.4]) @ gradV)
    assert out["mu"][0] == pytest.approx(expected, rel=1e-12)
    out2 = h.step(chi=chi_s * 2, chi_s=chi_s)   # no new transmission: mu held though W moved
    assert out2["mu"][0] == out["mu"][0]
    assert not np.allclose(out2["W"], W0)


def test_lqr_gain_matches_the_discounted_riccati_solution():
    import scipy.linalg

    lqr = DiscountedLqr("lqr", Q=[270.0, 40.0], R=0.01, discount=0.4)
    A = np.array([[-0.5, 1.0], [-0.8, -0.3]]) - 0.2 * np.eye(2)
    B = np.array([[-0.9], [-0.4]])
    P = scipy.linalg.solve_continuous_are(A, B, np.diag([270.0, 40.0]), np.array([[0.01]]))
    np.testing.assert_allclose(lqr.K, B.T @ P / 0.01, rtol=1e-5)


def test_reference_families_and_compensation_hold():
    ref = ReferenceODE("ref", family="linear", family_params={"S": [[0, 2.0], [-2.0, 0]]}, d0=[0.0, 1.0])
    h = Harness(ref, h=0.01)
    for _ in range(100):
        out = h.step()
    np.testing.assert_allclose(out["d"], [np.sin(2 * 0.99), np.cos(2 * 0.99)], atol=1e-8)
    comp = FaultCompensation("comp", hold="both")
    hc = Harness(comp, h=0.01)
    assert hc.step(mu=[1.0], uf_hat=[0.5])["u"][0] == 1.5
    assert hc.step(mu=[1.0], uf_hat=[0.9])["u"][0] == 1.5      # mu unchanged: uf_hat latched
    assert hc.step(mu=[2.0], uf_hat=[0.9])["u"][0] == pytest.approx(2.9)


def test_observer_sign_negates_the_whole_bracket_of_law_29():
    from cosim.blocks.models.affine import affine_model

    model = affine_model("affine2")
    x, xhat, mu, u = np.array([0.3, -0.2]), np.array([0.25, -0.1]), 0.4, 1.1
    state = np.concatenate([xhat, [0.5]])
    out = {}
    for sign in (1.0, -1.0):
        obs = NnFaultObserver("obs", model="affine2", xhat0=list(xhat), sign=sign, Theta=17.52, R=0.01)
        h = Harness(obs, h=0.01)
        h.set_inputs(x=x, u=[u], mu=[mu], d=[0.0, 0.0])
        out[sign] = obs.derivatives(0.0, state)
    g = model.g(xhat)[:, 0]
    bracket = g @ (xhat - x) - 2 * 0.01 * mu  # both terms of (29), computed here independently
    assert out[1.0][2] == pytest.approx(17.52 * bracket, rel=1e-12)
    assert out[-1.0][2] == pytest.approx(-17.52 * bracket, rel=1e-12)  # the mu term flips too
    np.testing.assert_array_equal(out[1.0][:2], out[-1.0][:2])  # the state estimate does not depend on it
    assert FaultCompensation("c").p["hold"] == "both"  # ambiguity 5 default: the total input is held
