"""Speculative grouped event location: several bisection levels of every fired member per round.

:class:`~cosim.master.ensemble_locate.GroupLocator` takes one bisection halving of every
fired member per round; a round costs mostly fixed Python work, so a step costs what its
slowest member's ~12 rounds per event cost. Bisection's probe times are deterministic
given the bracket: level 1 probes mid = 0.5 * (lo + hi), level 2 either 0.5 * (lo + mid)
or 0.5 * (mid + hi), and so on. Here a round probes, for each member, every node of the
next ``depth`` levels of its bisection tree (2^depth - 1 probes, each "restore the
snapshot, advance from ta to the node's time, probe there"), then follows the path the
results choose: the member's bracket after the round is, bit for bit, the one the
one-run bisection reaches after those levels (same floating-point midpoints, same
``hi - lo > tol`` test, per node). A round takes fewer levels where many members are bisected
(a probe off a member's path is wasted work, a round costs about ``ROUND_COST`` probes of
fixed work whatever its size): measured on et-nussbaum-example1, a 100-seed batch of an
event-triggered rule costs 10 to 15 % less than with 3 levels every round.

Each probe is a *job*: a row of a job sub-ensemble (its bus row, continuous state and
block state start as the member's snapshot; vectorised blocks run once over all jobs,
with per-row times) and, on the FMU side, one SetFMUState / advance / GetFMUState
sequence on the member's own instances, all jobs of a round in one C call
(:class:`~cosim.fmi.member_jobs.MemberJobs`). A job's arithmetic is that of the
one-run probe at that time, so every member's events and signals stay bitwise.

The state a probe reached is kept (FMU state saved into a handle of its slot, bus and
continuous state after the advance), so the one-run COMMIT (roll back, advance to hi,
every-step outputs at hi) needs no advance of its own: the saved state at hi *is* the
state "advance from ta to hi" gives; the every-step outputs act on it and it becomes
the snapshot of the next part of the step. The one-run RECHECK (snapshot, advance to
t_{k+1}, probe at the grid point) is a job of the next round, beside the first levels
of the bisection that follows if it fires. A member's grid-point job is its last job of
a round, so a member that is done leaves its FMU instances in the state the one-run
path leaves them in (advanced from its last ta to t_{k+1}).

A job of a member that fails on the FMU side fails the member (it is then simulated
again alone, as every failed member is), also where the job was off the member's path:
the one-run path would not have made it, so the rerun decides.
"""

from __future__ import annotations

import ctypes
import functools
import math
from ctypes import c_double, c_int, c_int64, c_void_p
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cosim.errors import SimulationError
from cosim.fmi.member_jobs import MemberJobs
from cosim.master.ensemble_locate import (STORM_EVENTS, GroupLocator, _Sub, every_pass, per_member_blocks,
                                          probe_pass, storm)
from cosim.native import CFLAGS as _NATIVE_FLAGS, cached_library

if TYPE_CHECKING:
    from cosim.master.ensemble import EnsembleMaster

BISECT, FINAL, COMMIT, RECHECK, DONE = 0, 1, 2, 3, 4
#: bisection levels probed per round at most (2^DEPTH - 1 probes per member, plus the grid job)
DEPTH = 4
#: what a round costs whatever its size, in probe jobs: with fewer levels per round than
#: ``depth`` where that costs less (many members to bisect: a probe off a member's path is
#: wasted work); 0: always ``depth`` levels
ROUND_COST = 40.0
#: bisection levels probed beside a re-check at most: most re-checks find no further event in
#: the step (3 in 4 on et-nussbaum-example1), which makes the probes of a bisection after it waste
RECHECK_LEVELS = 1
#: guided rounds: a member whose bracket ends' indicators are known follows the secant's guess
#: of its crossing down its tree, one node a level, ending in the full subtree of this many
#: levels (the probe times are the bisection's midpoints whatever the guess); 0: off. Off by
#: default: on et-nussbaum-example1 (100 seeds, stop 5 s) it takes 20 % fewer rounds with the
#: same jobs, but the members then finish their brackets in different rounds and commit in 2.4x
#: as many commit passes (each a pass of the every-step outputs): 3 % slower. On a smooth
#: indicator (tests/master/test_ensemble_grouped.py) it halves the rounds.
GUIDED_TAIL = 0
_PAD = 8  # job rows: padded to one of a few sizes (fewer job sub-ensembles to build)
CFLAGS = (*_NATIVE_FLAGS, "-ffp-contract=off", "-fno-fast-math")  # midpoints as Python computes them


