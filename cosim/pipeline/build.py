"""Turn a resolved run configuration into a checked System and an Experiment."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cosim.blocks import block_class
from cosim.errors import ConfigError, ConfigErrors, CosimError, SystemDefinitionError, SystemProblem
from cosim.fmi import resolve_fmu
from cosim.master import Experiment
from cosim.pipeline.loader import Pos, _locate
from cosim.pipeline.model import BlockComponentSpec, ExperimentSpec, FmuComponentSpec, SystemSpec
from cosim.system import Component, FmuComponent, System


def _where(pos: dict[tuple, Pos] | None, file: str, path: tuple) -> dict[str, Any]:
    if not pos:
        return {"file": file or None}
    f, ln, col = _locate(pos, path, file)
    return {"file": f, "line": ln, "column": col}


def build_system(system: SystemSpec, base_dir: Path, file: str = "",
                 pos: dict[tuple, Pos] | None = None,
                 fmu_paths: dict[tuple[str, Path], Path] | None = None) -> System:
    """Instantiate every component and check the graph; all problems reported at once.

    ``fmu_paths`` memoises :func:`~cosim.fmi.resolve_fmu` over the systems of one batch
    ((reference, base folder) -> FMU file): a plant's build check reads and hashes its
    sources, about 2 ms that N members of one ensemble need only once.
    """
    comps: dict[str, Component] = {}
    errors: list[ConfigError] = []
    for name, spec in system.components.items():
        path = ("system", "components", name)
        try:
            if isinstance(spec, FmuComponentSpec):
                fmu = fmu_paths.get((spec.fmu, base_dir)) if fmu_paths is not None else None
                if fmu is None:
                    fmu = resolve_fmu(spec.fmu, base_dir)
                    if fmu_paths is not None:
                        fmu_paths[(spec.fmu, base_dir)] = fmu
                comps[name] = FmuComponent(name, fmu, {**spec.parameters, **spec.start}, fmu_ref=spec.fmu,
                                           tolerance=spec.tolerance, validate=spec.validate_,
                                           interface=spec.interface)
            else:
                assert isinstance(spec, BlockComponentSpec)
                cls = block_class(spec.block, key=".".join(path + ("block",)))
                comps[name] = cls(name, **spec.parameters)
        except ConfigError as exc:
            sub = tuple(exc.key.split(".")[1:]) if exc.key and exc.key.startswith(name + ".") else ("block",)
            errors.append(ConfigError(exc.message, key=".".join(path + sub), **_where(pos, file, path + sub)))
        except CosimError as exc:
            errors.append(ConfigError(str(exc), key=".".join(path), **_where(pos, file, path)))
    if errors:
        raise ConfigErrors(errors)
    try:
        return System(comps, system.connections)
    except SystemDefinitionError as exc:
        raise ConfigErrors([_place(p, pos, file) for p in exc.problems]) from None


def _place(problem: SystemProblem, pos: dict[tuple, Pos] | None, file: str) -> ConfigError:
    """The ConfigError of a system problem, at the connection or component it is about."""
    path = problem.path
    if len(path) == 3 and path[:2] == ("system", "connections"):
        key = f"system.connections[{path[2]}]" + (f" '{problem.connection}'" if problem.connection else "")
    else:
        key = ".".join(str(p) for p in path)
    return ConfigError(problem.message, key=key, **_where(pos, file, path))


def build_experiment(exp: ExperimentSpec | Experiment) -> Experiment:
    """The master's frozen Experiment from the validated spec (an Experiment is returned as it is)."""
    return exp if isinstance(exp, Experiment) else exp.to_experiment()
