"""The probe pass of event location puts back the state of the blocks whose output it ran.

:meth:`cosim.master.events.EventLocator.probe` snapshots a block just before its output call
unless the block declares that the call leaves its state alone
(:meth:`cosim.blocks.base.Block.output_keeps_state`); a block without the declaration (any
user block) is put back as before, and the declarations change no number.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks import block_class
from cosim.blocks.base import Block, Port, PortViews
from cosim.blocks.triggers.threshold import SendOnDelta
from cosim.master import Experiment, Master, simulate
from cosim.system import FmuComponent, System

H = 0.1


class CountingPass(Block):
    """y = u, counting its output calls in its state (a user block: no declaration)."""

    kind = "test.counting_pass"
    state_fields: ClassVar[tuple[str, ...]] = ("calls",)

    def setup(self) -> None:
        self.inputs = (Port("u"),)
        self.outputs = (Port("y"), Port("calls"))
        self.calls = 0

    def start(self, t0: float) -> None:
        self.calls = 0

    def output(self, t: float) -> None:
        self.calls += 1
        self.y.y[:] = self.u.u
        self.y.calls[0] = self.calls


class UndeclaredSendOnDelta(SendOnDelta):
    """send-on-delta with Block's answer (False) to ``output_keeps_state``: always put back."""

    def output_keeps_state(self, indicator: float | None = None) -> bool:
        return Block.output_keeps_state(self, indicator)


class TransmittingSendOnDelta(SendOnDelta):
    """A subclass with its own output (it may change its state however it likes)."""

    def output(self, t: float) -> None:
        super().output(t)


def _system(fmu, trig: Block) -> System:
    comps = {
        "plant": FmuComponent("plant", fmu, {"m": 1.0, "c": 0.5, "k": 2.0, "x0": 1.0, "v0": 0.0}),
        "zero": block_class("constant")("zero", value=[0.0]),
        "pass": CountingPass("pass"),
        "trig": trig,
    }
    return System(comps, ["zero.y -> plant.F", "plant.x -> pass.u", "pass.y -> trig.u"])


def _off_grid(times: np.ndarray) -> int:
    return int(np.sum(np.abs(times / H - np.round(times / H)) > 1e-9))


def test_a_user_block_whose_output_changes_its_state_is_put_back_after_every_probe(msd_fmu):
    exp = Experiment(0.0, 3.0, H, ("pass.calls",))
    res = simulate(_system(msd_fmu, block_class("trigger.send_on_delta")("trig", delta=0.05)), exp)
    times = res.event_times("trig", "transmit")
    inside = _off_grid(times)
    assert inside > 5  # events located between grid points, each after a bisection of probes
    # the counter's last value counts only the calls that stand: one per grid point and one
    # at each located time; the probes' calls (hundreds) are all rolled back
    assert res.signal("pass.calls[0]")[-1] == exp.n_steps + 1 + inside


def test_probe_puts_back_the_blocks_it_ran_and_only_the_declared_ones_skip_it(msd_fmu):
    master = Master(_system(msd_fmu, block_class("trigger.send_on_delta")("trig", delta=0.05)),
                    Experiment(0.0, 1.0, H, ()))
    master.run()
    loc = master.locator
    counter, trig = master.system.components["pass"], master.system.components["trig"]
    before = (counter.calls, trig._held.copy(), trig.count, len(master.events))
    for t in (1.0, 1.03, 1.07):
        loc.probe(t, None)
        assert (counter.calls, trig.count, len(master.events)) == (before[0], before[2], before[3])
        assert np.array_equal(trig._held, before[1])


def test_declarations_change_no_number(msd_fmu):
    exp = Experiment(0.0, 4.0, H, ("plant.x", "pass.y", "pass.calls", "trig.y"))
    runs = [simulate(_system(msd_fmu, cls("trig", delta=0.05)), exp)
            for cls in (SendOnDelta, UndeclaredSendOnDelta, TransmittingSendOnDelta)]
    for other in runs[1:]:
        assert np.array_equal(runs[0].values, other.values)
        assert [(e.time, e.component, e.kind, e.value) for e in runs[0].events] == \
            [(e.time, e.component, e.kind, e.value) for e in other.events]