_LIB: ctypes.CDLL | None = None


def _library() -> ctypes.CDLL:
    """The compiled round bookkeeping (``csrc/rounds.c``), built once per source hash."""
    global _LIB
    if _LIB is None:
        path = cached_library(Path(__file__).with_name("csrc") / "rounds.c", "rounds", "cosim event rounds",
                              CFLAGS)
        lib = ctypes.CDLL(str(path))
        # sr_walk, sr_move and sr_fill are reached through their packed forms (sr_end_p, sr_fill_p)
        for name, arg_types in (("sr_jobs", [c_int, c_int, c_double, c_double] + [c_void_p] * 7 + [c_double, c_int]),
                                ("sr_rows", [c_int, c_void_p, c_int] + [c_void_p] * 3 + [c_int]),
                                ("sr_commit", [c_int, c_void_p, c_int, c_int, c_int] + [c_void_p] * 9
                                 + [c_double, c_int64, c_int64] + [c_void_p] * 3),
                                ("sr_jobs_p", [c_void_p] * 2), ("sr_fill_p", [c_int, c_void_p]),
                                ("sr_end_p", [c_void_p] * 4)):
            fn = getattr(lib, name)
            fn.restype = None if name in ("sr_rows", "sr_fill_p") else c_int
            fn.argtypes = arg_types
        _LIB = lib
    return _LIB


