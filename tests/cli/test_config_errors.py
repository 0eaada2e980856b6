"""Bad input: one line per problem naming file:line:column and key, exit code 2."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from click.testing import CliRunner

from cosim.cli.main import main

BASE = """\
name: bad
system:
  components:
    plant:
      fmu: MassSpringDamper
    ctrl:
      block: gain
      parameters: {K: [[-3.0, -1.5]]}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> plant.F
experiment:
  stop: 1.0
  step: 0.01
"""


def _check(tmp_path: Path, text: str) -> tuple[int, str]:
    f = tmp_path / "p.yaml"
    f.write_text(textwrap.dedent(text))
    res = CliRunner().invoke(main, ["check", str(f)])
    return res.exit_code, res.output


def test_good_file_passes(tmp_path):
    code, out = _check(tmp_path, BASE)
    assert code == 0, out
    assert "ok" in out


@pytest.mark.parametrize("mutate, expect", [
    (lambda s: s.replace("plant.x -> ctrl.u[0]", "plant.pos -> ctrl.u[0]"),
     r"'plant' has no output 'pos' \(outputs: x, v\)"),
    (lambda s: s.replace("plant.x -> ctrl.u[0]", "plant.x -> ctrl.u"),
     r"size mismatch, plant.x has 1 element\(s\), ctrl.u has 2"),
    (lambda s: s.replace("    - plant.v -> ctrl.u[1]\n", ""),
     r"input ctrl.u\[1\] is not connected"),
    (lambda s: s.replace("stop: 1.0", "stop: 1.0\n  stpe: 0.1"),
     r":15:3: experiment.stpe: unknown key"),
    (lambda s: s.replace("step: 0.01", "step: fast"),
     r":15:3: experiment.step: Input should be a valid number"),
    (lambda s: s.replace("block: gain", "block: gian"),
     r":7:7: system.components.ctrl.block: unknown block 'gian'"),
    (lambda s: s.replace("{K: [[-3.0, -1.5]]}", "{K: [[-3.0, -1.5]], gain: 2}"),
     r"system.components.ctrl.parameters.gain: block 'ctrl' \(gain\) has no parameter 'gain'"),
])
def test_each_error_one_line_exit_2(tmp_path, mutate, expect):
    import re

    code, out = _check(tmp_path, mutate(BASE))
    assert code == 2, out
    lines = [ln for ln in out.splitlines() if ln.strip()]
    assert len(lines) == 1, out
    assert re.search(expect, lines[0]), lines[0]
    assert str(tmp_path / "p.yaml") in lines[0]


def test_algebraic_loop_names_the_cycle(tmp_path):
    text = BASE.replace("""    ctrl:
      block: gain""", """    loop:
      block: gain
      parameters: {K: [[1.0]]}
    ctrl:
      block: gain""").replace("    - ctrl.y -> plant.F\n", "    - ctrl.y -> plant.F\n    - loop.y -> loop.u\n")
    code, out = _check(tmp_path, text)
    assert code == 2, out
    assert "algebraic loop: loop -> loop" in out


def test_duplicate_component_name(tmp_path):
    text = BASE.replace("    ctrl:\n      block: gain\n      parameters: {K: [[-3.0, -1.5]]}\n",
                        "    ctrl:\n      block: gain\n      parameters: {K: [[-3.0, -1.5]]}\n"
                        "    ctrl:\n      block: gain\n      parameters: {K: [[1.0, 1.0]]}\n")
    code, out = _check(tmp_path, text)
    assert code == 2, out
    assert "duplicate" in out.lower() and ":9:" in out


def test_all_problems_of_a_file_at_once(tmp_path):
    text = BASE.replace("stop: 1.0", "stop: soon").replace("step: 0.01", "step: -1")
    code, out = _check(tmp_path, text)
    assert code == 2
    assert "experiment.stop" in out and "experiment.step" in out


def test_yaml_syntax_error_has_position(tmp_path):
    code, out = _check(tmp_path, BASE + "  oops: [1, 2\n")
    assert code == 2
    assert "YAML syntax error" in out and str(tmp_path / "p.yaml") + ":" in out


def test_yaml_12_semantics(tmp_path):
    from cosim.pipeline import load_pipeline

    f = tmp_path / "p.yaml"
    f.write_text(BASE.replace("step: 0.01", "step: 1e-2") + "description: off\n")
    spec, _ = load_pipeline(f)
    assert spec.experiment.step == 0.01 and spec.description == "off"


def test_set_override_and_bad_set(tmp_path):
    from cosim.pipeline import load_pipeline

    f = tmp_path / "p.yaml"
    f.write_text(BASE)
    spec, _ = load_pipeline(f, ["ctrl.K=[[1, 2]]", "experiment.stop=2e0"])
    assert spec.system.components["ctrl"].parameters["K"] == [[1, 2]]
    assert spec.experiment.stop == 2.0
    res = CliRunner().invoke(main, ["check", str(f), "--set", "nothing.here=1"])
    assert res.exit_code == 2
    assert "neither a top-level key" in res.output


def test_system_problems_point_at_their_connection_lines(tmp_path):
    text = BASE.replace("plant.x -> ctrl.u[0]", "plant.pos -> ctrl.u[0]").replace(
        "ctrl.y -> plant.F", "ctrl.y -> plant.G")
    code, out = _check(tmp_path, text)
    assert code == 2
    lines = out.splitlines()
    # nothing drives plant.F any more: it keeps its declared start value (no error)
    assert len(lines) == 2, out
    assert ":10:7: system.connections[0] 'plant.pos -> ctrl.u[0]': 'plant' has no output 'pos'" in lines[0]
    assert ":12:7: system.connections[2] 'ctrl.y -> plant.G': 'plant' has no input 'G' (inputs: F)" in lines[1]


def test_bad_metric_is_a_config_error_at_check_time(tmp_path):
    text = BASE + "metrics:\n  - {name: rms_x, kind: rms, signal: \"plant.x[0]\"}\n  - {name: s, kind: setling_time, signal: \"plant.x[0]\"}\n"
    code, out = _check(tmp_path, text)
    assert code == 2, out
    assert ":18:5: metrics[1]:" in out and "setling_time" in out
