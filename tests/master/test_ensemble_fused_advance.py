"""The master's advance of the continuous states in one call of a block that integrates its
members itself (controller.nussbaum_dsc): bitwise what integrate() with its derivatives gives."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim.master.ensemble import EnsembleMaster
from cosim.master.ensemble_parts import EnsembleStates


def _run(variant: str, fused: bool, monkeypatch) -> tuple[list, int]:
    from cosim.pipeline.engine import prepare
    from cosim.pipeline.ensemble import _build

    root = Path(__file__).resolve().parents[2]
    _, runs = prepare(root / "pipelines" / "et-nussbaum-example1.yaml", ["seeds=5", "experiment.stop=0.3"],
                      variants=[variant])
    calls = [0]
    original = EnsembleStates.vectorise

    def vectorise(self, vec):
        original(self, vec)
        if not fused:
            self._fused = None
        elif self._fused is not None:
            inner = self._fused

            def counted(*args):
                calls[0] += 1
                return inner(*args)
            self._fused = counted
    with monkeypatch.context() as mp:
        mp.setattr(EnsembleStates, "vectorise", vectorise)
        got = EnsembleMaster([_build(r) for r in runs], runs[0].experiment).run()
    return got, calls[0]


@pytest.mark.parametrize("variant", ["periodic", "relative_csch"])
def test_fused_advance_equals_integrate_bitwise(variant, monkeypatch):
    fused, n_fused = _run(variant, True, monkeypatch)
    plain, _ = _run(variant, False, monkeypatch)
    assert n_fused == 30  # every communication step of the 0.3 s horizon, in one call
    for a, b in zip(fused, plain):
        assert a.error == "" and b.error == ""
        np.testing.assert_array_equal(a.result.values, b.result.values)
        assert a.result.events == b.result.events
