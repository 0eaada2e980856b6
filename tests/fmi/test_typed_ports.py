"""Integer, Boolean and Enumeration variables as ports, recording any variable, and
inputs left at their declared start, through whole pipelines on ModeCounter.

The reference is the same FMU driven by direct FMI calls through FMPy (``FMU2Slave``)
with the same inputs at the same communication points."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from click.testing import CliRunner
from fmpy.fmi2 import FMU2Slave

from cosim.cli.main import main
from cosim.errors import FmuError
from cosim.fmi import FmuSlave, build_fmu, extract_fmu
from cosim.fmi.callbacks import fmi2_callbacks
from cosim.fmi.model_exchange import ModelExchangeSlave
from cosim.pipeline import run_pipeline
from cosim.pipeline.ensemble import EnsembleOptions
from cosim.pipeline.executors import SerialExecutor

H, STOP = 0.01, 2.0
# enable (Boolean input) off for t >= 1.2 s; offset (Integer input) 0 -> 2.5 at t = 0.5 s,
# which rounds half to even to 2
PIPELINE = """\
name: typed
system:
  components:
    plant:
      fmu: ModeCounter
      parameters: {increment: INC}
    en:
      block: step
      parameters: {initial: 1.0, final: 0.0, time: 1.2}
    off:
      block: step
      parameters: {initial: 0.0, final: 2.5, time: 0.5}
    g:
      block: gain
      parameters: {K: [[2.0]]}
  connections:
    - en.y -> plant.enable
    - off.y -> plant.offset
    - plant.count -> g.u
experiment:
  stop: 2.0
  step: 0.01
  record: [plant.level, plant.count, plant.total, plant.odd, g.y, plant.der(level), plant.mode]
