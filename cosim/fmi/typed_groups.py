"""Which FMI function sets or gets each typed port element, for the C stepper's typed groups.

A port buffer is float64; its leading Float64 scalars go through one SetReal/GetReal
(SetFloat64/GetFloat64) call, every other element through one call per FMI type,
converted in ``csrc/stepper.c`` (:class:`~cosim.fmi.stepper.TypedGroup`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cosim.errors import FmuError

from .stepper import TypedGroup

# FMI type -> (element type code of csrc/stepper.c, function suffix), per FMI version;
# FMI 2.0 Enumerations are set and got as Integer, FMI 3.0 ones as Int64
_FMI2_TYPES = {"Real": (0, "Real"), "Integer": (6, "Integer"), "Enumeration": (6, "Integer"),
               "Boolean": (10, "Boolean")}
_FMI3_TYPES = {"Float64": (0, "Float64"), "Float32": (1, "Float32"), "Int8": (2, "Int8"), "UInt8": (3, "UInt8"),
               "Int16": (4, "Int16"), "UInt16": (5, "UInt16"), "Int32": (6, "Int32"), "UInt32": (7, "UInt32"),
               "Int64": (8, "Int64"), "UInt64": (9, "UInt64"), "Enumeration": (8, "Int64"),
               "Boolean": (11, "Boolean")}
_FLOAT64 = ("Real", "Float64")


def leading_float64(types: list[str], names: list[str] | None = None,
                    elements: Mapping[str, tuple[str, int]] | None = None) -> int:
    """How many leading elements are Float64 (Real) scalars: the one-call part of a buffer.

    ``elements`` (element name -> (array variable, index)) marks FMI 3.0 array elements,
    which are set and got with their array's value reference in a typed group instead.
    """
    n = 0
    while n < len(types) and types[n] in _FLOAT64 and not (elements and names and names[n] in elements):
        n += 1
    return n


def typed_groups(dll: Any, fmi_version: str, instance_name: str, names: list[str], types: list[str],
                 refs: list[int], first: int, verb: str,
                 elements: Mapping[str, tuple[str, int]] | None = None,
                 ) -> list[tuple[TypedGroup, int, Any, list[int]]]:
    """One setter (``verb="Set"``) or getter (``"Get"``) call per FMI type, for elements ``first:``.

    An FMI 3.0 array variable (its elements named in ``elements``, consecutive and in
    row-major order in the buffer) is one value reference of the call and as many values
    as it has elements: the call's ``nValues`` counts elements, ``nValueReferences`` variables.

    Parameters
    ----------
    dll : ctypes.CDLL
        The FMU's library (fresh function objects are taken from it).
    names, types, refs : list
        Variable name, FMI type and value reference of every element of the buffer.

    Returns
    -------
    list of (TypedGroup, int, function, list of int)
        The group, its element type code of ``csrc/stepper.c``, the FMI function and the
        value references (one per variable, fewer than elements when there are arrays), in
        the order the calls are made.
    """
    is3 = fmi_version.startswith("3")
    table = _FMI3_TYPES if is3 else _FMI2_TYPES
    prefix = "fmi3" if is3 else "fmi2"
    by_type: dict[str, list[int]] = {}
    for pos in range(first, len(names)):
        by_type.setdefault(types[pos], []).append(pos)
    out = []
    for fmi_type, positions in by_type.items():
        if fmi_type not in table:
            raise FmuError(f"FMU '{instance_name}': variable '{names[positions[0]]}' has type "
                           f"{fmi_type}, which FMI {fmi_version} does not define")
        kind, suffix = table[fmi_type]
        function = f"{prefix}{verb}{suffix}"
        group = TypedGroup(fmi_type, function, tuple(names[p] for p in positions), tuple(positions))
        vrs = [refs[p] for p in positions if not (elements and names[p] in elements and elements[names[p]][1] > 0)]
        out.append((group, kind, dll[function], vrs))
    return out
