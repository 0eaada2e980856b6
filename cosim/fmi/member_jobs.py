"""Rounds of "restore, advance, save" jobs on an ensemble's FMU instances, one C call each.

Speculative event location (:mod:`cosim.master.ensemble_rounds`) probes several times
of one member in one round, each from the member's snapshot and on the member's own
instances, one after the other. :class:`MemberJobs` hands all the jobs of a round to
``csrc/member_jobs.c``: per job, SetFMUState of every FMU of the member, the stepper's
own ``cosim_advance`` (the calls :class:`~cosim.fmi.EnsembleStepper` makes for that
member), a copy of the outputs into the job's row of a (jobs, bus size) array, and
GetFMUState into a handle of the job's slot.

State handles: each member has ``slots`` handles per FMU, allocated on the member's
first use by its slave (so the slave frees them when it terminates). Jobs name handles
by the address of their storage (a ``c_void_p``), so the caller can hand a handle from
one role to another by swapping addresses (:attr:`pool`).
"""

from __future__ import annotations

import ctypes
from ctypes import c_int, c_void_p
from pathlib import Path
from typing import Any

import numpy as np

from cosim.errors import CosimError, FmuError
from cosim.fmi.status import check_status
from cosim.fmi.stepper import EnsembleStepper, report
from cosim.fmi import stepper as _stepper
from cosim.native import cached_library

_SOURCE = Path(__file__).with_name("csrc") / "member_jobs.c"
_LIB: ctypes.CDLL | None = None


def _library() -> ctypes.CDLL:
    global _LIB
    if _LIB is None:
        lib = ctypes.CDLL(str(cached_library(_SOURCE, "member_jobs", "cosim member jobs", error=FmuError)))
        # cosim_member_jobs is called through its packed form (MemberJobs._io_args)
        lib.cosim_member_jobs_p.restype = c_int
        lib.cosim_member_jobs_p.argtypes = [c_void_p]
        lib.cosim_get_states.restype = c_int
        lib.cosim_get_states.argtypes = [c_int, c_int] + [c_void_p] * 5
        _LIB = lib
    return _LIB


