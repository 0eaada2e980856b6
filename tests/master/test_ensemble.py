"""The ensemble master: members equal single runs, events and failures per member."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from cosim.blocks.base import Block, Param, Port
from cosim.master import Experiment, simulate
from cosim.master.ensemble import EnsembleMaster
from cosim.system import FmuComponent, System

from .helpers import block, msd_state_feedback

M, C, K = 1.0, 0.5, 2.0


def test_members_with_different_parameters_equal_single_runs_bitwise(msd_fmu):
    exp = Experiment(0.0, 2.0, 1e-2, ())
    cases = [({"m": 1.0 + 0.1 * i, "x0": 1.0 - 0.05 * i}, (1.0, 0.7 + 0.1 * i)) for i in range(5)]
    master = EnsembleMaster([msd_state_feedback(msd_fmu, k, p) for p, k in cases], exp)
    assert master.vectorised == {}  # the gains differ: one instance per member
    got = master.run()
    for (p, k), member in zip(cases, got):
        ref = simulate(msd_state_feedback(msd_fmu, k, p), exp)
        assert member.error == ""
        assert member.result.names == ref.names
        np.testing.assert_array_equal(member.result.time, ref.time)
        np.testing.assert_array_equal(member.result.values, ref.values)
    # the members really differ
    assert not np.array_equal(got[0].result.values, got[4].result.values)


def test_vectorised_gain_serves_all_members_to_1e_12(msd_fmu):
    exp = Experiment(0.0, 2.0, 1e-2, ())
    plants = [{"m": 1.0 + 0.1 * i, "x0": 1.0 - 0.05 * i} for i in range(4)]
    master = EnsembleMaster([msd_state_feedback(msd_fmu, (1.0, 0.7), p) for p in plants], exp)
    assert list(master.vectorised) == ["ctrl"]
    for p, member in zip(plants, master.run()):
        ref = simulate(msd_state_feedback(msd_fmu, (1.0, 0.7), p), exp)
        np.testing.assert_allclose(member.result.values, ref.values, rtol=1e-12, atol=1e-15)


def _free_response(t, x0, m=M, c=C, k=K):
    zeta_w = c / (2 * m)
    wd = np.sqrt(k / m - zeta_w**2)
    return x0 * np.exp(-zeta_w * t) * (np.cos(wd * t) + zeta_w / wd * np.sin(wd * t))


def _trigger_system(fmu, x0, delta, k=K):
    comps = {
        "plant": FmuComponent("plant", fmu, {"m": M, "c": C, "k": k, "x0": x0, "v0": 0.0}),
        "zero": block("constant", "zero", value=[0.0]),
        "trig": block("trigger.send_on_delta", "trig", delta=delta),
    }
    return System(comps, ["zero.y -> plant.F", "plant.x -> trig.u"])


def test_events_located_per_member_at_closed_form_crossings(msd_fmu):
    exp = Experiment(0.0, 1.5, 0.1, ("plant.x", "trig.y"))
    cases = [(1.0, 0.3, 2.0), (0.8, 0.2, 3.0), (1.2, 0.5, 2.0), (1.0, 0.3, 2.0)]
    got = EnsembleMaster([_trigger_system(msd_fmu, *c) for c in cases], exp).run()
    firsts = []
    for (x0, delta, k), member in zip(cases, got):
        times = member.result.event_times("trig", "transmit")
        t1 = brentq(lambda t: _free_response(t, x0, k=k) - (x0 - delta), 1e-6, 1.5, xtol=1e-15)
        assert times[0] == 0.0
        assert abs(times[1] - t1) < 1e-8, (times[1], t1)
        ref = simulate(_trigger_system(msd_fmu, x0, delta, k), exp)
        np.testing.assert_allclose(times, ref.event_times("trig", "transmit"), rtol=0, atol=1e-12)
        np.testing.assert_array_equal(member.result.values, ref.values)
        firsts.append(times[1])
    assert len(set(firsts[:3])) == 3  # different parameters, different instants


class _FailsAt(Block):
    """y = u until t_fail, then raises (t_fail < 0: never)."""

    kind = "test.fails_at"
    params = (Param("t_fail", "float", -1.0), Param("nan", "bool", False))

    def setup(self) -> None:
        self.inputs = (Port("u", 1),)
        self.outputs = (Port("y", 1),)

    def output(self, t: float) -> None:
        if 0 <= self.p["t_fail"] <= t:
            if self.p["nan"]:
                self.y.y[0] = float("nan")
                return
            raise RuntimeError("boom")
        self.y.y[0] = self.u.u[0]


def _failing_system(fmu, t_fail, nan=False):
    comps = {
        "plant": FmuComponent("plant", fmu, {"m": M, "c": C, "k": K, "x0": 1.0, "v0": 0.0}),
        "pass": _FailsAt("pass", t_fail=t_fail, nan=nan),
        "ctrl": block("gain", "ctrl", K=[[-1.0]]),
    }
    return System(comps, ["plant.x -> pass.u", "pass.y -> ctrl.u", "ctrl.y -> plant.F"])


@pytest.mark.parametrize("nan", [False, True], ids=["raises", "non-finite"])
def test_a_failing_member_fails_alone(msd_fmu, nan):
    exp = Experiment(0.0, 1.0, 1e-2, ())
    t_fail = [-1.0, 0.5, -1.0, -1.0]
    got = EnsembleMaster([_failing_system(msd_fmu, tf, nan) for tf in t_fail], exp).run()
    for tf, member in zip(t_fail, got):
        try:
            ref = simulate(_failing_system(msd_fmu, tf, nan), exp)
            err = ""
        except Exception as exc:
            ref, err = None, str(exc)
        if nan and err:
            # the ensemble locates a non-finite value less precisely than the one-run path
            # (which finds the first bad recorded row); the pipeline simulates such a member
            # again on the one-run path, so its stored error is the reference's
            assert member.error.startswith("non-finite value in") and "pass.y[0]" in member.error
        else:
            assert member.error == err
        if ref is None:
            assert member.result is None and ("0.5" in err or "1" in err)
        else:
            np.testing.assert_array_equal(member.result.values, ref.values)
    assert got[1].error and all(not m.error for i, m in enumerate(got) if i != 1)


@pytest.mark.parametrize("pipeline,variant", [("et-nussbaum-example1", "relative_csch"),
                                              ("et-nussbaum-example1", "periodic"),
                                              ("et-nussbaum-example1", "fixed_threshold"),
                                              ("et-nussbaum-example1-k1-sweep", None)])
def test_study_blocks_vectorised_with_located_events_equal_one_run_bitwise(pipeline, variant):
    """Paper 000: controller (continuous states, per-member gains in the k1 sweep) and trigger
    (located events) are served by one member-axis instance; every member's signals and
    event times equal the one-run path's."""
    from pathlib import Path

    from cosim.master import Master
    from cosim.pipeline.engine import prepare
    from cosim.pipeline.ensemble import _build

    root = Path(__file__).resolve().parents[2]
    seeds = "seeds=4" if variant else "seeds=1"
    _, runs = prepare(root / "pipelines" / f"{pipeline}.yaml", [seeds, "experiment.stop=0.4"],
                      variants=[variant] if variant else None)
    exp = runs[0].experiment
    master = EnsembleMaster([_build(r) for r in runs], exp)
    assert {"ref", "ctrl", "trig"} <= set(master.vectorised)
    assert master.locate == (variant != "periodic")
    assert len(runs) == 4
    got = master.run()
    n_events = []
    for run, member in zip(runs, got):
        ref = Master(_build(run), exp).run()
        assert member.error == ""
        np.testing.assert_array_equal(member.result.values, ref.values)
        assert [(e.time, e.component, e.kind, e.value) for e in member.result.events] == \
            [(e.time, e.component, e.kind, e.value) for e in ref.events]
        n_events.append(len(ref.events))
    assert min(n_events) > 1  # transmissions happened (located inside steps for the threshold rules)
    assert not np.array_equal(got[0].result.values, got[1].result.values)  # the seeds differ


