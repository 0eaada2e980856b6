"""Metrics: pure functions of result tables (settling time, RMS, effort, triggers, ensembles).

Array level (``t`` shape (n,) in s, signals shape (n,) or (n, m)):
:mod:`~cosim.metrics.tracking`, :mod:`~cosim.metrics.effort`,
:mod:`~cosim.metrics.constraints`, :mod:`~cosim.metrics.events`.
Run level: :func:`metrics_of_run` (one run's arrays). Table level: :func:`compute_metrics` with :class:`MetricSpec` and the
:data:`METRIC_KINDS` registry. Ensembles: :func:`aggregate`, :func:`format_mean_std`.

This layer imports numpy, scipy, pandas, control and :mod:`cosim.errors` only.
"""

from cosim.metrics.constraints import ConstraintViolations, constraint_violations
from cosim.metrics.effort import (
    ControlEffort,
    control_effort,
    effort_energy,
    effort_max,
    effort_variation,
)
from cosim.metrics.ensemble import STAT_COLUMNS, aggregate, format_mean_std
from cosim.metrics.events import (
    InterEventTimes,
    communication_saving,
    inter_event_times,
    periodic_transmission_count,
    trigger_count,
)
from cosim.metrics.kinds import METRIC_KINDS, REQUIRED, MetricKind, MetricSpec, RunWindow
from cosim.metrics.table import RunEvents, compute_metrics, metrics_of_run
from cosim.metrics.timeseries import MetricInputError
from cosim.metrics.tracking import (
    iae,
    itae,
    max_abs_error,
    overshoot,
    rise_time,
    rms,
    settling_time,
    steady_state_error,
)

__all__ = [
    "METRIC_KINDS",
    "REQUIRED",
    "STAT_COLUMNS",
    "ConstraintViolations",
    "ControlEffort",
    "InterEventTimes",
    "MetricInputError",
    "MetricKind",
    "MetricSpec",
    "RunEvents",
    "RunWindow",
    "aggregate",
    "communication_saving",
    "compute_metrics",
    "constraint_violations",
    "control_effort",
    "effort_energy",
    "effort_max",
    "effort_variation",
    "format_mean_std",
    "iae",
    "inter_event_times",
    "itae",
    "max_abs_error",
    "metrics_of_run",
    "overshoot",
    "periodic_transmission_count",
    "rise_time",
    "rms",
    "settling_time",
    "steady_state_error",
    "trigger_count",
]
