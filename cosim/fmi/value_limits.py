"""Load-time checks of one value given to an FMU variable: name, type, finiteness, integer range.

Kept apart from :mod:`cosim.fmi.parameters` (which converts and applies values) so that
the pipeline can check every value against the model description without loading the
FMU's library. Decisions:

- NaN is never a valid value of an FMU variable;
- +inf / -inf are accepted for a Real (Float32/64) variable only where the description
  declares that bound itself infinite (``max="INF"`` / ``min="-INF"``), since C code
  written for finite values rarely survives an infinite one;
- an integer must fit the C type of the FMI type: ``Integer`` and ``Enumeration`` of FMI
  2.0 are ``int`` (int32); FMI 3.0 IntN/UIntN are their fixed widths (a value that does
  not fit would wrap silently in the ctypes conversion).
"""

from __future__ import annotations

import math
from typing import Any

from cosim.errors import ConfigError

from .model_description import FmuDescription
from .parameters import check_parameters

_FLOAT = ("Real", "Float64", "Float32")
_RANGES = {
    "Int8": (-2**7, 2**7 - 1), "UInt8": (0, 2**8 - 1), "Int16": (-2**15, 2**15 - 1), "UInt16": (0, 2**16 - 1),
    "Int32": (-2**31, 2**31 - 1), "UInt32": (0, 2**32 - 1), "Int64": (-2**63, 2**63 - 1),
    "UInt64": (0, 2**64 - 1),
}


def integer_range(kind: str, fmi_version: str) -> tuple[int, int] | None:
    """Smallest and largest value of an FMI integer type (None for other types)."""
    if kind in ("Integer", "Enumeration"):
        return _RANGES["Int32"] if fmi_version.startswith("2") or kind == "Integer" else _RANGES["Int64"]
    return _RANGES.get(kind)


def _declared_infinite(bound: Any, sign: float) -> bool:
    try:
        return float(bound) == sign * math.inf
    except (TypeError, ValueError):
        return False


def check_value(description: FmuDescription, name: str, value: Any, instance: str) -> None:
    """Reject a value that the variable ``name`` of this FMU cannot take.

    Parameters
    ----------
    description : FmuDescription
        From :func:`~cosim.fmi.describe`.
    name : str
        A settable variable (parameter or input).
    value : Any
        As written in the pipeline.
    instance : str
        Component name, for the message.

    Raises
    ------
    ConfigError
        Unknown name, wrong type, NaN, an infinity the variable does not declare, or an
        integer outside its C type; the message names the instance and the variable.
    """
    itf = description.interface
    check_parameters(itf, {name: value}, instance)
    var = itf.settable[name]
    where = f"FMU '{instance}': parameter '{name}' ({var.type})"
    if var.type in _FLOAT and isinstance(value, (int, float)) and not isinstance(value, bool):
        v = float(value)
        if math.isnan(v):
            raise ConfigError(f"{where} must be a finite number, got nan")
        if math.isinf(v) and not _declared_infinite(getattr(var, "max" if v > 0 else "min", None), math.copysign(1, v)):
            raise ConfigError(f"{where} must be a finite number, got {v} (the FMU declares no infinite bound)")
    bounds = integer_range(var.type, itf.fmi_version)
    if bounds is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
        lo, hi = bounds
        if not lo <= value <= hi:
            raise ConfigError(f"{where} must lie in {lo}..{hi} (its C type), got {value}")
