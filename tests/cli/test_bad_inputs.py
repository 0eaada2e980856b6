"""A battery of broken pipelines and FMUs, each through ``cosim check`` and ``cosim run``.

Every case asserts the exact exit code, a single line on stderr (``error: ...``) with no
traceback, and the ``file:line:column`` the message names. The offending line of a case
is marked with a trailing ``#!`` comment; the message must name that file and line.
Configuration mistakes are found before any FMU steps, by ``check`` and ``run`` alike
(exit 2); ``run`` of such a case must leave no result folder that looks finished.
"""

from __future__ import annotations

import re
import textwrap
import zipfile
from dataclasses import dataclass, field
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
      parameters: {m: 1.0, c: 0.5, k: 2.0}
    ref:
      block: step
      parameters: {initial: [0.0], final: [1.0], time: 0.1}
    ctrl:
      block: gain
      parameters: {K: [[-3.0, -1.5]]}
    sum:
      block: sum
      parameters: {signs: "++", size: 1}
  connections:
    - plant.x -> ctrl.u[0]
    - plant.v -> ctrl.u[1]
    - ctrl.y -> sum.u1
    - ref.y -> sum.u2
    - sum.y -> plant.F
experiment:
  stop: 0.2
  step: 0.01
  record: [plant.x, plant.v, ctrl.y]
