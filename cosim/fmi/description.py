"""What the master needs to know about an FMU, read once from its modelDescription."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cosim.errors import ConfigError, FmuError

_REAL_TYPES = ("Real", "Float64")
# every type carried on the float64 bus: integers exactly up to 2**53, Booleans as 0/1
PORT_TYPES = ("Real", "Float64", "Float32", "Integer", "Enumeration", "Boolean", "Int8", "UInt8",
              "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64")
_SETTABLE = ("parameter", "structuralParameter", "input")
SUPPORTED = "cosim runs FMI 2.0 and 3.0 Co-Simulation and Model Exchange"


def start_number(v: Any) -> float | None:
    """A variable's declared start value as the float64 the bus carries, None if it has none.

    Booleans are 1.0 / 0.0; String, Binary and Clock variables have no number.
    """
    raw = getattr(v, "start", None)
    if raw is None or v.type not in PORT_TYPES:
        return None
    if v.type == "Boolean":
        return 1.0 if str(raw).strip().lower() in ("true", "1") else 0.0
    try:
        return float(raw)
    except (TypeError, ValueError):
        return None


@dataclass(frozen=True)
class FmuInterface:
    """Ports, units and capabilities of a Co-Simulation FMU.

    Attributes
    ----------
    model_name, fmi_version, model_identifier, token
        From the model description; ``fmi_version`` is ``"2.0"`` or ``"3.0"``,
        ``token`` is the GUID (FMI 2.0) or instantiation token (FMI 3.0).
    input_names, output_names : list of str
        Port elements with causality input / output of a type in :data:`PORT_TYPES`:
        the Float64 (Real) scalars first, then the others, each in declared order (the C
        stepper sets and gets the Float64 scalars in one call, the others in typed groups).
        An FMI 3.0 array variable ``y`` of ``n`` elements is the elements ``y[0]`` ..
        ``y[n-1]`` (row-major), consecutive, among the others.
    input_refs, output_refs : list of int
        Their value references (an array's elements all carry the array's).
    input_types, output_types : tuple of str
        Their FMI types (``Real``, ``Integer``, ``Boolean``, ``Int8``, ...).
    units : dict
        Variable name -> unit string ('' if none), for every variable.
    start_values : dict
        Declared start values (float; Booleans 1.0/0.0) of the inputs and outputs that have one.
    can_rollback : bool
        ``canGetAndSetFMUstate``.
    output_feedthrough : bool
        True if any output depends on any input (missing ``dependencies`` = all).
    default_step : float or None
        ``DefaultExperiment/@stepSize`` in s.
    settable : dict
        Name -> FMPy variable, for every parameter and input that can be set.
    unported : tuple of str
        Inputs and outputs that cannot be ports (String, Binary, Clock, arrays), as
        ``"name (Type causality)"``; their start values can still be set.
    default_tolerance : float or None
        ``DefaultExperiment/@tolerance`` (relative).
    input_types, output_types : tuple of str
        The FMI type of each input / output (see above).
    variables : dict
        Name -> FMPy variable, for every model variable (what ``record:`` may read).
    elements : dict
        Element name (``y[0]``) -> (array variable name, flat row-major index), for the
        elements of every FMI 3.0 array variable whose size is known at load time.
    shapes : dict
        Array variable name -> its dimensions, for those arrays.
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
    input_types: tuple[str, ...] = ()
    output_types: tuple[str, ...] = ()
    variables: dict[str, Any] = field(default_factory=dict, repr=False)
    elements: dict[str, tuple[str, int]] = field(default_factory=dict, repr=False)
    shapes: dict[str, tuple[int, ...]] = field(default_factory=dict, repr=False)

    def element_names(self, name: str) -> list[str]:
        """The port element names of variable ``name``: ``[name]`` for a scalar, ``name[0]``,
        ``name[1]``, ... for an FMI 3.0 array of known size."""
        shape = self.shapes.get(name)
        return [name] if shape is None else [f"{name}[{k}]" for k in range(_size(shape))]


def readout_elements(itf: FmuInterface, instance_name: str, name: str) -> list[tuple[str, str, int]]:
    """The elements that recording variable ``name`` reads: (element name, FMI type, value reference).

    A scalar is itself; an FMI 3.0 array of known size is ``name[0]``, ``name[1]``, ...
    (row-major), all with the array's value reference.

    Raises
    ------
    ConfigError
        ``name`` is no variable of the FMU, or one whose type cannot be carried as a number.
    """
    v = itf.variables.get(name)
    if v is None:
        raise ConfigError(f"FMU '{instance_name}' ({itf.model_name}) has no variable '{name}'")
    if v.type not in PORT_TYPES or (v.dimensions and name not in itf.shapes):
        kind = f"{v.type}{'[]' if v.dimensions else ''}"
        raise ConfigError(f"FMU '{instance_name}': variable '{name}' is a {kind} variable; only "
                          f"numeric and Boolean variables (FMI 3.0 arrays of a size known at load "
                          f"time too) can be recorded")
    return [(element, str(v.type), int(v.valueReference)) for element in itf.element_names(name)]


