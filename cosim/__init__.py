"""cosim: FMI co-simulation and experiment pipelines for control research.

Python API (numpydoc in each function)::

    import cosim
    res = cosim.run("pipelines/msd-lqr.yaml", set={"experiment.stop": 5.0})
    res.table()                      # metrics per variant (DataFrame)
    res.figure("response", signals=["plant.x"], reference="ref.y")
    df = cosim.simulate(system, stop=5.0, step=1e-3)   # one run, DataFrame indexed by time

Public names: :func:`run`, :func:`load`, :func:`simulate`, :class:`System`,
:class:`Results` and the errors :class:`CosimError` (root), :class:`ConfigError`,
:class:`SimulationError`, :class:`FmuError`, :class:`FmiCallError`.
"""

from __future__ import annotations

import importlib
from typing import Any

from cosim.errors import ConfigError, CosimError, FmiCallError, FmuError, SimulationError

__version__ = "0.1.0"

# pandas, FMPy and matplotlib load only when an API name is first used: `cosim --help`
# imports this package and must stay fast. importlib (not an import statement) also keeps
# the layer contract's view of `import cosim` (done by lower layers for __version__) free
# of a path up to the report layer.
_LAZY = {"run": "cosim.api", "load": "cosim.api", "simulate": "cosim.api", "System": "cosim.api",
         "Results": "cosim.api"}

__all__ = ["ConfigError", "CosimError", "FmiCallError", "FmuError", "Results", "SimulationError", "System",
           "__version__", "load", "run", "simulate"]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'cosim' has no attribute '{name}'")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
