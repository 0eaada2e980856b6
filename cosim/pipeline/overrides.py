"""Dotted-path overrides: ``ctrl.K=[[1, 2]]``, ``experiment.stop=5``, ``plant.start.x=0.1``.

A path whose first segment names a component addresses that component's
parameters (``ctrl.lh`` is ``system.components.ctrl.parameters.lh``); a path that
starts with a top-level key of the pipeline is taken literally.

The command line's ``--set`` strings are parsed once, by :meth:`Overrides.parse`, at the
entry (``check``, ``run``, ``prepare``); the parsed :class:`Overrides` then travels to the
two documents it applies to: the pipeline document before validation (so the validated
spec, ``pipeline.json`` and the report show the overridden values) and, last, each run's
document (so an override wins over variants and sweep points).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, Iterable, Iterator

from ruamel.yaml import YAML

from cosim.errors import ConfigError

TOP_LEVEL = ("name", "description", "extends", "system", "experiment", "variants", "sweep",
             "seeds", "seed_targets", "metrics", "report")
COMPONENT_KEYS = ("parameters", "start", "fmu", "block")


@dataclass(frozen=True)
class Override:
    """One ``--set path=value``: the dotted path and its value parsed as YAML 1.2."""

    key: str
    value: Any


@dataclass(frozen=True)
class Overrides:
    """The command line's overrides, in the order given (a later one wins)."""

    items: tuple[Override, ...] = ()

    @classmethod
    def parse(cls, texts: "Iterable[str] | Overrides | None") -> "Overrides":
        """Parse ``path=value`` strings (an :class:`Overrides` is returned as it is)."""
        if isinstance(texts, Overrides):
            return texts
        return cls(tuple(Override(*parse_set(t)) for t in texts or ()))

    def __bool__(self) -> bool:
        return bool(self.items)

    def __iter__(self) -> Iterator[Override]:
        return iter(self.items)

    def apply(self, data: dict[str, Any], where: str = "--set") -> None:
        """Apply every override to the plain document ``data``, in place.

        A path that does not resolve is reported as ``--set KEY: message``.
        """
        for o in self.items:
            try:
                apply_set(data, o.key, o.value)
            except ConfigError as exc:
                raise ConfigError(exc.message, key=f"{where} {o.key}") from None


def parse_set(text: str) -> tuple[str, Any]:
    """Split ``path=value`` and parse the value as YAML 1.2."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set '{text}' must look like path=value", key="--set")
    y = YAML(typ="safe")
    y.version = (1, 2)
    try:
        value = y.load(raw) if raw.strip() else ""
    except Exception as exc:  # ruamel raises several unrelated classes
        problem = getattr(exc, "problem", None) or str(exc).strip().splitlines()[0]
        raise ConfigError(f"cannot parse value '{raw}' as YAML: {problem}", key=f"--set {key.strip()}") from None
    return key.strip(), value


def resolve_path(data: dict[str, Any], key: str) -> list[str]:
    """The literal key path a dotted override addresses in the document."""
    parts = key.split(".")
    if parts[0] in TOP_LEVEL:
        return parts
    comps = (data.get("system") or {}).get("components") or {}
    if parts[0] in comps:
        if len(parts) < 2:
            raise ConfigError(f"'{key}' names a component, not one of its parameters", key=key)
        if parts[1] in COMPONENT_KEYS:
            return ["system", "components", *parts]
        return ["system", "components", parts[0], "parameters", *parts[1:]]
    raise ConfigError(f"'{key}' is neither a top-level key ({', '.join(TOP_LEVEL)}) nor a component "
                      f"({', '.join(comps) or 'none'})", key=key)


def apply_set(data: dict[str, Any], key: str, value: Any) -> None:
    """Set ``value`` at the dotted ``key`` of the plain document, in place."""
    path = resolve_path(data, key)
    node: Any = data
    for part in path[:-1]:
        if isinstance(node, list):
            try:
                node = node[int(part)]
            except (ValueError, IndexError):
                raise ConfigError(f"'{key}': no element {part}", key=key) from None
            continue
        if node.get(part) is None:
            node[part] = {}
        node = node[part]
        if not isinstance(node, (dict, list)):
            raise ConfigError(f"'{key}': '{part}' is a value, not a mapping", key=key)
    if isinstance(node, list):
        try:
            node[int(path[-1])] = copy.deepcopy(value)
        except (ValueError, IndexError):
            raise ConfigError(f"'{key}': no element {path[-1]}", key=key) from None
    else:
        node[path[-1]] = copy.deepcopy(value)
