"""Where plant sources and built FMUs live.

``COSIM_FMUS`` overrides the plant source folder (default: the ``fmus/`` folder
found above this package); ``COSIM_CACHE`` overrides the cache folder (default:
``<repo>/.fmu-cache/``).
"""

from __future__ import annotations

import os
from pathlib import Path

from cosim.errors import FmuError


def _repo_root() -> Path | None:
    for parent in Path(__file__).resolve().parents:
        if (parent / "fmus").is_dir():
            return parent
    return None


def fmus_dir() -> Path:
    """The folder holding one sub-folder of C sources per plant."""
    env = os.environ.get("COSIM_FMUS")
    if env:
        return Path(env).resolve()
    root = _repo_root()
    if root is None:
        raise FmuError("no fmus/ folder found above the cosim package; set COSIM_FMUS")
    return root / "fmus"


def cache_dir() -> Path:
    """The folder for built FMUs and extracted archives (created on demand)."""
    env = os.environ.get("COSIM_CACHE")
    if env:
        path = Path(env).resolve()
    else:
        root = _repo_root()
        path = (root / ".fmu-cache") if root is not None else Path.home() / ".cache" / "cosim"
    path.mkdir(parents=True, exist_ok=True)
    return path
