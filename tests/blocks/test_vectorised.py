"""Every vectorised block: one call on (N, size) ports equals N single evaluations."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.blocks import block_class
from cosim.blocks.registry import all_blocks

N = 7

# parameters for the blocks that need some (others take their defaults)
PARAMS = {
    "gain": {"K": [[1.0, -2.0, 0.5], [3.0, 4.0, -1.5]]},
    "sum": {"signs": "+-+", "size": 2},
    "constant": {"value": [1.0, -2.0]},
    "step": {"initial": [0.0, 1.0], "final": [2.0, -1.0], "time": 0.4},
    "sine": {"amplitude": [1.0, 2.0], "omega": 3.0, "phase": [0.1, 0.2], "offset": [0.5, -0.5]},
    "table": {"times": [0.0, 0.5, 1.0], "values": [[0.0, 1.0], [1.0, 3.0], [-1.0, 2.0]]},
    "saturation": {"lower": [-0.5, -1.0], "upper": [0.5, 1.0]},
}


def _vectorised_kinds() -> list[str]:
    return sorted(info.kind for info in all_blocks() if getattr(info.cls, "vectorised", False))


def _bind(b, n: int | None, rng):
    shape = (lambda size: (n, size)) if n else (lambda size: (size,))
    u = {p.name: rng.normal(size=shape(p.size)) for p in b.inputs}
    y = {p.name: np.full(shape(p.size), np.nan) for p in b.outputs}
    b.bind(u, y)
    return u, y


def test_the_benchmark_blocks_are_vectorised():
    assert {"gain", "sum", "constant", "step", "sine", "saturation"} <= set(_vectorised_kinds())


@pytest.mark.parametrize("kind", _vectorised_kinds())
def test_one_call_equals_n_single_evaluations(kind):
    cls = block_class(kind)
    params = PARAMS.get(kind, {})
    rng = np.random.default_rng(1)
    vec = cls("b", **params)
    u, y = _bind(vec, N, rng)
    singles = []
    for m in range(N):
        b = cls("b", **params)
        b.bind({k: v[m].copy() for k, v in u.items()}, {p.name: np.full(p.size, np.nan) for p in b.outputs})
        singles.append(b)
    for b in (vec, *singles):
        b.start(0.0)
    for t in (0.0, 0.3, 0.45, 0.7, 1.2):
        for k in u:  # fresh random inputs at each time, the same for both paths
            u[k][...] = rng.normal(size=u[k].shape)
            for m, b in enumerate(singles):
                b.u[k][...] = u[k][m]
        vec.output(t)
        for m, b in enumerate(singles):
            b.output(t)
            for p in b.outputs:
                np.testing.assert_allclose(y[p.name][m], b.y[p.name], rtol=1e-12, atol=1e-15,
                                           err_msg=f"{kind}.{p.name} member {m} at t={t}")
        snap = vec.snapshot()
        vec.update(t)
        for b in singles:
            b.update(t)
        vec.restore(snap)  # stateless in time: restore of one member is restore of all
        vec.update(t)
