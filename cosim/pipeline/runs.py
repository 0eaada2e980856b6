"""Expand a pipeline into runs: variants x sweep points x seeds, each with a stable id."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
from pydantic import ValidationError

from cosim.blocks import block_class
from cosim.errors import ConfigError
from cosim.master import Experiment
from cosim.pipeline.model import (ChoiceSpec, FmuComponentSpec, PipelineSpec, SweepSpec, SystemSpec,
                                  ExperimentSpec, UniformSpec)
from cosim.pipeline.report_spec import band_variants
from cosim.pipeline.overrides import Overrides, apply_set, resolve_path


@dataclass(frozen=True)
class RunSpec:
    """One fully resolved run.

    Attributes
    ----------
    run_id : str
        16 hex characters hashed from the resolved configuration and FMU hashes.
    variant : str
    point : dict
        Sweep values of this run (dotted path -> value).
    seed : int or None
    system : dict
        The resolved system document (plain data, JSON-serialisable).
    experiment : Experiment
        The resolved experiment, as the master takes it.
    base_dir : str
        Folder of the pipeline file (relative FMU paths resolve against it).
    """

    run_id: str
    pipeline: str
    variant: str
    point: dict[str, Any]
    seed: int | None
    system: dict[str, Any]
    experiment: Experiment
    base_dir: str
    fmu_hashes: dict[str, str] = field(default_factory=dict)

    def params_json(self) -> str:
        return json.dumps({"point": self.point, "seed": self.seed}, sort_keys=True, default=_json_default)


def _json_default(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")


def sweep_points(sweep: SweepSpec | None) -> list[dict[str, Any]]:
    """The sweep as a list of {dotted path: value} (one empty point when no sweep)."""
    if sweep is None:
        return [{}]
    parts: list[list[dict[str, Any]]] = []
    if sweep.grid:
        keys = list(sweep.grid)
        parts.append([dict(zip(keys, vals)) for vals in itertools.product(*sweep.grid.values())])
    if sweep.zip:
        keys = list(sweep.zip)
        parts.append([dict(zip(keys, vals)) for vals in zip(*sweep.zip.values())])
    if sweep.random is not None:
        rng = np.random.default_rng(sweep.random.seed)
        pts = []
        for _ in range(sweep.random.samples):
            pt: dict[str, Any] = {}
            for key, dist in sweep.random.parameters.items():
                if isinstance(dist, UniformSpec):
                    pt[key] = float(rng.uniform(*dist.uniform))
                else:
                    assert isinstance(dist, ChoiceSpec)
                    pt[key] = dist.choice[int(rng.integers(len(dist.choice)))]
            pts.append(pt)
        parts.append(pts)
    out = []
    for combo in itertools.product(*parts):
        merged: dict[str, Any] = {}
        for p in combo:
            merged.update(p)
        out.append(merged)
    return out or [{}]


def seed_list(seeds: int | list[int] | None) -> list[int | None]:
    if seeds is None:
        return [None]
    if isinstance(seeds, int):
        return list(range(seeds))
    return list(seeds)


def component_seed(seed: int, component: str) -> int:
    """Seed handed to one component: decorrelated across components, stable across runs."""
    return (seed * 1_000_003 + zlib.crc32(component.encode())) % (2**31 - 1)


def _has_seed_parameter(name: str, comp: dict[str, Any], fmu_params: dict[str, set[str]]) -> bool:
    if "block" in comp:
        try:
            cls = block_class(comp["block"])
        except ConfigError:
            return False
        return any(p.name == "seed" for p in cls.params)
    return "seed" in fmu_params.get(name, set())


Where = Callable[[tuple], dict[str, Any]]


def _nowhere(path: tuple) -> dict[str, Any]:
    return {}


def _at(where: Where, path: tuple, message: str) -> ConfigError:
    """A ConfigError at ``path`` of the pipeline file (``where`` gives file, line, column)."""
    key = ""
    for part in path:
        key += f"[{part}]" if isinstance(part, int) else ("." if key else "") + str(part)
    return ConfigError(message, key=key, **where(path))


def connection_origins(spec: PipelineSpec, vname: str) -> list[tuple]:
    """Key path in the pipeline file of each connection of a variant's system, in order."""
    base = spec.system.connections if spec.system is not None else []
    origins: list[tuple] = [("system", "connections", i) for i in range(len(base))]
    variant = spec.variants.get(vname)
    if variant is None:
        return origins
    conns = list(base)
    if variant.connections is not None:
        conns = list(variant.connections)
        origins = [("variants", vname, "connections", i) for i in range(len(conns))]
    norm = [c.replace(" ", "") for c in conns]
    for c in variant.remove_connections:
        if c.replace(" ", "") in norm:
            i = norm.index(c.replace(" ", ""))
            norm.pop(i)
            origins.pop(i)
    return origins + [("variants", vname, "add_connections", i) for i in range(len(variant.add_connections))]


