"""controller.nussbaum_dsc for one run: the C law (``c_law``, the default) against the
Python reference law (``NussbaumDSC._law``, ``c_law = False``), bitwise.

Outputs, derivatives and the held integrator (``Block.held_integrator``, one C call a
step) on random states over many magnitudes, every option of the law; and where
``math`` raises in the Python law (``exp`` overflowing, ``cos`` of an infinity), the C
law raises the same exception at the same point, with the state as the Python
integrator leaves it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.blocks import block_class
from cosim.master.integrate import ContinuousStates, integrate

from .test_member_law import BASE, OPTIONS  # the law's options, as the member-axis tests take them


def _pair(opts: dict, xp: np.ndarray, yd: float):
    """(C block, Python block) with the same parameters and inputs, each on a bus slice of its
    own laid out as the master lays it out (ports consecutive in port order)."""
    made = []
    for c_law in (True, False):
        b = block_class("controller.nussbaum_dsc")("ctrl", **{**BASE, **opts})
        b.c_law = c_law
        width = sum(p.size for p in b.outputs)
        bus = np.full(width + 4, np.nan)
        y, off = {}, 2
        for p in b.outputs:
            y[p.name] = bus[off:off + p.size]
            off += p.size
        b.bind({"x": xp.copy(), "yd": np.array([yd])}, y)
        b.x = np.zeros(b.n_continuous)
        b.start(0.0)
        made.append(b)
    return made


def _bits(a) -> np.ndarray:
    return np.asarray(a, dtype=float).view(np.int64)


def _outcome(fn):
    """(value, None) or (None, (exception type, message))."""
    try:
        return fn(), None
    except (OverflowError, ValueError) as exc:
        return None, (type(exc), str(exc))


@pytest.mark.parametrize("opts", OPTIONS, ids=[str(i) for i in range(len(OPTIONS))])
def test_outputs_and_derivatives_equal_the_python_law_bitwise(opts):
    rng = np.random.default_rng(11)
    n = opts.get("n", 2)
    for trial in range(300):
        scale = 10.0 ** rng.uniform(-3, 0.5)
        xp = rng.normal(size=n) * scale
        c, py = _pair(opts, xp, float(rng.normal()))
        s = rng.normal(size=3 * n) * scale
        if trial % 50 == 0:  # the filters start on their input at the first output
            c.x[:], py.x[:] = s, s
            c.output(0.0)
            py.output(0.0)
            np.testing.assert_array_equal(_bits(c.x), _bits(py.x))
        c._filters_set = py._filters_set = True
        c.x[:], py.x[:] = s, s
        c.output(0.0)
        py.output(0.0)
        for p in c.outputs:
            np.testing.assert_array_equal(_bits(c.y[p.name]), _bits(py.y[p.name]), err_msg=f"{p.name} {trial}")
        np.testing.assert_array_equal(_bits(c.derivatives(0.0, s)), _bits(py.derivatives(0.0, s.copy())))
        out = np.full(3 * n, np.nan)
        c.derivatives_into(0.0, s, out)
        np.testing.assert_array_equal(_bits(out), _bits(py.derivatives(0.0, s)))


@pytest.mark.parametrize("scheme", ["rk4", "euler"])
@pytest.mark.parametrize("substeps", [1, 3])
@pytest.mark.parametrize("opts", OPTIONS[:3], ids=["0", "1", "2"])
def test_held_integrator_equals_integrate_with_the_python_law_bitwise(opts, scheme, substeps):
    rng = np.random.default_rng(12)
    n = opts.get("n", 2)
    for _ in range(40):
        xp = rng.normal(size=n) * 0.7
        c, py = _pair(opts, xp, float(rng.normal()))
        s = rng.normal(size=3 * n) * 0.5
        states = ContinuousStates([c], scheme, substeps)  # binds c.x to its stacked vector
        states.x[:] = s
        h = float(rng.uniform(1e-5, 0.02))
        got = _outcome(lambda: states.advance(0.0, h))[1]
        assert states._held is not None  # the C call served, not the stage loop
        want_x = s.copy()
        want = _outcome(lambda: integrate(want_x, py.derivatives, 0.0, h, substeps, scheme))[1]
        assert got == want
        np.testing.assert_array_equal(_bits(states.x), _bits(want_x))


@pytest.mark.parametrize("xi, error", [
    ([30.0, 0.1], OverflowError),        # exp(xi^2) overflows: math range error
    ([0.1, 27.0], OverflowError),
    ([math.inf, 0.1], ValueError),       # exp(inf) = inf is no error, cos(inf) is: math domain error
    ([math.inf, 30.0], ValueError),      # stage 1 raises first
    ([30.0, math.inf], OverflowError),
    ([1e200, 0.1], None),                # xi^2 = inf, exp(inf) = inf, cos finite: no error, an infinity
    ([math.nan, 0.1], None),             # NaN propagates without an error, as in math
])
def test_the_c_law_raises_what_math_raises(xi, error):
    xp = np.array([0.3, -0.2])
    c, py = _pair({}, xp, 0.1)
    s = np.array([0.05, 0.01, -0.02, 0.4, *xi])
    for b in (c, py):
        b.x[:] = s
        b._filters_set = True
    got_out, got_err = _outcome(lambda: c.output(0.0))
    want_out, want_err = _outcome(lambda: py.output(0.0))
    assert got_err == want_err and (want_err is None) == (error is None)
    if error is not None:
        assert want_err[0] is error
    else:
        for p in c.outputs:
            np.testing.assert_array_equal(_bits(c.y[p.name]), _bits(py.y[p.name]))
    got_d, got_err = _outcome(lambda: c.derivatives(0.0, s.copy()))
    want_d, want_err = _outcome(lambda: py.derivatives(0.0, s.copy()))
    assert got_err == want_err
    if want_err is None:
        np.testing.assert_array_equal(_bits(got_d), _bits(want_d))


@pytest.mark.parametrize("scheme", ["rk4", "euler"])
def test_held_integrator_fails_where_the_python_integrator_fails_with_its_state(scheme):
    """xi_2 driven past the first lobe of exp_cos within the step: the substeps before the
    failing one are applied, the failing one is not, and the exception is math's."""
    xp = np.array([1.5, -1.0])
    c, py = _pair({"gamma": [0.02, 2.0]}, xp, -0.5)
    s = np.array([0.5, 0.2, -0.1, 0.3, 0.0, 26.0])  # d xi_2/dt about 216 /s: past 26.64 within 3 ms
    for substeps in (4, 40):
        states = ContinuousStates([c], scheme, substeps)
        states.x[:] = s
        got = _outcome(lambda: states.advance(0.0, 0.05))[1]
        want_x = s.copy()
        want = _outcome(lambda: integrate(want_x, py.derivatives, 0.0, 0.05, substeps, scheme))[1]
        assert want is not None and want[0] is OverflowError, "the case must overflow"
        assert got == want
        np.testing.assert_array_equal(_bits(states.x), _bits(want_x))
        if scheme == "euler" and substeps == 40:
            assert want_x[-1] > s[-1]  # some substeps were applied before the failing one
