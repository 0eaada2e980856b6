"""An FMU that declares canBeInstantiatedOnlyOncePerProcess is never instantiated twice in a process.

The FMU is a copy of our MassSpringDamper whose modelDescription.xml declares the flag (an
XML comment makes each copy's hash, hence its extraction folder and loaded library, its own).
"""

from __future__ import annotations

import logging
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.errors import FmuError
from cosim.fmi import FmuSlave, build_fmu
from cosim.pipeline import run_pipeline
from cosim.pipeline.ensemble import EnsembleOptions
from cosim.pipeline.executors import SerialExecutor


def once_only_copy(src: Path, dest: Path, tag: str) -> Path:
    """``src`` with ``canBeInstantiatedOnlyOncePerProcess="true"`` on its CoSimulation element."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode("utf-8")
                assert "<CoSimulation" in text and "canBeInstantiatedOnlyOncePerProcess" not in text
                text = text.replace("<CoSimulation", '<CoSimulation canBeInstantiatedOnlyOncePerProcess="true"', 1)
                data = (text.rstrip() + f"\n<!-- {tag} -->\n").encode("utf-8")
            zout.writestr(item, data)
    return dest


def test_second_instance_in_one_process_is_refused(tmp_path):
    fmu = once_only_copy(build_fmu("MassSpringDamper"), tmp_path / "Once.fmu", "slave-test")
    first, second = FmuSlave(fmu, "a", {"x0": 1.0}), FmuSlave(fmu, "b", {"x0": 1.0})
    assert first.once_per_process and not first.instantiated_in_process
    y1, y2 = np.zeros(2), np.zeros(2)
    first.bind(np.zeros(1), y1)
    second.bind(np.zeros(1), y2)
    first.setup(0.0)
    assert second.instantiated_in_process  # the library is shared: the other slave sees it
    with pytest.raises(FmuError, match=r"^FMU 'b' \(MassSpringDamper\) declares "
                                       r"canBeInstantiatedOnlyOncePerProcess and was already instantiated"):
        second.setup(0.0)
    first.do_step(0.0, 1e-3)  # the first instance is untouched
    assert y1[0] != 1.0 and np.isfinite(y1).all()
    first.terminate()
    second.terminate()
    # a plain copy of the same binary takes any number of instances
    with FmuSlave(build_fmu("MassSpringDamper"), "c") as c, FmuSlave(build_fmu("MassSpringDamper"), "d") as d:
        for s in (c, d):
            s.bind(np.zeros(1), np.zeros(2))
            s.setup(0.0)
        assert not c.once_per_process


_PIPELINE = """
name: once
system:
  components:
    plant: {{fmu: "{fmu}", parameters: {{x0: 1.0}}}}
    ctrl: {{block: gain, parameters: {{K: [[-4.0, -1.5]]}}}}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> plant.F
experiment: {{start: 0.0, stop: 0.2, step: 1e-3, record: [plant.x, plant.v]}}
sweep:
  grid: {{system.components.plant.parameters.x0: [0.5, 1.0, 1.5]}}
"""


def _signals(path: Path, fmu: Path, out: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    path.write_text(_PIPELINE.format(fmu=fmu))
    run_pipeline(path, out, [], executor=SerialExecutor(EnsembleOptions(enabled=True)))
    runs = pd.read_parquet(out / "once" / "runs.parquet")
    signals = pd.read_parquet(out / "once" / "signals")
    return runs, signals.sort_values(["time"], kind="stable").sort_values(["run_id"], kind="stable")


def test_once_only_runs_each_get_a_process_and_equal_the_batched_runs(tmp_path, caplog):
    once = once_only_copy(build_fmu("MassSpringDamper"), tmp_path / "Once.fmu", "pipeline-test")
    with caplog.at_level(logging.INFO, logger="cosim.pipeline.ensemble"):
        runs, got = _signals(tmp_path / "once.yaml", once, tmp_path / "a")
    said = [r.getMessage() for r in caplog.records if "canBeInstantiatedOnlyOncePerProcess" in r.getMessage()]
    assert len(said) == 1 and "each runs alone in a process of its own" in said[0]
    # three runs in one serial process: only one could have instantiated the FMU here
    assert list(runs.status) == ["ok"] * 3, list(runs.error)
    # the same pipeline on the plain FMU runs as one batch: the same numbers, bitwise
    _, ref = _signals(tmp_path / "plain.yaml", build_fmu("MassSpringDamper"), tmp_path / "b")
    assert len(got) == len(ref) == 3 * 201
    for column in ("time", "plant.x[0]", "plant.v[0]"):
        np.testing.assert_array_equal(np.sort(got[column].to_numpy()), np.sort(ref[column].to_numpy()))
    for x0 in (0.5, 1.0, 1.5):  # each run starts where its sweep point says
        assert (got[got.time == 0.0]["plant.x[0]"] == x0).sum() == 1
