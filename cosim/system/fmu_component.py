"""An FMU as a system component: FMI variables grouped into vector ports.

Variables named ``q[1]``, ``q[2]`` (the FMI array convention) form one port ``q``
of size 2, ordered by index; an FMI 3.0 array variable ``y`` with ``n`` elements
(``<Dimension>``) is one port ``y`` of size ``n``, elements in row-major order,
recorded as ``y[0]`` .. ``y[n-1]``; every other scalar input/output is a port of size 1.
Ports of every numeric and Boolean FMI type are carried on the float64 bus (see
:mod:`cosim.fmi.stepper`); a recorded column keeps the variable's type
(:func:`column_dtypes`). ``record:`` may name any other variable of the FMU too
(:func:`attach_readouts`): it is read with the outputs after every step.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterable, Mapping

from cosim.blocks.base import Port
from cosim.errors import ConfigError
from cosim.fmi import open_slave

if TYPE_CHECKING:
    from cosim.system.graph import System

_ARRAY = re.compile(r"^(?P<base>.+)\[(?P<i>\d+)\]$")


@dataclass(frozen=True)
class PortLayout:
    """A port plus the positions of its elements in the FMU's variable list."""

    port: Port
    positions: tuple[int, ...]


def group_ports(names: list[str], units: Mapping[str, str],
                elements: Mapping[str, tuple[str, int]] | None = None) -> list[PortLayout]:
    """Group FMI variable names into ports (see module docstring).

    ``elements`` maps the element names of FMI 3.0 array variables to (variable, flat
    row-major index): such an array is one port of its size, named after the variable,
    whatever its elements are called.
    """
    groups: dict[str, list[tuple[int, int]]] = {}
    order: list[str] = []
    for pos, name in enumerate(names):
        m = _ARRAY.match(name)
        if elements and name in elements:
            base, idx = elements[name]
        else:
            base, idx = (m.group("base"), int(m.group("i"))) if m else (name, 0)
        if base not in groups:
            groups[base] = []
            order.append(base)
        groups[base].append((idx, pos))
    out = []
    for base in order:
        members = sorted(groups[base])
        first = names[members[0][1]]
        out.append(PortLayout(Port(base, len(members), units.get(first, "")), tuple(p for _, p in members)))
    return out


_LAYOUTS: dict[tuple[int, str], tuple[Any, tuple[str, ...], list[PortLayout]]] = {}


def _ports(interface: Any, side: str, names: list[str], units: Mapping[str, str]) -> list[PortLayout]:
    """:func:`group_ports` of a fresh slave's inputs or outputs, once per FMU interface: the
    members of an ensemble are many instances of one FMU (PortLayout and Port are frozen)."""
    key = (id(interface), side)
    hit = _LAYOUTS.get(key)
    if hit is None or hit[0] is not interface or hit[1] != tuple(names):
        hit = _LAYOUTS[key] = (interface, tuple(names), group_ports(names, units, interface.elements))
    return list(hit[2])


