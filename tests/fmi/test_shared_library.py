"""Instances of one FMU share one loaded library (cosim.fmi.library) and keep their own state.

Set-up goes through raw ctypes calls on the shared function table: its failures must name
the FMU, the function, the time and the status as FMPy's wrappers did; instances of one
library must not see each other's parameters or state; the library outlives any instance.
"""

from __future__ import annotations

import logging

import numpy as np
import pytest

from cosim.errors import FmiCallError
from cosim.fmi import FmuSlave, build_fmu
from cosim.master import Master
from cosim.master.ensemble import EnsembleMaster
from cosim.master.experiment import Experiment

from ..master.helpers import msd_state_feedback


def test_instances_share_the_library_and_keep_their_own_state():
    fmu = build_fmu("MassSpringDamper")
    a, b = FmuSlave(fmu, "a", {"x0": 1.0, "k": 2.0}), FmuSlave(fmu, "b", {"x0": -3.0, "k": 8.0})
    assert a._lib is b._lib  # one loaded binary and function table
    ya, yb = np.zeros(2), np.zeros(2)
    a.bind(np.zeros(1), ya)
    b.bind(np.zeros(1), yb)
    a.setup(0.0)
    b.setup(0.0)
    assert ya.tolist() == [1.0, 0.0] and yb.tolist() == [-3.0, 0.0]
    for k in range(100):
        a.do_step(k * 1e-3, 1e-3)
        b.do_step(k * 1e-3, 1e-3)
    # unforced x'' = -k x / m - c v / m: x falls as cos(sqrt(k) t) for small damping
    assert 0.99 < ya[0] < 1.0 and -3.0 < yb[0] < -2.8
    a.terminate()  # frees a's instance only: b goes on, and a new instance can be made
    b.do_step(0.1, 1e-3)
    c = FmuSlave(fmu, "c", {"x0": 1.0, "k": 2.0})
    yc = np.zeros(2)
    c.bind(np.zeros(1), yc)
    c.setup(0.0)
    for k in range(100):
        c.do_step(k * 1e-3, 1e-3)
    assert yc.tolist() == ya.tolist()  # the same parameters give the same numbers, bitwise
    b.terminate()
    c.terminate()


def test_a_set_up_failure_names_fmu_function_time_and_status():
    # dt = 0 is refused by the plant at fmi2ExitInitializationMode (status Error)
    s = FmuSlave(build_fmu("MassSpringDamper"), "p", {"dt": 0.0})
    s.bind(np.zeros(1), np.zeros(2))
    with pytest.raises(FmiCallError) as info:
        s.setup(0.25)
    assert str(info.value) == "FMU 'p': fmi2ExitInitializationMode returned Error (status 3) at t=0.25 s"
    s.terminate()  # after Error only fmi2FreeInstance is called; no crash, idempotent
    s.terminate()


def test_a_member_failing_at_set_up_fails_alone_in_an_ensemble(caplog):
    fmu = build_fmu("MassSpringDamper")
    exp = Experiment(0.0, 0.2, 1e-3, ("plant.x", "plant.v"))
    plants = [{"x0": 1.0}, {"x0": 0.5, "dt": 0.0}, {"x0": -1.0}]
    with caplog.at_level(logging.ERROR, logger="cosim.fmi.fmu"):
        got = EnsembleMaster([msd_state_feedback(fmu, (1.0, 0.7), p) for p in plants], exp).run()
    assert got[1].result is None
    assert got[1].error == "FMU 'plant': fmi2ExitInitializationMode returned Error (status 3) at t=0 s"
    # the FMU's own log line reached Python through the shared C logger, naming the instance
    assert any("FMU 'plant'" in r.getMessage() and "dt must be > 0" in r.getMessage() for r in caplog.records)
    for m in (0, 2):
        ref = Master(msd_state_feedback(fmu, (1.0, 0.7), plants[m]), exp).run()
        np.testing.assert_array_equal(got[m].result.values, ref.values)
