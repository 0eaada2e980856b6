"""Building plants into FMUs: validity, cache, resolution, safe extraction."""

from __future__ import annotations

import os
import re
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu

from cosim.errors import FmuError
from cosim.fmi import build_all, build_fmu, extract_fmu, fmu_hash, list_models, resolve_fmu, validate


@pytest.mark.parametrize("fixture, binary", [("msd2", "binaries/linux64/MassSpringDamper.so"),
                                              ("msd3", "binaries/x86_64-linux/MassSpringDamper3.so")])
def test_built_fmu_is_valid_and_keeps_sources(request, fixture, binary):
    path = request.getfixturevalue(fixture)
    assert validate_fmu(str(path)) == []
    assert validate(path) == []
    names = zipfile.ZipFile(path).namelist()
    assert binary in names
    for src in ("sources/model.c", "sources/model.h", "sources/plant.c", "sources/plant.h",
                "sources/fmu_identity.h"):
        assert src in names


def test_list_models_and_hash(msd2):
    assert {"MassSpringDamper", "MassSpringDamper3"} <= set(list_models())
    h = fmu_hash(msd2)
    assert re.fullmatch(r"[0-9a-f]{16}", h)
    assert fmu_hash(msd2) == h


def test_cache_hit_and_rebuild_on_source_change(plant_sandbox):
    first = build_fmu("MassSpringDamper")
    stamp = first.stat().st_mtime_ns
    again = build_fmu("MassSpringDamper")
    assert again == first and again.stat().st_mtime_ns == stamp  # not recompiled
    model_c = plant_sandbox / "MassSpringDamper" / "sources" / "model.c"
    model_c.write_text(model_c.read_text() + "\n/* changed */\n")
    changed = build_fmu("MassSpringDamper")
    assert changed != first and changed.is_file()
    assert validate(changed) == []
    forced = build_fmu("MassSpringDamper", force=True)
    assert forced == changed
    # a change in the shared runtime rebuilds the plants that use it
    before = build_all()
    runtime = plant_sandbox / "common" / "plant.c"
    runtime.write_text(runtime.read_text() + "\n/* changed */\n")
    after = build_all()
    assert len(after) == len(before) >= 2
    assert not set(before) & set(after)


def test_build_all_compiles_in_parallel_and_reports_in_model_order(plant_sandbox):
    """build_all returns the paths in model order and raises the first failure in that
    order, even when a later model fails first (an unknown name fails at once, a
    compile takes a while)."""
    models = list_models()
    got = build_all(force=True, models=models)
    assert [p.name.split("-")[0] for p in got] == models
    for bad in ("MassSpringDamper", "RobotArm"):
        model_c = plant_sandbox / bad / "sources" / "model.c"
        model_c.write_text(model_c.read_text() + "\nthis is not C;\n")
    with pytest.raises(FmuError, match="compiler failed"):
        build_all(models=["MassSpringDamper", "NoSuchPlant", "RobotArm"])
    with pytest.raises(FmuError, match="unknown model 'NoSuchPlant'"):
        build_all(models=["NoSuchPlant", "MassSpringDamper"])


def test_compiler_error_is_reported(plant_sandbox):
    model_c = plant_sandbox / "MassSpringDamper" / "sources" / "model.c"
    model_c.write_text(model_c.read_text() + "\nthis is not C;\n")
    with pytest.raises(FmuError, match="compiler failed"):
        build_fmu("MassSpringDamper")
    builds = Path(os.environ["COSIM_CACHE"]) / "builds"
    assert not [p for p in builds.iterdir() if p.name.endswith(".tmp")]


def test_resolve_fmu(msd2, tmp_path):
    assert resolve_fmu("MassSpringDamper") == msd2
    copy = tmp_path / "plant.fmu"
    copy.write_bytes(msd2.read_bytes())
    assert resolve_fmu("plant.fmu", base_dir=tmp_path) == copy.resolve()
    assert resolve_fmu(str(copy)) == copy.resolve()
    with pytest.raises(FmuError, match="NoSuchPlant.*MassSpringDamper"):
        resolve_fmu("NoSuchPlant")


def test_extraction_is_cached_and_rejects_unsafe_paths(msd2, tmp_path):
    folder = extract_fmu(msd2)
    assert folder.name == fmu_hash(msd2)
    assert (folder / "modelDescription.xml").is_file()
    assert extract_fmu(msd2) == folder
    for evil in ("../evil.txt", "/abs/evil.txt"):
        bad = tmp_path / "bad.fmu"
        with zipfile.ZipFile(bad, "w") as zf:
            zf.writestr("modelDescription.xml", "<fmiModelDescription/>")
            zf.writestr(evil, "x")
        with pytest.raises(FmuError, match="unsafe archive paths"):
            extract_fmu(bad)
        assert validate(bad) and "unsafe" in validate(bad)[0]
    assert not (tmp_path.parent / "evil.txt").exists()


def test_validate_reports_problems(tmp_path):
    bad = tmp_path / "broken.fmu"
    bad.write_bytes(b"not a zip")
    assert "not a zip" in validate(bad)[0]
    assert "not found" in validate(tmp_path / "missing.fmu")[0]