def _apply_variant(system: dict[str, Any], variant: dict[str, Any], name: str, where: Where = _nowhere) -> None:
    comps = system.setdefault("components", {})
    for cname, cspec in (variant.get("components") or {}).items():
        if cspec is None:
            comps.pop(cname, None)
        else:
            comps[cname] = copy.deepcopy(cspec)
    if variant.get("connections") is not None:
        system["connections"] = list(variant["connections"])
    conns = system.setdefault("connections", [])
    norm = [c.replace(" ", "") for c in conns]
    for j, c in enumerate(variant.get("remove_connections") or []):
        if c.replace(" ", "") not in norm:
            raise _at(where, ("variants", name, "remove_connections", j),
                      f"variant '{name}' removes connection '{c}' that does not exist")
        i = norm.index(c.replace(" ", ""))
        conns.pop(i)
        norm.pop(i)
    conns.extend(variant.get("add_connections") or [])


def _validated(doc: dict[str, Any], vname: str, point: dict[str, Any], where: Where = _nowhere) -> dict[str, Any]:
    """The resolved documents validated and normalised (a variant or sweep may break them)."""
    try:
        return {"system": _dump(SystemSpec.model_validate(doc["system"])),
                "experiment": _dump(ExperimentSpec.model_validate(doc["experiment"]))}
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"])
        what = f"variant '{vname}'" + (f" point {point}" if point else "")
        raise _at(where, ("sweep",) if point else ("variants", vname),
                  f"{what} makes {loc} invalid: {err['msg']}") from None


def _dump(model: Any) -> dict[str, Any]:
    # mode="python" keeps .inf and .nan as floats (the JSON mode would turn them into None);
    # the documents hold only plain YAML values, so the result is as plain as JSON's
    return model.model_dump(mode="python")


_GUARDS = {f.name: f.default for f in dataclasses.fields(Experiment) if f.metadata["guard"]}


def _identity(experiment: dict[str, Any]) -> dict[str, Any]:
    """The experiment as it enters the run id: a guard at its default is left out, so that
    declaring a new guard option keeps the ids (and stored results) of existing runs."""
    return {k: v for k, v in experiment.items() if not (k in _GUARDS and v == _GUARDS[k])}


def _is_parameter(doc: dict[str, Any], key: str) -> bool:
    try:
        path = resolve_path(doc, key)
    except ConfigError:
        return False  # reported where the override is applied, at its own position
    return len(path) >= 5 and path[:2] == ["system", "components"] and path[3] == "parameters"


