"""The signal bus: one float64 array holding every output of every component.

Output ports are slices of the bus. An input port is a view of its source when
the source elements are one contiguous, increasing range (no copy at all);
otherwise its elements are gathered from the bus just before the consumer runs.
The bus binds every component to it, in one place: blocks get their port views
and the event sink, FMUs their input and output buffers.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Callable

import numpy as np

from cosim.blocks.base import Block
from cosim.system import FmuComponent, System, parse_ref
from cosim.errors import ConfigError


@dataclass
class InputBinding:
    """The input vector of one component and how it is refreshed from the bus."""

    buffer: np.ndarray            # contiguous input vector (view of the bus when aliased)
    gather: Callable[[], object] | None  # refresh from the bus, None when aliased or no inputs


def _contiguous(idx: np.ndarray) -> bool:
    return idx.size > 0 and bool(np.all(np.diff(idx) == 1))


def layout(system: System) -> tuple[dict[tuple[str, str], np.ndarray], int]:
    """Bus index of every output element by (component, port), and the bus size."""
    out_index: dict[tuple[str, str], np.ndarray] = {}
    size = 0
    for name, comp in system.components.items():
        if isinstance(comp, FmuComponent):
            n = len(comp.slave.output_names)
            for lay in comp.out_layout:
                out_index[(name, lay.port.name)] = size + np.array(lay.positions, dtype=np.intp)
            size += n
        else:
            for port in comp.outputs:
                out_index[(name, port.name)] = np.arange(size, size + port.size, dtype=np.intp)
                size += port.size
    return out_index, size


@dataclass(frozen=True)
class _InputPlan:
    """How one component's input vector is drawn from the bus: the same in every member."""

    src: np.ndarray               # bus index of each element, -1 unconnected
    ports: list[tuple[str, int, int]]  # (port, offset in the vector, size)
    alias: bool                   # one contiguous connected range: a view of the bus
    connected: np.ndarray | None  # positions gathered when some are unconnected, else None


