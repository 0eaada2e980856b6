"""Paper 000, Example 2: the late peak of |z1| falls as the PLACEHOLDER gain k1 grows, whatever the seed."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosim.master.algorithm import Master
from cosim.pipeline.build import build_experiment, build_system
from cosim.pipeline.engine import prepare
from cosim.pipeline.model import ExperimentSpec, SystemSpec

PIPELINE = Path(__file__).parents[3] / "pipelines" / "et-nussbaum-example2-k1-sweep.yaml"
T_FROM, STOP = 5.0, 8.0
K1 = (2.0, 8.0)


def test_late_peak_of_z1_falls_with_k1_and_hardly_depends_on_the_seed():
    _, runs = prepare(PIPELINE, ["seeds=2", f"experiment.stop={STOP}"])
    runs = [r for r in runs if r.point["ctrl.k.0"] in K1]
    assert len(runs) == 2 * len(K1)
    peak: dict[float, list[float]] = {k: [] for k in K1}
    rms: dict[float, list[float]] = {k: [] for k in K1}
    for run in runs:
        assert run.system["components"]["ctrl"]["parameters"]["k"][0] == run.point["ctrl.k.0"]
        system = build_system(SystemSpec.model_validate(run.system), Path(run.base_dir))
        res = Master(system, build_experiment(ExperimentSpec.model_validate(run.experiment))).run()
        frame = res.signals_frame(run.run_id)
        z1 = frame.loc[frame.time >= T_FROM, "ctrl.z[0]"].to_numpy()
        # z1 is the controller's own error; cross-check it against x1 - y_d
        x1_minus_yd = (frame["plant.x[0]"] - frame["ref.y[0]"]).to_numpy()
        assert np.max(np.abs(frame["ctrl.z[0]"].to_numpy() - x1_minus_yd)) < 1e-9
        peak[run.point["ctrl.k.0"]].append(float(np.max(np.abs(z1))))
        rms[run.point["ctrl.k.0"]].append(float(np.sqrt(np.mean(z1**2))))
    low, high = K1
    # a deterministic lag: the seeds agree to well under the gap between the gains
    for k in K1:
        assert abs(peak[k][0] - peak[k][1]) < 0.01, (k, peak[k])
    assert max(peak[high]) < 0.8 * min(peak[low])
    assert max(rms[high]) < 0.8 * min(rms[low])
    # with the 3 s window the small gain misses 0.1 and the large one meets it
    assert min(peak[low]) > 0.1 > max(peak[high])
