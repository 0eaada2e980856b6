"""The metric kinds a pipeline can ask for, and the spec that asks for one.

Every kind reads one run's data restricted to a time window (options ``t_from``
and ``t_to``, in s, both inclusive, default the whole run) as a :class:`RunWindow`,
and returns one float. ``METRIC_KINDS`` maps the kind name to its
:class:`MetricKind`, which is callable and carries a one-line doc, the unit and
the options with their defaults (``cosim schema`` and the docs list them).
"""

from __future__ import annotations

import difflib
import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from cosim.errors import ConfigError
from cosim.metrics import constraints, effort, events, tracking


class _Required:
    """Marker for an option without a default."""

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()

WINDOW_OPTIONS: dict[str, Any] = {"t_from": None, "t_to": None, "until_event": None}
"""Options every kind accepts: the time window in s (None: start / end of the run), and
``until_event``: an event kind whose first event of the run ends the window (e.g.
``constraint_violated``, after which a run's values are meaningless; no such event: no cut)."""


@dataclass(frozen=True)
class RunWindow:
    """One run's data inside a metric's time window.

    Attributes
    ----------
    run_id : str
        The run.
    t : ndarray, shape (n,)
        Time in s, n >= 2.
    signal : ndarray, shape (n,) or (n, m), or None
        The spec's signal column(s); None for event kinds.
    reference : ndarray, same shape as ``signal``, or None
        The reference column(s) or constant broadcast to the signal's shape.
    event_times : ndarray, shape (k,), or None
        Times in s of the selected events inside the window; None for signal kinds.
    """

    run_id: str
    t: np.ndarray
    signal: np.ndarray | None = None
    reference: np.ndarray | None = None
    event_times: np.ndarray | None = None

    @property
    def error(self) -> np.ndarray:
        """``signal - reference`` (``signal`` when there is no reference)."""
        assert self.signal is not None
        return self.signal if self.reference is None else self.signal - self.reference

    @property
    def final(self) -> float | None:
        """Last reference value in the window, or None without a reference."""
        return None if self.reference is None else float(self.reference[-1])

    @property
    def horizon(self) -> float:
        """Window length ``t[-1] - t[0]`` in s."""
        return float(self.t[-1] - self.t[0])


Evaluate = Callable[[RunWindow, Mapping[str, Any]], float]


@dataclass(frozen=True)
class MetricKind:
    """A metric kind: how to compute it from a :class:`RunWindow` and what it accepts.

    Attributes
    ----------
    name : str
        Kind name used in ``MetricSpec.kind``.
    doc : str
        One line: what it computes.
    unit : str
        Unit of the value, in terms of the signal's unit ``[x]``.
    source : {"signal", "events", "window"}
        Whether it reads a signal column, the events table, or only the window's times.
    vector : bool
        Whether ``signal`` may name several columns (2-norm per sample).
    options : Mapping[str, Any]
        Kind-specific options and defaults (``REQUIRED`` if none); the window
        options ``t_from``/``t_to`` come on top.
    evaluate : callable
        ``evaluate(window, options) -> float`` with all options resolved.
    """

    name: str
    doc: str
    unit: str
    source: Literal["signal", "events", "window"]
    vector: bool
    options: Mapping[str, Any]
    evaluate: Evaluate = field(repr=False)

    def __call__(self, window: RunWindow, options: Mapping[str, Any]) -> float:
        return float(self.evaluate(window, options))

    @property
    def all_options(self) -> dict[str, Any]:
        """Kind options plus window options, with defaults."""
        return {**self.options, **WINDOW_OPTIONS}


_EVENT_OPTIONS: dict[str, Any] = {"component": None, "kind": "transmit"}


def _iet(field_name: str) -> Evaluate:
    def evaluate(w: RunWindow, o: Mapping[str, Any]) -> float:
        return getattr(events.inter_event_times(w.event_times), field_name)

    return evaluate


