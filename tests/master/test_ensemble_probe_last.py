"""The grid probe of the ensemble (EnsembleProbe) skips the output of its last op where that op
is a vectorised trigger (its indicator is all the probe needs), and the speculative locator's
job rows past the jobs are not integrated: the members' signals and events are bitwise what
they are with the trigger's output run and every job row integrated."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim.master import ensemble_locate
from cosim.master.ensemble import EnsembleMaster
from cosim.master.ensemble_parts import EnsembleProbe


def _run(variant: str, skip: bool, monkeypatch) -> tuple[list, list[int]]:
    from cosim.pipeline.engine import prepare
    from cosim.pipeline.ensemble import _build

    root = Path(__file__).resolve().parents[2]
    _, runs = prepare(root / "pipelines" / "et-nussbaum-example1.yaml", ["seeds=6", "experiment.stop=0.5"],
                      variants=[variant])
    skipped: list[int] = []
    original = EnsembleProbe.__init__
    original_integrate = ensemble_locate._Sub.integrate

    def init(self, *args, **kwargs):
        original(self, *args, **kwargs)
        last = self.ops[-1]
        if last[3] is not None and last[3][2] is None:
            skipped.append(1)
            if not skip:  # put the trigger's output back
                block, gather, _, is_ct = last[3]
                self.ops[-1] = (last[0], last[1], None, (block, gather, block.output, is_ct))

    def integrate(self, t, h, substeps, scheme, rows=None):
        original_integrate(self, t, h, substeps, scheme, rows if skip else None)

    with monkeypatch.context() as mp:
        mp.setattr(EnsembleProbe, "__init__", init)
        mp.setattr(ensemble_locate._Sub, "integrate", integrate)
        got = EnsembleMaster([_build(r) for r in runs], runs[0].experiment).run()
    return got, skipped


@pytest.mark.parametrize("variant", ["relative_csch", "fixed_threshold"])
def test_probe_without_the_last_trigger_output_is_bitwise(variant, monkeypatch):
    fast, skipped = _run(variant, True, monkeypatch)
    full, _ = _run(variant, False, monkeypatch)
    assert skipped  # the last op is the vectorised trigger: its output is skipped
    assert any(len(a.result.events) > 1 for a in fast)  # events were located
    for a, b in zip(fast, full):
        assert a.error == "" and b.error == ""
        np.testing.assert_array_equal(a.result.values.view(np.int64), b.result.values.view(np.int64))
        assert a.result.events == b.result.events
