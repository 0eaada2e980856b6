"""SSP 1.0 systems: read an ``.ssp`` archive or a ``SystemStructure.ssd`` into plain values.

What is read: the components of the top-level system (FMUs inside the archive, or beside
a bare ``.ssd``) with their connectors, the connections between components, and the
parameter bindings (a ``.ssv`` file, inline ``ParameterValues``, or bindings of the system
itself whose names are ``component.parameter``) as values per component.

The XML is checked against the SSP 1.0 schemas that ship with FMPy (the schemas of its
own reader, :func:`fmpy.ssp.ssd.read_ssd`); the reading is our own, with lxml, because
FMPy's reader opens only archives (not a bare ``.ssd``), loses the line of each element
and raises a bare ``Exception`` with every schema problem on its own line. Here every
element keeps its line, and every problem is one :class:`SspError` naming the file and
the line (or the element) it is about.

An archive is extracted once per content hash into ``<cache>/ssp/<hash>/``, never next
to the user's files; member names are checked as for FMUs before anything is written.

Not supported, each refused with one line: nested systems, signal dictionaries,
connections to the system's own connectors, connection transformations and parameter
mappings (``.ssm``).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import unquote

from lxml import etree

from cosim.errors import CosimError

from .archive import fmu_hash, unsafe_members
from .locations import cache_dir

_SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
_SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
_SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NS = {"ssd": _SSD, "ssv": _SSV, "ssc": _SSC}
#: name of the description inside an archive (SSP 1.0, section 3)
SSD_NAME = "SystemStructure.ssd"
_FMU_TYPES = ("application/x-fmu-sharedlibrary",)
_VALUE_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


class SspError(CosimError):
    """A problem of an SSP file, placed at a file and (where known) a line.

    Parameters
    ----------
    message : str
        What is wrong, in one line.
    file : str
        The ``.ssd`` or ``.ssv`` file, as shown to the user.
    line : int, optional
        1-based line in ``file``.
    """

    exit_code = 2

    def __init__(self, message: str, file: str, line: int | None = None) -> None:
        self.message, self.file, self.line = message, file, line
        super().__init__(f"{file}{f':{line}' if line else ''}: {message}")


@dataclass(frozen=True)
class SspParameter:
    """One bound parameter value.

    Attributes
    ----------
    name : str
        The FMU variable it sets (prefix of the binding removed).
    value : float, int, bool or str
        Of the type the parameter set declares (``Real`` -> float, ``Boolean`` -> bool,
        ``Enumeration`` -> the item name).
    file : str
        The ``.ssv`` or ``.ssd`` file that gives it.
    line : int or None
    """

    name: str
    value: Any
    file: str
    line: int | None


@dataclass(frozen=True)
class SspComponent:
    """One ``<Component>`` of the system.

    Attributes
    ----------
    name : str
    fmu : Path
        The ``.fmu`` file (inside the extracted archive, or beside the ``.ssd``).
    source : str
        The ``source`` attribute as written.
    connectors : dict of str to str
        Connector name -> kind (``input``, ``output``, ``parameter``, ...).
    parameters : tuple of SspParameter
        Bound values in binding order (a later binding of the same name wins).
    line : int or None
    """

    name: str
    fmu: Path
    source: str
    connectors: dict[str, str]
    parameters: tuple[SspParameter, ...]
    line: int | None


@dataclass(frozen=True)
class SspConnection:
    """``start_element.start_connector -> end_element.end_connector``, at ``line``."""

    start_element: str
    start_connector: str
    end_element: str
    end_connector: str
    line: int | None

    def __str__(self) -> str:
        return f"{self.start_element}.{self.start_connector} -> {self.end_element}.{self.end_connector}"


@dataclass(frozen=True)
class SspSystem:
    """The top-level system of an SSP.

    Attributes
    ----------
    ssd : str
        The description as shown in messages (``system.ssp/SystemStructure.ssd`` for an archive).
    name : str
    components : tuple of SspComponent
    connections : tuple of SspConnection
    """

    ssd: str
    name: str
    components: tuple[SspComponent, ...]
    connections: tuple[SspConnection, ...]


def _schema(name: str) -> etree.XMLSchema:
    from fmpy.ssp import ssd as fmpy_ssd  # the schemas FMPy's own reader validates with

    return etree.XMLSchema(file=str(Path(fmpy_ssd.__file__).parent / "schema" / name))


def _short(message: str) -> str:
    """A schema message with ``{namespace}Name`` written ``ssd:Name``, on one line."""
    for prefix, uri in NS.items():
        message = message.replace(f"{{{uri}}}", f"{prefix}:")
    return " ".join(message.split())


def _parse(path: Path, shown: str, schema: str) -> etree._Element:
    """The root of an XML file, checked against an SSP schema (first problem reported)."""
    if not path.is_file():
        raise SspError("file not found", shown)
    try:
        root = etree.parse(str(path), etree.XMLParser(resolve_entities=False, no_network=True)).getroot()
    except etree.XMLSyntaxError as exc:
        raise SspError(f"not well-formed XML: {exc.msg}", shown, exc.lineno) from None
    xsd = _schema(schema)
    if not xsd.validate(root):
        errors = list(xsd.error_log)
        first = errors[0]
        more = f" (and {len(errors) - 1} more problems)" if len(errors) > 1 else ""
        raise SspError(f"breaks the SSP 1.0 schema: {_short(first.message)}{more}", shown, first.line)
    return root


def _extract(archive: Path) -> Path:
    """The archive's folder in the cache, extracted once per content hash."""
    target = cache_dir() / "ssp" / fmu_hash(archive)
    if (target / SSD_NAME).is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    try:
        zf = zipfile.ZipFile(archive)
    except (zipfile.BadZipFile, OSError) as exc:
        raise SspError(f"not an SSP archive (a zip file holding {SSD_NAME}): {exc}", str(archive)) from None
    with zf:
        bad = unsafe_members(zf)
        if bad:
            raise SspError(f"unsafe archive paths: {', '.join(bad[:5])}", str(archive))
        if SSD_NAME not in zf.namelist():
            raise SspError(f"the archive has no {SSD_NAME} at its root", str(archive))
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}-", dir=target.parent))
        try:
            zf.extractall(tmp)
            try:
                os.replace(tmp, target)
            except OSError:
                # another process extracted the same archive first: keep theirs
                if not (target / SSD_NAME).is_file():
                    raise
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
    return target


