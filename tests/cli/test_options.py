"""Options shared by ``cosim run`` and ``cosim reproduce`` are one declaration."""

from __future__ import annotations

from cosim.cli.main import main
from cosim.pipeline.executors import EXECUTORS

SHARED = ("executor", "workers", "scheduler", "force")


def _params(name: str) -> dict:
    return {p.name: p for p in main.commands[name].params}


def test_run_and_reproduce_share_execution_options():
    run, reproduce = _params("run"), _params("reproduce")
    for name in SHARED:
        a, b = run[name], reproduce[name]
        assert (a.opts, a.default, a.help, a.is_flag, repr(a.type)) == \
               (b.opts, b.default, b.help, b.is_flag, repr(b.type)), name
    # the choice list is written out (lazy --help); it must be the executors that exist
    assert tuple(run["executor"].type.choices) == EXECUTORS
