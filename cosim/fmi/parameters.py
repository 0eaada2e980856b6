"""Checking and applying parameter values of any FMI type."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cosim.errors import ConfigError

from .description import FmuInterface

_FLOAT = ("Real", "Float64", "Float32")
_INT = ("Integer", "Enumeration", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
        "Int64", "UInt64")


def check_parameters(itf: FmuInterface, values: Mapping[str, Any], instance: str) -> None:
    """Reject unknown names and values that cannot be converted to the variable type.

    Raises
    ------
    ConfigError
        Naming the instance, the parameter and the valid names.
    """
    for name, value in values.items():
        var = itf.settable.get(name)
        if var is None:
            valid = ", ".join(sorted(itf.settable)) or "none"
            raise ConfigError(f"FMU '{instance}' ({itf.model_name}) has no parameter '{name}'; "
                              f"valid: {valid}")
        _convert(var, value, instance)


def _convert(var: Any, value: Any, instance: str) -> Any:
    kind = var.type
    where = f"FMU '{instance}': parameter '{name_of(var)}' ({kind})"
    if kind in _FLOAT:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where} needs a number, got {value!r}")
        return float(value)
    if kind in _INT:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
            raise ConfigError(f"{where} needs an integer, got {value!r}")
        return int(value)
    if kind == "Boolean":
        if not isinstance(value, (bool, int)) or value not in (0, 1):
            raise ConfigError(f"{where} needs true/false, got {value!r}")
        return bool(value)
    if kind == "String":
        if not isinstance(value, str):
            raise ConfigError(f"{where} needs a string, got {value!r}")
        return value
    raise ConfigError(f"{where}: type {kind} cannot be set from a pipeline")


def name_of(var: Any) -> str:
    return str(var.name)


def apply_parameters(fmu: Any, itf: FmuInterface, values: Mapping[str, Any]) -> None:
    """Set parameters through FMPy's typed setters (not on the hot path).

    Parameters
    ----------
    fmu : fmpy.fmi2.FMU2Slave or fmpy.fmi3.FMU3Slave
        Instantiated, not yet initialized.
    """
    is3 = itf.fmi_version == "3.0"
    for name, value in values.items():
        var = itf.settable[name]
        v = _convert(var, value, fmu.instanceName)
        vr = [var.valueReference]
        kind = var.type
        if not is3:
            setter = {"Real": fmu.setReal, "Integer": fmu.setInteger, "Enumeration": fmu.setInteger,
                      "Boolean": fmu.setBoolean, "String": fmu.setString}[kind]
        else:
            setter = getattr(fmu, "set" + ("Int64" if kind == "Enumeration" else kind))
        setter(vr, [v])
