"""Papers 001 and 002 and the generic linear/network/fault blocks: served by one member-axis
instance in the ensemble, every member equals its one-run simulation bitwise."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.master import Experiment, Master, simulate
from cosim.master.ensemble import EnsembleMaster
from cosim.system import FmuComponent, System

from .helpers import block

ROOT = Path(__file__).resolve().parents[2]


# trigger.beets' diagnostic outputs (lhs, rhs: quadratic forms) differ from the one-run path
# by an ulp on the bus (not a block of this change: its transmissions and every signal
# downstream are bitwise equal); compared to 1e-12 relative
_NEAR = ("trig.lhs", "trig.rhs")


def _same_as_one_run(runs, got) -> int:
    """Compare every member with its one-run simulation; return how many were compared.

    A run that a block ends early (``end_run``: paper 001's constraint check) ends in the
    ensemble too, at the same grid point, with the same reason and the same rows.
    """
    from cosim.pipeline.ensemble import _build

    compared = 0
    for run, member in zip(runs, got):
        ref = Master(_build(run), run.experiment).run()
        compared += 1
        assert member.error == ""
        assert (member.result.end_time, member.result.end_reason) == (ref.end_time, ref.end_reason)
        assert member.result.names == ref.names
        np.testing.assert_array_equal(member.result.time, ref.time)
        near = np.array([n.startswith(_NEAR) for n in ref.names], dtype=bool)
        np.testing.assert_array_equal(member.result.values[:, ~near], ref.values[:, ~near])
        np.testing.assert_allclose(member.result.values[:, near], ref.values[:, near], rtol=1e-12, atol=0)
        assert [(e.time, e.component, e.kind, e.value) for e in member.result.events] == \
            [(e.time, e.component, e.kind, e.value) for e in ref.events]
    return compared


@pytest.mark.parametrize("pipeline,variants,sets,vectorised", [
    ("adp-fttc-example1", ["beets", "beets_no_compensation"], [], {"ctrl", "obs", "comp", "trig", "fault"}),
    ("adp-fttc-example2", ["beets", "hold_mu"], [], {"ctrl", "obs", "trig"}),
    ("adp-fttc-options", ["defaults", "amb4_sign_minus", "amb4_no_mu_term", "amb5_hold_mu"], [],
     {"ctrl", "obs", "comp", "trig"}),
    ("pt-nn-cart-pendulum", ["pt_nn", "pt_nn_tanh", "pt_nn_wide", "pt_nn_literal", "pt_nn_on_reference"],
     ["experiment.stop=0.25"], {"ctrl"}),
    ("pt-nn-cart-pendulum-ic-sweep", ["pt_nn"], ["experiment.stop=0.2", "sweep.random.samples=6"], {"ctrl"}),
    ("pt-nn-cart-pendulum-ic-sweep", ["ct_pd"], ["sweep.random.samples=4"], {"ctrl"}),
])
def test_study_blocks_served_by_one_instance_equal_one_run_bitwise(pipeline, variants, sets, vectorised):
    from cosim.pipeline.engine import prepare
    from cosim.pipeline.ensemble import _build

    _, runs = prepare(ROOT / "pipelines" / f"{pipeline}.yaml", ["experiment.stop=0.6", *sets], variants=variants)
    runs = [r for r in runs if r.experiment == runs[0].experiment]  # a batch shares its experiment
    assert len(runs) >= 2
    master = EnsembleMaster([_build(r) for r in runs], runs[0].experiment)
    assert vectorised <= set(master.vectorised)
    got = master.run()
    assert _same_as_one_run(runs, got) >= 2
    assert not np.array_equal(got[0].result.values, got[-1].result.values)  # the members differ


def _generic_loop(fmu, seed: int, x0: float) -> System:
    """MassSpringDamper behind a lossy, delayed sensor channel, held, a continuous
    state-space controller, a discrete transfer-function filter and an additive fault."""
    comps = {
        "plant": FmuComponent("plant", fmu, {"m": 1.0, "c": 0.5, "k": 2.0, "x0": x0, "v0": 0.0}),
        "sensor": block("network.channel", "sensor", period=0.02, delay=1, loss=0.3, seed=seed,
                        quantization=1e-3, size=2),
        "hold": block("sample_hold", "hold", period=0.04, size=2),
        "ctrl": block("state_space", "ctrl", A=[[-5.0]], B=[[1.0, 0.0]], C=[[-2.0]], D=[[-1.0, -0.7]]),
        "filt": block("transfer_function", "filt", num=[0.5, 0.5], den=[1.0, -0.2], dt=0.02),
        "fault": block("fault.inject", "fault", shape="sine", amplitude=0.5, omega=7.0, t_on=0.3, t_off=0.8),
        "integ": block("integrator", "integ", x0=[0.1]),
    }
    return System(comps, ["plant.x -> sensor.u[0]", "plant.v -> sensor.u[1]", "sensor.y -> hold.u",
                          "hold.y -> ctrl.u", "ctrl.y -> filt.u", "filt.y -> fault.u", "fault.y -> plant.F",
                          "plant.x -> integ.u"])


def test_generic_blocks_served_by_one_instance_equal_one_run_bitwise(msd_fmu):
    exp = Experiment(0.0, 1.2, 1e-2, ())
    cases = [(3, 1.0), (4, 0.8), (5, 1.2), (17, 1.0)]  # each member its own loss seed
    master = EnsembleMaster([_generic_loop(msd_fmu, *c) for c in cases], exp)
    assert set(master.vectorised) == {"sensor", "hold", "ctrl", "filt", "fault", "integ"}
    got = master.run()
    lost = []
    for c, member in zip(cases, got):
        ref = simulate(_generic_loop(msd_fmu, *c), exp)
        assert member.error == ""
        np.testing.assert_array_equal(member.result.values, ref.values)
        assert [(e.time, e.component, e.kind, e.value) for e in member.result.events] == \
            [(e.time, e.component, e.kind, e.value) for e in ref.events]
        lost.append([e.value for e in ref.events if e.kind == "packet_lost"])
    assert all(10 < len(v) < 40 for v in lost) and lost[0] != lost[3]  # seeds 3 and 17 differ
    assert [e.kind for e in got[0].result.events if e.component == "fault"] == ["fault_onset", "fault_clear"]


_CLOCK = {"started", "finished", "wall_time", "wall_s", "host", "pid", "worker"}


def test_ic_sweep_pipeline_ensemble_equals_no_ensemble_bitwise(tmp_path):
    """The 001 initial-condition sweep through the pipeline (batching automatic): runs,
    signals, events and metrics equal the --no-ensemble path bitwise."""
    from cosim.pipeline import run_pipeline
    from cosim.pipeline.ensemble import EnsembleOptions
    from cosim.pipeline.executors import SerialExecutor

    path = ROOT / "pipelines" / "pt-nn-cart-pendulum-ic-sweep.yaml"
    sets = ["experiment.stop=1.5", "sweep.random.samples=5"]  # metrics look at t >= 1.185 s
    out = {}
    for enabled in (False, True):
        folder = tmp_path / str(enabled)
        run_pipeline(path, folder, sets, executor=SerialExecutor(EnsembleOptions(enabled=enabled)))
        out[enabled] = folder / "pt-nn-cart-pendulum-ic-sweep"
    for name, keys in (("runs.parquet", ["run_id"]), ("signals", ["run_id", "time"]),
                       ("events.parquet", ["run_id", "time", "component", "kind"]),
                       ("metrics.parquet", ["run_id", "metric"])):
        a, b = (pd.read_parquet(out[e] / name) if (out[e] / name).exists() else None for e in (False, True))
        assert (a is None) == (b is None), name
        if a is None:
            continue
        keys = [k for k in keys if k in a.columns]
        a = a.sort_values(keys, kind="stable").reset_index(drop=True)
        b = b.sort_values(keys, kind="stable").reset_index(drop=True)
        pd.testing.assert_frame_equal(a.drop(columns=[c for c in a.columns if c in _CLOCK]),
                                      b.drop(columns=[c for c in b.columns if c in _CLOCK]),
                                      check_exact=True)
    runs = pd.read_parquet(out[True] / "runs.parquet")
    assert len(runs) == 10 and (runs.status == "ok").all()
    # pt_nn leaves the constraint set (ended by the block, simulated again alone), ct_pd does not
    assert set(runs.end_reason) == {"constraint_violated", "stop_time"}
