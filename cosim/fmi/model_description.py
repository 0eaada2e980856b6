"""What an FMU declares, read once per FMU: the one place above FMPy that parses modelDescription.xml.

Other layers (the pipeline's parameter checks, ``cosim fmus info``, the report's units)
ask :func:`describe` instead of importing FMPy, so that FMPy stays inside ``cosim.fmi``.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cosim.errors import ConfigError, FmuError

from .archive import fmu_hash
from .description import FmuInterface, read_interface

log = logging.getLogger(__name__)
_ARRAY = re.compile(r"^(?P<base>.+)\[(?P<i>\d+)\]$")


@dataclass(frozen=True)
class Variable:
    """One model variable as declared.

    Attributes
    ----------
    name : str
    value_reference : int
    causality : str
        ``parameter``, ``input``, ``output``, ``local``, ...
    variability : str
        ``fixed``, ``tunable``, ``continuous``, ...
    type : str
        ``Real`` (FMI 2.0), ``Float64`` (FMI 3.0), ``Integer``, ``Boolean``, ...
    unit : str
        Unit of the variable or of its declared type ('' if none).
    start : str or None
        Declared start value, as written.
    description : str
    shape : tuple of int
        Array dimensions (FMI 3.0); ``()`` for a scalar.
    min, max : str or None
        Declared bounds (of the variable, else of its declared type), as written.
    port : str
        The port element it maps to, ``"q[0]"`` (the FMI 2.0 array convention ``q[1]``,
        ``q[2]`` makes one port ``q``), or ``"y[0..n-1]"`` for an FMI 3.0 array variable
        (one port ``y`` of its ``n`` elements); '' when it is no port.
    """

    name: str
    value_reference: int
    causality: str
    variability: str
    type: str
    unit: str
    start: str | None
    description: str
    shape: tuple[int, ...]
    min: str | None = None
    max: str | None = None
    port: str = ""


@dataclass(frozen=True)
class FmuDescription:
    """An FMU's model description, in cosim's terms.

    Attributes
    ----------
    path : Path
        What was described (a ``.fmu``, an extracted folder or a ``modelDescription.xml``).
    model_name, fmi_version, generation_tool : str
        ``fmi_version`` is ``"2.0"`` or ``"3.0"``.
    interface : FmuInterface
        Ports, units and capabilities as the master uses them.
    variables : tuple of Variable
        Every model variable in declared order.
    platforms : tuple of str
        Platforms the archive has binaries for (FMPy's names, e.g. ``linux64``, ``c-code``);
        ``()`` when what was described is not an archive.
    problems : tuple of str
        What breaks the standard (FMPy's validation), when read with ``validate=False``.
    """

    path: Path
    model_name: str
    fmi_version: str
    generation_tool: str
    interface: FmuInterface
    variables: tuple[Variable, ...]
    platforms: tuple[str, ...] = ()
    problems: tuple[str, ...] = ()

    def check_platform(self, where: str) -> None:
        """Raise a ConfigError when the archive has no binary for this machine.

        Parameters
        ----------
        where : str
            Instance or FMU name for the message.
        """
        from fmpy import platform

        if self.platforms and platform not in self.platforms:
            has = ", ".join(p for p in self.platforms if p != "c-code") or "none"
            src = " (it has sources: rebuild it for this platform)" if "c-code" in self.platforms else ""
            raise ConfigError(f"FMU '{where}' ({self.model_name}) has no binary for {platform}; "
                              f"its platforms: {has}{src}")

    @property
    def settable(self) -> frozenset[str]:
        """Names that can be set before initialisation (parameters and inputs)."""
        return frozenset(self.interface.settable)

    @property
    def parameters(self) -> tuple[str, ...]:
        """Settable names that are not inputs, sorted."""
        return tuple(sorted(n for n, v in self.interface.settable.items() if v.causality != "input"))

    @property
    def units(self) -> dict[str, str]:
        """Variable name -> unit, only for variables that declare one."""
        return {v.name: v.unit for v in self.variables if v.unit}


_CACHE: dict[tuple[str, ...], FmuDescription] = {}
_WARNED: set[tuple[str, tuple[str, ...]]] = set()  # (GUID, problems) of FMUs warned about
_QUIET = [False]  # True in a worker whose parent has given the warnings already


def quiet_validation_warnings() -> None:
    """Give no more modelDescription warnings in this process.

    A pipeline's worker processes call it: their parent describes every FMU with its
    component's ``validate`` flag before any run is dispatched and warns there, once;
    a worker forked before that would otherwise repeat each warning for its instances.
    """
    _QUIET[0] = True


def _key(path: Path) -> tuple[str, ...]:
    # an archive is keyed by its content, so two copies share one parse; a folder or an
    # XML file by its place and modification time
    if path.is_file() and path.suffix == ".fmu":
        return ("fmu", fmu_hash(path))
    xml = path / "modelDescription.xml" if path.is_dir() else path
    try:
        stamp = str(xml.stat().st_mtime_ns)
    except OSError as exc:
        raise FmuError(f"FMU '{path}' cannot be read: {exc.strerror}") from exc
    return ("xml", str(xml.resolve()), stamp)


def describe(path: str | Path, validate: bool = True) -> FmuDescription:
    """The description of the FMU at ``path``, parsed once per FMU and cached.

    Parameters
    ----------
    path : str or Path
        A ``.fmu`` archive, a folder holding ``modelDescription.xml``, or that file.
    validate : bool
        Reject a description that breaks the standard (FMPy's validation). With False
        it is read anyway, its problems kept in ``problems`` and one warning logged.

    Returns
    -------
    FmuDescription

    Raises
    ------
    FmuError
        The file is missing or not a readable FMI 2.0/3.0 Co-Simulation description.
    """
    p = Path(path)
    if not p.exists():
        raise FmuError(f"FMU '{p}': file not found")
    key = _key(p)
    cached = _CACHE.get(key + (str(validate),))
    if cached is None:
        # a description read the other way serves when it has no problems (read once, not twice)
        other = _CACHE.get(key + (str(not validate),))
        cached = other if other is not None and not other.problems else _read(p, validate)
        _CACHE[key + (str(validate),)] = cached
    return cached


def read_validated(path: Path, validate: bool, where: str) -> tuple[Any, tuple[str, ...]]:
    """FMPy's ``ModelDescription`` of ``path`` and, with ``validate=False``, its problems.

    Raises
    ------
    FmuError
        Unreadable, or (``validate=True``) it breaks the standard: the first problem
        and how many there are, in one line.
    """
    from fmpy import read_model_description
    from fmpy.model_description import ValidationError

    try:
        return read_model_description(str(path)), ()
    except ValidationError as exc:
        problems = tuple(str(p).replace("\n", " ") for p in exc.problems) or (str(exc),)
        if validate:
            raise FmuError(f"FMU '{where}': its modelDescription breaks the standard: {problems[0]}"
                           f"{_more(problems)} (set validate: false to run it anyway)") from exc
    except Exception as exc:  # FMPy raises bare Exception, zip and XML errors
        raise FmuError(f"FMU '{where}': cannot read its model description: {exc}") from exc
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:
        raise FmuError(f"FMU '{where}': cannot read its model description: {exc}") from exc
    warned = (str(md.guid), problems)
    if warned not in _WARNED and not _QUIET[0]:  # once per FMU, however often it is read
        _WARNED.add(warned)
        log.warning("FMU '%s': modelDescription breaks the standard: %s%s; running it with validate: false",
                    where, problems[0], _more(problems))
    return md, problems


def _more(problems: tuple[str, ...]) -> str:
    return f" (1 of {len(problems)} problems)" if len(problems) > 1 else ""


def _read(path: Path, validate: bool) -> FmuDescription:
    md, problems = read_validated(path, validate, path.name)
    # ports are the same whichever interface runs it; read the one a component would pick
    interface = read_interface(md, path.name, "co_simulation" if md.coSimulation is not None else "model_exchange")
    platforms: tuple[str, ...] = ()
    if path.is_file() and path.suffix == ".fmu":
        from fmpy import supported_platforms

        platforms = tuple(supported_platforms(str(path)))
    ports = port_elements(interface.input_names) | port_elements(interface.output_names)
    for name, shape in interface.shapes.items():  # an FMI 3.0 array: its port's elements
        if interface.element_names(name)[0] in ports:
            ports[name] = f"{name}[0..{len(interface.element_names(name)) - 1}]"
    return FmuDescription(path=path, model_name=interface.model_name, fmi_version=interface.fmi_version,
                          generation_tool=str(md.generationTool or ""), interface=interface,
                          variables=tuple(_variable(v, interface.units, ports) for v in md.modelVariables),
                          platforms=platforms, problems=problems)


def port_elements(names: list[str]) -> dict[str, str]:
    """Variable name -> port element ``"base[i]"``, grouping FMI 2.0 ``q[1]``, ``q[2]`` into ``q``.

    The same grouping as :func:`cosim.system.fmu_component.group_ports`: elements in
    order of the index, ports in order of their first variable.
    """
    groups: dict[str, list[tuple[int, str]]] = {}
    for name in names:
        m = _ARRAY.match(name)
        base, idx = (m.group("base"), int(m.group("i"))) if m else (name, 0)
        groups.setdefault(base, []).append((idx, name))
    return {name: f"{base}[{k}]" for base, members in groups.items()
            for k, (_, name) in enumerate(sorted(members))}


def _bound(v: Any, attr: str) -> str | None:
    raw = getattr(v, attr, None)
    if raw is None:
        raw = getattr(getattr(v, "declaredType", None), attr, None)
    return None if raw is None else str(raw)


def _variable(v: Any, units: dict[str, str], ports: dict[str, str]) -> Variable:
    shape = tuple(int(d.start) if d.start is not None else 0 for d in (v.dimensions or []))
    return Variable(name=str(v.name), value_reference=int(v.valueReference), causality=str(v.causality),
                    variability=str(v.variability), type=str(v.type), unit=units.get(v.name, ""),
                    start=None if v.start is None else str(v.start), description=str(v.description or ""),
                    shape=shape, min=_bound(v, "min"), max=_bound(v, "max"), port=ports.get(v.name, ""))