class FmuComponent:
    """An FMU instance inside a system.

    Parameters
    ----------
    name : str
        Component (instance) name.
    fmu_path : str or Path
        The .fmu file.
    parameters : mapping
        Parameter and start values set before initialisation. Inputs listed here,
        and inputs with a declared start value, may stay unconnected: they keep that
        value for the whole run.
    fmu_ref : str
        What the pipeline named (model name or path), for messages.
    tolerance : float, optional
        Relative tolerance for the FMU's set-up (see :class:`~cosim.fmi.FmuSlave`).
    validate : bool
        False runs an FMU whose modelDescription breaks the standard.
    interface : {"co_simulation", "model_exchange"}, optional
        Which FMI interface runs it; None: Co-Simulation if the FMU has it, else Model
        Exchange (integrated by cosim with CVode, see :class:`~cosim.fmi.ModelExchangeSlave`).
    """

    def __init__(self, name: str, fmu_path: Any, parameters: Mapping[str, Any] | None = None,
                 fmu_ref: str = "", tolerance: float | None = None, validate: bool = True,
                 interface: str | None = None) -> None:
        self.name = name
        self.fmu_ref = fmu_ref or str(fmu_path)
        self.parameters = dict(parameters or {})
        self.slave = open_slave(fmu_path, name, self.parameters, tolerance=tolerance, validate=validate,
                                interface=interface)
        self.fmu_path = fmu_path
        self._elements = self.slave.interface.elements
        self.in_layout = _ports(self.slave.interface, "in", self.slave.input_names, self.slave.units)
        self.out_layout = _ports(self.slave.interface, "out", self.slave.output_names, self.slave.units)
        self.inputs = tuple(p.port for p in self.in_layout)
        self.outputs = tuple(p.port for p in self.out_layout)
        self.readouts: tuple[Port, ...] = ()  # recorded variables that are no ports (add_readout)
        self.feedthrough = bool(self.slave.output_feedthrough)
        self.can_rollback = bool(self.slave.can_rollback)
        self.period: float | None = None

    def input_port(self, name: str) -> Port | None:
        return next((p for p in self.inputs if p.name == name), None)

    def output_port(self, name: str) -> Port | None:
        """The output port ``name``, or the recorded variable of that name (:meth:`add_readout`)."""
        return next((p for p in (*self.outputs, *self.readouts) if p.name == name), None)

    def add_readout(self, name: str) -> bool:
        """Read the variable ``name`` (or the ``name[1]``, ``name[2]``, ... of an FMI 2.0 array)
        after every step, so that it can be recorded as ``<component>.<name>``.

        Must be called before the bus is laid out. Returns False when the FMU has no
        such variable (nothing is added).

        Raises
        ------
        ConfigError
            The variable exists but is of a type that is not a number (String, Binary, ...).
        """
        if self.output_port(name) is not None:
            return True
        variables = self.slave.interface.variables
        if name in variables:
            names = [name]
        else:
            names = [n for n in variables if (m := _ARRAY.match(n)) and m.group("base") == name]
        if not names:
            return False
        first = len(self.slave.output_names)
        self.slave.add_readouts(names)
        grouped = group_ports(self.slave.output_names[first:], self.slave.units, self._elements)
        added = [PortLayout(lay.port, tuple(first + i for i in lay.positions)) for lay in grouped]
        self.out_layout = [*self.out_layout, *added]
        self.readouts = (*self.readouts, *(lay.port for lay in added))
        return True

    def column_dtype(self, port: str) -> str | None:
        """Parquet type of a recorded output (or read-out) port: ``int64``, ``uint64``, ``bool``,
        ``float32``, or None for float64 (Real / Float64 variables, and mixed ports)."""
        lay = next((p for p in self.out_layout if p.port.name == port), None)
        if lay is None:
            return None
        kinds = {_DTYPES.get(self.slave.output_types[i]) for i in lay.positions}
        return kinds.pop() if len(kinds) == 1 else None

    def may_leave_unconnected(self, port: str) -> bool:
        """True when every element of ``port`` has a value without a connection.

        A value given in ``parameters:``/``start:`` counts, and so does a start value
        declared in the modelDescription. FMI 2.0 requires a start on every input, so
        only a ``start`` attribute written in the XML counts there (FMPy reads none
        otherwise); ``cosim check`` lists every input left at its start value
        (:func:`unconnected_inputs`), so a forgotten connection is seen.
        """
        layout = next(p for p in self.in_layout if p.port.name == port)
        names = [self.slave.input_names[i] for i in layout.positions]
        return all(self.has_given_value(n) or n in self.slave.start_values for n in names)

    def unconnected_needs(self, port: str) -> list[str]:
        """Input variables of ``port`` with neither a given value nor a declared start."""
        layout = next(p for p in self.in_layout if p.port.name == port)
        names = [self.slave.input_names[i] for i in layout.positions]
        return [n for n in names if not self.has_given_value(n) and n not in self.slave.start_values]

    def input_start(self, position: int) -> float:
        """Value of the input variable at ``position`` before any connection drives it."""
        name = self.slave.input_names[position]
        if name in self._elements and self.has_given_value(name):  # an FMI 3.0 array: the list's element
            variable, k = self._elements[name]
            return float(self.parameters[variable][k])
        if name in self.parameters:
            return float(self.parameters[name])
        return float(self.slave.start_values.get(name, 0.0))

    def has_given_value(self, name: str) -> bool:
        """True when `parameters:`/`start:` give input `name` a value (an FMI 3.0 array element: its array)."""
        return name in self.parameters or (name in self._elements and self._elements[name][0] in self.parameters)


# FMI type -> Parquet column type of a recorded column (float64 types: None, unchanged)
_DTYPES = {"Float32": "float32", "Boolean": "bool", "UInt64": "uint64",
           **{t: "int64" for t in ("Integer", "Enumeration", "Int8", "UInt8", "Int16", "UInt16",
                                   "Int32", "UInt32", "Int64")}}


def attach_readouts(system: System, refs: Iterable[str]) -> None:
    """Make every FMU variable that ``refs`` name and that is no port recordable.

    Call before the bus of ``system`` is laid out. A reference that names no port
    and no variable is left for the recording to report (with the ports it has).

    Raises
    ------
    ConfigError
        A named variable cannot be recorded (String, Binary, array); key ``experiment.record``.
    """
    from cosim.system.graph import parse_ref

    for text in refs:
        try:
            ref = parse_ref(text)
        except ValueError:
            continue
        comp = system.components.get(ref.component)
        if not isinstance(comp, FmuComponent) or comp.input_port(ref.port) is not None:
            continue
        try:
            comp.add_readout(ref.port)
        except ConfigError as exc:
            raise ConfigError(f"cannot record '{text}': {exc.message}", key="experiment.record") from None


def column_dtypes(system: System, names: Iterable[str]) -> dict[str, str]:
    """Parquet type of each recorded column ``comp.port[i]`` that is not float64.

    Columns of FMU outputs and read-outs keep their variable's type; recorded inputs
    hold the driving signal and stay float64.
    """
    from cosim.system.graph import parse_ref

    out: dict[str, str] = {}
    for name in names:
        ref = parse_ref(name)
        comp = system.components.get(ref.component)
        if isinstance(comp, FmuComponent):
            kind = comp.column_dtype(ref.port)
            if kind is not None:
                out[name] = kind
    return out


def unconnected_inputs(system: System) -> list[str]:
    """One line per FMU input element no connection drives, with the value it keeps.

    E.g. ``"plant.u: unconnected, keeps start 0.0"`` (``start`` declared by the FMU,
    ``value`` given in the pipeline).
    """
    lines = []
    for name, comp in system.components.items():
        if not isinstance(comp, FmuComponent):
            continue
        for lay in comp.in_layout:
            driven = {de for de, *_ in system.sources.get((name, lay.port.name), [])}
            for e, pos in enumerate(lay.positions):
                if e in driven:
                    continue
                var = comp.slave.input_names[pos]
                label = f"{name}.{lay.port.name}" + (f"[{e}]" if lay.port.size > 1 else "")
                given = comp.has_given_value(var)
                lines.append(f"{label}: unconnected, keeps {'value' if given else 'start'} "
                             f"{comp.input_start(pos)!r}")
    return lines
