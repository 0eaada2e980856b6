"""What an FMU declares, read once per FMU: the one place above FMPy that parses modelDescription.xml.

Other layers (the pipeline's parameter checks, ``cosim fmus info``, the report's units)
ask :func:`describe` instead of importing FMPy, so that FMPy stays inside ``cosim.fmi``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cosim.errors import FmuError

from .archive import fmu_hash
from .description import FmuInterface, read_interface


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
    """

    path: Path
    model_name: str
    fmi_version: str
    generation_tool: str
    interface: FmuInterface
    variables: tuple[Variable, ...]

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


def describe(path: str | Path) -> FmuDescription:
    """The description of the FMU at ``path``, parsed once per FMU and cached.

    Parameters
    ----------
    path : str or Path
        A ``.fmu`` archive, a folder holding ``modelDescription.xml``, or that file.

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
    cached = _CACHE.get(key)
    if cached is None:
        cached = _CACHE[key] = _read(p)
    return cached


def _read(path: Path) -> FmuDescription:
    from fmpy import read_model_description

    try:
        md = read_model_description(str(path))
    except Exception as exc:  # FMPy raises ValidationError, bare Exception, zip and XML errors
        raise FmuError(f"FMU '{path.name}': cannot read its model description: {exc}") from exc
    interface = read_interface(md, path.name)
    return FmuDescription(path=path, model_name=interface.model_name, fmi_version=interface.fmi_version,
                          generation_tool=str(md.generationTool or ""), interface=interface,
                          variables=tuple(_variable(v, interface.units) for v in md.modelVariables))


def _variable(v: Any, units: dict[str, str]) -> Variable:
    shape = tuple(int(d.start) if d.start is not None else 0 for d in (v.dimensions or []))
    return Variable(name=str(v.name), value_reference=int(v.valueReference), causality=str(v.causality),
                    variability=str(v.variability), type=str(v.type), unit=units.get(v.name, ""),
                    start=None if v.start is None else str(v.start), description=str(v.description or ""),
                    shape=shape)