def _kinds() -> dict[str, MetricKind]:
    k = [
        MetricKind(
            "settling_time", "time after which |e| stays below band * scale (nan if never)",
            "s", "signal", True, {"band": 0.02, "reference_scale": None},
            lambda w, o: tracking.settling_time(w.t, w.error, o["band"], o["reference_scale"])),
        MetricKind(
            "rise_time", "time of the response from lo to hi of the step (final: reference end)",
            "s", "signal", False, {"lo": 0.1, "hi": 0.9, "final": None, "initial": None},
            lambda w, o: tracking.rise_time(
                w.t, w.signal, o["final"] if o["final"] is not None else w.final,
                o["lo"], o["hi"], o["initial"])),
        MetricKind(
            "overshoot", "peak excursion past the final value in % of the step",
            "%", "signal", False, {"final": None, "initial": None},
            lambda w, o: tracking.overshoot(
                w.t, w.signal, o["final"] if o["final"] is not None else w.final, o["initial"])),
        MetricKind("rms", "root mean square of e over the window", "[x]", "signal", True, {},
                   lambda w, o: tracking.rms(w.t, w.error)),
        MetricKind("mean_square", "time-averaged e² over the window (rms squared)", "[x]²", "signal",
                   True, {}, lambda w, o: tracking.rms(w.t, w.error) ** 2),
        MetricKind("iae", "integral of |e| dt", "[x]·s", "signal", True, {},
                   lambda w, o: tracking.iae(w.t, w.error)),
        MetricKind("itae", "integral of (t - t_start)|e| dt", "[x]·s²", "signal", True, {},
                   lambda w, o: tracking.itae(w.t, w.error)),
        MetricKind("max_abs", "largest |e|", "[x]", "signal", True, {},
                   lambda w, o: tracking.max_abs_error(w.t, w.error)),
        MetricKind(
            "steady_state_error", "time-averaged signed e over the tail of the window",
            "[x]", "signal", False, {"window": 0.1, "window_unit": "fraction"},
            lambda w, o: tracking.steady_state_error(w.t, w.error, o["window"], o["window_unit"])),
        MetricKind("effort_energy", "integral of |u|² dt", "[x]²·s", "signal", True, {},
                   lambda w, o: effort.effort_energy(w.t, w.error)),
        MetricKind("effort_max", "largest |u|", "[x]", "signal", True, {},
                   lambda w, o: effort.effort_max(w.t, w.error)),
        MetricKind("effort_variation", "total variation sum |Δu|", "[x]", "signal", True, {},
                   lambda w, o: effort.effort_variation(w.t, w.error)),
        MetricKind(
            "constraint_count", "number of samples with |x| >= bound", "1", "signal", True,
            {"bound": REQUIRED},
            lambda w, o: constraints.constraint_violations(w.error, o["bound"]).count),
        MetricKind(
            "constraint_margin", "min(bound - |x|); negative when violated", "[x]", "signal", True,
            {"bound": REQUIRED},
            lambda w, o: constraints.constraint_violations(w.error, o["bound"]).worst_margin),
        MetricKind("trigger_count", "number of events of the kind (default transmit)", "1",
                   "events", False, dict(_EVENT_OPTIONS),
                   lambda w, o: events.trigger_count(w.event_times)),
        MetricKind("first_event", "time of the first event of the kind in the window (nan if none)", "s",
                   "events", False, dict(_EVENT_OPTIONS),
                   lambda w, o: float(w.event_times[0]) if w.event_times.size else float("nan")),
        MetricKind("iet_min", "smallest inter-event time (nan if < 2 events)", "s",
                   "events", False, dict(_EVENT_OPTIONS), _iet("min")),
        MetricKind("iet_mean", "mean inter-event time (nan if < 2 events)", "s",
                   "events", False, dict(_EVENT_OPTIONS), _iet("mean")),
        MetricKind("iet_max", "largest inter-event time (nan if < 2 events)", "s",
                   "events", False, dict(_EVENT_OPTIONS), _iet("max")),
        MetricKind(
            "communication_saving", "1 - events / (horizon / period) against periodic sending",
            "1", "events", False, {**_EVENT_OPTIONS, "period": REQUIRED, "horizon": None},
            lambda w, o: events.communication_saving(
                events.trigger_count(w.event_times),
                w.horizon if o["horizon"] is None else o["horizon"], o["period"])),
        MetricKind(
            "periodic_count", "transmissions of a periodic scheme over the window (or horizon)",
            "1", "window", False, {"period": REQUIRED, "horizon": None},
            lambda w, o: events.periodic_transmission_count(
                w.horizon if o["horizon"] is None else o["horizon"], o["period"])),
    ]
    return {kind.name: kind for kind in k}


METRIC_KINDS: dict[str, MetricKind] = _kinds()
"""Kind name -> :class:`MetricKind`; ``METRIC_KINDS[name].doc`` is its one-line doc."""

