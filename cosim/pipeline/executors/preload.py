"""Imported once by the local executor's fork server, so every worker forks warm.

A run's first call in a fresh process would otherwise import python-control (with
matplotlib), scipy, FMPy's ctypes wrappers, pyarrow and every built-in block: about a
second per worker start, many seconds on a loaded machine, paid again after each crash.
"""

from __future__ import annotations

import pyarrow.parquet  # noqa: F401 - the run's tables (made without pandas: cosim.results.encode)

import cosim.fmi  # noqa: F401 - FMPy's FMI 2.0 / 3.0 wrappers come with it (FMPy stays in cosim.fmi)
import cosim.pipeline.execute  # noqa: F401
from cosim.blocks import all_blocks
from cosim.results.encode import pandas_version

pandas_version()  # looked up once, for the tables' metadata
all_blocks()  # imports every built-in block module (and what they import: control, scipy)
