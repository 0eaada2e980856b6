"""``cosim.simulate``: one system, one run, in this process, without a pipeline file."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
from pydantic import BaseModel

from cosim.api.validation import validated
from cosim.errors import ConfigError
from cosim.master import Master
from cosim.pipeline.build import build_experiment, build_system
from cosim.pipeline.loader import validate
from cosim.pipeline.model import SystemSpec


@dataclass(frozen=True)
class System:
    """A system built in Python: components and connections, as under a pipeline's ``system:``.

    Parameters
    ----------
    components : mapping
        Name -> component in the pipeline form: ``{"fmu": "MassSpringDamper",
        "parameters": {...}, "start": {...}}`` or ``{"block": "gain", "parameters": {...}}``
        (a registry name or ``package.module:Class``).
    connections : sequence of str
        ``"src.port -> dst.port"``, with indices as in a pipeline (``ctrl.x[0]``).

    Raises
    ------
    ConfigError
        A component or connection is not in the pipeline form (checked here; ports,
        sizes and loops are checked when the system is simulated).
    """

    components: Mapping[str, Any]
    connections: Sequence[str] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        object.__setattr__(self, "components", dict(self.components))
        if isinstance(self.connections, str):
            raise ConfigError("connections must be a list of 'src.port -> dst.port' strings", key="connections")
        object.__setattr__(self, "connections", tuple(self.connections))
        self.spec()  # fail here, at the line that built it

    def to_dict(self) -> dict[str, Any]:
        """The ``system:`` section of a pipeline (plain data)."""
        comps = {n: c.model_dump(mode="json", exclude_unset=True) if isinstance(c, BaseModel) else dict(c)
                 for n, c in self.components.items()}
        return {"components": comps, "connections": list(self.connections)}

    def spec(self) -> SystemSpec:
        """The validated :class:`~cosim.pipeline.model.SystemSpec`."""
        return validated(SystemSpec, self.to_dict(), "system")


def simulate(system: System | Mapping[str, Any], stop: float, step: float,
             record: Sequence[str] | None = None, start: float = 0.0, **experiment: Any) -> pd.DataFrame:
    """Co-simulate one system once and return its recorded signals.

    Parameters
    ----------
    system : System or mapping
        A :class:`System`, or a mapping in the pipeline's ``system:`` form
        (``components``, ``connections``). Relative FMU paths resolve against the
        working folder.
    stop, start : float
        Simulated time span in s.
    step : float
        Communication step H in s.
    record : sequence of str, optional
        Signals to record (``comp.port`` or ``comp.port[i]``); None records every output.
    **experiment
        The other keys of a pipeline's ``experiment:`` (``integrator``, ``substeps``,
        ``record_every``, ``event_tolerance``).

    Returns
    -------
    DataFrame
        Index ``time`` [s] (the communication grid), one float column per recorded
        signal ``comp.port[i]``.

    Raises
    ------
    ConfigError
        Invalid system or experiment (unknown key, port, block, size mismatch, loop).
    SimulationError, FmiCallError
        The run failed while simulating.
    """
    sys_data = system.to_dict() if isinstance(system, System) else system
    if not isinstance(sys_data, Mapping):
        raise ConfigError(f"system must be a cosim.System or a mapping, not {type(system).__name__}", key="system")
    exp_data = {"start": start, "stop": stop, "step": step, "record": list(record or []), **experiment}
    # validated as a pipeline document, so that problems read as they would in a YAML file
    spec = validate({"name": "simulate", "system": dict(sys_data), "experiment": exp_data}, {}, "simulate")
    assert spec.system is not None and spec.experiment is not None
    built = build_system(spec.system, Path.cwd(), "simulate")
    result = Master(built, build_experiment(spec.experiment)).run()
    frame = result.signals_frame().drop(columns="run_id").set_index("time")
    return frame


__all__ = ["System", "simulate"]
