"""``interface: model_exchange`` in a pipeline: runs, results against the Co-Simulation
build, configuration errors and solver failures through the real CLI."""

from __future__ import annotations

import json
import re
import zipfile

import numpy as np
import pandas as pd
import pytest

from cosim.fmi import build_fmu

from .helpers import cosim_cli, write_pipeline

LOOP = """
name: {name}
system:
  components:
    plant:
      fmu: {fmu}
      interface: {interface}
      tolerance: {tolerance}
      parameters: {{{params}}}
    ctrl: {{block: gain, parameters: {{K: [[-4.0, -1.5]]}}}}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> plant.F
experiment: {{start: 0.0, stop: 2.0, step: 0.01, record: [plant.x, plant.v]}}
sweep:
  grid: {{system.components.plant.parameters.k: [1.0, 2.0, 3.0]}}
"""


def _signals(out, name):
    runs = pd.read_parquet(out / name / "runs.parquet")
    sig = pd.read_parquet(out / name / "signals")
    k = {r.run_id: json.loads(r.params)["point"]["system.components.plant.parameters.k"] for r in runs.itertuples()}
    sig["k"] = sig["run_id"].map(k)
    return runs, sig.sort_values(["k", "time"]).reset_index(drop=True)


def test_model_exchange_pipeline_equals_cosimulation_pipeline(tmp_path):
    out = tmp_path / "out"
    for name, interface in (("cs", "co_simulation"), ("me", "model_exchange")):
        pipe = write_pipeline(tmp_path, name, LOOP.format(name=name, fmu="MassSpringDamper",
                                                          interface=interface, tolerance=1e-10, params="x0: 0.5"))
        cosim_cli("run", str(pipe), "--out", str(out), "--no-report", "--json", check_rc=0, timeout=240)
    cs_runs, cs = _signals(out, "cs")
    me_runs, me = _signals(out, "me")
    assert set(me_runs["status"]) == {"ok"} and len(me_runs) == 3
    assert len(me) == len(cs) == 3 * 201
    np.testing.assert_array_equal(me["time"], cs["time"])
    # CVode at rtol 1e-10 restarted at each of 200 steps (the input changes): measured 4e-8
    np.testing.assert_allclose(me[["plant.x[0]", "plant.v[0]"]], cs[["plant.x[0]", "plant.v[0]"]],
                               rtol=0, atol=5e-7)
    # the three stiffnesses give three different trajectories
    assert me.groupby("k")["plant.x[0]"].last().round(3).nunique() == 3


def test_model_exchange_on_a_cosimulation_only_fmu_is_a_config_error(tmp_path):
    pipe = write_pipeline(tmp_path, "bad", LOOP.format(name="bad", fmu="StochasticMassSpringDamper",
                                                       interface="model_exchange", tolerance=1e-6, params="k: 2.0"))
    proc = cosim_cli("check", str(pipe), check_rc=2)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"error: {pipe}:7:"), lines[0]  # the line of `interface:`
    assert lines[0].endswith("system.components.plant.interface: interface: model_exchange, but FMU 'plant' "
                             f"({lines[0].split('(')[1].split(')')[0]}) offers FMI 2.0 Co-Simulation")
    assert "StochasticMassSpringDamper" in lines[0]


def test_model_exchange_solver_failure_fails_the_run_with_one_line(tmp_path):
    pipe = write_pipeline(tmp_path, "fails", LOOP.format(name="fails", fmu="MassSpringDamper",
                                                         interface="model_exchange", tolerance=1e-300, params="x0: 0.5"))
    out = tmp_path / "out"
    proc = cosim_cli("run", str(pipe), "--out", str(out), "--no-report", "--json", check_rc=3, timeout=240)
    info = json.loads(proc.stdout)
    assert (info["runs"], info["failed"]) == (3, 3)
    runs = pd.read_parquet(out / "fails" / "runs.parquet")
    assert set(runs["status"]) == {"failed"}
    for err in runs["error"]:
        assert "\n" not in err
        assert err.startswith("FMU 'plant': CVode failed at t=0 s in the step from t=0 s: CV_"), err


def _rewrite(src, dst, edit):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
    return dst


_NO_CS = (lambda x: re.sub(r"<CoSimulation.*?/>", "", x, flags=re.S))
_SE_ONLY = (lambda x: _NO_CS(re.sub(r"<ModelExchange(.*?)/>", r"<ScheduledExecution\1/>", x, flags=re.S)))
_FMI1 = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="1.0" modelName="Lag1" modelIdentifier="Lag1"
  guid="{00000000-0000-0000-0000-000000000001}" numberOfContinuousStates="1" numberOfEventIndicators="0">
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="output"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="F" valueReference="2" causality="input"><Real start="0"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>
"""


def test_model_exchange_only_fmu_runs_in_a_pipeline_and_equals_the_cs_build(tmp_path):
    _rewrite(build_fmu("MassSpringDamper"), tmp_path / "MsdME.fmu", _NO_CS)
    out = tmp_path / "out"
    for name, fmu in (("cs", "MassSpringDamper"), ("me", "MsdME.fmu")):
        text = LOOP.format(name=name, fmu=fmu, interface="null", tolerance=1e-10, params="x0: 0.5")
        cosim_cli("run", str(write_pipeline(tmp_path, name, text)), "--out", str(out), "--no-report",
                  check_rc=0, timeout=240)
    _, cs = _signals(out, "cs")
    _, me = _signals(out, "me")
    np.testing.assert_allclose(me[["plant.x[0]", "plant.v[0]"]], cs[["plant.x[0]", "plant.v[0]"]],
                               rtol=0, atol=5e-7)


@pytest.mark.parametrize("kind, offers", [("se", "FMI 3.0 Scheduled Execution"), ("fmi1", "FMI 1.0 Model Exchange")])
def test_interfaces_cosim_does_not_run_are_refused_in_one_line(tmp_path, kind, offers):
    fmu = tmp_path / f"{kind}.fmu"
    if kind == "se":
        _rewrite(build_fmu("MassSpringDamper3"), fmu, _SE_ONLY)
    else:
        with zipfile.ZipFile(fmu, "w") as z:
            z.writestr("modelDescription.xml", _FMI1)
    text = LOOP.format(name=kind, fmu=fmu.name, interface="null", tolerance=1e-6, params="x0: 0.5")
    proc = cosim_cli("check", str(write_pipeline(tmp_path, kind, text)), check_rc=2)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert re.search(rf"{kind}\.yaml:\d+:\d+: system\.components\.plant(\.fmu)?: .*offers {offers}; "
                     r"cosim runs FMI 2\.0 and 3\.0 Co-Simulation and Model Exchange$", lines[0]), lines[0]
