"""`cosim fmus validate` checks the binary: required functions resolve, the GUID instantiates."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

from click.testing import CliRunner

from cosim.cli.fmus import fmus
from cosim.fmi import build_fmu, validate


def test_shipped_plant_is_valid(msd2, msd3):
    assert validate(msd2) == [] and validate(msd3) == []


def test_binary_without_dostep(plant_sandbox, tmp_path, monkeypatch):
    # the same plant, linked with fmi2DoStep hidden from the dynamic symbol table
    script = tmp_path / "hide.map"
    script.write_text("{ global: *; local: fmi2DoStep; };\n")
    monkeypatch.setenv("CC", f"gcc -Wl,--version-script={script}")
    broken = build_fmu("MassSpringDamper", force=True)
    problems = validate(broken)
    assert len(problems) == 1, problems
    assert re.fullmatch(r"MassSpringDamper-\w+\.fmu: binary MassSpringDamper\.so lacks fmi2DoStep "
                        r"\(Co-Simulation\)", problems[0]), problems
    out = CliRunner().invoke(fmus, ["validate", str(broken)])
    assert out.exit_code != 0 and "lacks fmi2DoStep" in out.output


def test_guid_that_does_not_match_the_binary(msd2, tmp_path):
    bad = tmp_path / "msd-guid.fmu"
    with zipfile.ZipFile(msd2) as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                guid = re.search(r'guid="([^"]+)"', text).group(1)
                data = text.replace(guid, "{00000000-0000-0000-0000-000000000000}").encode()
            dst.writestr(item, data)
    problems = validate(bad)
    # the plant has both interfaces, and each refuses the GUID
    assert [p.split(": Failed")[0] for p in problems] == [
        f"msd-guid.fmu: instantiation with the declared GUID {{00000000-0000-0000-0000-000000000000}} "
        f"fails ({kind})" for kind in ("Co-Simulation", "Model Exchange")], problems
    assert validate(msd2) == []  # the original, same binary, declares the right one