@functools.lru_cache(maxsize=4096)
def _padded(n: int) -> int:
    """Rows of the job sub-ensemble for n jobs: a few sizes only (each is built once, in about
    a millisecond), multiples of ``_PAD`` up to ``8 * _PAD``, then growing by 1/8: a padding row
    costs what a job costs (its block calls and integration), so at most about 1/8 is padding."""
    size = _PAD
    while size < n:
        size = size + _PAD if size < 8 * _PAD else (size * 9 // 8 + _PAD - 1) // _PAD * _PAD
    return size


def _take_rows(src: np.ndarray, idx: np.ndarray, block: Any, field: str) -> None:
    """``block.<field> = src[idx]``, into the block's own array where it has the shape and type
    (no new array per round; a snapshot is a copy, so nothing else holds it)."""
    dst = getattr(block, field)
    if type(dst) is np.ndarray and dst.base is None and dst.dtype == src.dtype and \
            dst.shape == (idx.size, *src.shape[1:]) and dst.flags.c_contiguous and src.flags.c_contiguous:
        src.take(idx, axis=0, out=dst)
    else:
        setattr(block, field, src[idx])


def _packed(args: tuple[Any, ...]) -> tuple[np.ndarray, int]:
    """Integer arguments and addresses (None: NULL) as one int64 array for the ``*_p`` calls of
    csrc/rounds.c, and its address."""
    a = np.array([0 if v is None else int(v) for v in args], dtype=np.int64)
    return a, a.ctypes.data


def _fast_rows(src: Any, dst: Any, rows: int) -> bool:
    """Whether ``dst[:rows] = src[idx]`` can be row copies in C: both arrays own, C-contiguous,
    of one dtype, ``dst`` of ``rows`` rows shaped as ``src``'s (the condition of :func:`_take_rows`)."""
    return type(src) is np.ndarray and type(dst) is np.ndarray and dst.base is None and \
        dst.dtype == src.dtype and dst.shape == (rows, *src.shape[1:]) and dst.flags.c_contiguous and \
        src.flags.c_contiguous and dst.flags.writeable


class _RowTable:
    """The arrays that move by row between two sub-ensembles (bus, continuous state, every
    block's state fields), as address tables for ``sr_rows`` / ``sr_fill``; a field that is
    not a plain own array moves by :func:`_take_rows` instead (:attr:`slow`).

    Parameters
    ----------
    src, dst : _Sub
        Rows move from ``src`` to ``dst`` (:attr:`args`: gather), and back (:attr:`back`:
        scatter of the first rows of ``dst`` into ``src``'s rows).
    rows : int
        The rows of ``dst``.
    bus, x : ndarray, optional
        Where the gather takes the bus and continuous state rows from instead of ``src``'s.
    extra : list of (ndarray, ndarray)
        Further (source, destination) arrays of the gather, rows of one element's size.
    """

    def __init__(self, src: _Sub, dst: _Sub, rows: int, bus: np.ndarray | None = None,
                 x: np.ndarray | None = None, extra: tuple[tuple[np.ndarray, np.ndarray], ...] = ()) -> None:
        fields: list[tuple[np.ndarray, np.ndarray]] = []
        self.fields: list[tuple[Any, Any, str, Any, Any]] = []
        self.slow: list[tuple[Any, Any, str]] = []
        for sb, db in zip(src.order, dst.order):
            for f in sb.state_fields:
                a, b = getattr(sb, f), getattr(db, f)
                self.fields.append((sb, db, f, a, b))
                if _fast_rows(a, b, rows) and a.ndim:
                    fields.append((a, b))
                else:
                    self.slow.append((sb, db, f))
        self._keep = [(src.values if bus is None else bus, dst.values), (src.x if x is None else x, dst.x),
                      *extra, *fields]
        self.args = self._table(self._keep)
        self._keep_back = [(dst.values, src.values), (dst.x, src.x), *[(b, a) for a, b in fields]]
        self.back = self._table(self._keep_back)

    def _table(self, pairs: list[tuple[np.ndarray, np.ndarray]]) -> tuple[int, int, int, int]:
        """(count, source addresses, destination addresses, row bytes) of ``pairs`` for sr_rows."""
        src = np.array([a.ctypes.data for a, _ in pairs], dtype=np.uint64)
        dst = np.array([b.ctypes.data for _, b in pairs], dtype=np.uint64)
        nbytes = np.array([b.itemsize * math.prod(b.shape[1:]) for _, b in pairs], dtype=np.int64)
        self.__dict__.setdefault("_arrays", []).extend((src, dst, nbytes))
        return (len(pairs), src.ctypes.data, dst.ctypes.data, nbytes.ctypes.data)

    def valid(self) -> bool:
        """Whether every field still holds the arrays the table was made for."""
        for sb, db, f, a, b in self.fields:
            if getattr(sb, f) is not a or getattr(db, f) is not b:
                return False
        return True

    def take_slow(self, idx: np.ndarray) -> None:
        """The fields the table does not serve: ``dst.<f> = src.<f>[idx]``."""
        for sb, db, f in self.slow:
            _take_rows(getattr(sb, f), idx, db, f)

    def put_slow(self, idx: np.ndarray, n: int) -> None:
        """Back: ``src.<f>[idx] = dst.<f>[:n]`` for the fields the table does not serve."""
        for sb, db, f in self.slow:
            getattr(sb, f)[idx] = getattr(db, f)[:n]


_FILL_K = 13  # where sr_fill_p's arguments hold the number of members


class _Frame:
    """The arrays of a location on one state sub-ensemble (its rows: up to that many members),
    made once, and the packed arguments of the round calls that name them.

    Parameters
    ----------
    loc : SpeculativeLocator
    S : _Sub
        The state sub-ensemble (its rows bound the members of a location).
    """

    def __init__(self, loc: SpeculativeLocator, S: _Sub) -> None:
        lib, jobs = _library(), loc.jobs
        R, P, d = S.values.shape[0], loc.P, loc.depth
        self.S, self.loc, self.P = S, loc, P
        cap = R * P
        self.rows = np.zeros(R, dtype=np.int64)
        self.ta, self.lo = np.zeros(R), np.zeros(R)
        self.commits = np.zeros(R, dtype=np.int64)
        self.phase = np.zeros(R, dtype=np.int8)
        self.jk, self.jc, self.ji = (np.zeros(cap, dtype=np.int64) for _ in range(3))
        self.te = np.zeros(cap)
        self.hit_job, self.hit_col = np.zeros(R, dtype=np.int64), np.zeros(R, dtype=np.int64)
        self.ended = np.zeros(R, dtype=np.int8)
        self.fired8 = np.zeros(cap, dtype=np.uint8)
        self.over = np.zeros(R, dtype=np.uint8)
        self.guided = loc.guided_tail > 0 and not loc._mixed
        self.g_lo, self.g_hi, self.g_job = np.full(R, np.nan), np.full(R, np.nan), np.full(cap, np.nan)
        p_glo, p_ghi = (self.g_lo.ctypes.data, self.g_hi.ctypes.data) if self.guided else (None, None)
        F = max(jobs.F, 1) if jobs is not None else 0
        self.pool = np.zeros((R, max(F, 1), P + 2), dtype=np.uint64)
        self.snap_cur = np.zeros((R, max(F, 1)), dtype=np.uint64)
        self.snap_slot, self.hi_slot = np.zeros(R, dtype=np.int64), np.zeros(R, dtype=np.int64)
        p_phase, p_lo, p_hi = self.phase.ctypes.data, self.lo.ctypes.data, S.hi.ctypes.data  # type: ignore[attr-defined]
        self.jobs_a, self.p_jobs = _packed((0, d, p_phase, p_lo, p_hi, self.jk.ctypes.data, self.jc.ctypes.data,
                                            self.te.ctypes.data, self.ji.ctypes.data, loc.recheck_levels, p_glo,
                                            p_ghi, loc.guided_tail))
        self.jobs_d = np.array([loc.tol, 0.0, loc.round_cost])
        self.walk_a, self.p_walk = _packed((0, d, p_phase, p_lo, p_hi, self.fired8.ctypes.data, self.ji.ctypes.data,
                                            self.hit_job.ctypes.data, self.hit_col.ctypes.data,
                                            self.ended.ctypes.data, self.te.ctypes.data,
                                            self.g_job.ctypes.data if self.guided else None, p_glo, p_ghi))
        self.walk_d = np.array([loc.tol, 0.0])
        fmu = jobs is not None
        self.move_a, self.p_move = _packed((0, P, F, P + 2, self.ended.ctypes.data, self.hit_job.ctypes.data,
                                            self.hit_col.ctypes.data, self.ji.ctypes.data,
                                            self.hi_slot.ctypes.data if fmu else None,
                                            self.pool.ctypes.data if fmu else None, S.values.shape[1],
                                            S.x.shape[1], S.values.ctypes.data, S.x.ctypes.data,
                                            S.bus_hi.ctypes.data, S.x_hi.ctypes.data))  # type: ignore[attr-defined]
        self.p_jobs_d, self.p_walk_d = self.jobs_d.ctypes.data, self.walk_d.ctypes.data
        self.sr_jobs_p, self.sr_fill_p, self.sr_end_p = lib.sr_jobs_p, lib.sr_fill_p, lib.sr_end_p
        self.commit_head = (P, F, P + 2, *((self.snap_slot.ctypes.data, self.hi_slot.ctypes.data,
                                             self.snap_cur.ctypes.data, self.pool.ctypes.data) if fmu
                                           else (None,) * 4),
                            self.ta.ctypes.data, self.lo.ctypes.data, p_hi, self.commits.ctypes.data, p_phase)
        self.commit_tail = (self.over.ctypes.data, p_glo, p_ghi)
        ms = loc.ms
        if not (ms.values.flags.c_contiguous and S.values.flags.c_contiguous):
            raise ValueError("the bus rows move as C-contiguous rows")
        if fmu:
            jobs.buffers(cap)  # type: ignore[union-attr]
            self._fmu_args = (F, P + 2, jobs.job_m.ctypes.data, jobs.t.ctypes.data,  # type: ignore[union-attr]
                              jobs.h.ctypes.data, jobs.snap.ctypes.data, jobs.save.ctypes.data,  # type: ignore[union-attr]
                              jobs.job_src.ctypes.data, self.snap_cur.ctypes.data,  # type: ignore[union-attr]
                              self.pool.ctypes.data)
            self._job_bufs = jobs.job_m  # type: ignore[union-attr]
        else:
            self._fmu_args = (0, 0) + (None,) * 8
            self._job_bufs = None
        self._head = (self.jk.ctypes.data, self.jc.ctypes.data, self.te.ctypes.data, self.ta.ctypes.data)
        self._bus = (0, self.rows.ctypes.data, ms.values.ctypes.data, S.values.ctypes.data, S.values.shape[1])
        #: per job sub-ensemble size: (its row table, its packed sr_fill arguments)
        self.fills: dict[int, tuple[_RowTable, tuple[np.ndarray, int]]] = {}

    def fill_args(self, J: _Sub, table: _RowTable) -> tuple[np.ndarray, int]:
        """sr_fill_p's arguments for the job sub-ensemble ``J`` (number of members: set per location)."""
        out = _packed((J.values.shape[0], *self._head, *J.fill_head,  # type: ignore[attr-defined]
                       *table.args, *self._bus, *self._fmu_args))
        assert out[0][_FILL_K] == 0
        return out

    def start(self, K: int, ta0: float, tb: float) -> None:
        """A location of K members over [ta0, tb] (s): the members' brackets, phases and counts."""
        S, P = self.S, self.P
        jobs = self.loc.jobs
        if jobs is not None and jobs.job_m is not self._job_bufs:
            raise RuntimeError("the FMU jobs' buffers moved")  # buffers() made room for every location first
        self.jobs_a[0] = self.walk_a[0] = self.move_a[0] = K
        self.jobs_d[1] = self.walk_d[1] = tb
        self.ta[:K] = ta0
        self.lo[:K] = ta0
        S.hi[:K] = tb  # type: ignore[attr-defined]
        S.bus_hi[:K] = 0.0  # type: ignore[attr-defined]
        S.x_hi[:K] = 0.0  # type: ignore[attr-defined]
        self.commits[:K] = 0
        self.phase[:K] = BISECT
        self.g_lo[:K] = np.nan
        self.g_hi[:K] = np.nan
        self.snap_slot[:K] = -1
        self.hi_slot[:K] = P


def _discard(component: str, kind: str, time: float, value: float) -> None:
    """Event sink of the job rows: a probe's events are undone anyway."""


class SpeculativeLocator:
    """Locate the events of every fired member of an :class:`EnsembleMaster` together,
    ``depth`` bisection levels per round.

    Parameters
    ----------
    master : EnsembleMaster
        Set up (locators made); :func:`~cosim.master.ensemble_locate.can_group` holds.
    depth : int
        Bisection levels per round at most (1: one halving a round, as the one-run path).
    round_cost : float
        What a round costs besides its jobs, in jobs: a round takes fewer than ``depth``
        levels where that costs less by this measure (``sr_jobs`` of csrc/rounds.c); 0: always
        ``depth``. Only the number of probes depends on it, never a member's result.
    recheck_levels : int
        Levels of the bisection that follows a re-check probed beside it, at most (0: the
        re-check's grid job alone).
    guided_tail : int
        Guided rounds (``GUIDED_TAIL``): levels of the full subtree at the end of a guessed
        path; 0: every round a full subtree. Only which nodes are probed depends on it.
    """

    def __init__(self, master: EnsembleMaster, depth: int = DEPTH, round_cost: float = ROUND_COST,
                 recheck_levels: int = RECHECK_LEVELS, guided_tail: int = GUIDED_TAIL) -> None:
        self.ms = ms = master
        self.guided_tail = guided_tail
        self.round_cost = round_cost
        self.recheck_levels = recheck_levels
        exp = master.exp
        self.H, self.t0, self.tol, self.max_events = exp.step, exp.start, exp.event_tolerance, \
            exp.max_events_per_step
        self.depth = depth
        self.P = 1 << depth  # job columns: heap nodes 0 .. P-2, column P-1 the grid-point job
        skip = {id(ms.buses[m].inputs[name].gather) for name in ms.vectorised for m in range(ms.n)}
        self.member_gathers = [[g for g in s.advance_gathers if id(g) not in skip] for s in ms.schedules]
        self.any_member_gathers = any(self.member_gathers)
        self.jobs: MemberJobs | None = None
        if ms.stepper is not None:
            self.jobs = MemberJobs(ms.stepper, [[f.slave for f in fmus] for fmus in ms.fmus], ms.values,
                                   self.P + 2)
            self.jobs.buffers(_padded(ms.n) * self.P)  # room for any round: the buffers never move
        # vectorised blocks whose member-axis instance holds per-member parameters
        self.per_member = sorted(per_member_blocks(ms))
        # the S rows of a commit pass, at an address made once (sr_commit and sr_rows read them)
        self._commit_rows = np.zeros(_padded(ms.n), dtype=np.int64)
        self._commit_rows_p = self._commit_rows.ctypes.data
        self._states: dict[int, _Sub] = {}
        self._job_subs: dict[int, _Sub] = {}
        self._commit_subs: dict[int, _Sub] = {}
        # row tables (S rows, job or commit rows): kept while the blocks keep their state arrays
        self._tables: dict[tuple[int, int], _RowTable] = {}
        self._commit_tables: dict[tuple[int, int], _RowTable] = {}
        self._mixed: bool | None = None

    # ------------------------------------------------------------------ sub-ensembles
    def _state_sub(self, k: int) -> _Sub:
        sub = self._states.get(k)
        if sub is None:
            sub = self._states[k] = _Sub(self.ms, k)
            sub.bus_hi = np.zeros_like(sub.values)  # type: ignore[attr-defined]
            sub.x_hi = np.zeros_like(sub.x)  # type: ignore[attr-defined]
            sub.hi = np.zeros(k)  # type: ignore[attr-defined]
        return sub

    def _job_sub(self, rows: int) -> _Sub:
        sub = self._job_subs.get(rows)
        if sub is None:
            sub = self._job_subs[rows] = _Sub(self.ms, rows)
            for b in sub.order:
                b._member_emits = [_discard] * rows
            sub.jk = np.zeros(rows, dtype=np.int64)  # type: ignore[attr-defined]
            sub.te = np.zeros(rows)  # type: ignore[attr-defined]
            sub.bus_adv = np.zeros_like(sub.values)  # type: ignore[attr-defined]
            sub.x_adv = np.zeros_like(sub.x)  # type: ignore[attr-defined]
            sub.fill_head = (sub.jk.ctypes.data, sub.te.ctypes.data,  # type: ignore[attr-defined]
                             sub.t_col.ctypes.data, sub.h_col.ctypes.data)
            # for sr_move: the bus and continuous states after the advance and after the probe
            sub.addresses = (sub.bus_adv.ctypes.data, sub.values.ctypes.data,  # type: ignore[attr-defined]
                             sub.x_adv.ctypes.data, sub.x.ctypes.data)
            sub.packed = _packed(sub.addresses)  # type: ignore[attr-defined]
            sub.g = np.zeros(rows)  # type: ignore[attr-defined]
        if self._mixed is None:
            self._mixed = any(sampled or mult != 1 for mult, sampled, *_ in sub.probe_ops)
        return sub

    # ------------------------------------------------------------------ location
    def resolve(self, k: int, rows: np.ndarray, bus: np.ndarray, x: np.ndarray, n_ev: list[int]) -> None:
        """Locate the events of step k of the members ``rows``, as GroupLocator.resolve."""
        ms = self.ms
        rows = np.ascontiguousarray(rows, dtype=np.int64)  # its address goes to sr_fill
        K = rows.size
        n_rows = _padded(K)
        S = self._state_sub(n_rows)
        # rows past K are padding (copies of the first member's): never probed, never unbound
        padded = rows if n_rows == K else np.concatenate([rows, np.full(n_rows - K, rows[0], dtype=rows.dtype)])
        S.bind(ms, padded)
        S.values[:] = bus[padded]
        S.x[:] = x[padded]
        for m in rows.tolist():
            del ms.events[m][n_ev[m]:]
        try:
            self._locate(S, k, rows)
        finally:
            S.unbind(ms, rows)

    def _frame(self, S: _Sub) -> _Frame:
        """The location arrays of the state sub-ensemble ``S`` (made on its first location)."""
        fr = S.__dict__.get("frame")
        if fr is None:
            if self._mixed is None:
                self._job_sub(_PAD)
            fr = S.frame = _Frame(self, S)  # type: ignore[attr-defined]
        return fr

    def _locate(self, S: _Sub, k: int, rows: np.ndarray) -> None:
        ms, jobs = self.ms, self.jobs
        K, H = rows.size, self.H
        ta0 = self.t0 + k * H
        tb = self.t0 + (k + 1) * H
        fr = self._frame(S)
        fr.start(K, ta0, tb)
        fr.rows[:K] = rows
        rows = fr.rows[:K]  # the members, at an address the packed calls hold
        phase, commits = fr.phase[:K], fr.commits[:K]
        guided = fr.guided
        jc, fired8, g_job = fr.jc, fr.fired8, fr.g_job
        if jobs is not None:
            for m, exc in jobs.ensure(rows):
                ms._fail(m, exc)
            pool = fr.pool[:K]  # (K, F, P + 2): slots 0..P-1 the job columns', P and P+1 roles
            jobs.pool.take(rows, axis=0, out=pool)
            fr.snap_cur[:K] = self._snap_addresses(rows)  # (K, F): the handles of each member's current snapshot
        sr_jobs_p, sr_fill_p, sr_end_p = fr.sr_jobs_p, fr.sr_fill_p, fr.sr_end_p
        p_jobs, p_jobs_d, p_walk, p_walk_d, p_move = fr.p_jobs, fr.p_jobs_d, fr.p_walk, fr.p_walk_d, fr.p_move
        commit_args = (*fr.commit_head, tb, self.max_events, STORM_EVENTS, *fr.commit_tail)
        over = fr.over
        fills = fr.fills
        tables, commit_tables = self._tables, self._commit_tables
        ms._label = "event location"
        n_commit = 0
        try:
            while True:
                if ms.errors:
                    phase[[m in ms.errors for m in rows.tolist()]] = DONE
                if n_commit:
                    self._commits(S, rows, phase, ta0, commits, commit_tables, over, commit_args)
                nj = sr_jobs_p(p_jobs, p_jobs_d)
                if not nj:
                    return
                n_rows = _padded(nj)
                J = self._job_sub(n_rows)
                fill = fills.get(n_rows)
                if fill is None or not fill[0].valid():
                    table = tables.get((S.values.shape[0], n_rows))
                    if table is None or not table.valid():
                        table = tables[S.values.shape[0], n_rows] = _RowTable(S, J, n_rows)
                    fill = fills[n_rows] = (table, fr.fill_args(J, table))
                fill[1][0][_FILL_K] = K
                # job rows: padded table, each row's advance, its member's snapshot (C)
                sr_fill_p(nj, fill[1][1])
                if fill[0].slow:
                    fill[0].take_slow(J.jk)  # type: ignore[attr-defined]
                if self.per_member:
                    self._bind_rows(J, rows[J.jk].tolist())  # type: ignore[attr-defined]
                fired = self._run_jobs(S, J, rows, J.jk, jc[:nj], J.te, nj, k, jobs is not None,  # type: ignore[attr-defined]
                                       J.g if guided else None)  # type: ignore[attr-defined]
                fired8[:nj] = fired[:nj]
                if guided:
                    g_job[:nj] = J.g[:nj]  # type: ignore[attr-defined]
                # ---- follow the paths (C), then move the states they chose
                n_commit = sr_end_p(p_walk, p_walk_d, p_move, J.packed[1])  # type: ignore[attr-defined]
        finally:
            if jobs is not None:
                jobs.pool[rows] = fr.pool[:K]

    def _snap_addresses(self, rows: np.ndarray) -> np.ndarray:
        """(K, F) storage addresses of the members' locator handles (the snapshot at the step's
        start; 0 where a member has none: it failed and is never probed). A live member's
        handles stay the same objects, so each member's row is looked up once."""
        ms = self.ms
        table = self.__dict__.get("_snap_table")
        if table is None:
            table = self._snap_table = np.zeros((ms.n, max(self.jobs.F, 1)), dtype=np.uint64)  # type: ignore[union-attr]
        got = table[rows]
        for i in np.flatnonzero(~got.any(axis=1)).tolist():
            m = int(rows[i])
            states = ms.locators[m]._fmu_states  # type: ignore[union-attr]
            got[i, :len(states)] = [ctypes.addressof(h) if h is not None else 0 for h in states]
            if all(h is not None for h in states):
                table[m] = got[i]
        return got

    def _commits(self, S: _Sub, rows: np.ndarray, phase: np.ndarray, ta0: float, commits: np.ndarray,
                 tables: dict[tuple[int, int], _RowTable], over: np.ndarray, args: tuple[Any, ...]) -> None:
        """The members in COMMIT (S rows) commit at their hi and go on to RECHECK (``sr_commit``:
        the FMU handles' roles, ta, the event count) or fail (too many events in the step)."""
        ms = self.ms
        c = np.flatnonzero(phase == COMMIT)
        if not c.size:
            return
        self._commit(S, rows, c, tables)
        if not _library().sr_commit(c.size, self._commit_rows_p, *args):  # c, as _commit put it there
            return
        c = c[over[:c.size] != 0]
        for j in c[commits[c] > self.max_events].tolist():
            ms._fail(int(rows[j]), SimulationError(
                f"more than {self.max_events} events inside the step "
                f"starting at t={ta0:.9g} s (Zeno behaviour?)"))
            phase[j] = DONE
        for j in c[commits[c] > STORM_EVENTS].tolist():
            if phase[j] != DONE:
                ms._fail(int(rows[j]), storm(STORM_EVENTS, ta0))
                phase[j] = DONE

    def _run_jobs(self, S: _Sub, J: _Sub, rows: np.ndarray, jk: np.ndarray, jc: np.ndarray, te: np.ndarray,
                  nj: int, k: int, fmu: bool, values: np.ndarray | None = None) -> np.ndarray:
        """Advance every job row from its member's ta to its te and probe it there (the rows'
        snapshot, their [t, t + h] and the FMU jobs' buffers are filled: ``sr_fill``)."""
        ms = self.ms
        t_col, h_col = J.t_col, J.h_col
        if self.any_member_gathers:
            for m in np.unique(rows[jk[:nj]]).tolist():
                for g in self.member_gathers[m]:
                    g()
        for g in J.adv_gathers:
            g()
        if J.cont:
            try:
                J.integrate(t_col, h_col, ms.cont.substeps, ms.cont.scheme, nj)  # padding rows: not advanced
            except Exception as exc:  # one call serves every member: all fail
                for m in rows.tolist():
                    ms._fail(m, exc)
        if fmu:
            jobs = self.jobs
            for j, exc in jobs.run(nj, J.values, S.values):  # type: ignore[union-attr]
                ms._fail(int(rows[jk[j]]), exc)
        J.bus_adv[:] = J.values  # type: ignore[attr-defined]
        J.x_adv[:] = J.x  # type: ignore[attr-defined]
        t_col[:, 0] = te
        # block state is reloaded every round and a probe's events go nowhere: nothing to put back
        if not self._mixed:
            if values is not None:
                values.fill(-np.inf)
            return probe_pass(ms, J, rows, t_col, None, values)
        grid_rows = jc[:nj] == self.P - 1
        if not grid_rows.any():
            return probe_pass(ms, J, rows, t_col, None)
        saved = [b.snapshot() for b in J.order]
        fired = probe_pass(ms, J, rows, t_col, None)
        for b, s in zip(J.order, saved):
            b.restore(s)
        g = np.flatnonzero(grid_rows)
        J.values[g] = J.bus_adv[g]  # type: ignore[attr-defined]
        J.x[g] = J.x_adv[g]  # type: ignore[attr-defined]
        fired[g] = probe_pass(ms, J, rows, t_col, k + 1)[g]
        return fired

    def _commit(self, S: _Sub, rows: np.ndarray, c: np.ndarray, tables: dict[tuple[int, int], _RowTable]) -> None:
        """COMMIT of the members ``c`` (S rows): from their hi state (``S.bus_hi``, ``S.x_hi``:
        bus and continuous state as the advance to hi, ``S.hi``, left them; block state of the
        snapshot), the every-step outputs act at hi, each member at its own hi, in a compact
        sub-ensemble of those rows; what they leave is the members' new snapshot in S (events go
        to the members' lists). ``tables``: the row tables, by (S rows, commit rows)."""
        ms, lib = self.ms, _library()
        n = c.size
        self._commit_rows[:n] = c  # for the C calls (here and in _commits)
        n_rows = _padded(n)
        C = self._commit_subs.get(n_rows)
        if C is None:
            C = self._commit_subs[n_rows] = _Sub(ms, n_rows)
            C.jk = np.zeros(n_rows, dtype=np.int64)  # type: ignore[attr-defined]
            C.jk_p = C.jk.ctypes.data  # type: ignore[attr-defined]
        idx = C.jk  # type: ignore[attr-defined]
        idx[:n] = c
        idx[n:] = c[0]  # padding rows: copies of the first, whose results and events go nowhere
        key = (S.values.shape[0], n_rows)
        table = tables.get(key)
        if table is None or not table.valid():
            table = tables[key] = _RowTable(S, C, n_rows, S.bus_hi, S.x_hi, ((S.hi, C.t_col),))  # type: ignore[attr-defined]
        # bus and continuous state at hi, block state of the snapshot, each row's time hi (C)
        lib.sr_rows(n_rows, C.jk_p, *table.args, 0)  # type: ignore[attr-defined]
        if table.slow:
            table.take_slow(idx)
        if self.per_member:
            self._bind_rows(C, rows[idx].tolist())
        pad = [_discard] * (n_rows - n)
        cl = c.tolist()
        for sb, cb in zip(S.order, C.order):
            emits = sb._member_emits
            cb._member_emits = [emits[j] for j in cl] + pad
        every_pass(ms, C, rows, C.t_col)
        if table.valid():
            c = np.ascontiguousarray(c, dtype=np.int64)
            lib.sr_rows(n, self._commit_rows_p, *table.back, 1)
            if table.slow:
                table.put_slow(c, n)
            return
        del tables[key]  # a block took new arrays for its state: moved back field by field
        S.values[c] = C.values[:n]
        S.x[c] = C.x[:n]
        for sb, cb in zip(S.order, C.order):
            for f in sb.state_fields:
                getattr(sb, f)[c] = getattr(cb, f)[:n]

    def _bind_rows(self, D: _Sub, members: list[int]) -> None:
        """The per-member parameters of ``members`` into the rows of ``D``."""
        ms = self.ms
        for j in self.per_member:
            b = ms.blocks[0][j]
            D.blocks[b.name].bind_member_parameters([ms.blocks[m][j] for m in members])


def group_locator(master: EnsembleMaster) -> Any:
    """The grouped locator for ``master``: speculative where the FMU jobs can serve it (every
    FMU's outputs a slice of its member's bus row), else one halving per round."""
    try:
        return SpeculativeLocator(master)
    except ValueError:
        return GroupLocator(master)