def _size(shape: tuple[int, ...]) -> int:
    n = 1
    for d in shape:
        n *= d
    return n


def array_shape(v: Any, by_ref: dict[int, Any]) -> tuple[int, ...] | None:
    """Dimensions of an FMI 3.0 array variable, None when one is not known at load time.

    A ``<Dimension start="n"/>`` is fixed; a ``<Dimension valueReference="..."/>`` takes the
    declared start of that (structural parameter) variable.
    """
    shape = []
    for d in v.dimensions:
        raw = d.start
        if raw is None and d.valueReference is not None:
            holder = by_ref.get(int(d.valueReference))
            raw = getattr(holder, "start", None)
        try:
            n = int(str(raw))
        except (TypeError, ValueError):
            return None
        if n < 1:
            return None
        shape.append(n)
    return tuple(shape)


def _expand(variables: list[Any], shapes: dict[str, tuple[int, ...]]) -> list[tuple[str, Any, int]]:
    # (element name, variable, flat index); a scalar is itself, index -1
    out = []
    for v in variables:
        if v.name in shapes:
            out += [(f"{v.name}[{k}]", v, k) for k in range(_size(shapes[v.name]))]
        else:
            out.append((v.name, v, -1))
    return out


def _array_starts(v: Any, n: int) -> list[float] | None:
    # an array's start is its n values separated by white space (Booleans as true/false)
    raw = getattr(v, "start", None)
    if raw is None:
        return None
    parts = str(raw).split()
    if len(parts) != n:
        return None
    if v.type == "Boolean":
        return [1.0 if p.lower() in ("true", "1") else 0.0 for p in parts]
    try:
        return [float(p) for p in parts]
    except ValueError:
        return None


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
    by_ref = {int(v.valueReference): v for v in md.modelVariables}
    shapes = {}
    for v in md.modelVariables:
        if v.dimensions and v.type in PORT_TYPES:
            shape = array_shape(v, by_ref)
            if shape is not None:
                shapes[v.name] = shape
    inputs = _expand(_float64_first([v for v in md.modelVariables if v.causality == "input" and _is_port(v, shapes)]),
                     shapes)
    outputs = _expand(_float64_first([v for v in md.modelVariables if v.causality == "output"
                                      and _is_port(v, shapes)]), shapes)
    unported = tuple(f"{v.name} ({v.type}{'[]' if v.dimensions else ''} {v.causality})"
                     for v in md.modelVariables if v.causality in ("input", "output") and not _is_port(v, shapes))
    start = {}
    for name, v, k in inputs + outputs:
        if k < 0:
            number = start_number(v)
        else:
            starts = _array_starts(v, _size(shapes[v.name]))
            number = None if starts is None else starts[k]
        if number is not None:
            start[name] = number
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
        input_names=[name for name, _, _ in inputs],
        output_names=[name for name, _, _ in outputs],
        input_refs=[int(v.valueReference) for _, v, _ in inputs],
        output_refs=[int(v.valueReference) for _, v, _ in outputs],
        units={**{v.name: _unit(v) for v in md.modelVariables},
               **{name: _unit(v) for name, v, _ in _expand([v for v in md.modelVariables if v.name in shapes],
                                                          shapes)}},
        start_values=start,
        can_rollback=bool(impl.canGetAndSetFMUstate),
        output_feedthrough=feedthrough,
        default_step=float(step) if step is not None else None,
        settable={v.name: v for v in md.modelVariables if v.causality in _SETTABLE},
        unported=unported,
        default_tolerance=float(tol) if tol is not None else None,
        input_types=tuple(str(v.type) for _, v, _ in inputs),
        output_types=tuple(str(v.type) for _, v, _ in outputs),
        variables={v.name: v for v in md.modelVariables},
        elements={name: (v.name, k) for name, v, k in _expand([v for v in md.modelVariables if v.name in shapes],
                                                              shapes)},
        shapes=shapes,
    )


def _is_port(v: Any, shapes: dict[str, tuple[int, ...]]) -> bool:
    return v.type in PORT_TYPES and (not v.dimensions or v.name in shapes)


def _float64_first(variables: list[Any]) -> list[Any]:
    # an FMU of Float64 ports only keeps its declared order (and its bus layout); Float64
    # arrays are no part of the one-call scalar block
    first = [v for v in variables if v.type in _REAL_TYPES and not v.dimensions]
    taken = {id(v) for v in first}
    return first + [v for v in variables if id(v) not in taken]


def offered(md: Any) -> str:
    """What an FMU offers, e.g. ``FMI 3.0 Model Exchange and Scheduled Execution``."""
    kinds = [label for attr, label in (("coSimulation", "Co-Simulation"), ("modelExchange", "Model Exchange"),
                                       ("scheduledExecution", "Scheduled Execution"))
             if getattr(md, attr, None) is not None]
    return f"FMI {md.fmiVersion} " + (" and ".join(kinds) or "no interface")