"""


@dataclass(frozen=True)
class Case:
    """One broken input.

    ``text`` replaces the base pipeline (``{base}`` is substituted); ``files`` adds files
    next to it; ``args`` are extra CLI arguments; ``commands`` which commands must fail
    the same way; ``marked`` whether the message must name the ``#!`` line.
    """

    id: str
    cls: str
    text: str
    message: str
    code: int = 2
    files: dict[str, str | bytes] = field(default_factory=dict)
    args: tuple[str, ...] = ()
    commands: tuple[str, ...] = ("check", "run")
    marked: bool = True


def _sub(old: str, new: str) -> str:
    assert old in BASE, old
    return BASE.replace(old, new, 1)


def _add(after: str, text: str) -> str:
    return _sub(after, after + text)


STEP_OK = "  stop: 0.2\n  step: 0.01\n"

CASES: list[Case] = [
    # ---- 1. check says ok, run fails later (must be load-time errors of both) ----------------
    Case("fmu-unknown-parameter", "load-time", _sub("{m: 1.0, c: 0.5, k: 2.0}", "{m: 1.0, mass: 2.0}  #!"),
         r"mass"),
    Case("fmu-unknown-start", "load-time",
         _add("      parameters: {m: 1.0, c: 0.5, k: 2.0}\n", "      start: {xx: 0.1}  #!\n"), r"xx"),
    Case("fmu-parameter-wrong-type", "load-time", _sub("{m: 1.0, c: 0.5, k: 2.0}", "{m: heavy}  #!"),
         r"'?m'?.*(number|float|Real|type)"),
    Case("fmu-parameter-nan", "load-time", _sub("{m: 1.0, c: 0.5, k: 2.0}", "{m: .nan}  #!"),
         r"(nan|finite)"),
    Case("fmu-parameter-inf", "load-time", _sub("{m: 1.0, c: 0.5, k: 2.0}", "{m: .inf}  #!"),
         r"(inf|finite)"),
    Case("block-unknown-kind", "load-time", _sub("block: gain", "block: gian  #!"), r"unknown block 'gian'"),
    Case("block-import-fails", "load-time", _sub("block: gain", "block: no_such_pkg.mod:Cls  #!"),
         r"cannot import"),
    Case("block-not-a-block", "load-time", _sub("block: gain", "block: math:sqrt  #!"), r"not a cosim Block"),
    Case("block-class-missing", "load-time", _sub("block: gain", "block: cosim.blocks.base:Nope  #!"),
         r"(cannot import|Nope)"),
    Case("block-unknown-parameter", "load-time",
         _sub("{K: [[-3.0, -1.5]]}", "{K: [[-3.0, -1.5]], gian: 2}  #!"), r"no parameter 'gian'"),
    Case("block-parameter-wrong-type", "load-time", _sub("{K: [[-3.0, -1.5]]}", "{K: fast}  #!"),
         r"expects matrix"),
    Case("control-rejects-matrix", "load-time", _sub("""    ctrl:
      block: gain
      parameters: {K: [[-3.0, -1.5]]}""", """    ctrl:
      block: controller.state_feedback
      parameters: {A: [[0.0, 1.0], [-2.0, -0.5]], B: [[0.0, 0.0], [1.0, 1.0]], Q: [[10.0, 0.0], [0.0, 1.0]], R: [[1.0, 2.0], [0.0, 1.0]]}  #!"""),
         r"(R|positive|definite|symmetric)"),
    # an FMU input with a declared start may stay unconnected (tests/fmi/test_typed_ports.py); a block's may not
    Case("block-input-unconnected", "load-time", _sub("    - plant.v -> ctrl.u[1]\n", ""),
         r"input ctrl\.u\[1\] is not connected", marked=False),
    Case("record-unknown-signal", "load-time", _sub("record: [plant.x, plant.v, ctrl.y]",
                                                     "record: [plant.x, plant.nope]  #!"), r"nope"),
    Case("record-unknown-component", "load-time", _sub("record: [plant.x, plant.v, ctrl.y]",
                                                        "record: [ghost.y]  #!"), r"ghost"),
    Case("metric-unknown-signal", "load-time",
         BASE + "metrics:\n  - {name: m, kind: rms, signal: \"plant.zz[0]\"}  #!\n", r"zz"),
    Case("metric-signal-not-recorded", "load-time",
         BASE + "metrics:\n  - {name: m, kind: rms, signal: \"ref.y[0]\"}  #!\n", r"ref\.y\[0\].*record"),
    Case("figure-unknown-signal", "load-time",
         BASE + "report:\n  figures:\n    - {kind: signals, signals: [\"plant.q[0]\"]}  #!\n", r"plant\.q"),
    Case("stop-before-start", "load-time", _sub(STEP_OK, "  start: 1.0\n  stop: 0.2  #!\n  step: 0.01\n"),
         r"stop"),
    Case("stop-equals-start", "load-time", _sub(STEP_OK, "  start: 0.2\n  stop: 0.2  #!\n  step: 0.01\n"),
         r"stop"),
    Case("step-longer-than-span", "load-time", _sub(STEP_OK, "  stop: 0.2\n  step: 0.5  #!\n"), r"step"),
    Case("span-not-multiple-of-step-over", "load-time", _sub(STEP_OK, "  stop: 0.26  #!\n  step: 0.1\n"),
         r"multiple"),
    Case("span-not-multiple-of-step-under", "load-time", _sub(STEP_OK, "  stop: 0.24  #!\n  step: 0.1\n"),
         r"multiple"),
    Case("stop-nan", "load-time", _sub(STEP_OK, "  stop: .nan  #!\n  step: 0.01\n"), r"(finite|nan)"),
    Case("stop-inf", "load-time", _sub(STEP_OK, "  stop: .inf  #!\n  step: 0.01\n"), r"(finite|inf)"),
    Case("step-zero", "load-time", _sub(STEP_OK, "  stop: 0.2\n  step: 0  #!\n"), r"step"),
    Case("step-negative", "load-time", _sub(STEP_OK, "  stop: 0.2\n  step: -0.01  #!\n"), r"step"),
    Case("seeds-zero", "load-time", BASE + "seeds: 0  #!\n", r"seeds"),
    Case("seeds-negative", "load-time", BASE + "seeds: -3  #!\n", r"seeds"),
    Case("seeds-duplicate", "load-time", BASE + "seeds: [1, 2, 1]  #!\n", r"(duplicate|twice|1)"),
    Case("sweep-empty-list", "load-time", BASE + "sweep:\n  grid: {plant.m: []}  #!\n", r"(empty|plant\.m)"),
    Case("name-dot", "load-time", _sub("name: bad", "name: .  #!"), r"name"),
    Case("name-dotdot", "load-time", _sub("name: bad", "name: ..  #!"), r"name"),
    Case("record-every-zero", "load-time", _add(STEP_OK, "  record_every: 0  #!\n"), r"record_every"),
    Case("integrator-unknown", "load-time", _add(STEP_OK, "  integrator: rk5  #!\n"), r"integrator"),
    Case("event-tolerance-negative", "load-time", _add(STEP_OK, "  event_tolerance: -1e-9  #!\n"),
         r"event_tolerance"),
    Case("metric-unknown-kind", "load-time",
         BASE + "metrics:\n  - {name: m, kind: rmss, signal: \"plant.x[0]\"}  #!\n", r"rmss"),
    # ---- 2. locations ------------------------------------------------------------------------
    Case("fmu-parameter-own-line", "location", _sub("      parameters: {m: 1.0, c: 0.5, k: 2.0}\n",
                                                     "      parameters:\n        m: 1.0\n        q: 2.0  #!\n"),
         r"system\.components\.plant\.parameters\.q"),
    Case("extends-base-error", "location", "name: child\nextends: base.yaml\n",
         r"no output 'pos'", files={"base.yaml": _sub("    - plant.x -> ctrl.u[0]\n",
                                                       "    - plant.pos -> ctrl.u[0]  #!\n")}),
    Case("variant-added-connection", "location",
         BASE + "variants:\n  a: {}\n  b:\n    add_connections:\n      - ref.y -> ctrl.nope  #!\n", r"nope"),
    Case("variant-set-unknown-component", "location",
         BASE + "variants:\n  a:\n    set: {ghost.K: 1.0}  #!\n", r"ghost"),
    Case("variant-removes-missing-connection", "location",
         BASE + "variants:\n  a:\n    remove_connections: [ref.y -> plant.F]  #!\n", r"does not exist"),
    Case("sweep-entry-unknown-component", "location", BASE + "sweep:\n  grid:\n    ghost.m: [1.0, 2.0]  #!\n",
         r"ghost"),
    Case("seed-targets-unknown", "location", BASE + "seeds: 2\nseed_targets:\n  - ghost  #!\n", r"ghost"),
    Case("seeds-wrong-type", "location", BASE + "seeds: many  #!\n", r"^(?!.*seeds\.int)"),
    Case("doubly-driven-input", "location", _add("    - sum.y -> plant.F\n", "    - ref.y -> plant.F  #!\n"),
         r"plant\.F"),
    Case("connection-syntax", "location", _sub("    - plant.x -> ctrl.u[0]\n", "    - plant.x => ctrl.u[0]  #!\n"),
         r"->"),
    Case("connection-index-out-of-range", "location",
         _sub("    - plant.x -> ctrl.u[0]\n", "    - plant.x[3] -> ctrl.u[0]  #!\n"), r"(range|index|3)"),
    Case("connection-unknown-component", "location",
         _sub("    - plant.x -> ctrl.u[0]\n", "    - ghost.x -> ctrl.u[0]  #!\n"), r"ghost"),
    Case("variant-set-nan-fmu-value", "location", BASE + "variants:\n  a:\n    set: {plant.m: .nan}  #!\n",
         r"plant\.m.*finite"),
    Case("sweep-value-wrong-type", "location", BASE + "sweep:\n  grid:\n    plant.m: [1.0, heavy]  #!\n",
         r"sweep\.grid\.plant\.m.*number"),
    # ---- 3. tracebacks and wrong codes -------------------------------------------------------
    Case("fmu-not-a-zip", "traceback", _sub("fmu: MassSpringDamper", "fmu: broken.fmu  #!"), r"broken\.fmu",
         files={"broken.fmu": "this is not a zip file\n"}),
    Case("fmu-bad-xml", "traceback", _sub("fmu: MassSpringDamper", "fmu: badxml.fmu  #!"), r"badxml\.fmu",
         files={"badxml.fmu": b"ZIP:modelDescription.xml=<fmiModelDescription fmiVersion='2.0'"}),
    Case("fmu-missing-file", "traceback", _sub("fmu: MassSpringDamper", "fmu: nowhere.fmu  #!"), r"nowhere"),
    Case("fmu-unknown-model", "traceback", _sub("fmu: MassSpringDamper", "fmu: NoSuchModel  #!"),
         r"NoSuchModel"),
    Case("not-utf8", "traceback", "name: bad\ndescription: caf\xe9\n", r"(UTF-8|utf-8|decode)", marked=False),
    Case("empty-file", "traceback", "", r"(empty|mapping|name)", marked=False),
    Case("yaml-list-document", "traceback", "- a\n- b\n", r"(mapping|top)", marked=False),
    Case("out-is-a-file", "traceback", BASE, r"(--out|not a folder|directory)", commands=("run",),
         args=("--out", "{dir}/occupied"), files={"occupied": "a file where the result folder should go\n"},
         marked=False),
    # ---- 4. hangs ----------------------------------------------------------------------------
    Case("yaml-alias-bomb", "hang",
         "name: bomb\n" + "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n"
         + "".join(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]\n" for i in range(1, 10)),
         r"(alias|too large|expan)", marked=False),
    Case("seeds-too-many", "hang", BASE + "seeds: 100000000  #!\n", r"(runs|limit)"),
    Case("file-too-large", "hang", BASE + "description: " + "x" * 5_100_000 + "\n", r"at most 5 MB", marked=False),
    Case("extends-cycle", "hang", "name: a\nextends: b.yaml\n", r"(cycle|a\.yaml|b\.yaml)",
         files={"b.yaml": "name: b\nextends: p.yaml\n"}, marked=False),
    # ---- 12. small ones ----------------------------------------------------------------------
    Case("integer-parameter-out-of-range", "small", _sub("fmu: MassSpringDamper",
                                                          "fmu: StochasticMassSpringDamper").replace(
        "{m: 1.0, c: 0.5, k: 2.0}", "{seed: 4294967297}  #!"), r"(range|4294967297)"),
    Case("missing-extends-file", "small", "name: child\nextends: nowhere.yaml  #!\n", r"^(?!.*extends: extends:)"),
    Case("bad-set-value", "small", BASE, r"^(?!.*--set: --set)", args=("--set", "ctrl.K=[[1,"), marked=False),
    Case("set-without-equals", "small", BASE, r"--set", args=("--set", "ctrl.K"), marked=False),
    Case("set-unknown-component", "small", BASE, r"ghost", args=("--set", "ghost.K=1"), marked=False),
]