class Bus:
    """Lay out the bus of a checked :class:`System` and bind every component to it.

    Parameters
    ----------
    system : System
    emit : callable, optional
        Event sink ``emit(component, kind, time, value)`` handed to every block.
    values : ndarray, optional
        The bus array to bind to, shape (size,) (an ensemble's member row); default a new one.
    like : Bus, optional
        A bus of a system of the same structure (an ensemble's first member): its layout
        and input plans are taken as they are instead of being worked out again.
    """

    def __init__(self, system: System, emit: Callable[[str, str, float, float], None] | None = None,
                 values: np.ndarray | None = None, like: Bus | None = None) -> None:
        self.system = system
        self._emit = emit  # the event sink handed to every block
        if like is None:
            self.out_index, size = layout(system)
            self._plans = {name: self._plan(name, comp) for name, comp in system.components.items()}
            self._fmu_first = {name: self._first_output(name, comp) for name, comp in system.components.items()
                               if isinstance(comp, FmuComponent)}
        else:
            if list(system.components) != list(like.system.components):
                raise ValueError("a bus like another needs the same components in the same order")
            self.out_index, size = like.out_index, like.values.shape[0]
            self._plans, self._fmu_first = like._plans, like._fmu_first
        if values is not None and values.shape != (size,):
            raise ValueError(f"bus values must have shape ({size},), got {values.shape}")
        # an ensemble hands each member one row of its (N, size) bus
        self.values = np.zeros(size) if values is None else values
        self.inputs: dict[str, InputBinding] = {}
        for name, comp in system.components.items():
            self.inputs[name] = self._bind_inputs(name, comp)

    # ------------------------------------------------------------------ inputs
    def _source_indices(self, name: str, comp) -> tuple[np.ndarray, list[tuple[str, int, int]]]:
        """Bus index of each element of the component's input vector (-1 unconnected)."""
        if isinstance(comp, FmuComponent):
            n = len(comp.slave.input_names)
            layout = [(lay.port.name, lay.positions) for lay in comp.in_layout]
        else:
            n, layout, off = 0, [], 0
            for port in comp.inputs:
                layout.append((port.name, tuple(range(off, off + port.size))))
                off += port.size
            n = off
        src = np.full(n, -1, dtype=np.intp)
        ports = []
        for pname, positions in layout:
            for de, s_comp, s_port, se in self.system.sources.get((name, pname), []):
                src[positions[de]] = self.out_index[(s_comp, s_port)][se]
            ports.append((pname, positions[0] if positions else 0, len(positions)))
        return src, ports

    def _plan(self, name: str, comp) -> _InputPlan:
        src, ports = self._source_indices(name, comp)
        connected = np.flatnonzero(src >= 0)
        alias = src.size > 0 and connected.size == src.size and _contiguous(src)
        return _InputPlan(src, ports, alias, None if connected.size == src.size else connected)

    def input_sources(self, name: str) -> tuple[np.ndarray, list[tuple[str, int, int]]]:
        """Component ``name``'s input vector: the bus index of each element (-1 unconnected)
        and ``(port, offset, size)`` of each input port in it."""
        plan = self._plans[name]
        return plan.src, plan.ports

    def _bind_inputs(self, name: str, comp) -> InputBinding:
        plan = self._plans[name]
        src, ports = plan.src, plan.ports
        bus = self.values
        if src.size == 0:
            binding = InputBinding(np.zeros(0), None)
        elif plan.alias:
            binding = InputBinding(bus[src[0]:src[-1] + 1], None)
        else:
            buf = np.zeros(src.size)
            if isinstance(comp, FmuComponent):
                for pos in range(src.size):
                    buf[pos] = comp.input_start(pos)
            if plan.connected is None:
                # np.take(bus, src, out=buf) as one C call, without a Python frame
                gather: Callable[[], object] = partial(bus.take, src, None, buf)
            else:
                sel = src[plan.connected]

                def gather(buf=buf, pos=plan.connected, sel=sel, bus=bus) -> None:
                    buf[pos] = bus[sel]
            binding = InputBinding(buf, gather)
        if isinstance(comp, Block):
            views = {p: binding.buffer[off:off + size] for p, off, size in ports}
            outs = {}
            for p in comp.outputs:
                ix = self.out_index[(name, p.name)]
                outs[p.name] = bus[ix[0]:ix[-1] + 1]
            comp.bind(views, outs, emit=self._emit)
        else:
            comp.slave.bind(binding.buffer, self.fmu_output_view(name, len(comp.slave.output_names)))
        return binding

    def _first_output(self, name: str, comp: FmuComponent) -> int:
        if not comp.out_layout:
            return -1
        return min(int(self.out_index[(name, lay.port.name)].min()) for lay in comp.out_layout)

    def fmu_output_view(self, name: str, n: int) -> np.ndarray:
        """The contiguous bus slice holding all outputs of FMU ``name``."""
        first = self._fmu_first[name]
        if first < 0:
            return np.zeros(0)
        return self.values[first:first + n]

    # ------------------------------------------------------------------ recording
    def record_indices(self, refs: tuple[str, ...]) -> tuple[np.ndarray, list[str]]:
        """Bus indices and column names for the signals to record (all outputs if empty)."""
        names: list[str] = []
        idx: list[int] = []
        if not refs:
            for (comp, port), ix in self.out_index.items():
                for e, i in enumerate(ix):
                    names.append(f"{comp}.{port}[{e}]")
                    idx.append(int(i))
            return np.array(idx, dtype=np.intp), names
        for text in refs:
            try:
                ref = parse_ref(text)
            except ValueError as exc:
                raise ConfigError(str(exc), key="experiment.record") from None
            comp = self.system.components.get(ref.component)
            if comp is None:
                raise ConfigError(f"cannot record '{text}': no component '{ref.component}'",
                                  key="experiment.record")
            port = comp.output_port(ref.port)
            if port is not None:
                ix = self.out_index[(ref.component, ref.port)]
                elements = ref.elements(port.size)
                sel = [(e, int(ix[e])) for e in elements if 0 <= e < port.size]
            else:
                port = comp.input_port(ref.port)
                if port is None:
                    ports = [p.name for p in (*comp.outputs, *comp.inputs)]
                    raise ConfigError(f"cannot record '{text}': '{ref.component}' has no port "
                                      f"'{ref.port}' (ports: {', '.join(ports)})", key="experiment.record")
                driven = {de: self.out_index[(sc, sp)][se]
                          for de, sc, sp, se in self.system.sources.get((ref.component, ref.port), [])}
                sel = [(e, int(driven[e])) for e in ref.elements(port.size) if e in driven]
            if not sel:
                raise ConfigError(f"cannot record '{text}': no element selected", key="experiment.record")
            for e, i in sel:
                names.append(f"{ref.component}.{ref.port}[{e}]")
                idx.append(i)
        return np.array(idx, dtype=np.intp), names
