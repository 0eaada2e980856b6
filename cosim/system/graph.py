"""A system: named components (FMUs and blocks) plus connections, checked.

Checks run before any simulation and are all collected into one report:
unknown components or ports, index out of range, size mismatches, inputs left
unconnected or driven twice, duplicate names and algebraic loops (the cycle is
named). Each problem is a :class:`~cosim.errors.SystemProblem` carrying the key
path of what it is about (``("system", "connections", i)`` for the i-th
connection, ``("system", "components", name)`` for a component), so the pipeline
layer can point at the line without reading the message.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Iterable, Union

from cosim.blocks.base import Block, Port
from cosim.errors import SystemDefinitionError, SystemProblem
from cosim.system.fmu_component import FmuComponent

Component = Union[Block, FmuComponent]

_REF = re.compile(r"^\s*(?P<comp>[A-Za-z_][\w-]*)\.(?P<port>[^\[\]\s]+)(\[(?P<index>[^\]]*)\])?\s*$")


@dataclass(frozen=True)
class PortRef:
    """``component.port`` or ``component.port[i]`` / ``component.port[i:j]``.

    ``start``/``stop`` select elements (None: the whole port).
    """

    component: str
    port: str
    start: int | None = None
    stop: int | None = None

    @property
    def text(self) -> str:
        if self.start is None:
            return f"{self.component}.{self.port}"
        if self.stop == self.start + 1:
            return f"{self.component}.{self.port}[{self.start}]"
        return f"{self.component}.{self.port}[{self.start}:{self.stop}]"

    def elements(self, size: int) -> range:
        """Element indices selected from a port of ``size`` elements."""
        if self.start is None:
            return range(size)
        return range(self.start, self.stop if self.stop is not None else size)


def parse_ref(text: str) -> PortRef:
    """Parse ``comp.port``, ``comp.port[2]`` or ``comp.port[0:2]``; ValueError if malformed."""
    m = _REF.match(text)
    if not m:
        raise ValueError(f"'{text}' is not of the form component.port or component.port[i]")
    idx = m.group("index")
    if idx is None:
        return PortRef(m.group("comp"), m.group("port"))
    try:
        if ":" in idx:
            a, _, b = idx.partition(":")
            start = int(a) if a.strip() else 0
            stop = int(b) if b.strip() else None
            return PortRef(m.group("comp"), m.group("port"), start, stop)
        i = int(idx)
    except ValueError:
        raise ValueError(f"'{text}': index '{idx}' is not an integer or i:j slice") from None
    return PortRef(m.group("comp"), m.group("port"), i, i + 1)


@dataclass(frozen=True)
class Connection:
    """``src -> dst``: elements of an output drive elements of an input."""

    src: PortRef
    dst: PortRef
    text: str


def parse_connection(text: str) -> Connection:
    """Parse ``"a.y -> b.u"`` (indices allowed on both sides)."""
    parts = text.split("->")
    if len(parts) != 2:
        raise ValueError(f"connection '{text}' must look like 'a.y -> b.u'")
    return Connection(parse_ref(parts[0]), parse_ref(parts[1]), text.strip())


class System:
    """Components and connections after every check has passed.

    Parameters
    ----------
    components : dict
        Name -> :class:`~cosim.blocks.base.Block` or :class:`FmuComponent`.
    connections : iterable of str or Connection
        ``"a.y -> b.u"`` strings or parsed connections.

    Attributes
    ----------
    order : list of str
        Gauss–Seidel evaluation order of the outputs (topological over the
        direct-feedthrough graph).
    sources : dict
        ``(component, input port) -> list of (element, source component, source port, source element)``.
    """

    def __init__(self, components: dict[str, Component], connections: Iterable[str | Connection]) -> None:
        self.components = dict(components)
        problems: list[SystemProblem] = []
        self.connections: list[Connection] = []
        self._unparsed = False  # an unreadable connection may be the one that drives an input
        self._position: list[int] = []  # index of each parsed connection in the given list
        for i, c in enumerate(connections):
            if isinstance(c, Connection):
                self.connections.append(c)
                self._position.append(i)
                continue
            try:
                self.connections.append(parse_connection(c))
                self._position.append(i)
            except ValueError as exc:
                problems.append(SystemProblem(str(exc), ("system", "connections", i)))  # names the text
                self._unparsed = True
        for name, comp in self.components.items():
            if comp.name != name:
                problems.append(SystemProblem(f"component registered as '{name}' is named '{comp.name}'",
                                              ("system", "components", name)))
        self.sources: dict[tuple[str, str], list[tuple[int, str, str, int]]] = {}
        self._resolve(problems)
        self._check_inputs(problems)
        self.order: list[str] = []
        if not problems:
            self.order = self._topological_order(problems)
        if problems:
            raise SystemDefinitionError(problems)

    # ----------------------------------------------------------------- checks
    def _port(self, ref: PortRef, output: bool, problem: Callable[[str], SystemProblem],
              problems: list[SystemProblem]) -> Port | None:
        comp = self.components.get(ref.component)
        if comp is None:
            problems.append(problem(f"unknown component '{ref.component}' "
                                    f"(components: {', '.join(self.components)})"))
            return None
        port = comp.output_port(ref.port) if output else comp.input_port(ref.port)
        if port is None:
            ports = comp.outputs if output else comp.inputs
            what = "output" if output else "input"
            problems.append(problem(f"'{ref.component}' has no {what} '{ref.port}' "
                                    f"({what}s: {', '.join(p.name for p in ports) or 'none'})"))
            return None
        sel = ref.elements(port.size)
        if ref.start is not None and (sel.start < 0 or sel.stop > port.size or len(sel) == 0):
            problems.append(problem(f"index {ref.text} out of range for '{ref.component}.{port.name}' "
                                    f"of size {port.size}"))
            return None
        return port

    def _resolve(self, problems: list[SystemProblem]) -> None:
        self._failed_targets: set[tuple[str, str]] = set()
        for i, c in zip(self._position, self.connections):
            def problem(message: str, i: int = i, c: Connection = c) -> SystemProblem:
                return SystemProblem(message, ("system", "connections", i), c.text)
            sp = self._port(c.src, True, problem, problems)
            dp = self._port(c.dst, False, problem, problems)
            if sp is None or dp is None:
                self._failed_targets.add((c.dst.component, c.dst.port))
                continue
            s_el, d_el = c.src.elements(sp.size), c.dst.elements(dp.size)
            if len(s_el) != len(d_el):
                problems.append(problem(f"size mismatch, {c.src.text} has {len(s_el)} element(s), "
                                        f"{c.dst.text} has {len(d_el)}"))
                self._failed_targets.add((c.dst.component, c.dst.port))
                continue
            if sp.unit and dp.unit and sp.unit != dp.unit:
                problems.append(problem(f"unit mismatch, {c.src.text} is '{sp.unit}', "
                                        f"{c.dst.text} is '{dp.unit}'"))
                self._failed_targets.add((c.dst.component, c.dst.port))
                continue
            lst = self.sources.setdefault((c.dst.component, c.dst.port), [])
            for se, de in zip(s_el, d_el):
                lst.append((de, c.src.component, c.src.port, se))

    def _check_inputs(self, problems: list[SystemProblem]) -> None:
        for name, comp in self.components.items():
            at = ("system", "components", name)
            for port in comp.inputs:
                driven = [d for d, *_ in self.sources.get((name, port.name), [])]
                twice = sorted({d for d in driven if driven.count(d) > 1})
                if twice:
                    problems.append(SystemProblem(
                        f"input {name}.{port.name}{twice} is driven by more than one connection",
                        self._second_driver(name, port.name, port.size, twice[0]) or at))
                missing = [i for i in range(port.size) if i not in driven]
                if (name, port.name) in self._failed_targets:
                    continue  # already reported with the connection that failed
                if missing and not self._unparsed and not comp.may_leave_unconnected(port.name):
                    sel = "" if len(missing) == port.size else str(missing)
                    problems.append(SystemProblem(f"input {name}.{port.name}{sel} is not connected", at))

    def _second_driver(self, name: str, port: str, size: int, element: int) -> tuple | None:
        """Key path of the connection that drives an input element a second time."""
        seen = 0
        for i, c in zip(self._position, self.connections):
            if (c.dst.component, c.dst.port) == (name, port) and element in c.dst.elements(size):
                seen += 1
                if seen == 2:
                    return ("system", "connections", i)
        return None

    def _topological_order(self, problems: list[SystemProblem]) -> list[str]:
        # edge src -> dst when dst's outputs depend directly on its inputs
        succ: dict[str, set[str]] = {n: set() for n in self.components}
        for (dst, _port), lst in self.sources.items():
            if self.components[dst].feedthrough:
                for _, src, _, _ in lst:
                    succ[src].add(dst)
        state = dict.fromkeys(self.components, 0)  # 0 new, 1 on stack, 2 done
        order: list[str] = []
        stack: list[str] = []

        def visit(n: str) -> bool:
            state[n] = 1
            stack.append(n)
            for m in sorted(succ[n]):
                if state[m] == 1:
                    cycle = stack[stack.index(m):] + [m]
                    problems.append(SystemProblem(
                        "algebraic loop: " + " -> ".join(cycle) +
                        " (every component on it has direct feedthrough; "
                        "break it with a delay, a sample-and-hold or a state)", ("system", "connections")))
                    return False
                if state[m] == 0 and not visit(m):
                    return False
            stack.pop()
            state[n] = 2
            order.append(n)
            return True

        for n in self.components:  # declaration order, for determinism
            if state[n] == 0 and not visit(n):
                return []
        order.reverse()
        return order

    # ----------------------------------------------------------------- helpers
    def fmus(self) -> list[FmuComponent]:
        return [c for c in self.components.values() if isinstance(c, FmuComponent)]

    def blocks(self) -> list[Block]:
        return [c for c in self.components.values() if isinstance(c, Block)]
