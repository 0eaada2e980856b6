"""`cosim reproduce`: how many local workers each pipeline's process gets."""

from __future__ import annotations

import os

from cosim.cli.report import _workers


def test_pipelines_running_together_share_the_cores():
    cores = os.cpu_count() or 1
    assert _workers(None, "local", 2) == max(1, cores // 2)
    assert _workers(None, "local", 4 * cores) == 1  # never none
    assert _workers(None, "local", 1) is None  # one at a time: a worker per core, as `cosim run`


def test_an_explicit_worker_count_and_other_executors_are_left_alone():
    assert _workers(3, "local", 2) == 3
    assert _workers(None, "serial", 2) is None
    assert _workers(None, "dask", 1) is None
