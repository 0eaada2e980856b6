"""Load-time checks shared by ``check`` and ``run`` (cosim.pipeline.checks, cosim.fmi.value_limits)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest

from cosim.errors import ConfigError, ConfigErrors, OutputError
from cosim.fmi import check_value, describe, resolve_fmu
from cosim.fmi.value_limits import integer_range
from cosim.pipeline import check_pipeline, prepare, run_pipeline
from cosim.pipeline.checks import SPAN_TOLERANCE, count_runs
from cosim.pipeline.loader import load_pipeline

PIPE = """\
name: lc
system:
  components:
    plant: {fmu: MassSpringDamper, parameters: {m: 1.0}}
    ctrl: {block: gain, parameters: {K: [[-3.0, -1.5]]}}
    sat: {block: saturation, parameters: {lower: [-.inf], upper: [2.0], size: 1}}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> sat.u
    - sat.y -> plant.F
experiment: {stop: 0.2, step: 0.01, record: [plant.x]}
"""


def _write(tmp_path: Path, text: str, name: str = "p.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_non_finite_values_reach_blocks_as_floats(tmp_path: Path) -> None:
    _spec, runs = prepare(_write(tmp_path, PIPE))
    lower = runs[0].system["components"]["sat"]["parameters"]["lower"]
    assert lower[0] == -math.inf


def test_every_problem_of_a_file_is_reported_at_once(tmp_path: Path) -> None:
    text = PIPE.replace("{m: 1.0}", "{m: 1.0, mass: 2.0}").replace("{K: [[-3.0, -1.5]]}", "{K: fast}")
    with pytest.raises(ConfigErrors) as info:
        check_pipeline(_write(tmp_path, text))
    lines = {e.key: e.line for e in info.value.errors}
    assert lines == {"system.components.ctrl.parameters.K": 5, "system.components.plant.parameters.mass": 4}


def test_run_checks_before_anything_is_written(tmp_path: Path) -> None:
    text = PIPE.replace("{m: 1.0}", "{m: .nan}")
    with pytest.raises(ConfigError, match="finite"):
        run_pipeline(_write(tmp_path, text), tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_out_that_is_a_file_is_a_usage_error(tmp_path: Path) -> None:
    (tmp_path / "occupied").write_text("x")
    with pytest.raises(OutputError, match="is a file, not a folder") as info:
        run_pipeline(_write(tmp_path, PIPE), tmp_path / "occupied" / "deeper")
    assert info.value.exit_code == 2


def test_run_limit_is_checked_from_counts_not_by_expanding(tmp_path: Path) -> None:
    text = PIPE + "variants: {a: {}, b: {set: {ctrl.K: [[-2.0, -1.0]]}}}\nsweep: {grid: {plant.m: [1.0, 2.0, 3.0]}}\nseeds: 100000000\n"
    spec, _pos = load_pipeline(_write(tmp_path, text))
    assert count_runs(spec) == (2 * 3 * 100_000_000, ("seeds",))
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match="600000000 runs") as info:
        check_pipeline(tmp_path / "p.yaml")
    assert time.perf_counter() - t0 < 30  # expanding 6e8 runs would take hours
    assert info.value.line == 15
    # the limit can be raised; 6 runs fit a limit of 6 and not of 5
    small = PIPE + "variants: {a: {}, b: {set: {ctrl.K: [[-2.0, -1.0]]}}}\nsweep: {grid: {plant.m: [1.0, 2.0, 3.0]}}\n"
    assert check_pipeline(_write(tmp_path, small), max_runs=6)["runs"] == 6
    with pytest.raises(ConfigError, match="limit of 5"):
        check_pipeline(tmp_path / "p.yaml", max_runs=5)


@pytest.mark.parametrize("stop, ok", [(0.2, True), (0.2 + 0.2 * SPAN_TOLERANCE / 10, True),
                                      (0.2 + 0.2 * SPAN_TOLERANCE * 10, False), (0.205, False)])
def test_span_must_be_a_whole_number_of_steps(tmp_path: Path, stop: float, ok: bool) -> None:
    text = PIPE.replace("stop: 0.2", f"stop: {stop!r}")
    if ok:
        assert check_pipeline(_write(tmp_path, text))["runs"] == 1
    else:
        with pytest.raises(ConfigError, match="not a multiple of step"):
            check_pipeline(_write(tmp_path, text))


def test_integer_ranges_follow_the_fmi_type() -> None:
    assert integer_range("Integer", "2.0") == (-2**31, 2**31 - 1)
    assert integer_range("UInt8", "3.0") == (0, 255)
    assert integer_range("Int64", "3.0") == (-2**63, 2**63 - 1)
    assert integer_range("Real", "2.0") is None
    desc = describe(resolve_fmu("StochasticMassSpringDamper"))
    check_value(desc, "seed", 2**31 - 1, "plant")
    with pytest.raises(ConfigError, match="2147483648"):
        check_value(desc, "seed", 2**31, "plant")
    with pytest.raises(ConfigError, match="finite"):
        check_value(desc, "m", math.inf, "plant")


def test_error_in_extends_base_names_the_base_file(tmp_path: Path) -> None:
    _write(tmp_path, PIPE.replace("plant.v -> ctrl.u[1]", "plant.w -> ctrl.u[1]"), "base.yaml")
    child = _write(tmp_path, "name: child\nextends: base.yaml\n")
    with pytest.raises(ConfigError) as info:
        check_pipeline(child)
    assert info.value.file == str(tmp_path / "base.yaml") and info.value.line == 9


def test_child_list_replaces_base_positions(tmp_path: Path) -> None:
    # the child's connection list replaces the base's: its third entry is in the child file
    _write(tmp_path, PIPE, "base.yaml")
    child = _write(tmp_path, "name: child\nextends: base.yaml\nsystem:\n  connections:\n"
                             "    - plant.x -> ctrl.u[0]\n    - plant.v -> ctrl.u[1]\n"
                             "    - ctrl.y -> sat.nope\n    - sat.y -> plant.F\n")
    with pytest.raises(ConfigError) as info:
        check_pipeline(child)
    assert (info.value.file, info.value.line) == (str(child), 7)


def test_set_override_is_named_instead_of_a_file_position(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as info:
        check_pipeline(_write(tmp_path, PIPE), ["plant.m=.nan"])
    assert info.value.key == "--set plant.m" and info.value.file is None
