"""The gain's compiled kernel (cosim/blocks/csrc/linear_kernels.c) against Python float arithmetic.

Python's float ``*`` and ``+`` are single IEEE 754 operations, so the left-to-right sum
written out in Python is an independent computation of what the kernel must give bitwise
(a fused multiply-add or a reordered sum would differ in the last bit on random inputs).
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks.linear_c import library
from cosim.blocks.registry import block_class


def _reference(K: np.ndarray, u: np.ndarray) -> np.ndarray:
    """y[i] = K[i, 0] u[0] + ... + K[i, m-1] u[m-1], summed left to right in Python floats."""
    y = []
    for row in K.tolist():
        s = row[0] * float(u[0])
        for k, x in zip(row[1:], u[1:].tolist()):
            s = s + k * x
        y.append(s)
    return np.array(y)


@pytest.mark.parametrize("shape", [(1, 1), (1, 2), (2, 2), (2, 3), (3, 5), (4, 4), (1, 40)])
def test_gain_kernel_is_the_left_to_right_sum(shape):
    rng = np.random.default_rng(sum(shape))
    gain = library().gain
    for _ in range(200):
        K = rng.standard_normal(shape)
        u = rng.standard_normal(shape[1])
        y = np.empty(shape[0])
        gain(K, u, y)
        assert y.tobytes() == _reference(K, u).tobytes()


def test_gain_kernel_rows_of_a_strided_bus_equal_single_calls():
    rng = np.random.default_rng(7)
    K = rng.standard_normal((2, 3))
    bus = rng.standard_normal((50, 9))
    u, y = bus[:, 1:4], bus[:, 6:8]  # column slices: row stride 9, like an ensemble's ports
    before = bus.copy()
    library().gain(K, u, y)
    for m in range(50):
        assert y[m].tobytes() == _reference(K, before[m, 1:4]).tobytes()
    untouched = np.ones(9, dtype=bool)
    untouched[6:8] = False
    assert np.array_equal(bus[:, untouched], before[:, untouched])


@pytest.mark.parametrize("args", [
    (np.ones((2, 3)), np.ones(2), np.ones(2)),        # u has 2 elements, K 3 columns
    (np.ones((2, 3)), np.ones(3), np.ones(3)),        # y has 3 elements, K 2 rows
    (np.ones((2, 3)), np.ones((4, 3)), np.ones((5, 2))),  # rows differ
    (np.ones((2, 3)).T, np.ones(2), np.ones(3)),      # K not C-contiguous
    (np.ones((2, 3)), np.ones(3, dtype=np.float32), np.ones(2)),
])
def test_gain_kernel_refuses_what_does_not_fit(args):
    with pytest.raises(ValueError):
        library().gain(*args)


def test_gain_block_keeps_signed_zero_and_nan():
    b = block_class("gain")("g", K=[[-2.0]])
    u, y = np.array([0.0]), np.zeros(1)
    b.bind({"u": u}, {"y": y})
    b.output(0.0)
    assert np.signbit(y[0])  # -2 * 0 is -0.0, as K.dot(u) gives
    u[0] = np.nan
    b.output(0.0)
    assert np.isnan(y[0])
