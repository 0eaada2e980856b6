"""controller.nussbaum_dsc on a member axis: the fused C integration and the outputs written
straight into the bus equal the generic paths bitwise.

``integrate_members`` (``nb_integrate`` of cosim/blocks/csrc/member_math.c) must give what
:func:`cosim.master.integrate.integrate` gives with the block's ``derivatives`` (inputs held),
per member h, both schemes, several substeps; ``output`` into the block's bus columns (one
C call, port order) what the port-by-port copy gives.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import block_class
from cosim.blocks.studies.et_nussbaum import members
from cosim.master.integrate import integrate

BASE = {"n": 2, "k": [2.0, 20.0], "c": [1.0, 2.0], "gamma": [0.02], "filter_tau": [0.01], "beta": 0.9,
        "lam": 0.1, "iota": 1.2}
OPTIONS = [
    {},
    {"nussbaum": "sq_cos", "smoothing": "none", "control_form": "spec_literal", "nn": [0.0, 1.0]},
    {"n": 3, "compensation": "off", "k": [1.0], "c": [0.5]},
]


def _block(opts: dict, n_members: int, rng: np.random.Generator, bus_cols: bool = False):
    b = block_class("controller.nussbaum_dsc")("ctrl", **{**BASE, **opts})
    b.members = n_members
    u = {p.name: rng.normal(size=(n_members, p.size)) * 0.7 for p in b.inputs}
    width = sum(p.size for p in b.outputs)
    bus = np.full((n_members, width + 3), np.nan)  # the block's columns from 2 on, as on a bus
    y, off = {}, 2
    for p in b.outputs:
        y[p.name] = bus[:, off:off + p.size] if bus_cols else np.full((n_members, p.size), np.nan)
        off += p.size
    b.bind(u, y)
    b.start(0.0)
    b._filters_set[:] = True  # type: ignore[index]
    return b, bus


@pytest.mark.parametrize("opts", OPTIONS)
@pytest.mark.parametrize("scheme, substeps", [("rk4", 1), ("rk4", 3), ("euler", 2)])
def test_integrate_members_equals_generic_integration_bitwise(opts, scheme, substeps):
    rng = np.random.default_rng(11)
    b, _ = _block(opts, 9, rng)
    x0 = rng.normal(size=(9, b.n_continuous)) * 0.3
    t = rng.uniform(0.0, 1.0, size=(9, 1))
    h = rng.uniform(0.0, 0.01, size=(9, 1))
    h[0, 0] = 0.0
    want = x0.copy()
    integrate(want, lambda ti, x: b.derivatives(ti, x), t, h, substeps, scheme)
    got = x0.copy()
    assert b.integrate_members(got, h, substeps, scheme)
    np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))
    assert not np.array_equal(got[1:], x0[1:])  # it moved (h > 0)


def test_integrate_members_declines_what_it_does_not_serve():
    rng = np.random.default_rng(2)
    b, _ = _block({}, 4, rng)
    x = rng.normal(size=(4, b.n_continuous))
    assert not b.integrate_members(x.copy(), np.full((4, 1), 0.01), 1, "bdf")
    single = block_class("controller.nussbaum_dsc")("ctrl", **BASE)
    assert not single.integrate_members(x[0].copy(), np.full((1, 1), 0.01), 1, "rk4")


@pytest.mark.parametrize("opts", OPTIONS)
def test_output_into_bus_columns_equals_port_by_port_bitwise(opts):
    a, bus = _block(opts, 7, np.random.default_rng(5), bus_cols=True)
    b, _ = _block(opts, 7, np.random.default_rng(5), bus_cols=False)
    x = np.random.default_rng(6).normal(size=(7, a.n_continuous)) * 0.3
    a.x, b.x = x.copy(), x.copy()
    assert members._port_columns(a) is not None and members._port_columns(b) is None
    a.output(0.0)
    b.output(0.0)
    for p in a.outputs:
        np.testing.assert_array_equal(a.y[p.name].view(np.int64), b.y[p.name].view(np.int64), err_msg=p.name)
    assert np.isnan(bus[:, :2]).all() and np.isnan(bus[:, -1]).all()  # nothing outside its columns


@pytest.mark.parametrize("scheme", ["rk4", "euler"])
def test_integrate_members_rows_advances_only_the_first_rows(scheme):
    """``rows``: the first rows advance as the full call advances them, the rest stay as they were."""
    rng = np.random.default_rng(5)
    b, _ = _block({}, 9, rng)
    x0 = rng.normal(size=(9, b.n_continuous)) * 0.3
    h = rng.uniform(0.001, 0.01, size=(9, 1))
    full = x0.copy()
    assert b.integrate_members(full, h, 2, scheme)
    part = x0.copy()
    assert b.integrate_members(part, h, 2, scheme, 6)
    np.testing.assert_array_equal(part[:6].view(np.int64), full[:6].view(np.int64))
    np.testing.assert_array_equal(part[6:].view(np.int64), x0[6:].view(np.int64))
    none = x0.copy()
    assert b.integrate_members(none, h, 2, scheme, 0)
    np.testing.assert_array_equal(none.view(np.int64), x0.view(np.int64))
    with pytest.raises(ValueError):
        b.integrate_members(x0.copy(), h, 2, scheme, 10)  # more rows than the constants' members
