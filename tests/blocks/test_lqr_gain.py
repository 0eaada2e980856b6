"""The state-feedback block's LQR design equals python-control's ``control.lqr`` bitwise.

The block computes the gain itself (SciPy's Riccati solver) so that a run does not
import python-control; this test imports python-control to cross-check it.
"""

from __future__ import annotations

import re

import control
import numpy as np
import pytest

from cosim.blocks.state_feedback import StateFeedback, lqr_gain
from cosim.errors import ConfigError


def _system(n: int, m: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    q = rng.normal(size=(n, n))
    r = rng.normal(size=(m, m))
    return A, B, q @ q.T + np.eye(n), r @ r.T + 0.1 * np.eye(m)


@pytest.mark.parametrize("n, m, seed", [(2, 1, 0), (3, 2, 1), (4, 1, 2), (5, 3, 3), (6, 6, 4)])
def test_gain_and_riccati_solution_equal_python_control_bitwise(n: int, m: int, seed: int) -> None:
    A, B, Q, R = _system(n, m, seed)
    K, X = lqr_gain(None, A, B, Q, R)
    K_ref, S_ref, E_ref = control.lqr(A, B, Q, R)
    assert np.array_equal(K, K_ref) and np.array_equal(X, S_ref)
    # and it is an LQR gain: the closed loop is stable
    assert np.all(np.linalg.eigvals(A - B @ K).real < 0)


def test_block_gain_of_the_shipped_msd_design_equals_python_control() -> None:
    A, B, Q, R = [[0.0, 1.0], [-2.0, -0.5]], [[0.0], [1.0]], [[10.0, 0.0], [0.0, 1.0]], [[0.1]]
    blk = StateFeedback("ctrl", A=A, B=B, Q=Q, R=R)
    K_ref, _S, E_ref = control.lqr(A, B, Q, R)
    assert np.array_equal(blk.K, K_ref)
    assert np.allclose(np.sort_complex(np.linalg.eigvals(np.array(A) - np.array(B) @ blk.K)),
                       np.sort_complex(E_ref))


@pytest.mark.parametrize("bad, ours, theirs", [
    ({"R": [[1.0, 2.0], [0.0, 1.0]], "B": [[0.0, 0.0], [1.0, 1.0]]},
     "parameter 'R' must be a symmetric matrix", "R must be a symmetric matrix"),
    ({"Q": [[1.0, 0.5], [0.0, 1.0]]}, "parameter 'Q' must be a symmetric matrix", "Q must be a symmetric matrix"),
    ({"A": [[0.0, 1.0, 0.0], [-2.0, -0.5, 0.0]]}, "parameter 'A' must be a square matrix",
     "A must be a square matrix"),
    ({"Q": np.eye(3)}, "parameter 'Q' has incompatible dimensions: expected (2, 2) but found (3, 3)",
     "Incompatible dimensions of Q matrix; expected (2, 2) but found (3, 3)"),
    ({"R": [[0.1, 0.0], [0.0, 0.1]]}, "parameter 'R' has incompatible dimensions: expected (1, 1) but found (2, 2)",
     "Incompatible dimensions of R matrix; expected (1, 1) but found (2, 2)"),
])
def test_rejects_what_python_control_rejects_naming_the_parameter(bad: dict, ours: str, theirs: str) -> None:
    args = {"A": [[0.0, 1.0], [-2.0, -0.5]], "B": [[0.0], [1.0]], "Q": np.eye(2), "R": [[0.1]], **bad}
    with pytest.raises((ValueError, TypeError), match=re.escape(theirs)):
        control.lqr(args["A"], args["B"], args["Q"], args["R"])
    with pytest.raises(ConfigError) as info:
        StateFeedback("ctrl", **args)
    assert info.value.message == f"block 'ctrl' (controller.state_feedback): {ours}"
    assert info.value.key == f"ctrl.parameters.{ours.split(chr(39))[1]}"


def test_nearly_symmetric_weights_pass_as_in_python_control() -> None:
    # python-control's symmetry test is one-sided (M - M.T < eps); the same matrices pass
    Q = np.array([[10.0, 1e-17], [0.0, 1.0]])
    K, _X = lqr_gain(None, [[0.0, 1.0], [-2.0, -0.5]], [[0.0], [1.0]], Q, [[0.1]])
    assert np.array_equal(K, control.lqr([[0.0, 1.0], [-2.0, -0.5]], [[0.0], [1.0]], Q, [[0.1]])[0])