def _bound_trigger(cls, **params) -> Block:
    b = cls("trig", **params)
    b.bind({"u": np.zeros(1)}, {"y": np.zeros(1)})
    b.start(0.0)
    return b


def test_trigger_keeps_its_state_only_below_a_negative_indicator():
    b = _bound_trigger(SendOnDelta, delta=0.5)
    assert not b.output_keeps_state(b.event_indicator(0.0))  # not started: the output transmits
    b.output(0.0)
    b.u.u[0] = 0.2
    ind = b.event_indicator(0.1)
    assert ind < 0 and b.output_keeps_state(ind)
    b.u.u[0] = 0.7
    assert not b.output_keeps_state(b.event_indicator(0.2))
    assert not b.output_keeps_state(None)
    # idle: it keeps its state and y holds the held value bit for bit
    b.u.u[0] = 0.2
    ind = b.event_indicator(0.3)
    b.y.y[0] = b._held[0]
    assert b.output_is_idle(ind)
    b.y.y[0] = -0.0 if b._held[0] == 0.0 else 0.0  # other bits: an output call would write them
    assert not b.output_is_idle(ind)
    b.y.y[0] = b._held[0]
    assert not b.output_is_idle(None) and not b.output_is_idle(0.0)
    # a subclass with its own output answers for itself: Block's False
    s = _bound_trigger(TransmittingSendOnDelta, delta=0.5)
    s.output(0.0)
    assert s.event_indicator(0.1) < 0 and not s.output_keeps_state(-1.0) and not s.output_is_idle(-1.0)


def test_nussbaum_controller_keeps_its_state_once_its_filters_are_set():
    from tests.blocks.test_member_law import BASE

    b = block_class("controller.nussbaum_dsc")("ctrl", **BASE)
    y = {p.name: np.zeros(p.size) for p in b.outputs}
    b.bind({"x": np.zeros(b.n), "yd": np.zeros(1)}, y)
    b.x = np.zeros(b.n_continuous)
    b.start(0.0)
    assert not b.output_keeps_state()
    b.output(0.0)
    assert b.output_keeps_state()
    assert not Block.output_keeps_state(b)


def test_relative_csch_scalar_condition_is_the_general_formula_bitwise():
    from cosim.blocks.triggers.relative_csch import csch

    rng = np.random.default_rng(5)
    b = block_class("trigger.relative_csch")("trig", mu0=0.2, mu1=1.0, shift=1.0, z0=0.7, n_errors=2)
    b.bind({"u": np.zeros(1), "z": np.zeros(2)}, {"y": np.zeros(1)})
    b.start(0.0)
    for _ in range(20000):
        scale = np.exp(rng.uniform(-30, 30, 3))
        b.u.u[0], b._held[0] = rng.standard_normal(2) * scale[:2]
        b.u.z[:] = rng.standard_normal(2) * scale[2]
        diff = b.u.u - b._held
        reference = abs(float(diff[0])) - (b._mu0 * abs(float(b._held[0]))
                                           + b._mu1 * csch(b._shift + float(np.dot(b.u.z, b.u.z)) / b._z0))
        got = b.condition(0.0)
        assert got == reference or (np.isnan(got) and np.isnan(reference))
        assert b.error_norm() == abs(float(diff[0]))


def test_sine_one_run_output_is_the_reference_expression_bitwise():
    rng = np.random.default_rng(2)
    for n in (1, 3):
        b = block_class("sine")("ref", amplitude=rng.standard_normal(n).tolist(), omega=2.7,
                                phase=rng.standard_normal(n).tolist(), offset=rng.standard_normal(n).tolist())
        bus = np.zeros(n + 3)
        b.y = PortViews({"y": bus[1:1 + n]})
        for t in rng.uniform(-50.0, 5000.0, 2000).tolist():
            b.output(t)
            ref = np.sin(b._omega * t + b._phase)
            ref *= b._amp
            ref += b._offset
            assert np.array_equal(b.y.y, ref)
