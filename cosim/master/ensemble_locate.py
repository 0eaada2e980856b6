"""Grouped event location: the members that fired in a step are bisected together.

:meth:`EventLocator.resolve` locates one member's events by rounds of "roll back,
advance to a probe time, probe". Here every member that fired in step k runs
that same sequence, each with its own bracket [lo, hi], its own start ``ta`` and
its own count of events, but the rounds are taken together: one masked rollback,
one C call that advances each member's FMUs over its own [t, t + h]
(:meth:`~cosim.fmi.EnsembleStepper.advance_at`), one integration of the
continuous states with per-member t and h, one probe pass of the vectorised
blocks with an (N, 1) array of member times. Each member's sequence of probe
times and its arithmetic are those of the one-run path, so its result is bitwise
the same; a member whose bracket is done drops out of the rounds.

A round serves members in four phases (a member is in exactly one):

* ``BISECT``: roll back, advance to mid = (lo + hi) / 2, probe at mid (between grid
  points), halve the bracket;
* ``FINAL``: roll back, advance to the grid point t_{k+1} (the crossing is at it);
* ``COMMIT``: roll back, advance to hi, every every-step output acts at hi (the
  trigger transmits), ta = hi;
* ``RECHECK``: snapshot, advance from ta to t_{k+1}, probe at t_{k+1}: another event
  in the same step, or done.

The rounds run on a compact sub-ensemble of the K fired members: for each K, one
more member-axis instance of every vectorised block (built as the master builds its
own) bound to a (K, bus_size) copy of their bus rows, with their rows of block and
continuous state moved in for the location and back after, so a round costs what K
members cost, not N. Inside it every masked operation leaves the rows of the members
it does not serve as they were (bus, continuous state, block state, event list).
Used where every block of the system is vectorised and takes member times and every
output op is a block's (no FMU feedthrough exchange): otherwise the master locates
member by member. Where every FMU's outputs are a slice of its member's bus row (always,
with cosim's bus), :class:`~cosim.master.ensemble_rounds.SpeculativeLocator` serves
instead: the same arithmetic, several bisection levels per round (``GroupLocator`` stays
the fallback and the reference the tests compare it with). Its sub-ensembles are this
module's :class:`_Sub`.
"""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from cosim.blocks.base import Block, rows_only
from cosim.master.ensemble_parts import bind_member_axis, same_parameters
from cosim.master.integrate import integrate
from cosim.errors import SimulationError

if TYPE_CHECKING:
    from cosim.master.ensemble import EnsembleMaster

BISECT, FINAL, COMMIT, RECHECK, DONE = 0, 1, 2, 3, 4


def probe_pass(master: EnsembleMaster, sub: _Sub, rows: np.ndarray, t: Any, grid_k: int | None,
               values: np.ndarray | None = None) -> np.ndarray:
    """The output pass of the sub-ensemble ``sub`` (serving members ``rows``) up to its last
    continuous-time trigger at times ``t`` (float or (K, 1), s): which of its rows fire.

    ``grid_k`` is the grid index when t is a grid point, None between grid points (sampled
    components hold). The last trigger's output is not evaluated: its indicator is all a
    probe needs. An exception fails every member of ``rows`` (each is then run alone).
    ``values`` (one per row, -inf on entry), where given, takes the largest indicator of each row
    (>= 0 where it fired).
    """
    fired = np.zeros(sub.values.shape[0], dtype=bool)
    if grid_k is None:
        _probe_between(master, sub, rows, t, values, fired)
        return fired
    last = sub.probe_last
    try:
        for i, (mult, _sampled, block, gather, is_ct) in enumerate(sub.probe_ops):
            if grid_k % mult:
                continue
            if gather is not None:
                gather()
            if is_ct:
                _indicate(block, t, fired, values)
            if i != last:
                block.output(t)
    except Exception as exc:  # one call serves every member: all fail (re-run alone)
        _fail_all(master, rows, exc)
    return fired


