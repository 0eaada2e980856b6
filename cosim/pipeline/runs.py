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
from typing import Any

import numpy as np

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


def _apply_variant(system: dict[str, Any], variant: dict[str, Any], name: str) -> None:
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
    for c in variant.get("remove_connections") or []:
        if c.replace(" ", "") not in norm:
            raise ConfigError(f"variant '{name}' removes connection '{c}' that does not exist",
                              key=f"variants.{name}.remove_connections")
        i = norm.index(c.replace(" ", ""))
        conns.pop(i)
        norm.pop(i)
    conns.extend(variant.get("add_connections") or [])


def _validated(doc: dict[str, Any], vname: str, point: dict[str, Any]) -> dict[str, Any]:
    """The resolved documents validated and normalised (a variant or sweep may break them)."""
    try:
        return {"system": SystemSpec.model_validate(doc["system"]).model_dump(mode="json"),
                "experiment": ExperimentSpec.model_validate(doc["experiment"]).model_dump(mode="json")}
    except Exception as exc:
        where = f"variant '{vname}'" + (f" point {point}" if point else "")
        raise ConfigError(f"{where}: {exc}".splitlines()[0] + " ...", key=f"variants.{vname}") from None


_GUARDS = {f.name: f.default for f in dataclasses.fields(Experiment) if f.metadata["guard"]}


def _identity(experiment: dict[str, Any]) -> dict[str, Any]:
    """The experiment as it enters the run id: a guard at its default is left out, so that
    declaring a new guard option keeps the ids (and stored results) of existing runs."""
    return {k: v for k, v in experiment.items() if not (k in _GUARDS and v == _GUARDS[k])}


def _is_parameter(doc: dict[str, Any], key: str) -> bool:
    path = resolve_path(doc, key)
    return len(path) >= 5 and path[:2] == ["system", "components"] and path[3] == "parameters"


def expand_runs(spec: PipelineSpec, base_dir: Path, overrides: Overrides | None = None,
                fmu_hashes: dict[str, str] | None = None,
                fmu_params: dict[str, set[str]] | None = None) -> list[RunSpec]:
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
    """
    assert spec.system is not None and spec.experiment is not None
    overrides = overrides or Overrides()
    base = {"system": spec.system.model_dump(mode="json"), "experiment": spec.experiment.model_dump(mode="json")}
    variants = {k: v.model_dump(mode="json", exclude_unset=True) for k, v in spec.variants.items()} or {"base": {}}
    # scorecard robustness bands: ordinary runs of hidden variants '<variant>~<band>'
    variants.update(band_variants(variants, spec.report.scorecard))
    points = sweep_points(spec.sweep)
    seeds = seed_list(spec.seeds)
    runs = []
    for vname, variant in variants.items():
        doc = copy.deepcopy(base)
        _apply_variant(doc["system"], variant, vname)
        for key, value in (variant.get("set") or {}).items():
            apply_set(doc, key, value)
        vdoc = _validated(doc, vname, {})
        for point in points:
            for seed in seeds:
                # a parameter value cannot break the schema (parameters are free-form), so
                # only overrides of anything else make the run document be validated again
                rdoc = json.loads(json.dumps(vdoc))
                revalidate = False
                for key in [*point, *(o.key for o in overrides)]:
                    revalidate |= not _is_parameter(rdoc, key)
                for key, value in point.items():
                    apply_set(rdoc, key, value)
                if seed is not None:
                    comps = rdoc["system"]["components"]
                    targets = spec.seed_targets if spec.seed_targets is not None else [
                        n for n, c in comps.items() if _has_seed_parameter(n, c, fmu_params or {})]
                    for t in targets:
                        if t not in comps:
                            raise ConfigError(f"seed target '{t}' is not a component", key="seed_targets")
                        comps[t].setdefault("parameters", {})["seed"] = component_seed(seed, t)
                overrides.apply(rdoc)
                if revalidate:
                    rdoc = _validated(rdoc, vname, point)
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


def fmu_refs(spec: PipelineSpec) -> set[str]:
    """Every FMU reference of the base system and of all variants."""
    refs = {c.fmu for c in (spec.system.components.values() if spec.system else [])
            if isinstance(c, FmuComponentSpec)}
    for v in spec.variants.values():
        refs |= {c.fmu for c in v.components.values() if isinstance(c, FmuComponentSpec)}
    return refs
