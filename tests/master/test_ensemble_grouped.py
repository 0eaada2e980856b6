"""Grouped event location: the members that fired in one step are bisected together.

Each member keeps its own bracket, its own probe times and its own events; the result
must equal the one-run path (and the member-by-member ensemble path) bitwise.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cosim.master import Experiment, Master
from cosim.master.ensemble import EnsembleMaster
from cosim.master.ensemble_locate import GroupLocator
from cosim.system import FmuComponent, System

from .helpers import block

W = 2.0  # rad/s of the reference


def _sine_trigger_plant(fmu, delta: float, k: float) -> System:
    """sin(W t) -> send-on-delta (delta) -> force of a MassSpringDamper (spring k)."""
    comps = {
        "ref": block("sine", "ref", amplitude=[1.0], omega=W),
        "trig": block("trigger.send_on_delta", "trig", delta=delta),
        "plant": FmuComponent("plant", fmu, {"m": 1.0, "c": 0.5, "k": k, "x0": 0.0, "v0": 0.0}),
    }
    return System(comps, ["ref.y -> trig.u", "trig.y -> plant.F"])


def _events(result):
    return [(e.time, e.component, e.kind, e.value) for e in result.events]


@pytest.fixture
def group_sizes(monkeypatch):
    """The number of members of every grouped location call."""
    sizes: list[int] = []
    original = GroupLocator.resolve

    def resolve(self, k, rows, *args):
        sizes.append(int(rows.size))
        return original(self, k, rows, *args)
    monkeypatch.setattr(GroupLocator, "resolve", resolve)
    return sizes


def test_members_firing_in_one_step_are_located_together_at_closed_form_times(msd_fmu, group_sizes):
    tol = 1e-7
    exp = Experiment(0.0, 0.7, 0.1, ("plant.x", "trig.y", "ref.y"), event_tolerance=tol)
    cases = [(0.05, 2.0), (0.07, 3.0), (0.09, 2.0), (0.11, 1.5), (0.06, 2.5)]
    master = EnsembleMaster([_sine_trigger_plant(msd_fmu, *c) for c in cases], exp)
    master.group_min = 1
    got = master.run()
    assert master._group is not None and "trig" in master.vectorised
    assert max(group_sizes) >= 3  # several members, different brackets, in one call
    per_member = EnsembleMaster([_sine_trigger_plant(msd_fmu, *c) for c in cases], exp,
                                group_events=False).run()
    starts = []
    for (delta, k), member, alone in zip(cases, got, per_member):
        assert member.error == ""
        ref = Master(_sine_trigger_plant(msd_fmu, delta, k), exp).run()
        np.testing.assert_array_equal(member.result.values, ref.values)
        assert _events(member.result) == _events(ref)
        np.testing.assert_array_equal(member.result.values, alone.result.values)
        assert _events(member.result) == _events(alone.result)
        # closed form: transmission i is where sin(W t) reaches the held value + delta
        # (rising part of the sine, W t < pi / 2); located to the bisection width
        ev = [e for e in member.result.events if e.kind == "transmit"]
        assert ev[0].time == 0.0 and len(ev) >= 5
        for prev, cur in zip(ev, ev[1:]):
            t_star = math.asin(prev.value + delta) / W
            assert -1e-12 <= cur.time - t_star <= tol * 1.01, (delta, cur.time, t_star)
        starts.append([e.time for e in ev[1:4]])
    # the members fire at different instants, some several times inside one step
    assert len({s[0] for s in starts}) == len(cases)
    steps = [int(t / 0.1) for t in (e.time for e in got[0].result.events[1:])]
    assert max(np.bincount(steps)) >= 2


@pytest.mark.parametrize("variant", ["relative_csch", "fixed_threshold"])
def test_study_grouped_location_equals_one_run_bitwise(variant, group_sizes):
    from cosim.pipeline.engine import prepare
    from cosim.pipeline.ensemble import _build

    root = Path(__file__).resolve().parents[2]
    _, runs = prepare(root / "pipelines" / "et-nussbaum-example1.yaml", ["seeds=6", "experiment.stop=0.5"],
                      variants=[variant])
    exp = runs[0].experiment
    master = EnsembleMaster([_build(r) for r in runs], exp)
    master.group_min = 1
    got = master.run()
    assert group_sizes and max(group_sizes) >= 2
    for run, member in zip(runs, got):
        ref = Master(_build(run), exp).run()
        assert member.error == ""
        np.testing.assert_array_equal(member.result.values, ref.values)
        assert _events(member.result) == _events(ref)
        assert len(ref.events) > 2
