"""The system checks: each problem names what is wrong and carries the key path it is about."""

from __future__ import annotations

import pytest

from cosim.blocks import Block, Param, Port, block_class
from cosim.errors import SystemDefinitionError, SystemProblem
from cosim.system import System


class Unit(Block):
    """A pass-through with a unit on both ports: y = u (feedthrough) or y = held u."""

    kind = "test.unit"
    params = (Param("unit", "str", ""), Param("size", "int", 1), Param("feedthrough", "bool", True))

    def setup(self) -> None:
        n, unit = self.p["size"], self.p["unit"]
        self.inputs = (Port("u", n, unit),)
        self.outputs = (Port("y", n, unit),)
        self.feedthrough = self.p["feedthrough"]


def const(name: str, size: int = 1):
    return block_class("constant")(name, value=[1.0] * size)


def gain(name: str, n: int = 1):
    return block_class("gain")(name, K=[[1.0] * n])


def problems(components: dict, connections: list[str]) -> list[SystemProblem]:
    with pytest.raises(SystemDefinitionError) as info:
        System(components, connections)
    err = info.value
    assert all(isinstance(p, SystemProblem) for p in err.problems)
    # the error's one-line text lists every problem
    for p in err.problems:
        assert str(p) in str(err)
    return err.problems


def only(components: dict, connections: list[str]) -> SystemProblem:
    found = problems(components, connections)
    assert len(found) == 1, found
    return found[0]


def test_unknown_component_and_port_point_at_their_connection():
    comps = {"src": const("src"), "g": gain("g")}
    found = problems(comps, ["src.y -> g.u", "nope.y -> g.u", "src.z -> g.u", "src.y -> g.w"])
    by_path = {p.path: p for p in found}
    assert by_path[("system", "connections", 1)].message == \
        "unknown component 'nope' (components: src, g)"
    assert by_path[("system", "connections", 1)].connection == "nope.y -> g.u"
    assert by_path[("system", "connections", 2)].message == "'src' has no output 'z' (outputs: y)"
    assert by_path[("system", "connections", 3)].message == "'g' has no input 'w' (inputs: u)"
    assert str(by_path[("system", "connections", 3)]) == "src.y -> g.w: 'g' has no input 'w' (inputs: u)"


def test_index_out_of_range_and_malformed_connection():
    comps = {"src": const("src", 2), "g": gain("g", 2)}
    found = problems(comps, ["src.y[5] -> g.u[0]", "src.y -> g.u", "src.y g.u"])
    assert found[0].path == ("system", "connections", 2)
    assert found[0].message == "connection 'src.y g.u' must look like 'a.y -> b.u'"
    assert found[1].path == ("system", "connections", 0)
    assert found[1].message == "index src.y[5] out of range for 'src.y' of size 2"


def test_size_mismatch():
    p = only({"src": const("src", 3), "g": gain("g", 2)}, ["src.y -> g.u"])
    assert p.path == ("system", "connections", 0) and p.connection == "src.y -> g.u"
    assert p.message == "size mismatch, src.y has 3 element(s), g.u has 2"


def test_unit_mismatch_and_matching_units_pass():
    comps = {"a": Unit("a", unit="m"), "b": Unit("b", unit="N"), "c": const("c")}
    p = only(comps, ["c.y -> a.u", "a.y -> b.u"])
    assert p.path == ("system", "connections", 1)
    assert p.message == "unit mismatch, a.y is 'm', b.u is 'N'"
    ok = System({"a": Unit("a", unit="m"), "b": Unit("b", unit="m"), "c": const("c")},
                ["c.y -> a.u", "a.y -> b.u"])
    assert ok.sources[("b", "u")] == [(0, "a", "y", 0)]


def test_unconnected_input_points_at_the_component_doubly_driven_at_the_second_connection():
    comps = {"c": const("c"), "d": const("d"), "g": gain("g", 2), "h": gain("h")}
    found = problems(comps, ["c.y -> g.u[0]", "c.y -> h.u", "d.y -> h.u"])
    assert found == [
        SystemProblem("input g.u[1] is not connected", ("system", "components", "g")),
        SystemProblem("input h.u[0] is driven by more than one connection", ("system", "connections", 2)),
    ]


def test_component_registered_under_another_name():
    p = only({"ctrl": const("other")}, [])
    assert p.path == ("system", "components", "ctrl")
    assert p.message == "component registered as 'ctrl' is named 'other'"


def test_algebraic_loop_names_the_cycle():
    comps = {"a": Unit("a"), "b": Unit("b"), "c": Unit("c")}
    p = only(comps, ["a.y -> b.u", "b.y -> c.u", "c.y -> a.u"])
    assert p.path == ("system", "connections")
    assert p.message.startswith("algebraic loop: a -> b -> c -> a (")


def test_a_state_breaks_the_loop_and_sets_the_gauss_seidel_order():
    # c has no feedthrough: the loop is broken there and c's output comes first
    comps = {"a": Unit("a"), "b": Unit("b"), "c": Unit("c", feedthrough=False), "s": const("s")}
    system = System(comps, ["c.y -> a.u", "a.y -> b.u", "b.y -> c.u"])
    assert system.order.index("c") < system.order.index("a") < system.order.index("b")
    # a chain declared backwards is evaluated source first
    chain = System({"b": Unit("b"), "a": Unit("a"), "s": const("s")}, ["a.y -> b.u", "s.y -> a.u"])
    assert chain.order.index("s") < chain.order.index("a") < chain.order.index("b")


def test_every_problem_is_reported_at_once():
    comps = {"src": const("src", 3), "g": gain("g", 2), "h": gain("h")}
    found = problems(comps, ["src.y -> g.u", "src.y[0] -> q.u"])
    assert [p.path for p in found] == [("system", "connections", 0), ("system", "connections", 1),
                                      ("system", "components", "h")]
    err = SystemDefinitionError(found)
    assert str(err).startswith("3 problems: src.y -> g.u: size mismatch")
