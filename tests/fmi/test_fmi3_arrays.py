"""FMI 3.0 array variables (``<Dimension>``) as ports, on ArrayLag3 (u[3] -> y[3], above[3]).

The reference is the same FMU driven through FMPy's own ``FMU3Slave`` calls, fed the
inputs the pipeline recorded at every communication point."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
from click.testing import CliRunner
from fmpy import read_model_description
from fmpy.fmi3 import FMU3Slave

from cosim.cli.main import main
from cosim.fmi import FmuSlave, build_fmu, extract_fmu
from cosim.pipeline import run_pipeline
from cosim.pipeline.ensemble import EnsembleOptions
from cosim.pipeline.executors import SerialExecutor

H, STOP = 0.01, 1.0
PIPELINE = """\
name: arrays
system:
  components:
    plant:
      fmu: ArrayLag3
      parameters: {T: 0.25}
    ref:
      block: sine
      parameters: {omega: 3.0}
    fan:
      block: gain
      parameters: {K: [[1.0], [2.0], [-0.5]]}
    sum:
      block: gain
      parameters: {K: [[1.0, 1.0, 1.0]]}
  connections:
    - ref.y -> fan.u
    - fan.y -> plant.u
    - plant.y -> sum.u
experiment:
  stop: 1.0
  step: 0.01
  record: [plant.y, plant.ysum, plant.above, sum.y, plant.u]