class MemberJobs:
    """The FMU side of speculative event location for the members of one ensemble.

    Parameters
    ----------
    stepper : EnsembleStepper
        The ensemble's stepper (its C records are advanced).
    slaves : list of (list of FmuSlave or None)
        Member m's F FMUs, as given to the stepper.
    bus : ndarray, shape (N, size)
        The ensemble's bus; every FMU's output buffer is a slice of its member's row.
    slots : int
        State handles per member and FMU.
    """

    def __init__(self, stepper: EnsembleStepper, slaves: list[list[Any] | None], bus: np.ndarray,
                 slots: int) -> None:
        self.n, self.F, self.slots = len(slaves), stepper.per_member, slots
        n, F = self.n, self.F
        self._stepper = stepper
        self._slaves = slaves
        self.comps = np.zeros(max(n * F, 1), dtype=np.uint64)
        self.set_fn = np.zeros(max(n * F, 1), dtype=np.uint64)
        self.get_fn = np.zeros(max(n * F, 1), dtype=np.uint64)
        self.outp = np.zeros(max(n * F, 1), dtype=np.uint64)
        self.out_n = np.zeros(max(n * F, 1), dtype=np.int64)
        self.dst_off = np.zeros(max(F, 1), dtype=np.int64)
        row_bytes = bus.strides[0]
        for m, members in enumerate(slaves):
            for f, s in enumerate(members or ()):
                i = m * F + f
                self.comps[i] = s._c.value or 0
                self.set_fn[i] = _stepper._fn_address(s._setst_fn)
                self.get_fn[i] = _stepper._fn_address(s._getst_fn)
                out = s._outputs
                self.outp[i] = out.ctypes.data
                self.out_n[i] = out.size
                off = out.ctypes.data - bus[m].ctypes.data
                if not (0 <= off and off + 8 * out.size <= row_bytes) or off % 8:
                    raise ValueError("an FMU's outputs are not a slice of its member's bus row")
                self.dst_off[f] = off // 8
        #: per member, FMU and slot: the address of a handle's storage (0: not allocated yet)
        self.pool = np.zeros((n, max(F, 1), slots), dtype=np.uint64)
        self._handles: list[list[c_void_p]] = [[] for _ in range(n)]
        self._fn_p = _library().cosim_member_jobs_p  # cosim_member_jobs, its arguments packed (_io_args)
        self._advance = _stepper._fn_address(_stepper._library().cosim_advance)
        self._records = ctypes.addressof(stepper._array)
        self._stride = ctypes.sizeof(_stepper._CosimFmu)
        self._cap = 0
        # by (id(dst), id(src)) of a run: (dst, src, their call arguments), see _io_args
        self._io: dict[tuple[int, int], tuple[np.ndarray, np.ndarray, np.ndarray, int]] = {}
        self._grow(64)

    def ensure(self, members: np.ndarray) -> list[tuple[int, Exception]]:
        """Allocate the slot handles of these members (master indices) where not done yet;
        return (member, error) of those whose FMU could not give a state handle."""
        failed: list[tuple[int, Exception]] = []
        for m in members.tolist():
            if self.pool[m, 0, 0]:
                continue
            try:
                for f, s in enumerate(self._slaves[m] or ()):
                    for k in range(self.slots):
                        h = s.get_state()  # allocated and tracked by the slave (freed at terminate)
                        self._handles[m].append(h)
                        self.pool[m, f, k] = ctypes.addressof(h)
            except Exception as exc:
                self.pool[m] = 0
                failed.append((m, exc))
        return failed

    def _grow(self, jobs: int) -> None:
        cap = max(jobs, 2 * self._cap, 64)
        F = max(self.F, 1)
        self.job_m = np.zeros(cap, dtype=np.int64)
        self.t = np.zeros(cap)
        self.h = np.zeros(cap)
        self.snap = np.zeros((cap, F), dtype=np.uint64)
        self.save = np.zeros((cap, F), dtype=np.uint64)
        self.job_src = np.zeros(cap, dtype=np.int64)
        self._where = np.zeros(cap, dtype=np.int32)
        self._fmu = np.zeros(cap, dtype=np.int32)
        self._outs = (_stepper._Outcome * cap)()
        self._cap = cap
        self._head = (self.job_m.ctypes.data, self.t.ctypes.data, self.h.ctypes.data,
                      self._records, self._stride, self._advance,
                      self.comps.ctypes.data, self.set_fn.ctypes.data, self.get_fn.ctypes.data,
                      self.snap.ctypes.data, self.save.ctypes.data,
                      self.outp.ctypes.data, self.out_n.ctypes.data)
        self._dst_off = self.dst_off.ctypes.data
        self._job_src = self.job_src.ctypes.data
        self._io = {}  # the offsets' address is one of the arguments
        self._tail = (self._where.ctypes.data, self._fmu.ctypes.data, ctypes.addressof(self._outs))

    def buffers(self, jobs: int) -> None:
        """Make room for this many jobs in :attr:`job_m`, :attr:`t`, :attr:`h`, :attr:`snap`,
        :attr:`save` and :attr:`job_src` (filled by the caller before :meth:`run`)."""
        if jobs > self._cap:
            self._grow(jobs)

    def run(self, jobs: int, dst: np.ndarray, src: np.ndarray) -> list[tuple[int, CosimError]]:
        """Run the first ``jobs`` jobs of the buffers; return (job index, error) of those that failed.

        The caller fills, per job j: :attr:`job_m` (member, master index; a member's jobs run
        in this order), :attr:`t` and :attr:`h` (start and length of its advance, s),
        :attr:`snap` and :attr:`save` (per FMU the storage address of the handle to restore
        from and to save into, 0: not saved), :attr:`job_src`.

        Parameters
        ----------
        dst : ndarray, shape (>= jobs, size), C-contiguous
            Row j receives job j's FMU outputs at their bus positions.
        src : ndarray (rows, size), C-contiguous like ``dst``
            Before job j, each FMU's output buffer (a slice of the member's bus row, which
            inputs may view) is put back to row ``job_src[j]`` of ``src``.
        """
        if not jobs or not self.F:
            return []
        io = self._io.get((id(dst), id(src)))
        if io is None or io[0] is not dst or io[1] is not src:
            io = self._io[id(dst), id(src)] = self._io_args(dst, src)
        packed = io[2]
        packed[0] = jobs
        n_rep = self._fn_p(io[3])
        if not n_rep:
            return []
        failed: list[tuple[int, CosimError]] = []
        for j in np.flatnonzero(self._where[:jobs] != -1).tolist():
            m, w = int(self.job_m[j]), int(self._where[j])
            out = self._outs[j]
            try:
                if w >= 0:
                    paths = self._stepper._paths[m]
                    report(paths[w // 4], w % 4, float(self.t[j]), int(out.status), int(out.flags),
                           float(out.last_time), int(out.group), int(out.element))
                else:
                    s = self._slaves[m][int(self._fmu[j])]  # type: ignore[index]
                    name = ("fmi3SetFMUState" if s._is3 else "fmi2SetFMUstate") if w == -2 else \
                        ("fmi3GetFMUState" if s._is3 else "fmi2GetFMUstate")
                    check_status(s.instance_name, name, float(self.t[j]), int(out.status))
            except CosimError as exc:
                failed.append((j, exc))
        return failed

    def _io_args(self, dst: np.ndarray, src: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """(dst, src, the packed arguments of ``cosim_member_jobs_p`` for them (int64; element 0,
        the number of jobs, set per call), the packed array's address), checked and made once
        per pair of arrays (the caller runs its rounds on the same few arrays, its sub-ensembles'
        buses; holding them keeps their ids and addresses valid)."""
        if src.strides != dst.strides or not (src.flags.c_contiguous and dst.flags.c_contiguous):
            raise ValueError("src and dst need the same C-contiguous layout")
        args = (0, self.F, *self._head, dst.ctypes.data, dst.strides[0] // 8, self._dst_off,
                src.ctypes.data, self._job_src, *self._tail)
        packed = np.array([int(a) for a in args], dtype=np.uint64).view(np.int64)
        return dst, src, packed, packed.ctypes.data


class MemberSnapshots:
    """The FMU snapshot of every live member at the start of a step, in one C call.

    The same calls as each member's ``slave.get_state(handle)`` on its locator's handles
    (GetFMUState into the handle, in member order), and the same bookkeeping: each
    slave's record of the handle's time. A member whose handles are not allocated yet
    (its first snapshot) takes the Python path, which allocates them.

    Parameters
    ----------
    slaves : list of (list of FmuSlave or None)
        Member m's FMUs (None: the member failed at setup).
    handles : list of list
        Member m's handles, one per FMU (its locator's list, filled in place; None: not
        allocated). A live member's handle objects stay the same once allocated.
    """

    def __init__(self, slaves: list[list[Any] | None], handles: list[list[Any]]) -> None:
        self.n = n = len(slaves)
        self.F = F = max((len(s) for s in slaves if s), default=0)
        self._slaves, self._handles = slaves, handles
        self.comps = np.zeros(max(n * F, 1), dtype=np.uint64)
        self.get_fn = np.zeros(max(n * F, 1), dtype=np.uint64)
        for m, members in enumerate(slaves):
            for f, s in enumerate(members or ()):
                self.comps[m * F + f] = s._c.value or 0
                self.get_fn[m * F + f] = _stepper._fn_address(s._getst_fn)
        self.addr = np.zeros(max(n * F, 1), dtype=np.uint64)
        self.take = np.zeros(max(n, 1), dtype=np.uint8)
        self.status = np.zeros(max(n * F, 1), dtype=np.int32)
        self._args = (n, F, self.take.ctypes.data, self.comps.ctypes.data, self.get_fn.ctypes.data,
                      self.addr.ctypes.data, self.status.ctypes.data)
        self._fn = _library().cosim_get_states
        self._seen: tuple[int, ...] | None = None
        self._alone: list[int] = []
        self._books: list[tuple[dict[int, Any], int, Any, Any]] = []

    def _plan(self, live: tuple[int, ...]) -> None:
        """Which live members the C call serves (their handles allocated), and their bookkeeping."""
        F = self.F
        self.take[:] = 0
        self._alone = []
        self._books = []
        for m in live:
            states = self._handles[m]
            if any(h is None for h in states) or len(states) != len(self._slaves[m] or ()):
                self._alone.append(m)
                continue
            self.take[m] = 1
            for f, (s, h) in enumerate(zip(self._slaves[m], states)):  # type: ignore[arg-type]
                self.addr[m * F + f] = ctypes.addressof(h)
                self._books.append((s._states, id(h), h, s))
        self._seen = live

    def snapshot(self, live: tuple[int, ...]) -> list[tuple[int, Exception]]:
        """GetFMUState of every FMU of every member of ``live`` into its handles; return
        (member, error) of those whose snapshot failed (the error the slave raises)."""
        if live is not self._seen:
            self._plan(live)
        failed: list[tuple[int, Exception]] = []
        if self._alone:
            for m in self._alone:
                states = self._handles[m]
                try:
                    for f, s in enumerate(self._slaves[m]):  # type: ignore[arg-type]
                        states[f] = s.get_state(states[f])
                except Exception as exc:
                    failed.append((m, exc))
            self._seen = None  # allocated now: the C call serves them from the next step on
        reported = self._fn(*self._args)
        if not reported:
            for states, key, h, s in self._books:
                states[key] = (h, s.time)
            return failed
        F, status = self.F, self.status
        bad: set[int] = set()
        for m in np.flatnonzero(self.take).tolist():
            for f, s in enumerate(self._slaves[m]):  # type: ignore[arg-type]
                st = int(status[m * F + f])
                if st:
                    try:
                        s._status(st, "fmi3GetFMUState" if s._is3 else "fmi2GetFMUstate", s.time)
                    except Exception as exc:
                        failed.append((m, exc))
                        bad.add(m)
                        break
        for m in np.flatnonzero(self.take).tolist():
            if m in bad:
                continue
            for s, h in zip(self._slaves[m], self._handles[m]):  # type: ignore[arg-type]
                s._states[id(h)] = (h, s.time)
        failed.sort(key=lambda item: item[0])
        return failed
