"""The Python API: run or load pipelines as :class:`Results`, simulate one system.

Reached through ``cosim.run``, ``cosim.load``, ``cosim.simulate``, ``cosim.System`` and
``cosim.Results`` (the top-level package imports this lazily, so ``import cosim`` and
``cosim --help`` stay fast).
"""

from cosim.api.results import Results
from cosim.api.running import load, run
from cosim.api.simulate import System, simulate

__all__ = ["Results", "System", "load", "run", "simulate"]