_STRING_OPTIONS = {"until_event", "component", "kind", "window_unit"}


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True)
class MetricSpec:
    """One metric to compute for every run.

    Attributes
    ----------
    name : str
        Metric name in the result table, e.g. ``settling_x``; unique per pipeline.
    kind : str
        A key of :data:`METRIC_KINDS`.
    signal : str or tuple of str, optional
        Signal column, e.g. ``plant.x[0]``; several columns for kinds that take a
        vector (2-norm per sample). Required for signal kinds, absent for event kinds.
    reference : str, tuple of str or float, optional
        Subtracted from ``signal`` to form the error (column(s) matching ``signal``
        or a constant). For ``rise_time``/``overshoot`` it gives the final value
        (its last sample in the window) unless option ``final`` is set.
    options : Mapping[str, Any]
        Kind options (see ``METRIC_KINDS[kind].options``) and ``t_from``/``t_to``.

    Raises
    ------
    ConfigError
        Unknown kind or option, missing required option, wrong option type,
        signal/reference given where not allowed or missing where needed.
    """

    name: str
    kind: str
    signal: str | tuple[str, ...] | None = None
    reference: str | tuple[str, ...] | float | None = None
    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if isinstance(self.signal, list):
            object.__setattr__(self, "signal", tuple(self.signal))
        if isinstance(self.reference, list):
            object.__setattr__(self, "reference", tuple(self.reference))
        object.__setattr__(self, "options", dict(self.options))
        problems = self._problems()
        if problems:
            raise ConfigError(f"metric '{self.name}' (kind {self.kind}): " + "; ".join(problems))

    def __hash__(self) -> int:
        return hash((self.name, self.kind, self.signal, self.reference,
                     repr(sorted(self.options.items()))))

    def _problems(self) -> list[str]:
        if not isinstance(self.name, str) or not self.name:
            return [f"name must be a non-empty string, got {self.name!r}"]
        kind = METRIC_KINDS.get(self.kind)
        if kind is None:
            close = difflib.get_close_matches(str(self.kind), METRIC_KINDS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            return [f"unknown kind{hint}; known kinds: {', '.join(METRIC_KINDS)}"]
        problems = []
        allowed = kind.all_options
        unknown = sorted(set(self.options) - set(allowed))
        if unknown:
            problems.append(f"unknown option(s) {', '.join(unknown)}; "
                            f"allowed: {', '.join(allowed)}")
        missing = [k for k, v in kind.options.items() if v is REQUIRED and k not in self.options]
        if missing:
            problems.append(f"missing required option(s) {', '.join(missing)}")
        for key, value in self.options.items():
            if key not in allowed or value is None:
                continue
            if key in _STRING_OPTIONS:
                if not isinstance(value, str):
                    problems.append(f"option {key} must be a string, got {value!r}")
            elif key == "bound" and not _is_number(value):
                if not (isinstance(value, (list, tuple)) and all(_is_number(b) for b in value)):
                    problems.append(f"option bound must be a number or list of numbers, got {value!r}")
            elif key != "bound" and not _is_number(value):
                problems.append(f"option {key} must be a number, got {value!r}")
        problems += self._signal_problems(kind)
        return problems

    def _signal_problems(self, kind: MetricKind) -> list[str]:
        if kind.source != "signal":
            if self.signal is not None or self.reference is not None:
                return [f"kind {kind.name} takes no signal or reference"]
            return []
        if self.signal is None:
            return ["needs a signal column"]
        if isinstance(self.signal, tuple):
            if not kind.vector:
                return ["takes a single signal column, not a list"]
            if not self.signal or not all(isinstance(s, str) for s in self.signal):
                return [f"signal must be a column name or a non-empty list of them, got {self.signal!r}"]
        elif not isinstance(self.signal, str):
            return [f"signal must be a column name, got {self.signal!r}"]
        ref = self.reference
        if ref is None or _is_number(ref):
            return []
        if isinstance(self.signal, str) and isinstance(ref, str):
            return []
        if (isinstance(self.signal, tuple) and isinstance(ref, tuple)
                and len(ref) == len(self.signal) and all(isinstance(r, str) for r in ref)):
            return []
        return [f"reference must be a number or column(s) matching signal {self.signal!r}, got {ref!r}"]

    @property
    def columns(self) -> list[str]:
        """Signal and reference columns this spec reads from the signals table."""
        cols: list[str] = []
        for part in (self.signal, self.reference):
            if isinstance(part, str):
                cols.append(part)
            elif isinstance(part, tuple):
                cols.extend(part)
        return cols

    def resolved_options(self) -> dict[str, Any]:
        """Options with the kind's defaults filled in."""
        return {**METRIC_KINDS[self.kind].all_options, **self.options}