def test_ensemble_batches_are_not_capped_at_the_one_run_batch_size():
    from cosim.pipeline.ensemble import EnsembleOptions
    from cosim.pipeline.executors.batching import batch_size

    # 400 runs on 2 workers: about 2 batches per worker with ensembles, 100 runs each
    # (4 per worker and at most 25 without)
    on, off, ten = EnsembleOptions(), EnsembleOptions(enabled=False), EnsembleOptions(size=10)
    assert batch_size(400, 2, max_batch=on.batch_cap(), per_worker=on.batches_per_worker()) == 100
    assert batch_size(400, 2, max_batch=off.batch_cap(), per_worker=off.batches_per_worker()) == 25
    assert batch_size(400, 2, max_batch=ten.batch_cap(), per_worker=ten.batches_per_worker()) == 10


def test_batches_end_at_every_change_of_variant():
    from cosim.pipeline.executors.batching import batches
    from cosim.pipeline.runs import RunSpec

    def run(variant: str, seed: int) -> RunSpec:
        return RunSpec(run_id=f"{variant}{seed}", pipeline="p", variant=variant, point={}, seed=seed,
                       system={}, experiment=None, base_dir=".")  # type: ignore[arg-type]

    runs = [run("a", s) for s in range(5)] + [run("b", s) for s in range(3)] + [run("a", 9)]
    got = [[r.run_id for r in b] for b in batches(runs, 2)]
    assert got == [["a0", "a1"], ["a2", "a3"], ["a4"], ["b0", "b1"], ["b2"], ["a9"]]
    assert sum(len(b) for b in batches(runs, 100)) == len(runs) and len(batches(runs, 100)) == 3
