"""Where plant sources and built FMUs live.

``COSIM_FMUS`` overrides the plant source folder (default: the ``fmus/`` folder
found above this package); ``COSIM_CACHE`` overrides the cache folder (default:
``<repo>/.fmu-cache/``).
"""

from __future__ import annotations

import os
from pathlib import Path

from cosim.errors import FmuError
from cosim.native import cache_dir, repo_root

__all__ = ["cache_dir", "fmus_dir"]


def fmus_dir() -> Path:
    """The folder holding one sub-folder of C sources per plant."""
    env = os.environ.get("COSIM_FMUS")
    if env:
        return Path(env).resolve()
    root = repo_root()
    if root is None:
        raise FmuError("no fmus/ folder found above the cosim package; set COSIM_FMUS")
    return root / "fmus"