def _value(kind: str, raw: str | None, shown: str, line: int | None, name: str) -> Any:
    if raw is None:
        raise SspError(f"parameter '{name}' has no value", shown, line)
    try:
        if kind == "Real":
            return float(raw)
        if kind == "Integer":
            return int(raw)
        if kind == "Boolean":
            if raw not in ("true", "false", "1", "0"):
                raise ValueError(raw)
            return raw in ("true", "1")
    except ValueError:
        raise SspError(f"parameter '{name}': '{raw}' is not a {kind} value", shown, line) from None
    return raw


def _parameter_set(root: etree._Element, shown: str, prefix: str) -> list[SspParameter]:
    out = []
    for p in root.findall("ssv:Parameters/ssv:Parameter", NS):
        name = p.get("name", "")
        if not name.startswith(prefix):
            continue  # SSP 1.0: a binding applies only the names that carry its prefix
        typed = next((c for c in p if etree.QName(c).localname in _VALUE_TYPES), None)
        if typed is None:
            raise SspError(f"parameter '{name}' has a type cosim cannot set (Binary?)", shown, p.sourceline)
        out.append(SspParameter(name[len(prefix):], _value(etree.QName(typed).localname, typed.get("value"),
                                                           shown, p.sourceline, name), shown, p.sourceline))
    return out


@dataclass(frozen=True)
class _Place:
    """Where the description lies: ``base`` folder on disk, ``shown`` in messages."""

    base: Path
    shown: str
    archive: bool
    ssd: str

    def file(self, source: str, what: str, line: int | None) -> tuple[Path, str]:
        """The file a ``source`` URI names, and how messages show it."""
        rel = unquote(source.removeprefix("file:"))
        path = (self.base / rel).resolve()
        if self.archive and not path.is_relative_to(self.base.resolve()):
            raise SspError(f"{what} '{source}' lies outside the archive", self.ssd, line)
        return path, f"{self.shown}/{rel}"


def _bindings(element: etree._Element, at: _Place) -> list[SspParameter]:
    """Every value the ``<ParameterBindings>`` of an element give, in order."""
    out: list[SspParameter] = []
    for b in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        if b.find("ssd:ParameterMapping", NS) is not None:
            raise SspError("parameter mappings (.ssm) are not supported; bind the values directly",
                           at.ssd, b.sourceline)
        prefix = b.get("prefix", "")
        source = b.get("source")
        if source is not None:
            path, shown = at.file(source, "binding source", b.sourceline)
            out += _parameter_set(_parse(path, shown, "SystemStructureParameterValues.xsd"), shown, prefix)
        for inline in b.findall("ssd:ParameterValues/ssv:ParameterSet", NS):
            out += _parameter_set(inline, at.ssd, prefix)
    return out


