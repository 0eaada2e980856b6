"""Ensemble statistic of the shipped Example 1 pipeline: bounded second moment of z1 after settling."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosim.master.algorithm import Master
from cosim.pipeline.build import build_experiment, build_system
from cosim.pipeline.engine import prepare
from cosim.pipeline.model import ExperimentSpec, SystemSpec

PIPELINE = Path(__file__).parents[3] / "pipelines" / "et-nussbaum-example1.yaml"
SEEDS = 20
T_SETTLE, STOP = 5.0, 8.0


def test_second_moment_of_z1_after_settling_is_bounded():
    _, runs = prepare(PIPELINE, [f"seeds={SEEDS}", f"experiment.stop={STOP}"])
    runs = [r for r in runs if r.variant == "relative_csch"]
    assert len(runs) == SEEDS
    second, peaks, gaps = [], [], []
    for run in runs:
        system = build_system(SystemSpec.model_validate(run.system), Path(run.base_dir))
        res = Master(system, build_experiment(ExperimentSpec.model_validate(run.experiment))).run()
        frame = res.signals_frame(run.run_id)
        late = frame[frame.time >= T_SETTLE]
        z1 = late["ctrl.z[0]"].to_numpy()
        second.append(float(np.mean(z1**2)))
        peaks.append(float(np.max(np.abs(z1))))
        times = np.array([e.time for e in res.events if e.component == "trig"])
        gaps.append(float(np.min(np.diff(times))))
    second = np.array(second)
    # E[z1^2] after the transient: small in the mean and for every seed
    assert second.mean() < 0.005
    assert second.max() < 0.01
    assert max(peaks) < 0.2
    # the seeds really differ (the noise enters the loop)
    assert second.std() > 0.0
    # no two transmissions in one instant, in any seed
    assert min(gaps) > 1e-4
