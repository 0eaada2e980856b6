"""FMU archives: content hash and safe, cached extraction.

An ``.fmu`` is a zip file.  Extraction goes to ``<cache>/extracted/<hash>/``,
keyed by the hash of the archive bytes, so every process that loads the same
FMU shares one folder; archive member names are never trusted (absolute paths,
drive letters and ``..`` are rejected before anything is written).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import zipfile
from pathlib import Path, PurePosixPath

from cosim.errors import FmuError

from .locations import cache_dir

_HASH_MEMO: dict[tuple[str, int, int], str] = {}


def fmu_hash(path: Path | str) -> str:
    """Content hash of an FMU file.

    Parameters
    ----------
    path : Path or str
        The ``.fmu`` file.

    Returns
    -------
    str
        The first 16 hex digits of the SHA-256 of the file bytes.
    """
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        raise FmuError(f"FMU '{p}' cannot be read: {exc.strerror}") from exc
    key = (str(p.resolve()), st.st_size, st.st_mtime_ns)
    cached = _HASH_MEMO.get(key)
    if cached is None:
        digest = hashlib.sha256()
        with open(p, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
        cached = digest.hexdigest()[:16]
        _HASH_MEMO[key] = cached
    return cached


def unsafe_members(zf: zipfile.ZipFile) -> list[str]:
    """Names of archive members that would escape the extraction folder."""
    bad = []
    for name in zf.namelist():
        posix = PurePosixPath(name.replace("\\", "/"))
        if (
            posix.is_absolute()
            or ".." in posix.parts
            or (posix.parts and ":" in posix.parts[0])
        ):
            bad.append(name)
    return bad


def extract_fmu(path: Path | str) -> Path:
    """Extract an FMU into the cache (once per content hash) and return the folder.

    Parameters
    ----------
    path : Path or str
        The ``.fmu`` file.

    Returns
    -------
    Path
        ``<cache>/extracted/<fmu_hash>/``, containing ``modelDescription.xml``.

    Raises
    ------
    FmuError
        If the file is not a zip archive or has a member outside the archive root.
    """
    p = Path(path)
    target = cache_dir() / "extracted" / fmu_hash(p)
    if (target / "modelDescription.xml").is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    try:
        zf = zipfile.ZipFile(p)
    except (zipfile.BadZipFile, OSError) as exc:
        raise FmuError(f"FMU '{p}' is not a valid zip archive: {exc}") from exc
    with zf:
        bad = unsafe_members(zf)
        if bad:
            raise FmuError(f"FMU '{p}' has unsafe archive paths: {', '.join(bad[:5])}")
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}-", dir=target.parent))
        try:
            zf.extractall(tmp)
            if not (tmp / "modelDescription.xml").is_file():
                raise FmuError(f"FMU '{p}' has no modelDescription.xml")
            try:
                os.replace(tmp, target)
            except OSError:
                # Another process extracted the same FMU first: keep theirs.
                if not (target / "modelDescription.xml").is_file():
                    raise
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
    return target
