"""An FMU as a system component: scalar FMI variables grouped into vector ports.

Variables named ``q[1]``, ``q[2]`` (the FMI array convention) form one port ``q``
of size 2, ordered by index; every other real input/output is a port of size 1.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping

from cosim.blocks.base import Port
from cosim.fmi import open_slave

_ARRAY = re.compile(r"^(?P<base>.+)\[(?P<i>\d+)\]$")


@dataclass(frozen=True)
class PortLayout:
    """A port plus the positions of its elements in the FMU's variable list."""

    port: Port
    positions: tuple[int, ...]


def group_ports(names: list[str], units: Mapping[str, str]) -> list[PortLayout]:
    """Group FMI variable names into ports (see module docstring)."""
    groups: dict[str, list[tuple[int, int]]] = {}
    order: list[str] = []
    for pos, name in enumerate(names):
        m = _ARRAY.match(name)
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


class FmuComponent:
    """An FMU instance inside a system.

    Parameters
    ----------
    name : str
        Component (instance) name.
    fmu_path : str or Path
        The .fmu file.
    parameters : mapping
        Parameter and start values set before initialisation. Inputs listed here
        may stay unconnected: they keep this value for the whole run.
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
        self.in_layout = group_ports(self.slave.input_names, self.slave.units)
        self.out_layout = group_ports(self.slave.output_names, self.slave.units)
        self.inputs = tuple(p.port for p in self.in_layout)
        self.outputs = tuple(p.port for p in self.out_layout)
        self.feedthrough = bool(self.slave.output_feedthrough)
        self.can_rollback = bool(self.slave.can_rollback)
        self.period: float | None = None

    def input_port(self, name: str) -> Port | None:
        return next((p for p in self.inputs if p.name == name), None)

    def output_port(self, name: str) -> Port | None:
        return next((p for p in self.outputs if p.name == name), None)

    def may_leave_unconnected(self, port: str) -> bool:
        """True when every element of ``port`` is given a value (``parameters:``/``start:``).

        A declared start value alone does not yet count: FMI 2.0 requires one on every
        input, so a forgotten connection would pass silently until ``cosim check`` lists
        the inputs left at their start values (see :meth:`unconnected_needs`).
        """
        layout = next(p for p in self.in_layout if p.port.name == port)
        names = [self.slave.input_names[i] for i in layout.positions]
        return all(n in self.parameters for n in names)

    def unconnected_needs(self, port: str) -> list[str]:
        """Input variables of ``port`` with neither a given value nor a declared start."""
        layout = next(p for p in self.in_layout if p.port.name == port)
        names = [self.slave.input_names[i] for i in layout.positions]
        return [n for n in names if n not in self.parameters and n not in self.slave.start_values]

    def input_start(self, position: int) -> float:
        """Value of the input variable at ``position`` before any connection drives it."""
        name = self.slave.input_names[position]
        if name in self.parameters:
            return float(self.parameters[name])
        return float(self.slave.start_values.get(name, 0.0))