def _component(c: etree._Element, at: _Place) -> SspComponent:
    name, source, kind = c.get("name", ""), c.get("source", ""), c.get("type")
    if kind is not None and kind not in _FMU_TYPES:
        raise SspError(f"component '{name}' is of type '{kind}'; cosim runs FMUs "
                       f"({', '.join(_FMU_TYPES)})", at.ssd, c.sourceline)
    fmu, _ = at.file(source, f"component '{name}': source", c.sourceline)
    if not fmu.is_file():
        raise SspError(f"component '{name}': FMU '{source}' not found "
                       f"{'in the archive' if at.archive else f'beside {at.ssd}'}", at.ssd, c.sourceline)
    connectors = {k.get("name", ""): k.get("kind", "") for k in c.findall("ssd:Connectors/ssd:Connector", NS)}
    return SspComponent(name, fmu, source, connectors, tuple(_bindings(c, at)), c.sourceline)


def _connection(c: etree._Element, comps: dict[str, SspComponent], ssd: str) -> SspConnection:
    start, end = c.get("startElement"), c.get("endElement")
    text = f"{start or '(system)'}.{c.get('startConnector')} -> {end or '(system)'}.{c.get('endConnector')}"
    if start is None or end is None:
        raise SspError(f"connection '{text}': connections to the system's own connectors are not supported; "
                       f"connect the components directly (or in the pipeline's connections)", ssd, c.sourceline)
    if len(c):
        raise SspError(f"connection '{text}': transformations on connections are not supported",
                       ssd, c.sourceline)
    conn = SspConnection(start, c.get("startConnector", ""), end, c.get("endConnector", ""), c.sourceline)
    for element, connector in ((conn.start_element, conn.start_connector), (conn.end_element, conn.end_connector)):
        if element not in comps:
            raise SspError(f"connection '{text}' names unknown component '{element}' "
                           f"(components: {', '.join(comps) or 'none'})", ssd, c.sourceline)
        if connector not in comps[element].connectors:
            raise SspError(f"connection '{text}': component '{element}' has no connector '{connector}' "
                           f"(connectors: {', '.join(comps[element].connectors) or 'none'})", ssd, c.sourceline)
    return conn


def _system_bindings(system: etree._Element, comps: dict[str, SspComponent], at: _Place) -> None:
    """Bindings of the system itself (``component.parameter`` names), added to the components.

    They come after the component's own bindings, so they win: in SSP a binding of an
    enclosing system overrides those of the elements inside it.
    """
    for p in _bindings(system, at):
        comp, dot, name = p.name.partition(".")
        if not dot or comp not in comps:
            raise SspError(f"system parameter '{p.name}' names no component "
                           f"(expected component.parameter; components: {', '.join(comps)})", p.file, p.line)
        c = comps[comp]
        comps[comp] = SspComponent(c.name, c.fmu, c.source, c.connectors,
                                   (*c.parameters, SspParameter(name, p.value, p.file, p.line)), c.line)


def read_ssp(path: str | Path) -> SspSystem:
    """The top-level system of an SSP archive or of a bare ``SystemStructure.ssd``.

    Parameters
    ----------
    path : str or Path
        An ``.ssp`` file (a zip archive), or an ``.ssd`` file whose FMUs and ``.ssv`` files
        lie beside it.

    Returns
    -------
    SspSystem

    Raises
    ------
    SspError
        A missing file, a file that is not a zip archive, XML that is not well-formed or
        breaks the schema, a connection naming an unknown component or connector, an
        element cosim does not support.
    """
    p = Path(path)
    if not p.is_file():
        raise SspError("file not found", str(p))
    if p.suffix.lower() == ".ssd":
        at, file = _Place(p.parent, str(p.parent), False, str(p)), p
    else:
        if not zipfile.is_zipfile(p):
            raise SspError(f"not an SSP archive (a zip file holding {SSD_NAME}); a bare description "
                           f"must be named *.ssd", str(p))
        at = _Place(_extract(p), str(p), True, f"{p}/{SSD_NAME}")
        file = at.base / SSD_NAME
    ssd = at.ssd
    root = _parse(file, ssd, "SystemStructureDescription.xsd")
    system = root.find("ssd:System", NS)
    assert system is not None  # required by the schema
    for tag, what in (("System", "nested systems"), ("SignalDictionaryReference", "signal dictionaries")):
        nested = system.find(f"ssd:Elements/ssd:{tag}", NS)
        if nested is not None:
            raise SspError(f"{what} are not supported (element '{nested.get('name')}')", ssd, nested.sourceline)
    comps: dict[str, SspComponent] = {}
    for c in system.findall("ssd:Elements/ssd:Component", NS):
        comp = _component(c, at)
        if comp.name in comps:
            raise SspError(f"component name '{comp.name}' used twice", ssd, c.sourceline)
        comps[comp.name] = comp
    _system_bindings(system, comps, at)
    conns = tuple(_connection(c, comps, ssd) for c in system.findall("ssd:Connections/ssd:Connection", NS))
    return SspSystem(ssd, system.get("name", ""), tuple(comps.values()), conns)