def expand_runs(spec: PipelineSpec, base_dir: Path, overrides: Overrides | None = None,
                fmu_hashes: dict[str, str] | None = None,
                fmu_params: dict[str, set[str]] | None = None, where: Where = _nowhere) -> list[RunSpec]:
    """Every run of the pipeline, in a deterministic order (variant, point, seed).

    Parameters
    ----------
    spec : PipelineSpec
    base_dir : Path
        Folder of the pipeline file.
    overrides : Overrides
        Command-line overrides (already applied to ``spec``), applied again last to
        every run so that they win over variants and sweep points.
    fmu_hashes : dict
        FMU reference (as written in ``fmu:``) -> content hash; part of the run id.
    fmu_params : dict
        Component name -> its FMU's parameter names (to find ``seed`` parameters).
    where : callable
        Key path of the pipeline file -> ``file``, ``line``, ``column`` keyword arguments
        of the ConfigError reported there.
    """
    assert spec.system is not None and spec.experiment is not None
    overrides = overrides or Overrides()
    base = {"system": _dump(spec.system), "experiment": _dump(spec.experiment)}
    variants = {k: v.model_dump(mode="python", exclude_unset=True) for k, v in spec.variants.items()} or {"base": {}}
    # scorecard robustness bands: ordinary runs of hidden variants '<variant>~<band>'
    variants.update(band_variants(variants, spec.report.scorecard))
    points = sweep_points(spec.sweep)
    seeds = seed_list(spec.seeds)
    runs = []
    for vname, variant in variants.items():
        doc = copy.deepcopy(base)
        _apply_variant(doc["system"], variant, vname, where)
        for key, value in (variant.get("set") or {}).items():
            try:
                apply_set(doc, key, value)
            except ConfigError as exc:
                raise _at(where, ("variants", vname, "set", key), exc.message) from None
        vdoc = _validated(doc, vname, {}, where)
        for point in points:
            for seed in seeds:
                # a parameter value cannot break the schema (parameters are free-form), so
                # only overrides of anything else make the run document be validated again
                rdoc = _copy_document(vdoc)
                revalidate = False
                for key in [*point, *(o.key for o in overrides)]:
                    revalidate |= not _is_parameter(rdoc, key)
                for key, value in point.items():
                    try:
                        apply_set(rdoc, key, value)
                    except ConfigError as exc:
                        raise _at(where, ("sweep", *_section(spec.sweep, key), key), exc.message) from None
                if seed is not None:
                    comps = rdoc["system"]["components"]
                    targets = spec.seed_targets if spec.seed_targets is not None else [
                        n for n, c in comps.items() if _has_seed_parameter(n, c, fmu_params or {})]
                    for j, t in enumerate(targets):
                        if t not in comps:
                            raise _at(where, ("seed_targets", j),
                                      f"seed target '{t}' is not a component ({', '.join(comps)})")
                        comps[t].setdefault("parameters", {})["seed"] = component_seed(seed, t)
                overrides.apply(rdoc)
                if revalidate:
                    rdoc = _validated(rdoc, vname, point, where)
                system, experiment = rdoc["system"], rdoc["experiment"]
                refs = {n: c["fmu"] for n, c in system["components"].items() if "fmu" in c}
                hashes = {n: (fmu_hashes or {}).get(r, "") for n, r in refs.items()}
                blob = json.dumps({"system": system, "experiment": _identity(experiment), "seed": seed,
                                   "fmu": hashes}, sort_keys=True, default=_json_default)
                run_id = hashlib.sha256(blob.encode()).hexdigest()[:16]
                # validated above (a non-parameter override revalidates), so no second pass
                runs.append(RunSpec(run_id, spec.name, vname, point, seed, system, Experiment(**experiment),
                                    str(base_dir), hashes))
    ids = [r.run_id for r in runs]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        twins = [f"{r.variant}{r.point}" for r in runs if r.run_id == dup]
        raise ConfigError(f"runs {' and '.join(twins)} resolve to the same configuration", key="variants")
    return runs


def _copy_document(value: Any) -> Any:
    """A copy of a validated run document: new dicts and lists, scalars shared (what
    ``copy.deepcopy`` gives for such plain data, several times faster; anything else is
    deep-copied)."""
    kind = type(value)
    if kind is dict:
        return {k: _copy_document(v) for k, v in value.items()}
    if kind is list:
        return [_copy_document(v) for v in value]
    if kind in (str, float, int, bool) or value is None:
        return value
    return copy.deepcopy(value)


def _section(sweep: SweepSpec | None, key: str) -> tuple[str, ...]:
    """Where a sweep key is written: ``grid``, ``zip`` or ``random.parameters``."""
    if sweep is not None and key in sweep.grid:
        return ("grid",)
    return ("zip",) if sweep is not None and key in sweep.zip else ("random", "parameters")


def fmu_refs(spec: PipelineSpec) -> set[str]:
    """Every FMU reference of the base system and of all variants."""
    refs = {c.fmu for c in (spec.system.components.values() if spec.system else [])
            if isinstance(c, FmuComponentSpec)}
    for v in spec.variants.values():
        refs |= {c.fmu for c in v.components.values() if isinstance(c, FmuComponentSpec)}
    return refs
