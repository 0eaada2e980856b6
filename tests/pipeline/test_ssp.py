"""SSP systems (``system: {ssp: ...}``): an archive of our FMUs against the same system in YAML.

The archives are built here, in a temporary folder, by ``examples/ssp/make_ssp.py``
from FMUs compiled from ``fmus/`` (AffineNonlinear2 feeding LagWithStop and back, the
plant's values bound through a ``.ssv``, the lag's inline).
"""

from __future__ import annotations

import importlib.util
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import cosim
from cosim.fmi.ssp import SspError, read_ssp

from .helpers import REPO, cosim_cli, write_pipeline

EXPERIMENT = """experiment:
  stop: 2.0
  step: 0.01
  record: [plant.x, lag.y]
"""
YAML_SYSTEM = """system:
  components:
    plant: {fmu: AffineNonlinear2, parameters: {"x0[1]": 0.5, u_f: 0.0}}
    lag: {fmu: LagWithStop, parameters: {t_stop: 100.0}}
  connections:
    - plant.x[0] -> lag.u
    - lag.y -> plant.u
"""


def _make_ssp():
    spec = importlib.util.spec_from_file_location("make_ssp", REPO / "examples" / "ssp" / "make_ssp.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_ssp = _make_ssp()


def _signals(pipeline: Path, out: Path, **kw) -> pd.DataFrame:
    res = cosim.run(pipeline, out=out, executor="serial", **kw)
    assert list(res.runs["status"]) == ["ok"], res.runs["error"].tolist()
    return res.signals(res.runs["run_id"].iloc[0])


@pytest.fixture(scope="module")
def archive(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_ssp.write_ssp(tmp_path_factory.mktemp("ssp") / "loop.ssp")


@pytest.fixture(scope="module")
def yaml_signals(tmp_path_factory: pytest.TempPathFactory) -> pd.DataFrame:
    folder = tmp_path_factory.mktemp("yaml")
    return _signals(write_pipeline(folder, "loop", "name: loop\n" + YAML_SYSTEM + EXPERIMENT), folder / "out")


def test_reader_gives_components_connections_and_bindings(archive: Path) -> None:
    ssp = read_ssp(archive)
    assert [c.name for c in ssp.components] == ["plant", "lag"]
    plant, lag = ssp.components
    assert plant.fmu.is_file() and plant.source == "resources/plant.fmu"
    assert {p.name: p.value for p in plant.parameters} == make_ssp.PLANT_VALUES
    assert plant.parameters[0].file.endswith("loop.ssp/resources/plant.ssv") and plant.parameters[0].line == 4
    assert [(p.name, p.value, p.file) for p in lag.parameters] == [("t_stop", 100.0, ssp.ssd)]
    assert [str(c) for c in ssp.connections] == ["plant.x[1] -> lag.u", "lag.y -> plant.u"]
    # extracted into the cache, never beside the archive
    assert sorted(p.name for p in archive.parent.iterdir()) == ["loop.ssp"]
    assert plant.fmu.is_relative_to(cosim.fmi.locations.cache_dir() / "ssp")


def test_ssp_system_equals_the_yaml_system_bitwise(archive: Path, yaml_signals: pd.DataFrame,
                                                   tmp_path: Path) -> None:
    p = write_pipeline(tmp_path, "loop", f"name: loop\nsystem:\n  ssp: {archive}\n" + EXPERIMENT)
    got = _signals(p, tmp_path / "out")
    assert list(got.columns) == ["plant.x[0]", "plant.x[1]", "lag.y[0]"]
    pd.testing.assert_frame_equal(got, yaml_signals, check_exact=True)
    # the binding took effect (declared start of x0[1] is 0.32), and the loop is closed
    assert got["plant.x[0]"].iloc[0] == 0.5
    assert np.ptp(got["lag.y[0]"].to_numpy()) > 0.05


def test_bare_ssd_beside_its_fmus_equals_the_archive(archive: Path, yaml_signals: pd.DataFrame,
                                                     tmp_path: Path) -> None:
    folder = tmp_path / "unpacked"
    with zipfile.ZipFile(archive) as zf:
        zf.extractall(folder)
    before = sorted(p.relative_to(folder) for p in folder.rglob("*"))
    # the pipeline lies elsewhere: the path is relative to the pipeline file
    p = write_pipeline(tmp_path, "loop", "name: loop\nsystem:\n  ssp: unpacked/SystemStructure.ssd\n" + EXPERIMENT)
    pd.testing.assert_frame_equal(_signals(p, tmp_path / "out"), yaml_signals, check_exact=True)
    assert sorted(p.relative_to(folder) for p in folder.rglob("*")) == before


def test_python_controller_around_an_ssp_plant(tmp_path: Path) -> None:
    # the SSP holds the plant alone; the pipeline closes the loop with a gain block
    only_plant = {"plant": make_ssp.COMPONENTS["plant"]}
    ssp = make_ssp.write_ssp(tmp_path / "plant.ssp", make_ssp.system_structure(only_plant, ()),
                             components=only_plant)
    around = """  components:
    ctrl: {block: gain, parameters: {K: -1.5}}
  connections:
    - plant.x[0] -> ctrl.u
    - ctrl.y -> plant.u
experiment: {stop: 2.0, step: 0.01, record: [plant.x, ctrl.y]}
"""
    got = _signals(write_pipeline(tmp_path, "ctl", f"name: ctl\nsystem:\n  ssp: plant.ssp\n{around}"),
                   tmp_path / "out")
    plant = '    plant: {fmu: AffineNonlinear2, parameters: {"x0[1]": 0.5, u_f: 0.0}}\n'
    yaml = "name: ctl_yaml\nsystem:\n" + around.replace("  components:\n", "  components:\n" + plant, 1)
    want = _signals(write_pipeline(tmp_path, "ctl_yaml", yaml), tmp_path / "out")
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    # the block really drives the plant: its output is -1.5 x1 one step later at most
    np.testing.assert_allclose(got["ctrl.y[0]"], -1.5 * got["plant.x[0]"], rtol=0, atol=1e-15)


def test_set_and_pipeline_entries_override_ssp_bindings(archive: Path, tmp_path: Path) -> None:
    p = write_pipeline(tmp_path, "loop", f"name: loop\nsystem:\n  ssp: {archive}\n" + EXPERIMENT)
    by_set = _signals(p, tmp_path / "out", set=["plant.x0[1]=0.25"])
    assert by_set["plant.x[0]"].iloc[0] == 0.25
    merged = write_pipeline(tmp_path, "merged", f"name: merged\nsystem:\n  ssp: {archive}\n"
                            '  components:\n    plant: {parameters: {"x0[1]": 0.25}}\n' + EXPERIMENT)
    pd.testing.assert_frame_equal(_signals(merged, tmp_path / "out"), by_set, check_exact=True)


def _bad_archive(folder: Path, name: str, **kw) -> Path:
    return make_ssp.write_ssp(folder / f"{name}.ssp", **kw)


BAD = {
    "missing": (lambda d: d / "nowhere.ssp", "nowhere.ssp: file not found"),
    "not_zip": (lambda d: (d / "plain.ssp").write_text("not a zip") and d / "plain.ssp", "not an SSP archive"),
    "bad_xml": (lambda d: _bad_archive(d, "xml", ssd=make_ssp.system_structure()[:-40]),
                "xml.ssp/SystemStructure.ssd:"),
    "dangling_component": (lambda d: _bad_archive(d, "dang", ssd=make_ssp.system_structure(
        connections=(*make_ssp.CONNECTIONS, ("plant", "x[2]", "ghost", "u")))),
        "names unknown component 'ghost'"),
    "dangling_connector": (lambda d: _bad_archive(d, "conn", ssd=make_ssp.system_structure(
        connections=(("plant", "x[1]", "lag", "w"), ("lag", "y", "plant", "u")))),
        "component 'lag' has no connector 'w'"),
    "unknown_parameter": (lambda d: _bad_archive(d, "param", plant_ssv=make_ssp.parameter_set({"gain": 2.0})),
                          "param.ssp/resources/plant.ssv:4: binding of unknown parameter 'gain'"),
}


@pytest.mark.parametrize("command", ["check", "run"])
@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_ssp_is_one_line_exit_2(case: str, command: str, tmp_path: Path) -> None:
    make, expected = BAD[case]
    ssp = make(tmp_path)
    p = write_pipeline(tmp_path, "bad", f"name: bad\nsystem:\n  ssp: {ssp.name}\n" + EXPERIMENT)
    args = [command, str(p)] + (["--out", str(tmp_path / "out")] if command == "run" else [])
    proc = cosim_cli(*args)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert lines[0].startswith(f"error: {p}:3:3: system.ssp: "), lines[0]
    assert expected in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


def test_bad_xml_names_the_line(tmp_path: Path) -> None:
    text = make_ssp.system_structure().replace('<ssd:Connections>', '<ssd:Connections><oops>', 1)
    ssp = _bad_archive(tmp_path, "xml", ssd=text)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "<oops>" in t)
    with pytest.raises(SspError) as err:
        read_ssp(ssp)
    assert err.value.line is not None and err.value.line >= line
    assert err.value.file == f"{ssp}/SystemStructure.ssd"


def test_dangling_connection_names_its_line(archive: Path, tmp_path: Path) -> None:
    text = make_ssp.system_structure(connections=(("plant", "x[1]", "ghost", "u"),))
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "ghost" in t)
    folder = tmp_path / "bare"
    folder.mkdir()
    (folder / "resources").mkdir()
    shutil.copy(read_ssp(archive).components[0].fmu, folder / "resources" / "plant.fmu")
    shutil.copy(read_ssp(archive).components[1].fmu, folder / "resources" / "lag.fmu")
    (folder / "resources" / "plant.ssv").write_text(make_ssp.parameter_set(make_ssp.PLANT_VALUES))
    (folder / "SystemStructure.ssd").write_text(text)
    with pytest.raises(SspError, match="unknown component 'ghost'") as err:
        read_ssp(folder / "SystemStructure.ssd")
    assert (err.value.file, err.value.line) == (str(folder / "SystemStructure.ssd"), line)


