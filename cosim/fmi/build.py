"""Build our plants (C sources under ``fmus/<Model>/``) into FMUs.

One binary serves every interface the runtime has (Co-Simulation and Model
Exchange); ``modelDescription.xml`` says which ones the FMU declares: a
``<CoSimulation>`` element, a ``<ModelExchange>`` element, or both (then with
the same ``modelIdentifier``).  When Model Exchange is declared, the number of
state derivatives and event indicators in the XML is written into
``fmu_identity.h`` and checked against ``MODEL_NX`` / ``MODEL_NZ`` at compile
time, so a plant whose XML and equations disagree does not build.

A plant folder holds ``modelDescription.xml`` (FMI 2.0 or 3.0) and ``sources/``
(``model.h``, ``model.c``); an optional ``sources.txt`` lists further files,
relative to ``fmus/``, to copy into ``sources/`` (e.g. the equations of another
plant).  The runtime in ``fmus/common/`` is added, plus a generated
``fmu_identity.h``; everything is compiled with the system C compiler
(``$CC``, default ``gcc``) against the FMI headers that ship with FMPy and
zipped with ``sources/`` kept.  The result is cached as
``<cache>/builds/<Model>-<hash>.fmu`` keyed by the hash of all inputs; it is
written to a temporary file and moved into place, so concurrent processes may
build the same plant safely.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from cosim import native
from cosim.errors import FmuError

from .locations import cache_dir, fmus_dir

BUILDER_VERSION = "2"
CFLAGS = native.CFLAGS
_RUNTIME = ["plant.h", "plant.c"]
_GLUE = {"2": ["fmi2_instance.h", "fmi2_plant.c", "fmi2_model_exchange.c"],
         "3": ["fmi3_instance.h", "fmi3_plant.c", "fmi3_model_exchange.c"]}
_PLATFORM = {"2": "linux64", "3": "x86_64-linux"}
_ZIP_DATE = (2020, 1, 1, 0, 0, 0)


def list_models() -> list[str]:
    """Names of the plants under ``fmus/`` (folders with a ``modelDescription.xml``)."""
    root = fmus_dir()
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if (p / "modelDescription.xml").is_file())


def _fmi_headers() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


@dataclass(frozen=True)
class _Description:
    """What the builder reads from a plant's modelDescription.xml."""

    major: str  # "2" or "3"
    identifier: str  # modelIdentifier shared by the declared interfaces
    token: str  # guid (2.0) / instantiationToken (3.0)
    model_exchange: bool  # a <ModelExchange> element is declared
    derivatives: int  # variables with a derivative attribute
    event_indicators: int  # numberOfEventIndicators (2.0) / <EventIndicator> count (3.0)


def _read_description(xml: bytes, model: str) -> _Description:
    where = f"fmus/{model}/modelDescription.xml"
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise FmuError(f"{where}: {exc}") from exc
    version = root.get("fmiVersion", "")
    major = version.split(".")[0]
    if major not in _GLUE:
        raise FmuError(f"{where}: unsupported fmiVersion '{version}'")
    interfaces = [e for e in (root.find("CoSimulation"), root.find("ModelExchange")) if e is not None]
    identifiers = {e.get("modelIdentifier", "") for e in interfaces}
    if not interfaces or "" in identifiers:
        raise FmuError(f"{where}: no CoSimulation or ModelExchange element with a modelIdentifier")
    if len(identifiers) > 1:
        raise FmuError(f"{where}: CoSimulation and ModelExchange must share one modelIdentifier "
                       f"(one binary serves both), got {', '.join(sorted(identifiers))}")
    token = root.get("guid") if major == "2" else root.get("instantiationToken")
    if not token:
        raise FmuError(f"{where}: no guid / instantiationToken")
    variables = root.find("ModelVariables")
    if major == "2":
        derivatives = sum(1 for r in root.iterfind("ModelVariables/ScalarVariable/Real") if r.get("derivative"))
        indicators = int(root.get("numberOfEventIndicators", "0"))
    else:
        derivatives = sum(1 for v in (variables if variables is not None else []) if v.get("derivative"))
        indicators = len(root.findall("ModelStructure/EventIndicator"))
    return _Description(major, identifiers.pop(), token, root.find("ModelExchange") is not None,
                        derivatives, indicators)


