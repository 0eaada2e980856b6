"""What the master needs to know about an FMU, read once from its modelDescription."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cosim.errors import ConfigError, FmuError

_REAL_TYPES = ("Real", "Float64")
_SETTABLE = ("parameter", "structuralParameter", "input")
SUPPORTED = "cosim runs FMI 2.0 and 3.0 Co-Simulation and Model Exchange"


@dataclass(frozen=True)
class FmuInterface:
    """Ports, units and capabilities of a Co-Simulation FMU.

    Attributes
    ----------
    model_name, fmi_version, model_identifier, token
        From the model description; ``fmi_version`` is ``"2.0"`` or ``"3.0"``,
        ``token`` is the GUID (FMI 2.0) or instantiation token (FMI 3.0).
    input_names, output_names : list of str
        Real / Float64 scalar variables with causality input / output, declared order.
    input_refs, output_refs : list of int
        Their value references.
    units : dict
        Variable name -> unit string ('' if none), for every variable.
    start_values : dict
        Declared start values (float) of the inputs and outputs that have one.
    can_rollback : bool
        ``canGetAndSetFMUstate``.
    output_feedthrough : bool
        True if any output depends on any input (missing ``dependencies`` = all).
    default_step : float or None
        ``DefaultExperiment/@stepSize`` in s.
    settable : dict
        Name -> FMPy variable, for every parameter and input that can be set.
    unported : tuple of str
        Inputs and outputs that cannot be ports yet (not Float64 scalars), as
        ``"name (Type causality)"``; their start values can still be set.
    default_tolerance : float or None
        ``DefaultExperiment/@tolerance`` (relative).
    """

    model_name: str
    fmi_version: str
    model_identifier: str
    token: str
    input_names: list[str]
    output_names: list[str]
    input_refs: list[int]
    output_refs: list[int]
    units: dict[str, str]
    start_values: dict[str, float]
    can_rollback: bool
    output_feedthrough: bool
    default_step: float | None
    settable: dict[str, Any] = field(repr=False)
    unported: tuple[str, ...] = ()
    default_tolerance: float | None = None


def _unit(variable: Any) -> str:
    if getattr(variable, "unit", None):
        return str(variable.unit)
    declared = getattr(variable, "declaredType", None)
    if declared is not None and getattr(declared, "unit", None):
        return str(declared.unit)
    return ""


def read_interface(md: Any, where: str, kind: str = "co_simulation") -> FmuInterface:
    """Build an :class:`FmuInterface` from an FMPy ``ModelDescription``.

    Parameters
    ----------
    md : fmpy.model_description.ModelDescription
    where : str
        Name of the FMU for error messages.
    kind : {"co_simulation", "model_exchange"}
        The interface whose identifier and capabilities are read.
    """
    version = str(md.fmiVersion)
    impl = md.coSimulation if kind == "co_simulation" else md.modelExchange
    if impl is None or not (version.startswith("2.") or version.startswith("3.")):
        raise ConfigError(f"FMU '{where}' offers {offered(md)}; {SUPPORTED}")
    inputs = [v for v in md.modelVariables if v.causality == "input" and _is_port(v)]
    outputs = [v for v in md.modelVariables if v.causality == "output" and _is_port(v)]
    unported = tuple(f"{v.name} ({v.type}{'[]' if v.dimensions else ''} {v.causality})"
                     for v in md.modelVariables if v.causality in ("input", "output") and not _is_port(v))
    start = {}
    for v in inputs + outputs:
        if v.start is not None:
            start[v.name] = float(v.start)
    input_set = {id(v) for v in md.modelVariables if v.causality == "input"}
    feedthrough = False
    for unknown in md.outputs:
        deps = unknown.dependencies
        if deps is None:
            feedthrough = feedthrough or bool(input_set)
        elif any(id(d) in input_set for d in deps):
            feedthrough = True
    step = md.defaultExperiment.stepSize if md.defaultExperiment is not None else None
    tol = md.defaultExperiment.tolerance if md.defaultExperiment is not None else None
    token = md.guid if version.startswith("2.") else md.instantiationToken
    return FmuInterface(
        model_name=str(md.modelName),
        fmi_version="2.0" if version.startswith("2.") else "3.0",
        model_identifier=impl.modelIdentifier,
        token=str(token),
        input_names=[v.name for v in inputs],
        output_names=[v.name for v in outputs],
        input_refs=[int(v.valueReference) for v in inputs],
        output_refs=[int(v.valueReference) for v in outputs],
        units={v.name: _unit(v) for v in md.modelVariables},
        start_values=start,
        can_rollback=bool(impl.canGetAndSetFMUstate),
        output_feedthrough=feedthrough,
        default_step=float(step) if step is not None else None,
        settable={v.name: v for v in md.modelVariables if v.causality in _SETTABLE},
        unported=unported,
        default_tolerance=float(tol) if tol is not None else None,
    )


def _is_port(v: Any) -> bool:
    return v.type in _REAL_TYPES and not v.dimensions


def offered(md: Any) -> str:
    """What an FMU offers, e.g. ``FMI 3.0 Model Exchange and Scheduled Execution``."""
    kinds = [label for attr, label in (("coSimulation", "Co-Simulation"), ("modelExchange", "Model Exchange"),
                                       ("scheduledExecution", "Scheduled Execution"))
             if getattr(md, attr, None) is not None]
    return f"FMI {md.fmiVersion} " + (" and ".join(kinds) or "no interface")
