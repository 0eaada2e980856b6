"""Independent check: the cosim run of Example 1 against a separately written numpy model.

Both sides use the same discretisation (H = 1 ms, plant RK4 dt = 1 ms, observer and
reference RK4 over H with held inputs, trigger and critic at t_k = kT). The only
differences are the order of floating-point operations (C vs numpy, basis gradient
from exponent vectors vs written out), so the trigger instants must coincide exactly
and the weights, the fault estimate and the state agree to 1e-9 over 8 s (which
includes the fault onset at 5 s and ~40 critic-weight updates per transmission).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.studies.adp_fttc.helpers import column, run_variant
from tests.studies.adp_fttc.independent_example1 import Options, simulate

STOP = 8.0


@pytest.fixture(scope="module")
def pair():
    sets = [f"experiment.stop={STOP}", "experiment.record_every=1"]
    ours = run_variant("adp-fttc-example1.yaml", "beets", sets)
    ref = simulate(Options(stop=STOP))
    return ours, ref


def test_trigger_instants_coincide(pair):
    ours, ref = pair
    t_ours = np.array([e.time for e in ours.events if e.kind == "transmit" and e.component == "trig"])
    assert len(ref.events) >= 5
    assert t_ours.size == len(ref.events)
    np.testing.assert_allclose(t_ours, ref.events, rtol=0, atol=1e-12)


def test_weights_state_and_fault_estimate_agree(pair):
    ours, ref = pair
    np.testing.assert_allclose(ours.time, ref.t, rtol=0, atol=1e-12)
    # the critic is sampled at T: its W output is refreshed at t_k = kT (before that
    # sample's update) and held between samples, so compare on the sample grid
    hits = slice(0, None, 10)
    W = np.column_stack([column(ours, f"ctrl.W[{i}]") for i in range(6)])[hits]
    assert np.max(np.abs(W[-1] - W[0])) > 1e-3  # the weights did move
    np.testing.assert_allclose(W, ref.W[hits], rtol=0, atol=1e-9)
    x = np.column_stack([column(ours, "plant.x[0]"), column(ours, "plant.x[1]")])
    np.testing.assert_allclose(x, ref.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(column(ours, "obs.uf_hat[0]"), ref.uf_hat, rtol=0, atol=1e-9)
    np.testing.assert_allclose(column(ours, "comp.u[0]"), ref.u, rtol=0, atol=1e-9)