def _collect(model: str) -> tuple[bytes, dict[str, bytes], str, str]:
    """Read a plant folder: (modelDescription bytes, sources by name, major, identifier)."""
    root = fmus_dir()
    folder = root / model
    xml_path = folder / "modelDescription.xml"
    if not xml_path.is_file():
        raise FmuError(f"unknown model '{model}'; models under {root}: {', '.join(list_models()) or 'none'}")
    xml = xml_path.read_bytes()
    desc = _read_description(xml, model)
    major, identifier = desc.major, desc.identifier
    sources: dict[str, bytes] = {}
    for name in _RUNTIME + _GLUE[major]:
        sources[name] = (root / "common" / name).read_bytes()
    extra = folder / "sources.txt"
    if extra.is_file():
        for line in extra.read_text().splitlines():
            line = line.split("#", 1)[0].strip()
            if line:
                path = (root / line).resolve()
                if not path.is_file():
                    raise FmuError(f"fmus/{model}/sources.txt: '{line}' not found")
                sources[path.name] = path.read_bytes()
    if (folder / "sources").is_dir():
        for path in sorted((folder / "sources").iterdir()):
            if path.suffix in (".c", ".h"):
                sources[path.name] = path.read_bytes()
    define = "MODEL_GUID" if major == "2" else "MODEL_TOKEN"
    identity = (
        "/* generated by cosim.fmi.build from modelDescription.xml */\n"
        f'#define MODEL_IDENTIFIER_STRING "{identifier}"\n'
        f'#define {define} "{desc.token}"\n'
    )
    if desc.model_exchange:
        identity += (f"#define MODEL_XML_DERIVATIVES {desc.derivatives}\n"
                     f"#define MODEL_XML_EVENT_INDICATORS {desc.event_indicators}\n")
    sources["fmu_identity.h"] = identity.encode()
    return xml, sources, major, identifier


def _source_hash(xml: bytes, sources: dict[str, bytes], compiler: str) -> str:
    digest = hashlib.sha256()
    for part in (BUILDER_VERSION, compiler, " ".join(CFLAGS), sys.platform):
        digest.update(part.encode() + b"\0")
    digest.update(xml + b"\0")
    for name in sorted(sources):
        digest.update(name.encode() + b"\0" + sources[name] + b"\0")
    return digest.hexdigest()[:16]


def _zip_add(zf: zipfile.ZipFile, name: str, data: bytes) -> None:
    info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o644 << 16
    zf.writestr(info, data)


def compile_shared(sources: list[Path], includes: list[Path], library: Path, what: str) -> None:
    """Compile C sources into the shared library ``library`` (:func:`cosim.native.compile_shared`).

    Raises
    ------
    FmuError
        Compiler missing or failed (with the end of its output), naming ``what``.
    """
    native.compile_shared(sources, includes, library, what, CFLAGS, FmuError)


def build_fmu(model: str, force: bool = False) -> Path:
    """Build (or fetch from the cache) the FMU of a plant under ``fmus/``.

    Parameters
    ----------
    model : str
        Plant folder name, e.g. ``"MassSpringDamper"``.
    force : bool
        Recompile even when a cached FMU with the same source hash exists.

    Returns
    -------
    Path
        ``<cache>/builds/<model>-<source hash>.fmu``.

    Raises
    ------
    FmuError
        Unknown model, bad modelDescription.xml or a compiler error (with its output).
    """
    xml, sources, major, identifier = _collect(model)
    compiler = native.compiler()
    out_dir = cache_dir() / "builds"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{model}-{_source_hash(xml, sources, compiler)}.fmu"
    if target.is_file() and not force:
        return target
    with tempfile.TemporaryDirectory(prefix=f"build-{model}-") as tmp:
        src = Path(tmp) / "sources"
        src.mkdir()
        for name, data in sources.items():
            (src / name).write_bytes(data)
        library = Path(tmp) / f"{identifier}.so"
        compile_shared([src / n for n in sorted(sources) if n.endswith(".c")],
                       [src, _fmi_headers()], library, model)
        fd, tmp_fmu = tempfile.mkstemp(prefix=f".{model}-", suffix=".fmu.tmp", dir=out_dir)
        try:
            with os.fdopen(fd, "wb") as f, zipfile.ZipFile(f, "w") as zf:
                _zip_add(zf, "modelDescription.xml", xml)
                for name in sorted(sources):
                    _zip_add(zf, f"sources/{name}", sources[name])
                _zip_add(zf, f"binaries/{_PLATFORM[major]}/{identifier}.so", library.read_bytes())
            os.replace(tmp_fmu, target)
        finally:
            if os.path.exists(tmp_fmu):
                os.unlink(tmp_fmu)
    return target


def build_all(force: bool = False, models: Sequence[str] | None = None) -> list[Path]:
    """Build every plant under ``fmus/`` (or ``models``), one compiler per core at a time.

    Returns the FMU paths in model order. Where several fail, the first in model
    order is raised, as a build one after another would raise it.
    """
    names = list(models) if models is not None else list_models()
    if len(names) < 2:
        return [build_fmu(m, force=force) for m in names]
    with ThreadPoolExecutor(max_workers=min(len(names), os.cpu_count() or 1)) as pool:
        futures = [pool.submit(build_fmu, m, force) for m in names]
    return [f.result() for f in futures]


def resolve_fmu(ref: str, base_dir: Path | None = None) -> Path:
    """Turn an FMU reference into the path of a ``.fmu`` file.

    Parameters
    ----------
    ref : str
        A plant name under ``fmus/`` (built on demand) or a path to a ``.fmu``.
    base_dir : Path, optional
        Folder that relative paths are resolved against (default: the working directory).

    Raises
    ------
    FmuError
        If ``ref`` is neither a known plant nor an existing ``.fmu`` file.
    """
    models = list_models()
    if ref in models:
        return build_fmu(ref)
    path = Path(ref).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if path.is_file():
        return path.resolve()
    raise FmuError(
        f"FMU '{ref}' not found: not a model under {fmus_dir()} "
        f"(known: {', '.join(models) or 'none'}) and no file {path}"
    )
