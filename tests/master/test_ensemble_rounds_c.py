"""The round bookkeeping of the speculative locator in C (cosim/master/csrc/rounds.c).

``sr_jobs`` probes, per member, every node of the next levels of its bisection tree; how many
levels a round takes (at most ``depth``) may change the number of probes, never their times.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.master.ensemble_rounds import BISECT, DONE, RECHECK, _library


def _jobs(phase: list[int], lo: list[float], hi: list[float], depth: int, round_cost: float,
          tol: float = 1e-5, tb: float = 0.01, recheck_levels: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(member, column, time) of every job of one round."""
    K, P = len(phase), 1 << depth
    ph = np.array(phase, dtype=np.int8)
    lo_a, hi_a = np.array(lo), np.array(hi)
    jk, jc, ji = (np.zeros(K * P, dtype=np.int64) for _ in range(3))
    te = np.zeros(K * P)
    nj = _library().sr_jobs(K, depth, tol, tb, ph.ctypes.data, lo_a.ctypes.data, hi_a.ctypes.data,
                            jk.ctypes.data, jc.ctypes.data, te.ctypes.data, ji.ctypes.data, round_cost,
                            recheck_levels)
    return jk[:nj], jc[:nj], te[:nj]


def _one_run_probes(lo: float, hi: float, tol: float, levels: int) -> list[float]:
    """The probe times of every node of the next ``levels`` levels of a bisection, as the one-run
    loop computes each midpoint (0.5 * (lo + hi)), breadth first."""
    out, level = [], [(lo, hi)]
    for _ in range(levels):
        nxt = []
        for a, b in level:
            if not b - a > tol:
                continue
            mid = 0.5 * (a + b)
            out.append(mid)
            nxt += [(a, mid), (mid, b)]
        level = nxt
    return out


@pytest.mark.parametrize("members, levels", [(1, 4), (4, 4), (8, 2), (40, 1), (100, 1)])
def test_many_members_take_fewer_levels_a_round(members, levels):
    # 10 halvings of a 0.01 s step to 1e-5 s; with a round worth 40 jobs: 4 levels (3 rounds,
    # 29 jobs each) for a few members, 1 level (10 rounds, 10 jobs each) for many
    jk, jc, te = _jobs([BISECT] * members, [0.0] * members, [0.01] * members, 4, 40.0)
    assert jk.size == members * ((1 << levels) - 1)
    want = sorted(_one_run_probes(0.0, 0.01, 1e-5, levels))
    for j in range(members):
        assert sorted(te[jk == j].tolist()) == want  # the one-run midpoints, bit for bit


def test_no_round_cost_takes_every_level():
    jk, _, _ = _jobs([BISECT] * 100, [0.0] * 100, [0.01] * 100, 3, 0.0)
    assert jk.size == 100 * 7


def test_levels_never_exceed_what_the_bracket_needs_and_done_members_have_no_jobs():
    # member 0: 2 halvings left (4e-5 s); member 1 done; member 2 re-checks: its grid job last,
    # beside the first level of the bisection that follows if it fires
    jk, jc, te = _jobs([BISECT, DONE, RECHECK], [0.0, 0.0, 0.005], [4e-5, 0.01, 0.01], 4, 40.0)
    assert sorted(te[jk == 0].tolist()) == sorted(_one_run_probes(0.0, 4e-5, 1e-5, 2))
    assert not (jk == 1).any()
    assert jc[jk == 2].tolist() == [0, 15] and te[jk == 2].tolist() == [0.5 * (0.005 + 0.01), 0.01]


@pytest.mark.parametrize("recheck_levels", [0, 1, 2])
def test_a_recheck_takes_at_most_recheck_levels(recheck_levels):
    jk, jc, te = _jobs([RECHECK], [0.005], [0.01], 4, 40.0, recheck_levels=recheck_levels)
    assert jk.size == (1 << recheck_levels) - 1 + 1 and jc[-1] == 15 and te[-1] == 0.01
    assert sorted(te[:-1].tolist()) == sorted(_one_run_probes(0.005, 0.01, 1e-5, recheck_levels))
