"""Integer, Boolean and Enumeration ports on a Model Exchange FMU: ModeCounter's ME build
(integrated by cosim with CVode) against its Co-Simulation build, through whole pipelines, for
FMI 2.0 (ModeCounter) and FMI 3.0 (ModeCounter3: Int32 and Boolean, an EventIndicator variable)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from cosim.fmi import build_fmu
from cosim.fmi.model_exchange import ModelExchangeSlave
from cosim.pipeline import run_pipeline
from cosim.pipeline.ensemble import EnsembleOptions
from cosim.pipeline.executors import SerialExecutor
from test_typed_ports import PIPELINE as TYPED_PIPELINE

H = 0.01
# ModeCounter's typed-ports pipeline (enable off for t >= 1.2 s; offset 0 -> 2.5 at t = 0.5 s,
# rounding to 2), with the interface chosen
PIPELINE = TYPED_PIPELINE.replace("name: typed\n", "name: typed_me\n").replace(
    "      parameters: {increment: INC}\n", "      INTERFACE\n      parameters: {increment: 1}\n")
TYPED = ["plant.count[0]", "plant.odd[0]", "g.y[0]"]


def _run(tmp_path: Path, interface: str, ensemble: bool = False, out: str | None = None,
         fmu: str = "ModeCounter") -> pd.DataFrame:
    text = PIPELINE.replace("INTERFACE", f"interface: {interface}").replace("fmu: ModeCounter\n", f"fmu: {fmu}\n")
    f = tmp_path / f"{interface}.yaml"
    f.write_text(textwrap.dedent(text))
    folder = tmp_path / (out or interface)
    run_pipeline(f, folder, executor=SerialExecutor(EnsembleOptions(enabled=ensemble)))
    runs = pd.read_parquet(folder / "typed_me" / "runs.parquet")
    assert list(runs.status) == ["ok"], runs.error.tolist()
    return pd.read_parquet(folder / "typed_me" / "signals").sort_values("time").reset_index(drop=True)


@pytest.mark.parametrize("fmu", ["ModeCounter", "ModeCounter3"])
def test_model_exchange_typed_ports_equal_co_simulation(tmp_path, fmu):
    cs = _run(tmp_path, "co_simulation", fmu=fmu)
    me = _run(tmp_path, "model_exchange", fmu=fmu)
    assert list(cs.columns) == list(me.columns) and len(me) == 201
    schema = pq.read_schema(next((tmp_path / "model_exchange" / "typed_me" / "signals").rglob("*.parquet")))
    assert str(schema.field("plant.count[0]").type) == "int64" and str(schema.field("plant.odd[0]").type) == "bool"
    # the level is integrated by CVode (rtol 1e-6 by default), the counter events located by root finding:
    # no event falls within the tolerance of a sample, so the discrete outputs agree exactly
    np.testing.assert_allclose(me["plant.level[0]"], cs["plant.level[0]"], rtol=0, atol=1e-6)
    for col in TYPED:
        np.testing.assert_array_equal(me[col].to_numpy(), cs[col].to_numpy(), err_msg=col)
    # total = count + offset, offset 2.5 rounded half to even to 2 from t = 0.5 s. ME computes it
    # from the input just set (the declared feedthrough); the CS build only in doStep, so at the
    # instant the offset steps (t = 0.5 s) CS still shows the old sum: the one sample they differ
    count = me["plant.count[0]"].to_numpy()
    offset = np.where(me.time.to_numpy() >= 0.5, 2, 0)
    np.testing.assert_array_equal(me["plant.total[0]"].to_numpy(), count + offset)
    differ = np.flatnonzero(me["plant.total[0]"].to_numpy() != cs["plant.total[0]"].to_numpy())
    assert list(differ) == [50]
    # counting stops at 1.2 s (enable false)
    assert count[-1] == count[121] > 0
    # a local variable (the derivative) recorded: 0 once disabled
    assert me["plant.der(level)[0]"].iloc[-1] == 0.0 and me["plant.der(level)[0]"].iloc[10] == pytest.approx(0.7)


@pytest.mark.parametrize("fmu", ["ModeCounter", "ModeCounter3"])
def test_model_exchange_typed_ports_ensemble_equals_no_ensemble(tmp_path, fmu):
    one = _run(tmp_path, "model_exchange", ensemble=False, out="one", fmu=fmu)
    ens = _run(tmp_path, "model_exchange", ensemble=True, out="ens", fmu=fmu)
    pd.testing.assert_frame_equal(one, ens, check_exact=True)


def test_model_exchange_boolean_input_rounds_half_to_even():
    def level(enable: float) -> float:
        with ModelExchangeSlave(build_fmu("ModeCounter"), "mc") as s:
            out = np.zeros(len(s.output_names))
            s.bind(np.array([0.0, enable]), out)
            s.setup(0.0, 1.0)
            s.do_step(0.0, 0.1)
            return float(out[s.output_names.index("level")])
    # 0.5 rounds to 0 (false: no fill), 1.5 to 2 (true: fills at the rate 0.7 1/s)
    assert level(0.5) == 0.0 and level(0.4) == 0.0
    assert level(1.5) == pytest.approx(0.07, abs=1e-7) and level(1.0) == level(1.5)
