"""Grouped event location: the members that fired in one step are bisected together.

Each member keeps its own bracket, its own probe times and its own events; the result
must equal the one-run path (and the member-by-member ensemble path) bitwise.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from cosim.master import Experiment, Master
from cosim.master.ensemble import EnsembleMaster
from cosim.master import ensemble as ensemble_module
from cosim.master.ensemble_locate import GroupLocator
from cosim.master.ensemble_rounds import SpeculativeLocator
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


# the grouped locators: speculative with 1 to 4 bisection levels every round (one fewer beside
# a re-check), the default (up to 4 levels a round, fewer where many members are bisected, 1
# beside a re-check), guided (down the path the secant guesses), and GroupLocator (one halving
# a round, the fallback)
LOCATORS = ["speculative-1", "speculative-2", "speculative-3", "speculative-4", "speculative-default",
            "speculative-guided", "halving"]


@pytest.fixture(params=LOCATORS)
def group_sizes(request, monkeypatch):
    """The number of members of every grouped location call, for each grouped locator."""
    sizes: list[int] = []
    cls = GroupLocator if request.param == "halving" else SpeculativeLocator
    original = cls.resolve

    def resolve(self, k, rows, *args):
        sizes.append(int(rows.size))
        return original(self, k, rows, *args)
    monkeypatch.setattr(cls, "resolve", resolve)
    if request.param == "halving":
        monkeypatch.setattr(ensemble_module, "group_locator", GroupLocator)
    elif request.param == "speculative-default":
        monkeypatch.setattr(ensemble_module, "group_locator", SpeculativeLocator)
    elif request.param == "speculative-guided":  # the secant's guess picks the nodes probed
        monkeypatch.setattr(ensemble_module, "group_locator", lambda ms: SpeculativeLocator(ms, guided_tail=2))
    else:
        depth = int(request.param.split("-")[1])
        monkeypatch.setattr(ensemble_module, "group_locator", lambda ms: SpeculativeLocator(ms, depth, 0.0, depth - 1))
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


def test_a_member_with_an_event_storm_leaves_the_ensemble_and_the_others_stay(msd_fmu, group_sizes,
                                                                               monkeypatch):
    """More than STORM_EVENTS events of one member inside one step: that member is failed
    as 'simulated alone' (the pipeline then simulates it on the one-run path), and only it:
    the members below the limit finish, bitwise the one-run results."""
    from cosim.master import ensemble_locate, ensemble_rounds

    monkeypatch.setattr(ensemble_locate, "STORM_EVENTS", 2)
    monkeypatch.setattr(ensemble_rounds, "STORM_EVENTS", 2)
    exp = Experiment(0.0, 0.7, 0.1, ("plant.x", "trig.y"), event_tolerance=1e-7)
    cases = [(0.04, 2.0), (0.5, 2.0), (0.05, 3.0), (0.6, 1.5)]  # delta 0.04, 0.05: 3+ events a step
    master = EnsembleMaster([_sine_trigger_plant(msd_fmu, *c) for c in cases], exp)
    master.group_min = 1
    got = master.run()
    assert group_sizes
    for (delta, k), member in zip(cases, got):
        ref = Master(_sine_trigger_plant(msd_fmu, delta, k), exp).run()
        per_step = np.bincount([int(e.time / 0.1 + 1e-9) for e in ref.events if e.time > 0.0])
        if per_step.max() > 2:
            assert member.result is None and "events inside the step" in member.error \
                and "simulated alone" in member.error, (delta, member.error)
        else:
            assert member.error == "", (delta, member.error)
            np.testing.assert_array_equal(member.result.values, ref.values)
            assert _events(member.result) == _events(ref)
    assert sum(m.result is None for m in got) == 2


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


MEMBER_TIME_PARAMS = {
    "sine": {"amplitude": [1.0, 0.5], "omega": 3.0, "phase": [0.1, 0.2]},
    "trigger.send_on_delta": {"delta": 0.8, "size": 2},
    "trigger.relative_threshold": {"delta": 0.2, "m": 0.5},
    "trigger.relative_csch": {"mu0": 0.2, "mu1": 1.0, "n_errors": 2},
    "controller.nussbaum_dsc": {"n": 2, "k": [2.0, 20.0], "c": [1.0, 2.0], "gamma": [0.02],
                                "filter_tau": [0.01], "beta": 0.9, "lam": 0.1, "iota": 1.2},
}


@pytest.mark.parametrize("kind", sorted(MEMBER_TIME_PARAMS))
def test_member_time_blocks_evaluate_each_row_at_its_own_time(kind):
    """A block with member_time: output, derivatives, indicator and events at an (N, 1) array
    of member times equal N one-run instances each at its own time, bitwise; and
    restore_members / merge_members move only the rows asked for."""
    from cosim.blocks import block_class

    cls = block_class(kind)
    assert cls.vectorised and cls.member_time
    n, params, rng = 5, MEMBER_TIME_PARAMS[kind], np.random.default_rng(3)
    events: list[list[tuple]] = [[] for _ in range(n)]
    vec = cls("b", **params)
    vec.members = n
    u = {p.name: rng.normal(size=(n, p.size)) * 0.5 for p in vec.inputs}
    y = {p.name: np.full((n, p.size), np.nan) for p in vec.outputs}
    vec.bind(u, y)
    vec._member_emits = [lambda c, k, t, v, m=m: events[m].append((t, k, v)) for m in range(n)]
    singles, single_events = [], [[] for _ in range(n)]
    for m in range(n):
        b = cls("b", **params)
        b.bind({k: v[m].copy() for k, v in u.items()}, {p.name: np.full(p.size, np.nan) for p in b.outputs},
               emit=lambda c, k, t, v, m=m: single_events[m].append((t, k, v)))
        singles.append(b)
    for b in (vec, *singles):
        b.start(0.0)
    if vec.n_continuous:
        x = rng.normal(size=(n, vec.n_continuous)) * 0.1
        vec.x = x.copy()
        for m, b in enumerate(singles):
            b.x = x[m].copy()
    for _ in range(3):
        times = rng.uniform(0.0, 2.0, size=(n, 1))
        for k in u:
            u[k][...] = rng.normal(size=u[k].shape) * 0.5
            for m, b in enumerate(singles):
                b.u[k][...] = u[k][m]
        if vec.has_event_indicator:
            ind = vec.event_indicator(times)
            for m, b in enumerate(singles):
                assert ind[m] == b.event_indicator(float(times[m, 0]))
        vec.output(times)
        for m, b in enumerate(singles):
            b.output(float(times[m, 0]))
            for p in b.outputs:
                np.testing.assert_array_equal(y[p.name][m], b.y[p.name], err_msg=f"{kind}.{p.name} member {m}")
        if vec.n_continuous:
            d = vec.derivatives(times, vec.x)
            for m, b in enumerate(singles):
                np.testing.assert_array_equal(d[m], b.derivatives(float(times[m, 0]), b.x))
    assert events == single_events
    # masked state moves: rows 1 and 3 back to an earlier snapshot, the others untouched
    before = vec.snapshot()
    rows_before = [vec.member_state(m) for m in range(n)]
    u_all = {k: v.copy() for k, v in u.items()}
    for k in u:
        u[k][...] = u_all[k] + 3.0
    vec.output(np.full((n, 1), 2.5))
    after = [vec.member_state(m) for m in range(n)]
    if kind.startswith("trigger"):  # they all transmitted: the rows moved
        assert all(a[1] == b[1] + 1 for a, b in zip(after, rows_before))
    idx = np.array([1, 3])
    vec.restore_members(before, idx)
    for m in range(n):
        want = rows_before[m] if m in (1, 3) else after[m]
        for a, b in zip(vec.member_state(m), want):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    # a snapshot with rows 0 and 2 taken from now (their state after the last output)
    merged = vec.merge_members(copy.deepcopy(before), np.array([0, 2]))
    vec.restore(merged)
    for m in range(n):
        for a, b in zip(vec.member_state(m), after[m] if m in (0, 2) else rows_before[m]):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def test_row_tables_move_rows_as_fancy_indexing_does(msd_fmu):
    """The speculative locator's row tables (C row copies) give what ``dst = src[idx]`` gives, for
    the bus, the continuous state and every block state field; a field that is no own array of
    the right shape moves by numpy instead (and still lands), and a table notices a field that
    took a new array."""
    from cosim.master.ensemble_locate import _Sub
    from cosim.master.ensemble_rounds import _library, _RowTable

    ms = EnsembleMaster([_sine_trigger_plant(msd_fmu, 0.05, k) for k in (2.0, 3.0, 4.0)],
                        Experiment(0.0, 0.5, 0.1, ("plant.x",)))
    ms._setup()
    try:
        S, J = _Sub(ms, 3), _Sub(ms, 8)
        rng = np.random.default_rng(1)
        S.values[:] = rng.normal(size=S.values.shape)
        trig_s, trig_j = S.blocks["trig"], J.blocks["trig"]
        fields = trig_s.state_fields
        assert fields
        for f in fields:
            a = getattr(trig_s, f)
            setattr(trig_s, f, (rng.normal(size=a.shape) * 10).astype(a.dtype))
        first = getattr(trig_j, fields[0])
        setattr(trig_j, fields[0], np.zeros((4, *first.shape[1:]), dtype=first.dtype))  # 4 rows, not 8: numpy
        table = _RowTable(S, J, 8)
        assert table.slow and table.valid()
        idx = np.array([2, 0, 1, 1, 2, 0, 0, 2], dtype=np.int64)
        _library().sr_rows(8, idx.ctypes.data, *table.args, 0)
        table.take_slow(idx)
        assert np.array_equal(J.values, S.values[idx])
        for f in fields:
            assert np.array_equal(getattr(trig_j, f), getattr(trig_s, f)[idx])
        setattr(trig_j, fields[-1], getattr(trig_j, fields[-1]).copy())
        assert not table.valid()  # a new array: the table is made again before its next use
    finally:
        for m in range(ms.n):
            ms._terminate_member(m)
