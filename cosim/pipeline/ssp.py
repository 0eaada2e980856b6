"""``system: {ssp: file}``: an SSP system expanded into the pipeline document.

The SSP's components, connections and bound parameter values become the same
``system.components`` / ``system.connections`` entries a YAML system gives, before
``--set`` overrides apply and before validation, so that ``cosim check`` and ``cosim run``
treat an SSP system exactly like one written in YAML. The pipeline's own ``components:``
and ``connections:`` come on top: a component of the pipeline with the name of an SSP
component is merged into it (``plant: {parameters: {k: 3}}`` overrides a bound value; an
entry with ``fmu:`` or ``block:`` replaces the component), other components are added,
and the pipeline's connections follow the SSP's.

Connectors map to FMU variables by name; a variable of the FMI array convention
``q[1]``, ``q[2]`` maps to the element of cosim's vector port ``q`` (``q[0]``, ``q[1]``).

A problem of the SSP is one line: the pipeline file and line of the ``ssp:`` key, then the
``.ssd`` or ``.ssv`` file and line it is about.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from cosim.errors import ConfigError, CosimError
from cosim.fmi import describe
from cosim.fmi.ssp import SspComponent, SspError, SspSystem, read_ssp
from cosim.pipeline.loader import Pos, _merge

_ARRAY = re.compile(r"^.+\[\d+\]$")
_KEY = ("system", "ssp")


def _port(comp: SspComponent, connector: str, ports: dict[str, str], file: str, line: int | None) -> str:
    """The cosim port element of a connector (``x``, or ``q[0]`` for the variable ``q[1]``)."""
    port = ports.get(connector)
    if port is None:
        raise SspError(f"component '{comp.name}': connector '{connector}' is no variable of FMU "
                       f"'{comp.source}'", file, line)
    if not port:
        raise SspError(f"component '{comp.name}': connector '{connector}' is not an input or output of FMU "
                       f"'{comp.source}', so it cannot be connected", file, line)
    return port if _ARRAY.match(connector) else connector


def _documents(ssp: SspSystem, own: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """The SSP's components and connections as pipeline document entries.

    ``own`` is the pipeline's ``components:``; its ``validate: false`` on an SSP component
    is honoured here already.
    """
    components: dict[str, Any] = {}
    ports: dict[str, dict[str, str]] = {}
    for comp in ssp.components:
        try:
            entry = own.get(comp.name)
            desc = describe(comp.fmu, validate=not (isinstance(entry, dict) and entry.get("validate") is False))
        except CosimError as exc:
            raise SspError(f"component '{comp.name}': {exc}", ssp.ssd, comp.line) from None
        ports[comp.name] = {v.name: v.port for v in desc.variables}
        params: dict[str, Any] = {}
        for p in comp.parameters:
            if p.name not in desc.settable:
                raise SspError(f"binding of unknown parameter '{p.name}' of component '{comp.name}' "
                               f"(FMU '{comp.source}' has no settable variable of that name)", p.file, p.line)
            params[p.name] = p.value
        components[comp.name] = {"fmu": str(comp.fmu), "parameters": params}
    by_name = {c.name: c for c in ssp.components}
    connections = []
    for c in ssp.connections:
        src = _port(by_name[c.start_element], c.start_connector, ports[c.start_element], ssp.ssd, c.line)
        dst = _port(by_name[c.end_element], c.end_connector, ports[c.end_element], ssp.ssd, c.line)
        connections.append(f"{c.start_element}.{src} -> {c.end_element}.{dst}")
    return components, connections


def expand_ssp(data: dict[str, Any], pos: dict[tuple, Pos]) -> None:
    """Replace ``system.ssp`` of a loaded document by the components and connections it names.

    ``data`` and ``pos`` (key path -> file, line, column) are changed in place; the entries
    that come from the SSP are placed at the ``ssp:`` key, so that a later check of one of
    them (a parameter value out of range, say) points there.

    Raises
    ------
    ConfigError
        One line: the pipeline file and line of ``ssp:``, then the SSP problem.
    """
    system = data.get("system")
    if not isinstance(system, dict) or "ssp" not in system:
        return
    file, line, column = pos.get(_KEY, pos.get(("system",), ("", None, None)))
    where = {"file": file or None, "line": line, "column": column, "key": "system.ssp"}
    ref = system.pop("ssp")
    if not isinstance(ref, str) or not ref:
        raise ConfigError(f"must be the path of an .ssp archive or a .ssd file, got {ref!r}", **where)
    path = Path(ref).expanduser()
    if not path.is_absolute():
        # relative to the file that holds the key (a base file of extends:), like FMU paths
        path = Path(file).resolve().parent / path
    own = system.get("components") or {}
    if not isinstance(own, dict):
        own = {}  # validation reports it
    try:
        components, connections = _documents(read_ssp(path), own)
    except SspError as exc:
        raise ConfigError(str(exc), **where) from None
    merged = {name: _merge(comp, own[name]) if isinstance(own.get(name), dict) and not
              ({"fmu", "block"} & set(own[name])) else own.get(name, comp)
              for name, comp in components.items()}
    merged.update({name: c for name, c in own.items() if name not in components})
    own_connections = system.get("connections") or []
    system["components"] = merged
    system["connections"] = connections + list(own_connections) if isinstance(own_connections, list) \
        else own_connections
    _shift_positions(pos, components, len(connections), (file, line, column))


def _shift_positions(pos: dict[tuple, Pos], components: dict[str, Any], n: int, at: Pos) -> None:
    """Positions of the SSP's entries (the ``ssp:`` key), the pipeline's connections moved by ``n``."""
    conns = ("system", "connections")
    moved = {}
    for key in [k for k in pos if len(k) > 2 and k[:2] == conns and isinstance(k[2], int)]:
        moved[(*conns, key[2] + n, *key[3:])] = pos.pop(key)
    pos.update(moved)
    pos.setdefault(conns, at)
    pos.setdefault(("system", "components"), at)
    for i in range(n):
        pos[(*conns, i)] = at
    for name, comp in components.items():
        pos.setdefault(("system", "components", name), at)
        for p in comp["parameters"]:
            pos.setdefault(("system", "components", name, "parameters", p), at)
