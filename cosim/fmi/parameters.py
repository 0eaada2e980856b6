"""Checking and applying start and parameter values of any FMI type.

:func:`check_values` is the load-time check (every problem of every value, with the
variable's name, so that the pipeline can point at the key); :func:`set_start_values`
sets the converted values through the FMU's typed setters before initialisation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from cosim.errors import ConfigError

from .description import FmuInterface

_FLOAT = ("Real", "Float64", "Float32")
_INT = ("Integer", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64")
_INT_RANGE = {"Int8": (-2**7, 2**7 - 1), "UInt8": (0, 2**8 - 1), "Int16": (-2**15, 2**15 - 1),
              "UInt16": (0, 2**16 - 1), "Int32": (-2**31, 2**31 - 1), "Integer": (-2**31, 2**31 - 1),
              "UInt32": (0, 2**32 - 1), "Int64": (-2**63, 2**63 - 1), "UInt64": (0, 2**64 - 1)}


@dataclass(frozen=True)
class ValueProblem:
    """One value that cannot be set.

    Attributes
    ----------
    name : str
        The variable (the key under ``parameters:`` or ``start:``).
    message : str
        What is wrong, one line, without the FMU's name.
    """

    name: str
    message: str

    def __str__(self) -> str:
        return f"'{self.name}' is invalid: {self.message}"


class _Invalid(ValueError):
    pass


def _interface(description: Any) -> FmuInterface:
    return description.interface if hasattr(description, "interface") else description


def check_values(description: Any, values: Mapping[str, Any]) -> list[ValueProblem]:
    """Every problem of ``values`` for this FMU: unknown name, wrong type, outside min/max.

    Parameters
    ----------
    description : FmuDescription or FmuInterface
        From :func:`cosim.fmi.describe`.
    values : mapping
        Variable name -> value as written in the pipeline: a number for Float and
        Integer variables, ``true``/``false`` for Boolean, a number or an item name for
        Enumeration, text for String.

    Returns
    -------
    list of ValueProblem
        Empty when every value can be set; in the order of ``values``.
    """
    itf = _interface(description)
    problems = []
    for name, value in values.items():
        var = itf.settable.get(name)
        if var is None:
            valid = ", ".join(sorted(itf.settable)) or "none"
            problems.append(ValueProblem(name, f"{itf.model_name} has no parameter '{name}' (nor input); "
                                               f"valid: {valid}"))
            continue
        try:
            for converted in _elements(itf, var, value):
                _check_range(var, converted)
        except _Invalid as exc:
            problems.append(ValueProblem(name, str(exc)))
    return problems


def check_parameters(itf: FmuInterface, values: Mapping[str, Any], instance: str) -> None:
    """Raise the first problem of :func:`check_values` as a ConfigError naming the instance."""
    problems = check_values(itf, values)
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise ConfigError(f"FMU '{instance}' ({itf.model_name}): parameter {problems[0]}{more}")


def convert_value(var: Any, value: Any) -> Any:
    """``value`` as the Python value of the variable's FMI type.

    Raises
    ------
    ValueError
        The value does not fit the type (message names type and value).
    """
    kind = var.type
    if kind in _FLOAT:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _Invalid(f"{kind} variable needs a number, got {value!r}")
        return float(value)
    if kind in _INT:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
            raise _Invalid(f"{kind} variable needs an integer, got {value!r}")
        lo, hi = _INT_RANGE[kind]
        if not lo <= int(value) <= hi:
            raise _Invalid(f"{kind} variable cannot hold {int(value)} (range {lo}..{hi})")
        return int(value)
    if kind == "Enumeration":
        return _enumeration(var, value)
    if kind == "Boolean":
        if not isinstance(value, bool) and not (isinstance(value, int) and value in (0, 1)):
            raise _Invalid(f"Boolean variable needs true or false, got {value!r}")
        return bool(value)
    if kind == "String":
        if not isinstance(value, str):
            raise _Invalid(f"String variable needs text, got {value!r}")
        return value
    raise _Invalid(f"a {kind} variable cannot be set from a pipeline")


def _elements(itf: FmuInterface, var: Any, value: Any) -> list[Any]:
    # an FMI 3.0 array takes a list of all its elements (row-major), a scalar one value
    shape = itf.shapes.get(var.name)
    if shape is None:
        return [convert_value(var, value)]
    n = len(itf.element_names(var.name))
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise _Invalid(f"{var.type} array of {n} element(s) needs a list of {n} values (row-major), "
                       f"got {value!r}")
    return [convert_value(var, v) for v in value]


def _items(var: Any) -> dict[str, int]:
    declared = getattr(var, "declaredType", None)
    return {str(i.name): int(i.value) for i in (getattr(declared, "items", None) or [])}


def _enumeration(var: Any, value: Any) -> int:
    items = _items(var)
    names = ", ".join(f"{n} ({v})" for n, v in items.items()) or "none declared"
    if isinstance(value, str):
        if value not in items:
            raise _Invalid(f"Enumeration has no item {value!r}; items: {names}")
        return items[value]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
        raise _Invalid(f"Enumeration needs an item name or number, got {value!r}")
    if items and int(value) not in items.values():
        raise _Invalid(f"Enumeration has no item {int(value)}; items: {names}")
    return int(value)


def _bound(var: Any, attr: str) -> float | None:
    raw = getattr(var, attr, None)
    if raw is None:
        raw = getattr(getattr(var, "declaredType", None), attr, None)
    try:
        return None if raw is None else float(raw)
    except (TypeError, ValueError):
        return None


def _check_range(var: Any, value: Any) -> None:
    if isinstance(value, (str, bool)) or var.type == "Enumeration":
        return
    lo, hi = _bound(var, "min"), _bound(var, "max")
    if lo is not None and value < lo or hi is not None and value > hi:
        span = f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
        raise _Invalid(f"{value!r} is outside the declared range {span}")


# FMI type -> (ctypes element type, setter suffix); Enumerations go as Integer (2.0) / Int64 (3.0)
_C2 = {"Real": ("c_double", "Real"), "Integer": ("c_int", "Integer"), "Enumeration": ("c_int", "Integer"),
       "Boolean": ("c_int", "Boolean"), "String": ("c_char_p", "String")}
_C3 = {"Float64": ("c_double", "Float64"), "Float32": ("c_float", "Float32"), "Int8": ("c_int8", "Int8"),
       "UInt8": ("c_uint8", "UInt8"), "Int16": ("c_int16", "Int16"), "UInt16": ("c_uint16", "UInt16"),
       "Int32": ("c_int32", "Int32"), "UInt32": ("c_uint32", "UInt32"), "Int64": ("c_int64", "Int64"),
       "UInt64": ("c_uint64", "UInt64"), "Enumeration": ("c_int64", "Int64"), "Boolean": ("c_bool", "Boolean"),
       "String": ("c_char_p", "String")}


def set_start_values(call: Callable[..., int], component: Any, itf: FmuInterface,
                     values: Mapping[str, Any]) -> None:
    """Set parameters and start values of the instance ``component`` (instantiated, not yet
    initialized; not on the hot path): one typed setter call per variable, ``nValues`` its
    number of elements, strings UTF-8.

    ``call(function, *args)`` calls the FMI function of that name and raises above Warning
    (:meth:`cosim.fmi.library.FmuLibrary.call`; the Model Exchange slave's own).
    """
    import ctypes

    is3 = itf.fmi_version == "3.0"
    prefix, table = ("fmi3Set", _C3) if is3 else ("fmi2Set", _C2)
    for name, value in values.items():
        var = itf.settable[name]
        v = _elements(itf, var, value)
        ctype_name, suffix = table[var.type]
        if ctype_name == "c_char_p":
            v = [s.encode("utf-8") for s in v]
        arr = (getattr(ctypes, ctype_name) * len(v))(*v)
        vr = (ctypes.c_uint * 1)(var.valueReference)
        if is3:
            call(prefix + suffix, component, vr, ctypes.c_size_t(1), arr, ctypes.c_size_t(len(v)))
        else:
            call(prefix + suffix, component, vr, ctypes.c_size_t(1), arr)
