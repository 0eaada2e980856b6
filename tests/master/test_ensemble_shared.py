"""What the ensemble shares across members: one bus layout and schedule plan, compiled
gain and recording; each member still equals its one-run result bitwise."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.errors import SimulationError
from cosim.master import Experiment, simulate
from cosim.master.bus import Bus
from cosim.master.ensemble import EnsembleMaster
from cosim.master.ensemble_parts import Recording
from cosim.master.schedule import Schedule
from cosim.system import FmuComponent, System

from .helpers import block


def _two_gains(fmu, plant: dict) -> System:
    """plant -> mix (2x2 gain, inputs gathered in reverse order) -> ctrl (1x2 gain) -> plant."""
    p = {"m": 1.0, "c": 0.5, "k": 2.0, "x0": 1.0, "v0": 0.0, **plant}
    comps = {
        "plant": FmuComponent("plant", fmu, p),
        # 2 x 2: the shape where a BLAS gemv and a left-to-right sum differ in the last bit
        "mix": block("gain", "mix", K=[[0.3, -1.7], [2.9, 0.45]]),
        "ctrl": block("gain", "ctrl", K=[[-0.61, -0.27]]),
    }
    return System(comps, ["plant.v -> mix.u[0]", "plant.x -> mix.u[1]", "mix.y -> ctrl.u", "ctrl.y -> plant.F"])


def test_vectorised_matrix_gains_equal_single_runs_bitwise(msd_fmu):
    exp = Experiment(0.0, 3.0, 1e-2, ("plant.x", "plant.v", "mix.y", "ctrl.y"), record_every=3)
    plants = [{"m": 1.0 + 0.13 * i, "x0": 1.0 - 0.07 * i} for i in range(6)]
    master = EnsembleMaster([_two_gains(msd_fmu, p) for p in plants], exp)
    assert sorted(master.vectorised) == ["ctrl", "mix"]
    got = master.run()
    for p, member in zip(plants, got):
        ref = simulate(_two_gains(msd_fmu, p), exp)
        assert member.error == "" and member.result.names == ref.names
        assert member.result.time.tobytes() == ref.time.tobytes()
        assert member.result.values.tobytes() == ref.values.tobytes()
    assert not np.array_equal(got[0].result.values, got[-1].result.values)
    # every member's grid is the one grid, shared and read-only
    assert got[0].result.time is got[-1].result.time and not got[0].result.time.flags.writeable


def test_member_buses_are_bound_like_a_bus_of_their_own(msd_fmu):
    systems = [_two_gains(msd_fmu, {"x0": 0.5 * i}) for i in range(3)]
    values = np.zeros((3, 5))
    first = Bus(systems[0], values=values[0])
    others = [Bus(s, values=values[m], like=first) for m, s in enumerate(systems) if m]
    alone = Bus(_two_gains(msd_fmu, {}))
    for bus, m in zip([first, *others], range(3)):
        assert bus.out_index.keys() == alone.out_index.keys()
        assert all(np.array_equal(bus.out_index[k], alone.out_index[k]) for k in alone.out_index)
        mix = bus.system.components["mix"]
        assert bus.inputs["mix"].gather is not None  # reversed sources: gathered
        assert np.shares_memory(mix.y.y, values[m]) and np.shares_memory(mix.u.u, bus.inputs["mix"].buffer)
        assert bus.inputs["ctrl"].gather is None and np.shares_memory(bus.system.components["ctrl"].u.u, values[m])
        values[m] = np.arange(5) + 10 * m
        bus.inputs["mix"].gather()
        src, _ = bus.input_sources("mix")
        assert mix.u.u.tolist() == values[m, src].tolist()


def test_a_member_unlike_the_first_is_refused(msd_fmu):
    a = _two_gains(msd_fmu, {})
    b = System({"plant": FmuComponent("plant", msd_fmu, {}), "ctrl": block("gain", "ctrl", K=[[-1.0, -1.0]])},
               ["plant.x -> ctrl.u[0]", "plant.v -> ctrl.u[1]", "ctrl.y -> plant.F"])
    first = Bus(a)
    with pytest.raises(ValueError, match="same components"):
        Bus(b, like=first)
    plan = Schedule(a, first, 0.01)
    c = _two_gains(msd_fmu, {})
    c.components["mix"].period = 0.02  # as if a member's block had another period
    with pytest.raises(SimulationError, match="differs from the first"):
        Schedule(c, Bus(c, like=first), 0.01, like=plan)


@pytest.mark.parametrize("n", [1, 7])
def test_recording_copies_the_selected_columns_member_major(n):
    rng = np.random.default_rng(n)
    values = np.zeros((n, 6))
    idx = np.array([4, 0, 4, 2])
    rec = Recording(values, idx, 9)
    rows = []
    for _ in range(9):
        values[:] = rng.standard_normal((n, 6))
        rows.append(values[:, idx].copy())
        rec.record()
    table = rec.table()
    assert table.shape == (n, 9, 4)
    assert table.tobytes() == np.ascontiguousarray(np.stack(rows, axis=1)).tobytes()