def _indicate(block: Any, t: Any, fired: np.ndarray, values: np.ndarray | None) -> None:
    """A continuous-time trigger's indicator at ``t``: ``fired`` takes its rows >= 0,
    ``values`` (where given) the largest indicator of each row."""
    ind = block.event_indicator(t)
    if ind is not None:
        ind = np.asarray(ind)
        fired |= ind >= 0
        if values is not None:
            np.maximum(values, ind, out=values)


def _fail_all(master: EnsembleMaster, rows: np.ndarray, exc: Exception) -> None:
    """Fail every member of ``rows`` with ``exc`` (one call served them all: each is re-run alone)."""
    for m in rows.tolist():
        master._fail(m, exc)


def _probe_between(master: EnsembleMaster, sub: _Sub, rows: np.ndarray, t: Any, values: np.ndarray | None,
                   fired: np.ndarray) -> None:
    """:func:`probe_pass` between grid points (the sampled ops hold): the same calls in the same
    order, from the op list made once (``sub.probe_between``); ``fired`` takes the rows that fire."""
    try:
        for block, gather, is_ct, out in sub.probe_between:
            if gather is not None:
                gather()
            if is_ct:
                _indicate(block, t, fired, values)
            if out:
                block.output(t)
    except Exception as exc:  # one call serves every member: all fail (re-run alone)
        _fail_all(master, rows, exc)


def every_pass(master: EnsembleMaster, sub: _Sub, rows: np.ndarray, t: np.ndarray) -> None:
    """The every-step outputs of the sub-ensemble ``sub`` (serving members ``rows``), each
    row at its own time ``t`` ((K, 1), s). An exception fails every member of ``rows``."""
    try:
        for block, gather in sub.every:
            if gather is not None:
                gather()
            block.output(t)
    except Exception as exc:  # one call serves every member: all fail (re-run alone)
        _fail_all(master, rows, exc)


def can_group(master: EnsembleMaster) -> bool:
    """Whether :class:`GroupLocator` serves ``master`` (see the module docstring)."""
    vec = master.vectorised
    if not vec or any(not getattr(b, "member_time", False) or not rows_only(b) for b, _ in vec.values()):
        return False
    if any(b.name not in vec for b in master.blocks[0]):
        return False
    return all(op.component in vec for op in master.schedules[0].outputs)


def per_member_blocks(master: EnsembleMaster) -> frozenset[int]:
    """Indices (in ``master.blocks[0]``) of the blocks whose ``member_params`` differ among the
    members: their member-axis instances hold per-member values (computed once per master)."""
    got = master.__dict__.get("_per_member_blocks")
    if got is None:
        got = frozenset(j for j, b in enumerate(master.blocks[0])
                        if b.member_params and not same_parameters([blocks[j] for blocks in master.blocks]))
        master.__dict__["_per_member_blocks"] = got
    return got


