"""The compiled copy of the ensemble's recording (``csrc/recording.c``), built on first use.

``record(values, idx, table, row)`` copies the recorded bus columns ``values[:, idx]`` of
every member into ``table[:, row, :]`` of the member-major table (see
:class:`~cosim.master.ensemble_parts.Recording`). Built by
:func:`cosim.native.extension_module` into the cache folder, keyed by the source hash.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from cosim import native

_SOURCE = Path(__file__).with_name("csrc") / "recording.c"
_LIB: ModuleType | None = None


def library() -> ModuleType:
    """The extension module ``_recording`` (built once per source hash)."""
    global _LIB
    if _LIB is None:
        _LIB = native.extension_module(_SOURCE, "_recording", "ensemble recording")
    return _LIB