"""
Y = [f"plant.y[{k}]" for k in range(3)]
U = [f"plant.u[{k}]" for k in range(3)]
ABOVE = [f"plant.above[{k}]" for k in range(3)]


def _write(tmp_path: Path, text: str) -> Path:
    f = tmp_path / "p.yaml"
    f.write_text(textwrap.dedent(text))
    return f


def _run(tmp_path: Path, text: str, ensemble: bool, out: str = "out") -> pd.DataFrame:
    run_pipeline(_write(tmp_path, text), tmp_path / out, executor=SerialExecutor(EnsembleOptions(enabled=ensemble)))
    folder = tmp_path / out / "arrays"
    runs = pd.read_parquet(folder / "runs.parquet")
    assert set(runs.status) == {"ok"}, runs.error.tolist()
    return pd.read_parquet(folder / "signals").sort_values(["run_id", "time"], kind="stable").reset_index(drop=True)


def _reference(u: np.ndarray, T: float) -> dict[str, np.ndarray]:
    """ArrayLag3 through FMPy's FMU3Slave: u[k] (shape (n, 3)) set at t_k, doStep(t_k, H)."""
    unzip = extract_fmu(build_fmu("ArrayLag3"))
    md = read_model_description(str(unzip / "modelDescription.xml"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=str(unzip), modelIdentifier="ArrayLag3",
                    instanceName="ref")
    fmu.instantiate()
    fmu.setFloat64([vr["T"]], [T])
    fmu.enterInitializationMode(startTime=0.0, stopTime=STOP)
    fmu.exitInitializationMode()
    rows: dict[str, list] = {"y": [], "ysum": [], "above": []}
    for k in range(len(u)):
        fmu.setFloat64([vr["u"]], list(u[k]))  # one value reference, three values
        rows["y"].append(fmu.getFloat64([vr["y"]], nValues=3))
        rows["ysum"].append(fmu.getFloat64([vr["ysum"]])[0])
        rows["above"].append(fmu.getInt32([vr["above"]], nValues=3))
        if k < len(u) - 1:
            fmu.doStep(k * H, H)
    fmu.terminate()
    fmu.freeInstance()
    return {k: np.array(v) for k, v in rows.items()}


def test_array_ports_equal_fmpy_fmu3slave_calls_bitwise(tmp_path):
    sig = _run(tmp_path, PIPELINE, ensemble=False)
    assert len(sig) == round(STOP / H) + 1
    u = sig[U].to_numpy()
    # the Python blocks drove all three elements of the array input: u = [1, 2, -0.5] sin(3 t)
    np.testing.assert_allclose(u, np.outer(np.sin(3.0 * sig.time.to_numpy()), [1.0, 2.0, -0.5]), rtol=0,
                               atol=1e-15)
    ref = _reference(u, 0.25)
    np.testing.assert_array_equal(sig[Y].to_numpy(), ref["y"])
    np.testing.assert_array_equal(sig["plant.ysum[0]"].to_numpy(), ref["ysum"])
    np.testing.assert_array_equal(sig[ABOVE].to_numpy(), ref["above"])
    # each lag followed its own input (the elements are not mixed up): y[1] = 2 y[0], y[2] = -y[0] / 2
    assert sig["plant.y[0]"].iloc[-1] > 0.2
    np.testing.assert_allclose(sig["plant.y[1]"], 2.0 * sig["plant.y[0]"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sig["plant.y[2]"], -0.5 * sig["plant.y[0]"], rtol=1e-12, atol=1e-15)
    # the array output reached a Python block as one port of size 3
    np.testing.assert_allclose(sig["sum.y[0]"], sig[Y].sum(axis=1), rtol=1e-14, atol=1e-15)
    assert 0 < sig["plant.above[1]"].sum() and sig["plant.above[2]"].sum() == 0


def test_array_columns_keep_their_type(tmp_path):
    _run(tmp_path, PIPELINE, ensemble=False)
    schema = pq.read_schema(next((tmp_path / "out" / "arrays" / "signals").rglob("*.parquet")))
    assert all(str(schema.field(n).type) == "int64" for n in ABOVE)
    assert all(str(schema.field(n).type) == "double" for n in Y)


def test_ensemble_and_no_ensemble_agree_bitwise_for_array_ports(tmp_path):
    text = PIPELINE + "sweep:\n  grid: {plant.T: [0.1, 0.25, 0.6]}\n"
    one = _run(tmp_path, text, ensemble=False, out="one")
    ens = _run(tmp_path, text, ensemble=True, out="ens")
    assert list(one.columns) == list(ens.columns)
    pd.testing.assert_frame_equal(one, ens, check_exact=True)
    finals = sorted(one.groupby("run_id")["plant.y[0]"].last())
    assert finals[0] < finals[1] < finals[2]  # three time constants, three different lags


def test_slave_exposes_array_elements_and_structural_parameter_dimension():
    with FmuSlave(build_fmu("ArrayLag3"), "lag") as s:
        assert s.input_names == ["u[0]", "u[1]", "u[2]"]
        # the Float64 scalar first (one call), then the arrays (y's size is the structural parameter n)
        assert s.output_names == ["ysum", "y[0]", "y[1]", "y[2]", "above[0]", "above[1]", "above[2]"]
        assert s.interface.shapes == {"y": (3,), "u": (3,), "above": (3,)}
        assert s.start_values["u[2]"] == 0.0
        u, y = np.array([1.0, -2.0, 4.0]), np.zeros(7)
        s.bind(u, y)
        s.setup(0.0, 1.0)
        for k in range(50):
            s.do_step(k * H, H)
        # exact first-order lag y = u (1 - exp(-t / T)) within RK4's error
        np.testing.assert_allclose(y[1:4], u * (1.0 - np.exp(-0.5 / 0.5)), rtol=1e-9)
        assert abs(y[0] - y[1:4].sum()) < 1e-15
        assert list(y[4:]) == [1.0, 0.0, 1.0]  # above 0.5: 0.632, -1.26, 2.53


def test_array_port_connected_to_a_port_of_another_size_is_one_line_exit_2(tmp_path):
    text = PIPELINE.replace("K: [[1.0, 1.0, 1.0]]", "K: [[1.0, 1.0]]")
    res = CliRunner().invoke(main, ["check", str(_write(tmp_path, text))])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert f"{tmp_path / 'p.yaml'}:19:7: system.connections[2] 'plant.y -> sum.u': size mismatch, " \
           f"plant.y has 3 element(s), sum.u has 2" in lines[0]


UNCONNECTED = """\
name: arrays
system:
  components:
    plant:
      fmu: ArrayLag3
      parameters: {T: 0.2, U}
    sum:
      block: gain
      parameters: {K: [[1.0, 1.0, 1.0]]}
  connections:
    - plant.y -> sum.u
experiment:
  stop: 1.0
  step: 0.01
  record: [plant.y]
"""


def test_unconnected_array_input_keeps_its_list_value_or_declared_start(tmp_path):
    text = UNCONNECTED.replace("U", "u: [1.0, -2.0, 0.5]")
    res = CliRunner().invoke(main, ["check", str(_write(tmp_path, text))])
    assert res.exit_code == 0, res.output
    assert res.output.splitlines()[:3] == ["plant.u[0]: unconnected, keeps value 1.0",
                                           "plant.u[1]: unconnected, keeps value -2.0",
                                           "plant.u[2]: unconnected, keeps value 0.5"]
    sig = _run(tmp_path, text, ensemble=False)
    # y = u (1 - exp(-t / T)), element by element, within RK4's error
    expected = np.outer(1.0 - np.exp(-sig.time.to_numpy() / 0.2), [1.0, -2.0, 0.5])
    np.testing.assert_allclose(sig[Y].to_numpy(), expected, rtol=1e-9, atol=1e-12)
    # the declared start "0 0 0": listed as kept, the lags stay at rest
    text = UNCONNECTED.replace(", U", "")
    res = CliRunner().invoke(main, ["check", str(_write(tmp_path, text))])
    assert res.exit_code == 0 and res.output.splitlines()[0] == "plant.u[0]: unconnected, keeps start 0.0", res.output


def test_array_parameter_of_the_wrong_size_is_one_line_exit_2(tmp_path):
    text = UNCONNECTED.replace("U", "u: [1.0, 2.0]")
    res = CliRunner().invoke(main, ["check", str(_write(tmp_path, text))])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {tmp_path / 'p.yaml'}:6:"), res.output
    assert "system.components.plant.parameters.u: FMU 'plant' (ArrayLag3): parameter 'u' is invalid: Float64 " \
           "array of 3 element(s) needs a list of 3 values (row-major), got [1.0, 2.0]" in lines[0]
