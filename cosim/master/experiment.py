"""What one simulation is asked to do, and what it gives back."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class Experiment:
    """Time grid and options of one co-simulation.

    Parameters
    ----------
    start, stop : float
        Simulated time span in s.
    step : float
        Communication step H in s; every component period is a multiple of it.
    record : tuple of str
        Signals to record (``comp.port``, ``comp.port[i]``, input ports allowed);
        empty means every output of every component.
    record_every : int
        Record every n-th grid point (the last point is always recorded).
    event_tolerance : float
        Width in s to which a continuous-time event is bisected.
    integrator : str
        Scheme for continuous block states over one step: ``rk4`` or ``euler``.
    substeps : int
        Integrator substeps per communication step.
    max_events_per_step : int
        Guard against Zeno behaviour: more located events inside one step is an error.
    """

    start: float = 0.0
    stop: float = 1.0
    step: float = 1e-3
    record: tuple[str, ...] = ()
    record_every: int = 1
    event_tolerance: float = 1e-9
    integrator: str = "rk4"
    substeps: int = 1
    max_events_per_step: int = 1000

    @property
    def n_steps(self) -> int:
        """Number of communication steps between start and stop."""
        n = (self.stop - self.start) / self.step
        return int(round(n))


class Event(NamedTuple):
    """One recorded event: time in s, component, kind, value, whether localized."""

    time: float
    component: str
    kind: str
    value: float
    localized: bool


@dataclass
class SimulationResult:
    """Recorded signals on the grid and events at their (located) times.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Grid times in s.
    names : list of str
        Column names ``comp.port[i]``.
    values : ndarray, shape (n, len(names))
    events : list of Event
    """

    time: np.ndarray
    names: list[str]
    values: np.ndarray
    events: list[Event] = field(default_factory=list)

    def signal(self, name: str) -> np.ndarray:
        """One recorded column by name, shape (n,)."""
        return self.values[:, self.names.index(name)]

    def signals_frame(self, run_id: str = "") -> pd.DataFrame:
        """The signals table of DESIGN.md: run_id, time, one float64 column per signal."""
        data = {"run_id": np.full(len(self.time), run_id, dtype=object), "time": self.time}
        for j, n in enumerate(self.names):
            data[n] = self.values[:, j]
        return pd.DataFrame(data)

    def events_frame(self, run_id: str = "") -> pd.DataFrame:
        """The events table: run_id, time, component, kind, value, localized."""
        ev = self.events
        return pd.DataFrame({
            "run_id": pd.Series([run_id] * len(ev), dtype=object),
            "time": pd.Series([e.time for e in ev], dtype="float64"),
            "component": pd.Series([e.component for e in ev], dtype=object),
            "kind": pd.Series([e.kind for e in ev], dtype=object),
            "value": pd.Series([e.value for e in ev], dtype="float64"),
            "localized": pd.Series([e.localized for e in ev], dtype=bool),
        })

    def event_times(self, component: str | None = None, kind: str | None = None) -> np.ndarray:
        """Times (s) of the events matching component and kind."""
        return np.array([e.time for e in self.events
                         if (component is None or e.component == component)
                         and (kind is None or e.kind == kind)], dtype=float)