class _Sub:
    """The sub-ensemble of K members: one member-axis instance per vectorised block on a (K, size) bus."""

    def __init__(self, master: EnsembleMaster, k: int) -> None:
        size = master.values.shape[1]
        self.values = np.zeros((k, size))
        self.x = np.zeros((k, master.cont.n))
        self.blocks: dict[str, Block] = {}
        self.gathers: dict[str, Callable[[], None] | None] = {}
        for b in master.blocks[0]:
            vec = copy.deepcopy(b)
            vec.members = k
            self.gathers[b.name] = bind_member_axis(vec, master.buses[0], self.values)
            vec.start(master.exp.start)
            self.blocks[b.name] = vec
        self.cont = [(self.blocks[b.name], sl) for b, sl in master.cont.vec]
        for b, sl in self.cont:
            b.x = self.x[:, sl]
        # one block holding every state and integrating its members itself (integrate_members)
        self._fused: Callable[[np.ndarray, np.ndarray, int, str], bool] | None = None
        if len(self.cont) == 1 and self.cont[0][1].start == 0 and self.cont[0][1].stop == self.x.shape[1]:
            self._fused = getattr(self.cont[0][0], "integrate_members", None)
        self.order = list(self.blocks.values())
        outs = master.schedules[0].outputs
        ct = master._ct_names
        ops = []
        for op in outs:
            b, g = self.blocks[op.component], self.gathers[op.component]
            ops.append((op.multiple, op.sampled, b, g, op.component in ct))
        last = max((i for i, o in enumerate(ops) if o[4]), default=-1)
        self.probe_ops = ops[:last + 1]
        # the last probe op is a trigger whose indicator is all the probe needs: its output
        # (a transmission, events) would be undone at once (the one-run probe stops there
        # when it fires; when it does not, that output rewrites the held value unchanged)
        self.probe_last = last
        # the probe between grid points (grid_k None: the sampled ops hold), in call order:
        # (block, gather, indicator wanted, output wanted)
        self.probe_between = [(b, g, is_ct, i != last) for i, (_, sampled, b, g, is_ct) in enumerate(self.probe_ops)
                              if not sampled]
        self.every = [(self.blocks[op.component], self.gathers[op.component]) for op in master.schedules[0].every_step]
        self.adv_gathers = [g for b, g in ((self.blocks[n], self.gathers[n]) for n in self.blocks)
                            if g is not None and b.n_continuous]
        self.t_col = np.zeros((k, 1))
        self.h_col = np.zeros((k, 1))

    def rhs(self, ti: Any, x: np.ndarray) -> np.ndarray:
        """dx/dt of the K members' stacked states at their times ``ti`` ((K, 1), s)."""
        out = np.zeros_like(x)
        for b, sl in self.cont:
            out[:, sl] = b.derivatives(ti, x[:, sl])
        return out

    def integrate(self, t: np.ndarray, h: np.ndarray, substeps: int, scheme: str, rows: int | None = None) -> None:
        """Advance the K members' continuous states over their own [t, t + h] ((K, 1), s),
        inputs held: in one call of the block where a single block holds them all and
        integrates its members itself (``integrate_members``), else by :func:`integrate`.
        ``rows``: the fused call may advance only the first ``rows`` members (the rest are
        padding whose state nothing reads); the generic integration advances all."""
        fused = self._fused
        if fused is not None and (fused(self.x, h, substeps, scheme) if rows is None
                                  else fused(self.x, h, substeps, scheme, rows)):
            return
        integrate(self.x, self.rhs, t, h, substeps, scheme)  # type: ignore[arg-type]

    def bind(self, master: EnsembleMaster, rows: np.ndarray) -> None:
        """Serve the members ``rows``: parameters, event sinks, state and bus rows moved in."""
        rl = rows.tolist()
        per_member = per_member_blocks(master)
        for j, b in enumerate(master.blocks[0]):
            sub = self.blocks[b.name]
            vec = master.vectorised[b.name][0]
            if j in per_member:  # else the copy of member 0's block has every member's values
                sub.bind_member_parameters([master.blocks[m][j] for m in rl])
            sub._member_emits = [vec._member_emits[m] for m in rl]
            for f in sub.state_fields:
                _rows_of(getattr(vec, f), rows, sub, f)
        self.values[:] = master.values[rows]
        self.x[:] = master.cont.x[rows]

    def unbind(self, master: EnsembleMaster, rows: np.ndarray) -> None:
        """Move the members' state and bus rows back into the master (the first rows.size
        rows of this sub-ensemble serve ``rows``; any further rows were padding)."""
        n = rows.size
        for name, sub in self.blocks.items():
            vec = master.vectorised[name][0]
            for f in sub.state_fields:
                getattr(vec, f)[rows] = getattr(sub, f)[:n]
        master.values[rows] = self.values[:n]
        master.cont.x[rows] = self.x[:n]


