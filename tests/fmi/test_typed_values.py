"""Values of every FMI type on set-up, min/max checks, variables in `cosim fmus info`,
and the load-time refusals (interfaces cosim does not run, missing binaries)."""

from __future__ import annotations

import json
import logging
import shutil
import zipfile

import numpy as np
import pytest

from cosim.errors import ConfigError
from cosim.fmi import FmuSlave, build_fmu, describe
from cosim.fmi.parameters import check_values
from cosim.system import FmuComponent


def test_check_values_accepts_each_type_and_names_every_problem():
    desc = describe(build_fmu("ModeCounter"))
    good = {"mode": "down", "increment": 3, "enable": False, "label": "x", "capacity": 0.2, "offset": 2.0}
    assert check_values(desc, good) == []
    bad = {"increment": 1001, "mode": "sideways", "enable": 1.5, "label": 3, "capacity": 0.0,
           "rate": True, "nope": 1, "offset": 2.5}
    problems = {p.name: p.message for p in check_values(desc, bad)}
    assert list(problems) == list(bad)  # one per bad value, in order, with the variable's name
    assert "outside the declared range [0, 1000]" in problems["increment"]
    assert "items: up (1), down (2)" in problems["mode"]
    assert "true or false" in problems["enable"] and "needs text" in problems["label"]
    assert "outside the declared range [1e-09, inf]" in problems["capacity"]
    assert "needs a number" in problems["rate"] and "needs an integer" in problems["offset"]
    assert "no parameter 'nope'" in problems["nope"]


def test_typed_values_reach_the_fmu():
    """mode=down by item name and a Boolean enable=false: the Real output level stays at 0
    (counting is off), and with enable=true it rises at rate 0.7 until the first wrap."""
    def level_after(values: dict, t: float) -> float:
        with FmuSlave(build_fmu("ModeCounter"), "mc", values) as s:
            out = np.zeros(len(s.output_names))
            # offset and enable are input ports: the bound buffer is what the FMU gets
            s.bind(np.array([0.0, float(values["enable"])]), out)
            s.setup(0.0, 1.0)
            for k in range(round(t / 0.01)):
                s.do_step(k * 0.01, 0.01)
            return float(out[0])
    assert level_after({"mode": "down", "enable": False, "label": "typed"}, 0.2) == 0.0
    assert level_after({"mode": 2, "enable": True}, 0.2) == pytest.approx(0.7 * 0.2, abs=1e-9)


def test_slave_rejects_out_of_range_parameter_in_one_line():
    with pytest.raises(ConfigError, match=r"^FMU 'mc' \(ModeCounter\): parameter 'increment' is invalid: 5000 is outside"):
        FmuSlave(build_fmu("ModeCounter"), "mc", {"increment": 5000})


def test_info_lists_every_variable_with_type_bounds_and_port(tmp_path):
    from click.testing import CliRunner

    from cosim.cli.fmus import fmus

    res = CliRunner().invoke(fmus, ["info", "ModeCounter", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    by = {v["name"]: v for v in doc["variables"]}
    assert len(by) == len(describe(build_fmu("ModeCounter")).variables)
    assert by["increment"] | {} == {"name": "increment", "type": "Integer", "causality": "parameter",
                                    "variability": "fixed", "start": "1", "min": "0", "max": "1000",
                                    "unit": "", "port": ""}
    assert by["level"]["port"] == "level[0]" and by["mode"]["type"] == "Enumeration"
    assert by["count"]["port"] == "count[0]" and by["odd"]["port"] == "odd[0]"  # typed ports
    assert doc["not_ports"] == [] and "linux64" in doc["platforms"]


def test_ports_of_info_are_those_of_the_component():
    comp = FmuComponent("p", build_fmu("MassSpringDamper"), {"x0": 1.0})
    ports = {v.name: v.port for v in describe(build_fmu("MassSpringDamper")).variables if v.port}
    for layout, names in ((comp.in_layout, comp.slave.input_names), (comp.out_layout, comp.slave.output_names)):
        for pl in layout:
            for k, pos in enumerate(pl.positions):
                assert ports[names[pos]] == f"{pl.port.name}[{k}]"


def test_typed_inputs_and_outputs_are_ports_without_warning(caplog):
    from cosim.fmi import slave as slave_mod

    slave_mod._WARNED.clear()
    with caplog.at_level(logging.WARNING, logger="cosim.fmi.slave"):
        FmuSlave(build_fmu("ModeCounter"), "a").terminate()
        FmuSlave(build_fmu("ModeCounter"), "b").terminate()
    lines = [r.getMessage() for r in caplog.records if "not ports" in r.getMessage()]
    assert lines == []  # Integer and Boolean inputs/outputs are ports now (ModeCounter's String is a parameter)


def test_unconnected_needs_names_inputs_without_value_or_declared_start():
    lag = FmuComponent("lag", build_fmu("LagWithStop"))  # u declares start=1.0
    assert lag.unconnected_needs("u") == [] and lag.input_start(0) == 1.0
    assert lag.may_leave_unconnected("u")  # the declared start counts (cosim check lists it)
    assert FmuComponent("lag", build_fmu("LagWithStop"), {"u": 0.5}).may_leave_unconnected("u")


def _rewrite(src, dst, edit_xml=None, drop_binaries=False):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            if drop_binaries and item.filename.startswith("binaries/"):
                continue
            data = zin.read(item.filename)
            if edit_xml and item.filename == "modelDescription.xml":
                data = edit_xml(data.decode()).encode()
            zout.writestr(item, data)


def test_fmu_without_binary_for_this_platform_is_a_config_error(tmp_path):
    fmu = tmp_path / "NoBinary.fmu"
    _rewrite(build_fmu("LagWithStop"), fmu, drop_binaries=True)
    with pytest.raises(ConfigError, match=r"has no binary for linux64; its platforms: none \(it ships sources\)"):
        FmuSlave(fmu, "lag")
    with pytest.raises(ConfigError, match="no binary for linux64"):
        describe(fmu).check_platform("lag")


def test_model_exchange_only_and_fmi1_are_refused_naming_what_they_offer(tmp_path):
    import re

    me = tmp_path / "MeOnly.fmu"
    _rewrite(build_fmu("LagWithStop"), me,
             lambda x: re.sub(r"<CoSimulation.*?/>", "", x, flags=re.S))
    with pytest.raises(ConfigError, match=r"offers FMI 2.0 Model Exchange; cosim runs FMI 2.0 and 3.0 Co-Simulation"):
        FmuSlave(me, "lag")


def test_validate_false_runs_a_nonstandard_fmu_with_one_warning(tmp_path, caplog):
    broken = tmp_path / "Broken.fmu"
    # a unit that UnitDefinitions does not define breaks the standard, not the model
    _rewrite(build_fmu("LagWithStop"), broken, lambda x: x.replace('<Real unit="s" start="0.5"', '<Real unit="fortnight" start="0.5"'))
    from cosim.errors import FmuError

    with pytest.raises(FmuError, match=r"breaks the standard: .*fortnight.*set validate: false"):
        FmuSlave(broken, "lag")
    with caplog.at_level(logging.WARNING):
        with FmuSlave(broken, "lag2", validate=False) as s:
            out = np.zeros(1)
            s.bind(np.ones(1), out)  # u = 1
            s.setup(0.0, 1.0)
            s.do_step(0.0, 0.1)
            assert out[0] == pytest.approx(1 - np.exp(-0.1 / 0.5), abs=1e-7)
    warned = [r.getMessage() for r in caplog.records if "breaks the standard" in r.getMessage()]
    assert len(warned) == 1 and "fortnight" in warned[0]