def _materialise(tmp_path: Path, case: Case) -> Path:
    for name, content in case.files.items():
        target = tmp_path / name
        if isinstance(content, bytes) and content.startswith(b"ZIP:"):
            member, _, data = content[4:].partition(b"=")
            with zipfile.ZipFile(target, "w") as zf:
                zf.writestr(member.decode(), data)
        elif isinstance(content, bytes):
            target.write_bytes(content)
        else:
            target.write_text(content)
    path = tmp_path / "p.yaml"
    if case.id == "not-utf8":
        path.write_bytes(case.text.encode("latin-1"))
    else:
        path.write_text(case.text)
    return path


def _marker(tmp_path: Path) -> tuple[str, int] | None:
    for f in sorted(tmp_path.glob("*.yaml")):
        try:
            lines = f.read_text().splitlines()
        except UnicodeDecodeError:
            continue
        for i, line in enumerate(lines, start=1):
            if line.rstrip().endswith("#!"):
                return str(f), i
    return None


@pytest.mark.parametrize("command", ["check", "run"])
@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input(tmp_path: Path, case: Case, command: str) -> None:
    if command not in case.commands:
        pytest.skip(f"{case.id} is about `cosim {' '.join(case.commands)}`")
    path = _materialise(tmp_path, case)
    args = [a.replace("{dir}", str(tmp_path)) for a in case.args]
    if command == "run" and "--out" not in args:
        args += ["--out", str(tmp_path / "out")]
    if command == "run":
        args += ["--executor", "serial"]
    result = CliRunner().invoke(main, [command, str(path), *args])
    err = result.stderr
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"uncaught {type(result.exception).__name__}: {result.exception}")
    assert "Traceback" not in err and "Traceback" not in result.stdout
    assert result.exit_code == case.code, f"exit {result.exit_code}\nstdout: {result.stdout}\nstderr: {err}"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}:\n{err}"
    line = lines[0]
    assert line.startswith("error: "), line
    assert re.search(case.message, line), f"{case.message!r} not in {line!r}"
    if case.marked:
        marker = _marker(tmp_path)
        assert marker is not None, "case has no #! marker"
        file, lineno = marker
        assert re.search(re.escape(file) + rf":{lineno}:\d+: ", line), f"expected {file}:{lineno}:COL in {line!r}"
    if command == "run":
        assert not (tmp_path / "out" / "bad" / "runs.parquet").exists(), "a failed load left a result"


