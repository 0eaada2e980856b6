"""What one simulation is asked to do, and what it gives back."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from cosim.master.integrate import SCHEMES

if TYPE_CHECKING:  # pandas (about 0.8 s to import) only where a table is made: `cosim check` needs none
    import pandas as pd


def option(default: Any, doc: str, *, required: bool = False, gt: float | None = None,
           ge: float | None = None, choices: tuple[str, ...] | None = None, guard: bool = False) -> Any:
    """A field of :class:`Experiment` with what the configuration boundary needs to know.

    Parameters
    ----------
    default : the value when not given (in Python; also in a pipeline unless ``required``)
    doc : one line, with the unit
    required : a pipeline file must state it
    gt, ge : bounds the value must respect
    choices : the allowed values of a string option
    guard : an option that changes a run only by failing it (a safety limit); it enters
        a run's id only when set away from its default, so adding one keeps stored runs
    """
    return field(default=default, metadata={"doc": doc, "required": required, "gt": gt, "ge": ge,
                                            "choices": choices, "guard": guard})


@dataclass(frozen=True)
class Experiment:
    """Time grid and options of one co-simulation.

    The single declaration of the experiment options: the pipeline's ``experiment:``
    section is generated from these fields (names, defaults, bounds, docs), validated
    there and handed to the master as this object.
    """

    start: float = option(0.0, "start time, s")
    stop: float = option(1.0, "stop time, s", required=True)
    step: float = option(1e-3, "communication step H, s; every component period is a multiple of it",
                         required=True, gt=0)
    record: tuple[str, ...] = option((), "signals to record (comp.port, comp.port[i], input ports "
                                         "allowed); empty = every output of every component")
    record_every: int = option(1, "record every n-th grid point (the last point is always recorded)", ge=1)
    event_tolerance: float = option(1e-9, "width to which a continuous-time event is bisected, s", gt=0)
    integrator: str = option("rk4", "scheme for continuous block states over one step", choices=SCHEMES)
    substeps: int = option(1, "integrator substeps per communication step", ge=1)
    max_events_per_step: int = option(1000, "Zeno guard: more located events inside one step is an error",
                                      ge=1, guard=True)
    # guard=True only so that runs which do not set it keep their ids
    tolerance: float | None = option(None, "relative tolerance passed to every FMU's set-up (fmi2SetupExperiment, "
                                     "fmi3EnterInitializationMode); default: each FMU's DefaultExperiment "
                                     "tolerance, else none; a component's own tolerance wins", gt=0, guard=True)
    timeout: float | None = option(None, "wall-clock limit of one run, s, after which its worker is killed "
                                         "and the run failed; none = the executor's --run-timeout",
                                   gt=0, guard=True)

    def __post_init__(self) -> None:
        # a list given from Python (or JSON) would make the frozen object unhashable
        object.__setattr__(self, "record", tuple(self.record))

    @property
    def n_steps(self) -> int:
        """Number of communication steps between start and stop."""
        n = (self.stop - self.start) / self.step
        return int(round(n))


def _parameters_doc() -> str:
    lines = ["", "    Parameters", "    ----------"]
    for f in fields(Experiment):
        m = f.metadata
        lines.append(f"    {f.name} : {f.type}" + (" (required in a pipeline)" if m["required"] else
                                                    f", default {f.default!r}"))
        lines.append(f"        {m['doc'][0].upper()}{m['doc'][1:]}.")
    return "\n".join(lines) + "\n"


Experiment.__doc__ = (Experiment.__doc__ or "") + _parameters_doc()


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
    end_time : float
        Time in s at which the run ended (the experiment's stop, or earlier when asked to).
    end_reason : str
        ``stop_time``, ``fmu_terminated`` or the reason a block gave to ``end_run``.
    dtypes : dict
        Column name -> type of its table column when not float64 (``int64``, ``bool``,
        ``float32``, ...: FMU variables of that type); ``values`` holds them as float64.
    """

    time: np.ndarray
    names: list[str]
    values: np.ndarray
    events: list[Event] = field(default_factory=list)
    end_time: float = float("nan")
    end_reason: str = "stop_time"
    dtypes: dict[str, str] = field(default_factory=dict)

    def signal(self, name: str) -> np.ndarray:
        """One recorded column by name, shape (n,)."""
        return self.values[:, self.names.index(name)]

    def signals_frame(self, run_id: str = "") -> pd.DataFrame:
        """The signals table of DESIGN.md: run_id, time, one column per signal, typed as its
        variable (float64 unless :attr:`dtypes` says otherwise)."""
        import pandas as pd

        data = {"run_id": np.full(len(self.time), run_id, dtype=object), "time": self.time}
        for j, n in enumerate(self.names):
            kind = self.dtypes.get(n)
            data[n] = self.values[:, j] if kind is None else self.values[:, j].astype(kind)
        return pd.DataFrame(data)

    def event_columns(self, run_id: str = "") -> dict[str, list[Any]]:
        """The events table's columns as lists (what a run's run.json stores): run_id, time
        (s), component, kind, value (float, NaN where None), localized (bool)."""
        ev = self.events
        return {"run_id": [run_id] * len(ev),
                "time": np.array([e.time for e in ev], dtype=np.float64).tolist(),
                "component": [e.component for e in ev],
                "kind": [e.kind for e in ev],
                "value": np.array([e.value for e in ev], dtype=np.float64).tolist(),
                "localized": np.array([e.localized for e in ev], dtype=bool).tolist()}

    def events_frame(self, run_id: str = "") -> pd.DataFrame:
        """The events table: run_id, time, component, kind, value, localized."""
        import pandas as pd

        dtypes = {"run_id": object, "time": "float64", "component": object, "kind": object,
                  "value": "float64", "localized": bool}
        return pd.DataFrame({c: pd.Series(v, dtype=dtypes[c]) for c, v in self.event_columns(run_id).items()})

    def event_times(self, component: str | None = None, kind: str | None = None) -> np.ndarray:
        """Times (s) of the events matching component and kind."""
        return np.array([e.time for e in self.events
                         if (component is None or e.component == component)
                         and (kind is None or e.kind == kind)], dtype=float)
