"""The C per-step kernels (:mod:`cosim.blocks.step_kernels`) equal the numpy / Python code they stand in for, bitwise.

Gathers against ``np.take`` and fancy assignment, the two-summand Sum kernel against
``Sum.output``, the observer's and the reference's output kernels against their
``output``, on random values with signed zeros, infinities and NaNs; and the checks that
refuse arrays a kernel cannot serve.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import held_c, step_kernels
from cosim.blocks.linear import Sum
from cosim.blocks.reference_ode import ReferenceODE
from cosim.blocks.studies.adp_fttc.fault_observer import NnFaultObserver

RNG = np.random.default_rng(20261226)
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def _values(k: int) -> np.ndarray:
    v = RNG.standard_normal(k) * 10.0 ** RNG.integers(-300, 300, k)
    draw = RNG.random(k)
    v[draw < 0.05] = 0.0
    v[(draw >= 0.05) & (draw < 0.10)] = -0.0
    v[(draw >= 0.10) & (draw < 0.13)] = np.inf
    v[(draw >= 0.13) & (draw < 0.15)] = np.nan
    return v


def test_gather_and_scatter_copy_the_elements_numpy_copies():
    bus = np.zeros(50)
    src = np.array([7, 3, 3, 49, 0, 12])
    buf, want = np.zeros(6), np.zeros(6)
    k = step_kernels.gather(bus, src, buf)
    pos = np.array([0, 2, 5])
    part, want_part = np.zeros(6), np.zeros(6)
    k2 = step_kernels.gather(bus, src[pos], part, pos)
    for _ in range(200):
        bus[:] = _values(50)
        k()
        np.take(bus, src, out=want)
        assert buf.tobytes() == want.tobytes()
        k2(1.5)  # as an output call: t is ignored
        want_part[pos] = bus[src[pos]]
        assert part.tobytes() == want_part.tobytes()


def test_kernels_refuse_what_they_cannot_serve():
    bus = np.zeros(10)
    assert step_kernels.gather(bus, np.array([0, 10]), np.zeros(2)) is None       # out of range
    assert step_kernels.gather(bus, np.array([0, 1]), np.zeros(3)) is None        # sizes differ
    assert step_kernels.gather(bus[::2], np.array([0, 1]), np.zeros(2)) is None   # strided source
    assert step_kernels.gather(bus, np.array([0, 1]), bus[4:6]) is None           # overlapping
    y = np.zeros(4)
    assert step_kernels.sum2(y[:2], y[1:3], 1.0, True, np.zeros(2)) is None        # y overlaps a summand
    assert step_kernels.copy(np.zeros(3), y[:2], y[3:4]) is None                   # views not end to end
    assert step_kernels.copy(np.zeros(3), y[:2], y[2:3]) is not None


@pytest.mark.parametrize("signs", ["+-", "-+", "++", "--"])
@pytest.mark.parametrize("size", [1, 2, 3])
def test_sum_kernel_equals_sum_output(signs, size):
    bus = np.zeros(3 * size)
    s = Sum("s", signs=signs, size=size)
    s.bind({"u1": bus[:size], "u2": bus[size:2 * size]}, {"y": bus[2 * size:]})
    k = s.one_run_kernel("output")
    assert k is not None
    for _ in range(300):
        bus[:2 * size] = _values(2 * size)
        s.output(0.0)
        want = bus[2 * size:].copy()
        bus[2 * size:] = 7.0
        k(0.0)
        assert bus[2 * size:].tobytes() == want.tobytes()


def test_observer_output_kernel_equals_output():
    obs = NnFaultObserver("obs", xhat0=[0.6, -0.6])
    bus = np.zeros(9)
    obs.bind({"x": bus[0:2], "u": bus[2:3], "mu": bus[3:4], "d": bus[4:6]}, {"xhat": bus[6:8], "uf_hat": bus[8:9]})
    assert obs.one_run_kernel("output") is None  # no state yet
    obs.x = np.empty(3)
    k = obs.one_run_kernel("output")
    for _ in range(100):
        obs.x[:] = _values(3)
        obs.output(0.0)
        want = bus.copy()
        bus[6:] = 0.5
        k(0.0)
        assert bus.tobytes() == want.tobytes()


@pytest.mark.skipif(held_c.numpy_blas() is None, reason="numpy's BLAS is not the scipy-openblas of its wheel")
@pytest.mark.parametrize("n", [2, 3])
def test_reference_output_kernel_equals_output(n):
    ref = ReferenceODE("ref", family="linear", family_params={"S": np.eye(n).tolist()}, d0=np.zeros(n))
    bus = np.zeros(2 * n)
    ref.bind({}, {"d": bus[:n], "phi": bus[n:]})
    ref.x = np.empty(n)
    k = ref.one_run_kernel("output")
    assert k is not None
    for _ in range(300):
        ref.dyn.jacobian[:] = _values(n * n).reshape(n, n)
        ref.x[:] = _values(n)
        ref.output(0.0)
        want = bus.copy()
        bus[:] = 0.25
        k(0.0)
        assert bus.tobytes() == want.tobytes()
    harmonic = ReferenceODE("ref", family="time_harmonic", d0=[0.0, 0.0])
    assert harmonic.one_run_kernel("output") is None


def test_sequence_runs_its_kernels_in_order_and_the_master_merges_runs_of_them():
    from cosim.master.algorithm import _merge_kernels

    bus = np.arange(8.0)
    buf, y = np.zeros(2), np.zeros(2)
    g = step_kernels.gather(bus, np.array([5, 2]), buf)
    s = step_kernels.sum2(y, buf, -1.0, True, bus[:2])  # reads what g gathered
    seq = step_kernels.sequence((g, s))
    seq(0.0)
    assert buf.tolist() == [5.0, 2.0] and y.tolist() == [-5.0 + 0.0, -2.0 + 1.0]
    with pytest.raises(TypeError):
        step_kernels.sequence((g, print))

    def py(t: float) -> None:
        pass

    ops = [(g, s, "a"), (None, s, "b"), (None, py, "c"), (g, s, "d"), (g, py, "e")]
    merged = _merge_kernels(ops)
    assert [label for _, _, label in merged] == ["a + b", "c", "d", "e"]
    assert merged[0][0] is None and step_kernels.is_kernel(merged[0][1])
    assert merged[2] == ops[3] and merged[3] == ops[4]