def _rows_of(src: Any, rows: np.ndarray, block: Block, field: str) -> None:
    """``block.<field> = src[rows]``, into the block's own array where it has the shape and type
    (its array stays the same one: row tables that name it hold)."""
    dst = getattr(block, field)
    if type(src) is np.ndarray and type(dst) is np.ndarray and dst.base is None and dst.dtype == src.dtype and \
            dst.shape == (rows.size, *src.shape[1:]) and dst.flags.c_contiguous and dst.flags.writeable:
        src.take(rows, axis=0, out=dst)
    else:
        setattr(block, field, src[rows])


#: located events of one member inside one step beyond which it leaves the ensemble and is
#: simulated alone on the one-run path (as a failed member is; the results are that path's,
#: so the same whatever this value). Members of the shipped studies locate 1 to 9 events a
#: step; a member near divergence, hundreds, and in rounds with few members the ensemble
#: pays a round's fixed cost for each: et-nussbaum-example2-actuators' 20 diverging runs
#: took 44 s in the ensemble then alone against 23 s alone.
STORM_EVENTS = 32


def storm(events: int, t: float) -> str:
    """Why a member left the ensemble for the one-run path: more than ``events`` events
    located inside the step starting at t (s). The one-run path's result replaces it."""
    return f"more than {events} events inside the step starting at t={t:.9g} s: simulated alone"


