"""cosim.fmi.describe: an FMU's description read once, checked against the XML itself."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
import zipfile

import pytest

from cosim.errors import FmuError
from cosim.fmi import describe


def _xml_variables(fmu) -> dict[str, dict[str, str]]:
    with zipfile.ZipFile(fmu) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
    out = {}
    for var in root.find("ModelVariables"):
        attrs = dict(var.attrib)
        if var.tag == "ScalarVariable":  # FMI 2.0: the type is a child element
            for child in var:
                attrs.update({f"child.{k}": v for k, v in child.attrib.items()})
        elif "unit" in attrs:  # FMI 3.0: the type is the element
            attrs["child.unit"] = attrs["unit"]
        out[var.get("name")] = attrs
    return out


@pytest.mark.parametrize("which", ["msd2", "msd3"])
def test_description_matches_the_xml(which, request):
    fmu = request.getfixturevalue(which)
    d = describe(fmu)
    xml = _xml_variables(fmu)
    assert [v.name for v in d.variables] == list(xml)
    for v in d.variables:
        assert v.value_reference == int(xml[v.name]["valueReference"])
        assert v.causality == xml[v.name].get("causality", "local")
        assert v.unit == xml[v.name].get("child.unit", "")
    assert d.settable == {n for n, a in xml.items() if a.get("causality") in ("parameter", "input")}
    assert "seed" in d.parameters and "F" not in d.parameters and "F" in d.settable
    assert d.units == {n: a["child.unit"] for n, a in xml.items() if a.get("child.unit")}
    assert d.fmi_version == ("2.0" if which == "msd2" else "3.0")
    assert d.interface.output_names == ["x", "v"] and d.interface.can_rollback


def test_cached_per_content(msd2, tmp_path):
    copy = tmp_path / "copy.fmu"
    shutil.copy(msd2, copy)
    assert describe(msd2) is describe(msd2)
    assert describe(copy) is describe(msd2)  # same bytes, one parse


def test_errors_name_the_fmu(tmp_path):
    with pytest.raises(FmuError, match="nope.fmu"):
        describe(tmp_path / "nope.fmu")
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip")
    with pytest.raises(FmuError, match="bad.fmu"):
        describe(bad)
