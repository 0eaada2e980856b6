"""FMU jobs of speculative event location (cosim/fmi/member_jobs.py): restore, advance, save,
several jobs of one member on its one instance in one C call, failures reported per job."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from cosim.errors import FmuError
from cosim.fmi.member_jobs import MemberJobs, MemberSnapshots
from cosim.master import Experiment
from cosim.master.ensemble import EnsembleMaster

from .test_ensemble_grouped import _sine_trigger_plant


def test_jobs_equal_stepper_advances_and_fail_alone(msd_fmu):
    ms = EnsembleMaster([_sine_trigger_plant(msd_fmu, 0.05, k) for k in (2.0, 3.0)],
                        Experiment(0.0, 0.5, 0.1, ("plant.x",)))
    ms._setup()
    try:
        ms.values[:, :] = 0.7  # every input (the held force) at 0.7
        snaps = [[f.slave.get_state() for f in fmus] for fmus in ms.fmus]
        jobs = MemberJobs(ms.stepper, [[f.slave for f in fmus] for fmus in ms.fmus], ms.values, 3)
        assert jobs.ensure(np.array([0, 1])) == []
        src = ms.values.copy()
        # member 1 three times from its snapshot (the last at a time its state is not at), member 0 once
        plan = [(1, 0.0, 0.05), (0, 0.0, 0.02), (1, 0.0, 0.01), (1, 0.3, 0.05)]
        n = len(plan)
        jobs.buffers(n)
        for j, (m, t, h) in enumerate(plan):
            jobs.job_m[j], jobs.t[j], jobs.h[j] = m, t, h
            jobs.snap[j] = [ctypes.addressof(s) for s in snaps[m]]
            jobs.save[j] = jobs.pool[m, :, j % 3]
            jobs.job_src[j] = m
        dst = np.full((n, ms.values.shape[1]), np.nan)
        failed = jobs.run(n, dst, src)
        assert [j for j, _ in failed] == [3] and isinstance(failed[0][1], FmuError)
        # each job as the stepper's advance from the restored snapshot
        for j, (m, t, h) in enumerate(plan[:3]):
            for f, s in zip(ms.fmus[m], snaps[m]):
                f.slave.set_state(s)
            ms.values[:] = src
            st = ms.stepper
            st.select[:] = 0
            st.select[m] = 1
            st.t_at[m], st.h_at[m] = t, h
            assert st.advance_at() == []
            cols = np.flatnonzero(~np.isnan(dst[j]))
            assert cols.size and np.array_equal(dst[j, cols], ms.values[m, cols])
        assert not np.array_equal(dst[0], dst[2])  # different h, different state
    finally:
        for m in range(ms.n):
            ms._terminate_member(m)


def test_outputs_must_be_bus_slices(msd_fmu):
    ms = EnsembleMaster([_sine_trigger_plant(msd_fmu, 0.05, k) for k in (2.0, 3.0)],
                        Experiment(0.0, 0.5, 0.1, ("plant.x",)))
    ms._setup()
    try:
        with pytest.raises(ValueError, match="slice of its member's bus row"):
            MemberJobs(ms.stepper, [[f.slave for f in fmus] for fmus in ms.fmus], np.zeros_like(ms.values), 2)
    finally:
        for m in range(ms.n):
            ms._terminate_member(m)


def test_snapshots_of_all_members_in_one_call(msd_fmu):
    """MemberSnapshots takes what each slave's get_state takes, keeps the slave's record of the
    handle's time (set_state restores it), and leaves the members outside ``live`` alone."""
    ms = EnsembleMaster([_sine_trigger_plant(msd_fmu, 0.05, k) for k in (2.0, 3.0, 4.0)],
                        Experiment(0.0, 0.5, 0.1, ("plant.x",)))
    ms._setup()
    try:
        ms.values[:, :] = 0.7
        st = ms.stepper
        handles = [[None] for _ in range(ms.n)]
        snaps = MemberSnapshots([[f.slave for f in fmus] for fmus in ms.fmus], handles)
        assert snaps.snapshot((0, 1, 2)) == []  # first: allocated by the slaves
        assert all(h[0] is not None for h in handles)
        first = [h[0] for h in handles]
        assert st.advance(0.0, 0.1) == []
        assert snaps.snapshot((0, 2)) == []  # in C, into the same handles; member 1 not taken
        assert [h[0] for h in handles] == first
        at_01 = ms.values.copy()
        assert st.advance(0.1, 0.1) == []
        after = ms.values.copy()
        assert not np.array_equal(after, at_01)
        for m in range(ms.n):
            slave = ms.fmus[m][0].slave
            slave.set_state(handles[m][0])
            assert slave.time == (0.1 if m != 1 else 0.0)  # the handle's time, as get_state records it
        ms.values[:] = at_01
        st.select[:] = 0
        st.select[[0, 2]] = 1
        st.t_at[:], st.h_at[:] = 0.1, 0.1
        assert st.advance_at() == []
        assert np.array_equal(ms.values[[0, 2]], after[[0, 2]])  # the snapshot at 0.1, advanced again
    finally:
        for m in range(ms.n):
            ms._terminate_member(m)