class GroupLocator:
    """Locate the events of every fired member of an :class:`EnsembleMaster` together.

    Parameters
    ----------
    master : EnsembleMaster
        Set up (locators made); :func:`can_group` holds.
    """

    def __init__(self, master: EnsembleMaster) -> None:
        self.ms = master
        exp = master.exp
        self.H, self.t0, self.tol, self.max_events = exp.step, exp.start, exp.event_tolerance, \
            exp.max_events_per_step
        skip = {id(master.buses[m].inputs[name].gather) for name in master.vectorised for m in range(master.n)}
        self.member_gathers = [[g for g in s.advance_gathers if id(g) not in skip] for s in master.schedules]
        self._subs: dict[int, _Sub] = {}

    # ------------------------------------------------------------------ masked state
    def _restore(self, sub: _Sub, rows: np.ndarray, local: np.ndarray, snap: dict[str, Any]) -> None:
        """Roll the members ``local`` (sub rows; members ``rows[local]``) back to ``snap``."""
        ms = self.ms
        for j, m in zip(local.tolist(), rows[local].tolist()):
            loc = ms.locators[m]
            try:
                for i, f in enumerate(loc.fmus):  # type: ignore[union-attr]
                    f.slave.set_state(loc._fmu_states[i])  # type: ignore[union-attr]
            except Exception as exc:
                ms._fail(m, exc)
            del ms.events[m][snap["n_ev"][j]:]
        sub.values[local] = snap["bus"][local]
        for b, s in zip(sub.order, snap["vec"]):
            b.restore_members(s, local)
        sub.x[local] = snap["x"][local]

    def _snapshot(self, sub: _Sub, rows: np.ndarray, local: np.ndarray, snap: dict[str, Any]) -> None:
        """Take the members ``local``' current state into ``snap`` (FMU handles reused)."""
        ms = self.ms
        for j, m in zip(local.tolist(), rows[local].tolist()):
            loc = ms.locators[m]
            try:
                states = loc._fmu_states  # type: ignore[union-attr]
                for i, f in enumerate(loc.fmus):  # type: ignore[union-attr]
                    states[i] = f.slave.get_state(states[i])
            except Exception as exc:
                ms._fail(m, exc)
            snap["n_ev"][j] = len(ms.events[m])
        snap["bus"][local] = sub.values[local]
        snap["vec"] = [b.merge_members(s, local) for b, s in zip(sub.order, snap["vec"])]
        snap["x"][local] = sub.x[local]

    def _keep_others(self, sub: _Sub, rows: np.ndarray, local: np.ndarray) -> Callable[[], None]:
        """Save every sub row but ``local``; the returned call puts them back."""
        others = np.ones(rows.size, dtype=bool)
        others[local] = False
        idx = np.flatnonzero(others)
        if not idx.size:
            return _nothing
        bus = sub.values[idx]
        vec = [b.snapshot() for b in sub.order]
        events = self.ms.events
        n_ev = [len(events[m]) for m in rows[idx].tolist()]

        def put_back() -> None:
            sub.values[idx] = bus
            for b, s in zip(sub.order, vec):
                b.restore_members(s, idx)
            for m, k in zip(rows[idx].tolist(), n_ev):
                del events[m][k:]
        return put_back

    # ------------------------------------------------------------------ masked steps
    def _advance(self, sub: _Sub, rows: np.ndarray, local: np.ndarray, ta: np.ndarray, te: np.ndarray) -> None:
        """Advance each member of ``local`` from ta to te (s), as its locator's advance does."""
        ms = self.ms
        t, h = sub.t_col, sub.h_col
        t[:, 0] = ta
        h[:, 0] = 0.0
        h[local, 0] = te[local] - ta[local]
        ms.values[rows] = sub.values  # the FMUs' inputs and outputs live on the master's bus
        for m in rows[local].tolist():
            for g in self.member_gathers[m]:
                g()
        for g in sub.adv_gathers:
            g()
        if sub.cont:
            keep = sub.x.copy()
            try:
                integrate(sub.x, sub.rhs, t, h, ms.cont.substeps, ms.cont.scheme)  # type: ignore[arg-type]
            except Exception as exc:  # one call serves every member: all fail
                _fail_all(ms, rows, exc)
            others = np.ones(rows.size, dtype=bool)
            others[local] = False
            sub.x[others] = keep[others]
        if ms.stepper is not None:
            st = ms.stepper
            st.select[:] = 0
            st.select[rows[local]] = 1
            st.t_at[rows] = ta
            st.h_at[rows] = h[:, 0]
            for m, exc in st.advance_at():
                ms._fail(m, exc)
        sub.values[:] = ms.values[rows]

    def _probe(self, sub: _Sub, rows: np.ndarray, local: np.ndarray, t: Any, grid_k: int | None) -> np.ndarray:
        """Which of ``local`` fire at t (float, or (K, 1) member times); everything put back."""
        ms = self.ms
        # every row's block state and events are put back below; of the other rows' bus
        # (left as the probe found it for ``local``, as the one-run probe does) only the bus
        others = np.ones(rows.size, dtype=bool)
        others[local] = False
        bus_others = sub.values[others]
        saved = [b.snapshot() for b in sub.order]
        n_ev = [len(ms.events[m]) for m in rows.tolist()]
        fired = probe_pass(ms, sub, rows, t, grid_k)
        for b, s in zip(sub.order, saved):
            b.restore(s)
        for m, k in zip(rows.tolist(), n_ev):
            del ms.events[m][k:]
        sub.values[others] = bus_others
        return fired[local]

    def _every_step(self, sub: _Sub, rows: np.ndarray, local: np.ndarray, t: np.ndarray) -> None:
        """The every-step outputs of the members ``local``, each at its own t (s)."""
        ms = self.ms
        put_back = self._keep_others(sub, rows, local)
        col = sub.t_col
        col[:, 0] = t
        every_pass(ms, sub, rows, col)
        put_back()

    # ------------------------------------------------------------------ location
    def resolve(self, k: int, rows: np.ndarray, bus: np.ndarray, x: np.ndarray, n_ev: list[int]) -> None:
        """Locate the events of step k of the members ``rows`` (indices), all together.

        The step was advanced from t_k and probed at t_{k+1}; ``bus``, ``x`` and
        ``n_ev`` are the master's bus, continuous states and event counts at t_k, and
        the FMU states at t_k are in each member's locator (block states are at t_k).
        """
        ms = self.ms
        K = rows.size
        sub = self._subs.get(K)
        if sub is None:
            sub = self._subs[K] = _Sub(ms, K)
        sub.bind(ms, rows)
        try:
            self._locate(sub, k, rows, bus[rows], x[rows], [n_ev[m] for m in rows.tolist()])
        finally:
            sub.unbind(ms, rows)

    def _locate(self, sub: _Sub, k: int, rows: np.ndarray, bus: np.ndarray, x: np.ndarray,
                n_ev: list[int]) -> None:
        ms = self.ms
        K, H, tol = rows.size, self.H, self.tol
        ta0 = self.t0 + k * H
        tb = self.t0 + (k + 1) * H
        snap: dict[str, Any] = {"bus": bus, "x": x, "n_ev": n_ev, "vec": [b.snapshot() for b in sub.order]}
        ta = np.full(K, ta0)
        lo = np.full(K, ta0)
        hi = np.full(K, tb)
        tb_arr = np.full(K, tb)
        commits = np.zeros(K, dtype=np.int64)
        phase = np.full(K, BISECT, dtype=np.int8)
        self._settle(phase, phase == BISECT, lo, hi, tb, tol)
        while True:
            if ms.errors:
                phase[[m in ms.errors for m in rows.tolist()]] = DONE
            if not (phase != DONE).any():
                return
            b_rows = np.flatnonzero(phase == BISECT)
            r_rows = np.flatnonzero(phase == RECHECK)
            c_rows = np.flatnonzero(phase == COMMIT)
            back = np.flatnonzero((phase == BISECT) | (phase == FINAL) | (phase == COMMIT))
            moving = np.flatnonzero(phase != DONE)
            mid = 0.5 * (lo + hi)
            te = np.where(phase == BISECT, mid, np.where(phase == COMMIT, hi, tb_arr))
            self._restore(sub, rows, back, snap)
            if r_rows.size:
                self._snapshot(sub, rows, r_rows, snap)
            ms._label = "event location"
            self._advance(sub, rows, moving, ta, te)
            phase[phase == FINAL] = DONE
            if ms.errors:  # a member that failed in the advance takes no further part
                ok = np.array([m not in ms.errors for m in rows.tolist()])
                b_rows, r_rows, c_rows = b_rows[ok[b_rows]], r_rows[ok[r_rows]], c_rows[ok[c_rows]]
            if b_rows.size:
                col = sub.t_col
                col[:, 0] = mid
                hit = self._probe(sub, rows, b_rows, col, None)
                hi[b_rows[hit]] = mid[b_rows[hit]]
                lo[b_rows[~hit]] = mid[b_rows[~hit]]
            if r_rows.size:
                again = self._probe(sub, rows, r_rows, tb, k + 1)
                phase[r_rows[~again]] = DONE
                nxt = r_rows[again]
                lo[nxt] = ta[nxt]
                hi[nxt] = tb
                phase[nxt] = BISECT
            if c_rows.size:
                self._every_step(sub, rows, c_rows, hi)
                ta[c_rows] = hi[c_rows]
                commits[c_rows] += 1
                phase[c_rows] = RECHECK
                for j in c_rows[commits[c_rows] > self.max_events].tolist():
                    ms._fail(int(rows[j]), SimulationError(
                        f"more than {self.max_events} events inside the step "
                        f"starting at t={self.t0 + k * H:.9g} s (Zeno behaviour?)"))
                for j in c_rows[commits[c_rows] > STORM_EVENTS].tolist():
                    ms._fail(int(rows[j]), storm(STORM_EVENTS, self.t0 + k * H))
            self._settle(phase, phase == BISECT, lo, hi, tb, tol)

    @staticmethod
    def _settle(phase: np.ndarray, rows: np.ndarray, lo: np.ndarray, hi: np.ndarray, tb: float,
                tol: float) -> None:
        """Members of ``rows`` (mask) whose bracket is done go on to FINAL or COMMIT."""
        done = rows & ~(hi - lo > tol)
        phase[done & (tb - hi <= tol)] = FINAL
        phase[done & ~(tb - hi <= tol)] = COMMIT


def _nothing() -> None:
    pass


def _then(first: Callable[[], None], second: Callable[[Any], None]) -> Callable[[Any], None]:
    def op(t: Any) -> None:
        first()
        second(t)
    return op
