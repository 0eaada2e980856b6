"""The ``cosim`` process ends without the interpreter's teardown, after what must run has run.

``CosimGroup.main`` ends the process with ``os._exit`` once output is flushed and the
``atexit`` functions have run (the teardown of numpy, SciPy and pydantic's modules takes
0.1-0.3 s); called from other Python code (tests, ``CliRunner``) it raises ``SystemExit``
as click does.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from cosim.cli.main import _is_the_process, main

REPO = Path(__file__).resolve().parents[2]

_PROBE = """
import atexit, sys
OUT = sys.argv.pop(1)
atexit.register(lambda: open(OUT + ".atexit", "w").write("ran"))
class Teardown:
    def __init__(self):
        self.path, self.open = OUT + ".teardown", open
    def __del__(self):
        self.open(self.path, "w").write("ran")
keep = Teardown()  # deleted by the interpreter's teardown only
sys.argv[0] = "cosim"
from cosim.cli.main import main
main()
"""


@pytest.mark.parametrize("args, code", [(["--version"], 0), (["check", "/no/such.yaml"], 2), (["check"], 2)])
def test_the_process_exits_with_its_code_after_atexit_without_teardown(tmp_path: Path, args: list[str],
                                                                         code: int) -> None:
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = tmp_path / "probe"
    proc = subprocess.run([sys.executable, "-c", _PROBE, str(out), *args], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == code, proc.stderr
    assert (out.parent / "probe.atexit").read_text() == "ran"
    assert not (out.parent / "probe.teardown").exists()  # the teardown was skipped
    if code == 2 and len(args) == 2:
        assert proc.stderr.strip() == "error: /no/such.yaml: cannot read pipeline: No such file or directory"


def test_called_from_python_it_raises_system_exit_as_click_does() -> None:
    assert not _is_the_process()
    result = CliRunner().invoke(main, ["check", "/no/such.yaml"])
    assert result.exit_code == 2
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0


def test_python_m_cosim_cli_main_is_the_process_too(tmp_path: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    probe = ("import atexit, runpy, sys\n"
             "out = sys.argv.pop(1)\nsys.argv[0] = 'x'\n"
             "class T:\n    def __init__(self):\n        self.path, self.open = out + '.teardown', open\n"
             "    def __del__(self):\n        self.open(self.path, 'w').write('ran')\n"
             "keep = T()\n"
             "atexit.register(lambda: open(out + '.atexit', 'w').write('ran'))\n"
             "runpy.run_module(sys.argv.pop(1), run_name='__main__', alter_sys=True)\n")
    for module, torn_down in (("cosim.cli.main", False), ("click.testing", True)):  # click.testing: a control
        out = tmp_path / module
        proc = subprocess.run([sys.executable, "-c", probe, str(out), module, "--version"], env=env,
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr
        assert (tmp_path / f"{module}.atexit").is_file()
        assert (tmp_path / f"{module}.teardown").exists() == torn_down, module