def test_battery_is_large_and_covers_every_class() -> None:
    classes = {c.cls for c in CASES}
    assert len(CASES) >= 60
    assert {"load-time", "location", "traceback", "hang", "small"} <= classes
    assert len({c.id for c in CASES}) == len(CASES)


def test_base_pipeline_is_valid(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(BASE)
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 0, result.output


def test_non_finite_limits_are_legitimate(tmp_path: Path) -> None:
    """``-.inf`` is a valid saturation limit: carried as a float, not rejected as nan."""
    text = textwrap.dedent(_add("""    sum:
      block: sum
      parameters: {signs: "++", size: 1}
""", """    sat:
      block: saturation
      parameters: {lower: [-.inf], upper: [.inf], size: 1}
""").replace("    - sum.y -> plant.F\n", "    - sum.y -> sat.u\n    - sat.y -> plant.F\n"))
    path = tmp_path / "p.yaml"
    path.write_text(text)
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 0, result.output


def test_unreachable_dask_scheduler_is_one_line_exit_1(tmp_path: Path) -> None:
    """Exit 1 (a runtime failure) within the given timeout, saying what to check."""
    import time

    path = tmp_path / "p.yaml"
    path.write_text(BASE)
    t0 = time.monotonic()
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(tmp_path / "out"), "--executor", "dask",
                                       "--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout", "1"])
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert result.exit_code == 1, result.output
    assert len(lines) == 1 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9 within 1 s" in lines[0], lines
    assert "--scheduler-timeout" in lines[0]
    assert time.monotonic() - t0 < 60  # the load-time checks and the connection attempt, not 30 s of waiting
