"""An FMU that cannot roll back: events snap to the grid and are marked not localized."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from cosim.master import Experiment, simulate
from cosim.system import FmuComponent, System

from ..fmi.container import make_container_fmu
from .helpers import block
from .test_events import _free_response


def test_third_party_fmu_without_rollback_snaps_events_to_grid(msd_fmu, tmp_path):
    container = make_container_fmu(msd_fmu, tmp_path / "Container.fmu", fmi_major=2)
    plant = FmuComponent("plant", container, {"x0": 1.0})
    assert not plant.can_rollback  # FMPy's container does not offer get/set FMU state
    comps = {"plant": plant, "zero": block("constant", "zero", value=[0.0]),
             "trig": block("trigger.send_on_delta", "trig", delta=0.3)}
    system = System(comps, ["zero.y -> plant.F", "plant.x -> trig.u"])
    H = 0.1
    res = simulate(system, Experiment(0.0, 1.5, H, ("plant.x",)))
    times = res.event_times("trig", "transmit")
    t1 = brentq(lambda t: _free_response(t) - 0.7, 1e-6, 1.5, xtol=1e-15)
    # the first grid point at or after the true crossing, not the crossing itself
    assert abs(times[1] - np.ceil(t1 / H) * H) < 1e-12
    assert abs(times[1] - t1) > 1e-3
    assert [e.localized for e in res.events if e.time > 0] == [False] * (len(times) - 1)
    # the plant itself (container around our FMU) still follows the analytic response
    assert np.abs(res.signal("plant.x[0]") - _free_response(res.time)).max() < 1e-9