def test_ssp_path_is_relative_to_the_file_that_names_it(archive: Path, yaml_signals: pd.DataFrame,
                                                         tmp_path: Path) -> None:
    base = tmp_path / "base"
    base.mkdir()
    shutil.copy(archive, base / "loop.ssp")
    write_pipeline(base, "base", "name: base\nsystem:\n  ssp: loop.ssp\n" + EXPERIMENT)
    top = write_pipeline(tmp_path, "top", "name: top\nextends: base/base.yaml\n"
                         "variants:\n  early: {set: {\"plant.x0[1]\": 0.25}}\n  as_bound: {}\n")
    res = cosim.run(top, out=tmp_path / "out", executor="serial")
    assert sorted(res.runs["status"]) == ["ok", "ok"]
    pd.testing.assert_frame_equal(res.signals(variant="as_bound"), yaml_signals, check_exact=True)
    assert res.signals(variant="early")["plant.x[0]"].iloc[0] == 0.25


def test_reader_agrees_with_fmpys_reader(tmp_path: Path) -> None:
    # an independent reading of the same archive: FMPy's own SSP reader
    from fmpy.ssp.ssd import read_ssd

    ssp = make_ssp.write_ssp(tmp_path / "sys.ssp", make_ssp.system_structure(system_values={"plant.x0[1]": 0.125}))
    ours, theirs = read_ssp(ssp), read_ssd(str(ssp)).system
    fmpy_comps = list(theirs.elements)
    assert [(c.name, c.source) for c in ours.components] == [(c.name, c.source) for c in fmpy_comps]
    assert [(c.start_element, c.start_connector, c.end_element, c.end_connector) for c in ours.connections] == \
        [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in theirs.connections]
    for mine, fc in zip(ours.components, fmpy_comps):
        assert mine.connectors == {c.name: c.kind for c in fc.connectors}
        fmpy_values = [(p.name, float(p.value)) for b in fc.parameterBindings for s in b.parameterValues
                       for p in s.parameters]
        # the component's own bindings first (the system's follow, below)
        assert [(p.name, p.value) for p in mine.parameters[:len(fmpy_values)]] == fmpy_values
    # the system's own binding comes last, so it wins over the plant's .ssv
    system_values = {p.name: float(p.value) for b in theirs.parameterBindings for s in b.parameterValues
                     for p in s.parameters}
    assert system_values == {"plant.x0[1]": 0.125}
    assert ours.components[0].parameters[-1].name == "x0[1]" and ours.components[0].parameters[-1].value == 0.125


def test_system_binding_wins_over_the_components_own(tmp_path: Path) -> None:
    ssp = make_ssp.write_ssp(tmp_path / "sys.ssp", make_ssp.system_structure(system_values={"plant.x0[1]": 0.125}))
    p = write_pipeline(tmp_path, "sys", "name: sys\nsystem:\n  ssp: sys.ssp\n" + EXPERIMENT)
    assert _signals(p, tmp_path / "out")["plant.x[0]"].iloc[0] == 0.125