"""


def _reference(increment: int) -> dict[str, np.ndarray]:
    """The same run by direct FMI calls: inputs of the blocks at t_k, then doStep(t_k, H)."""
    unzip = extract_fmu(build_fmu("ModeCounter"))
    from fmpy import read_model_description

    md = read_model_description(str(unzip / "modelDescription.xml"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzip), modelIdentifier="ModeCounter", instanceName="ref")
    callbacks = fmi2_callbacks("ref")
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0, stopTime=STOP)
    fmu.setInteger([vr["increment"]], [increment])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    n = round(STOP / H)
    rows: dict[str, list] = {k: [] for k in ("level", "count", "total", "odd", "der", "mode")}

    def read() -> None:
        level, der = fmu.getReal([vr["level"], vr["der(level)"]])
        count, total, mode = fmu.getInteger([vr["count"], vr["total"], vr["mode"]])
        rows["level"].append(level)
        rows["der"].append(der)
        rows["count"].append(count)
        rows["total"].append(total)
        rows["mode"].append(mode)
        rows["odd"].append(bool(fmu.getBoolean([vr["odd"]])[0]))

    for k in range(n + 1):
        t = k * H
        fmu.setBoolean([vr["enable"]], [t < 1.2])
        fmu.setInteger([vr["offset"]], [2 if t >= 0.5 else 0])
        read()  # total depends directly on offset: read after the inputs of t_k are set
        if k < n:
            fmu.doStep(t, H)
    fmu.terminate()
    fmu.freeInstance()
    return {k: np.array(v) for k, v in rows.items()}


def _write(tmp_path: Path, text: str, name: str = "p.yaml") -> Path:
    f = tmp_path / name
    f.write_text(textwrap.dedent(text))
    return f


def _signals(folder: Path) -> pd.DataFrame:
    return pd.read_parquet(folder / "signals").sort_values(["run_id", "time"], kind="stable").reset_index(drop=True)


def test_typed_outputs_recorded_with_their_type_and_equal_to_direct_fmi_calls(tmp_path):
    f = _write(tmp_path, PIPELINE.replace("INC", "1"))
    run_pipeline(f, tmp_path / "out", executor=SerialExecutor(EnsembleOptions(enabled=False)))
    folder = tmp_path / "out" / "typed"
    runs = pd.read_parquet(folder / "runs.parquet")
    assert list(runs.status) == ["ok"], runs.error.tolist()
    schema = pq.read_schema(next((folder / "signals").rglob("*.parquet")))
    types = {n: str(schema.field(n).type) for n in schema.names}
    assert types["plant.count[0]"] == types["plant.total[0]"] == types["plant.mode[0]"] == "int64"
    assert types["plant.odd[0]"] == "bool"
    # Real variables and Python block outputs stay float64
    assert types["plant.level[0]"] == types["g.y[0]"] == types["plant.der(level)[0]"] == "double"
    sig = _signals(folder)
    ref = _reference(1)
    assert len(sig) == len(ref["count"]) == 201
    np.testing.assert_array_equal(sig["plant.count[0]"].to_numpy(), ref["count"])
    np.testing.assert_array_equal(sig["plant.total[0]"].to_numpy(), ref["total"])
    np.testing.assert_array_equal(sig["plant.odd[0]"].to_numpy(), ref["odd"])
    np.testing.assert_array_equal(sig["plant.level[0]"].to_numpy(), ref["level"])
    # a local variable (the derivative), read after every step like an output
    np.testing.assert_array_equal(sig["plant.der(level)[0]"].to_numpy(), ref["der"])
    assert set(sig["plant.mode[0]"]) == {1}  # an Enumeration parameter, recorded as int64
    # the Python block saw the Integer output as a float64 on the bus
    np.testing.assert_array_equal(sig["g.y[0]"].to_numpy(), 2.0 * ref["count"])
    # the inputs took effect: counting stops at 1.2 s, offset 2.5 rounds (half to even) to 2
    assert ref["count"][-1] == ref["count"][121] > 0 and sig["plant.total[0]"].iloc[-1] == ref["count"][-1] + 2
    assert sig["plant.der(level)[0]"].iloc[-1] == 0.0 and sig["plant.der(level)[0]"].iloc[10] == pytest.approx(0.7)


def test_ensemble_and_no_ensemble_agree_bitwise_for_a_typed_fmu(tmp_path):
    text = PIPELINE.replace("INC", "1") + "sweep:\n  grid: {plant.increment: [1, 2, 3]}\n"
    f = _write(tmp_path, text)
    frames = []
    for enabled in (False, True):
        out = tmp_path / ("ens" if enabled else "one")
        run_pipeline(f, out, executor=SerialExecutor(EnsembleOptions(enabled=enabled)))
        runs = pd.read_parquet(out / "typed" / "runs.parquet")
        assert list(runs.status) == ["ok"] * 3, runs.error.tolist()
        frames.append(_signals(out / "typed"))
    one, ens = frames
    assert list(one.columns) == list(ens.columns)
    assert dict(one.dtypes) == dict(ens.dtypes) and str(ens.dtypes["plant.odd[0]"]) == "bool"
    pd.testing.assert_frame_equal(one, ens, check_exact=True)
    # the three increments give three different counts
    finals = one.groupby("run_id")["plant.count[0]"].last()
    assert sorted(finals) == sorted(_reference(i)["count"][-1] for i in (1, 2, 3))


@pytest.mark.parametrize("slave_class", [FmuSlave, ModelExchangeSlave])  # the same conversion in C
def test_out_of_range_input_fails_the_run_naming_fmu_variable_and_time(slave_class):
    with slave_class(build_fmu("ModeCounter"), "mc") as s:
        u = np.array([0.0, 1.0])
        s.bind(u, np.zeros(len(s.output_names)))
        s.setup(0.0, 1.0)
        s.do_step(0.0, H)
        u[0] = 3.0e9  # Integer is 32 bits
        with pytest.raises(FmuError, match=r"FMU 'mc': input 'offset' \(Integer\) cannot take 3000000000.0 at "
                                           r"t=0.01 s: not finite or outside the range of Integer"):
            s.do_step(H, H)
        u[0], u[1] = 0.0, float("nan")
        with pytest.raises(FmuError, match=r"input 'enable' \(Boolean\) cannot take nan"):
            s.do_step(H, H)
        u[1] = 0.0
        s.do_step(H, H)  # the refused values never reached the FMU: it goes on


def test_integer_and_boolean_inputs_round_half_to_even():
    def total(offset: float) -> float:
        with FmuSlave(build_fmu("ModeCounter"), "mc") as s:
            out = np.zeros(len(s.output_names))
            s.bind(np.array([offset, 0.4]), out)  # enable 0.4 rounds to 0: false
            s.setup(0.0, 1.0)
            s.do_step(0.0, H)
            assert out[s.output_names.index("level")] == 0.0  # disabled: no fill
            return float(out[s.output_names.index("total")])
    assert [total(x) for x in (2.5, 3.5, -2.5, 2.4999, 7.0)] == [2.0, 4.0, -2.0, 2.0, 7.0]


def _check(tmp_path: Path, text: str) -> tuple[int, str]:
    res = CliRunner().invoke(main, ["check", str(_write(tmp_path, text))])
    return res.exit_code, res.output


def test_unconnected_inputs_with_start_are_listed_by_check(tmp_path):
    text = PIPELINE.replace("INC", "1").replace("    - en.y -> plant.enable\n", "")
    code, out = _check(tmp_path, text)
    assert code == 0, out
    lines = out.splitlines()
    assert lines[0] == "plant.enable: unconnected, keeps start 1.0" and "ok" in lines[-1]
    text = text.replace("{increment: 1}", "{increment: 1, enable: false}")
    code, out = _check(tmp_path, text)
    assert code == 0 and out.splitlines()[0] == "plant.enable: unconnected, keeps value 0.0", out


def test_unconnected_input_without_start_stays_an_error(tmp_path):
    import zipfile

    from cosim.errors import SystemDefinitionError
    from cosim.system import FmuComponent, System

    src, dst = build_fmu("ModeCounter"), tmp_path / "NoStart.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'<Boolean start="true"/>', b"<Boolean/>")
            zout.writestr(item, data)
    # FMI 2.0 requires a start on every input: such an FMU runs only with validate: false
    comp = FmuComponent("plant", dst, validate=False)
    assert comp.unconnected_needs("enable") == ["enable"] and not comp.may_leave_unconnected("enable")
    assert comp.may_leave_unconnected("offset")  # declares start="0"
    with pytest.raises(SystemDefinitionError, match=r"input plant\.enable is not connected") as info:
        System({"plant": comp}, [])
    assert [p.message for p in info.value.problems] == ["input plant.enable is not connected"]
    comp.slave.terminate()


@pytest.mark.parametrize("edit, message", [
    # label is a String parameter: no port
    (lambda s: s.replace("plant.count -> g.u", "plant.label -> g.u"), r":\d+:7: system\.connections\[2\] "
     r"'plant\.label -> g\.u': 'plant' has no output 'label'"),
    (lambda s: s.replace("plant.mode]", "plant.nope]"), r":\d+:\d+: experiment\.record\[6\]: cannot record "
     r"'plant\.nope': 'plant' has no port 'nope'"),
    (lambda s: s.replace("plant.mode]", "plant.label]"), r":\d+:3: experiment\.record: cannot record "
     r"'plant\.label': FMU 'plant': variable 'label' is a String variable; only numeric and Boolean"),
])
def test_bad_typed_input_is_one_line_with_file_and_line(tmp_path, edit, message):
    code, out = _check(tmp_path, edit(PIPELINE.replace("INC", "1")))
    assert code == 2, out
    lines = [ln for ln in out.strip().splitlines() if ln]
    assert len(lines) == 1 and re.search(message, lines[0]) and "p.yaml" in lines[0], out


def _reference3(offsets: list[int], enables: list[bool]) -> dict[str, np.ndarray]:
    """ModeCounter3 (FMI 3.0) by direct FMPy calls: inputs of step k, then doStep."""
    from fmpy import read_model_description
    from fmpy.fmi3 import FMU3Slave

    unzip = extract_fmu(build_fmu("ModeCounter3"))
    md = read_model_description(str(unzip / "modelDescription.xml"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=str(unzip), modelIdentifier="ModeCounter3",
                    instanceName="ref3")
    fmu.instantiate()
    fmu.enterInitializationMode(startTime=0.0, stopTime=STOP)
    fmu.exitInitializationMode()
    rows: dict[str, list] = {"count": [], "total": [], "odd": [], "der": []}
    for k, (off, en) in enumerate(zip(offsets, enables)):
        fmu.setInt32([vr["offset"]], [off])
        fmu.setBoolean([vr["enable"]], [en])
        count, total = fmu.getInt32([vr["count"], vr["total"]])
        rows["count"].append(count)
        rows["total"].append(total)
        rows["odd"].append(bool(fmu.getBoolean([vr["odd"]])[0]))
        rows["der"].append(fmu.getFloat64([vr["der(level)"]])[0])
        fmu.doStep(k * H, H)
    fmu.terminate()
    fmu.freeInstance()
    return {k: np.array(v) for k, v in rows.items()}


def test_fmi3_int32_and_boolean_ports_equal_direct_fmi3_calls():
    n = 150
    offsets = [(k // 10) % 4 - 1 for k in range(n)]  # -1, 0, 1, 2, ...
    enables = [(k // 50) % 3 != 1 for k in range(n)]  # off for 0.5 s in the middle
    ref = _reference3(offsets, enables)
    with FmuSlave(build_fmu("ModeCounter3"), "mc3") as s:
        assert s.fmi_version == "3.0" and s.input_types == ["Int32", "Boolean"]
        assert s.output_types == ["Float64", "Int32", "Int32", "Boolean"]
        s.add_readouts(["der(level)"])
        u, y = np.zeros(2), np.zeros(len(s.output_names))
        s.bind(u, y)
        s.setup(0.0, STOP)
        got = []
        for k in range(n):
            u[0], u[1] = offsets[k], float(enables[k])
            s.set_inputs()  # total depends directly on offset
            s.get_outputs()
            got.append(y.copy())
            s.do_step(k * H, H)
    got = np.array(got)
    np.testing.assert_array_equal(got[:, 1], ref["count"])
    np.testing.assert_array_equal(got[:, 2], ref["total"])
    np.testing.assert_array_equal(got[:, 3], ref["odd"].astype(float))
    np.testing.assert_array_equal(got[:, 4], ref["der"])
    assert ref["count"][-1] == 2 and set(ref["odd"]) == {False, True}  # the inputs mattered
    assert set(got[:, 4]) == {0.0, 0.7}  # the local der(level) follows enable
