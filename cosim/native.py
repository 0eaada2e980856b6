"""The C code cosim compiles itself: where it is cached and how it is built.

These are compiled with ``$CC`` (default gcc) on first use: our plants' FMUs
(:mod:`cosim.fmi.build`), the stepper and its call module (:mod:`cosim.fmi.stepper`),
the member-axis kernels (:mod:`cosim.blocks.member_c`), the gain kernel
(:mod:`cosim.blocks.linear_c`) and the ensemble's recording copy
(:mod:`cosim.master.recording_c`). They share one
cache folder and one compile step, here, below every layer (``cosim.blocks`` and
``cosim.fmi`` may not import each other).

``COSIM_CACHE`` overrides the cache folder (default: ``<repo>/.fmu-cache/`` where the
package sits in a checkout with ``fmus/``, else ``~/.cache/cosim``).
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import shlex
import subprocess
import sysconfig
import tempfile
from pathlib import Path
from types import ModuleType
from typing import Sequence

from cosim.errors import CosimError

CFLAGS = ("-O2", "-shared", "-fPIC", "-std=c99", "-Wall")


def repo_root() -> Path | None:
    """The checkout holding this package and a ``fmus/`` folder, or None when installed."""
    for parent in Path(__file__).resolve().parents:
        if (parent / "fmus").is_dir():
            return parent
    return None


def cache_dir() -> Path:
    """The folder for built FMUs, libraries and extracted archives (created on demand)."""
    env = os.environ.get("COSIM_CACHE")
    if env:
        path = Path(env).resolve()
    else:
        root = repo_root()
        path = (root / ".fmu-cache") if root is not None else Path.home() / ".cache" / "cosim"
    path.mkdir(parents=True, exist_ok=True)
    return path


def compiler() -> str:
    """The C compiler command (``$CC``, default gcc)."""
    return os.environ.get("CC", "gcc")


def compile_shared(sources: Sequence[Path], includes: Sequence[Path], library: Path, what: str,
                   flags: Sequence[str] = CFLAGS, error: type[CosimError] = CosimError) -> None:
    """Compile C sources into the shared library ``library``.

    Raises
    ------
    CosimError
        (of class ``error``) Compiler missing or failed (with the end of its output), naming ``what``.
    """
    cc = compiler()
    cmd = [*shlex.split(cc), *flags, *(f"-I{i}" for i in includes), "-o", str(library)]
    cmd += [str(s) for s in sources] + ["-lm"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    except FileNotFoundError as exc:
        raise error(f"cannot build '{what}': C compiler '{cc}' not found") from exc
    if proc.returncode != 0:
        raise error(f"cannot build '{what}': compiler failed:\n{proc.stderr.strip()[-3000:]}")


def cached_library(source: Path, stem: str, what: str, flags: Sequence[str] = CFLAGS,
                   includes: Sequence[Path] = (), key: bytes = b"",
                   error: type[CosimError] = CosimError) -> Path:
    """The shared library built from one C file, ``<cache>/builds/<stem>-<hash>.so``.

    Built once per hash of the source, the compiler, the flags and ``key`` (anything
    else the binary depends on), written atomically: concurrent first uses in several
    processes each compile into a temporary file and the last rename wins, never a
    half-written library.
    """
    digest = hashlib.sha256(b"\0".join([source.read_bytes(), compiler().encode(),
                                        " ".join(flags).encode(), key])).hexdigest()[:16]
    out_dir = cache_dir() / "builds"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{stem}-{digest}.so"
    if target.is_file():
        return target
    fd, tmp = tempfile.mkstemp(prefix=f".{stem}-", suffix=".so", dir=out_dir)
    os.close(fd)
    try:
        compile_shared([source], includes, Path(tmp), what, flags, error)
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target


def extension_module(source: Path, name: str, what: str, flags: Sequence[str] = CFLAGS,
                     error: type[CosimError] = CosimError) -> ModuleType:
    """Build (once per source hash) and import the CPython extension module ``name`` of one C file.

    A call into such a module costs a fraction of a microsecond (ctypes costs several),
    which matters for kernels called once per communication step. The build is keyed by
    the interpreter's extension suffix too.
    """
    target = cached_library(source, name, what, flags, [Path(sysconfig.get_paths()["include"])],
                            str(sysconfig.get_config_var("EXT_SUFFIX")).encode(), error)
    loader = importlib.machinery.ExtensionFileLoader(name, str(target))
    spec = importlib.util.spec_from_file_location(name, str(target), loader=loader)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module
