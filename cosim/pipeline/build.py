"""Turn a resolved run configuration into a checked System and an Experiment."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cosim.blocks import block_class
from cosim.errors import ConfigError, ConfigErrors, CosimError, SystemDefinitionError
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
                 pos: dict[tuple, Pos] | None = None) -> System:
    """Instantiate every component and check the graph; all problems reported at once."""
    comps: dict[str, Component] = {}
    errors: list[ConfigError] = []
    for name, spec in system.components.items():
        path = ("system", "components", name)
        try:
            if isinstance(spec, FmuComponentSpec):
                fmu = resolve_fmu(spec.fmu, base_dir)
                comps[name] = FmuComponent(name, fmu, {**spec.parameters, **spec.start}, fmu_ref=spec.fmu)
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
        raise ConfigErrors([_place(msg, system, pos, file) for msg in exc.problems]) from None


def _place(message: str, system: SystemSpec, pos: dict[tuple, Pos] | None, file: str) -> ConfigError:
    """Attach a system problem to the connection or component it is about."""
    for i, text in enumerate(system.connections):
        if message.startswith(text.strip() + ":"):
            path: tuple = ("system", "connections", i)
            return ConfigError(message[len(text.strip()) + 2:], key=f"system.connections[{i}] '{text.strip()}'",
                               **_where(pos, file, path))
    words = message.split()
    if len(words) > 1 and words[0] == "input":
        comp = words[1].split(".", 1)[0]
        if comp in system.components:
            return ConfigError(message, key=f"system.components.{comp}",
                               **_where(pos, file, ("system", "components", comp)))
    return ConfigError(message, key="system.connections", **_where(pos, file, ("system", "connections")))


def build_experiment(exp: ExperimentSpec | Experiment) -> Experiment:
    """The master's frozen Experiment from the validated spec (an Experiment is returned as it is)."""
    return exp if isinstance(exp, Experiment) else exp.to_experiment()
