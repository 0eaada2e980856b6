"""The records of one stored run: what ``runs.parquet`` holds per run, and its small tables.

A run's ``.runs/<run_id>/run.json`` is a :class:`StoredRun` as JSON::

    {"format": 2, "record": {run_id, pipeline, ..., finished[, traceback]},
     "events": {column: values} | null, "metrics": {column: values} | null}

Documents of format 1 (the record's fields at the top level, the tables under
``_events`` / ``_metrics``) are still read.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

#: A small table as {column: values}: how events and metrics travel and sit in run.json.
Columns = dict[str, list[Any]]

FORMAT = 2


@dataclass(frozen=True)
class RunRecord:
    """One row of ``runs.parquet``.

    Attributes
    ----------
    run_id : str
        16 hex characters hashed from the resolved configuration and FMU hashes.
    pipeline, variant : str
    seed : int or None
    params : str
        JSON of the run's sweep point and seed.
    status : str
        ``ok`` or ``failed``.
    error : str
        One line; '' when ok.
    end_time : float or None
        Time in s at which the simulation ended; None when it failed or is unknown
        (NaN in ``runs.parquet``; None so that records compare equal after a round trip).
    end_reason : str
        Why it ended there: ``stop_time`` (the experiment's stop), ``fmu_terminated``
        (an FMU asked to end the simulation), or a reason a block gave
        (:meth:`cosim.blocks.base.Block.end_run`, e.g. ``constraint_violated``); '' when failed.
    wall_s : float
        Wall time of the run in s (NaN when unknown, e.g. its worker died).
    fmu_hashes : str
        JSON of component -> FMU content hash.
    cosim_version : str
    started, finished : str
        ISO 8601 UTC times, to the second.
    traceback : str
        The Python traceback of a failure ('' if none); kept in run.json, not in runs.parquet.
    """

    run_id: str
    pipeline: str
    variant: str
    seed: int | None
    params: str
    status: str
    error: str
    # keyword-only so that positional construction keeps working; declared here so that
    # runs.parquet shows them beside the status
    end_time: float | None = field(default=None, kw_only=True)
    end_reason: str = field(default="", kw_only=True)
    wall_s: float
    fmu_hashes: str
    cosim_version: str
    started: str
    finished: str
    traceback: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def failed(self, error: str) -> "RunRecord":
        """This record marked failed with ``error`` (its first line)."""
        return dataclasses.replace(self, status="failed", error=error.splitlines()[0] if error else "",
                                   end_time=None, end_reason="")

    def relabel(self, labels: dict[str, Any]) -> "RunRecord":
        """This record with some fields replaced (e.g. a renamed variant)."""
        return dataclasses.replace(self, **labels) if labels else self

    def row(self) -> dict[str, Any]:
        """The fields of ``runs.parquet`` (``RUN_COLUMNS``), in order."""
        return {c: getattr(self, c) for c in RUN_COLUMNS}

    def to_json(self) -> dict[str, Any]:
        """The fields as a mapping (all are scalars: what ``dataclasses.asdict`` gives,
        without its recursive copy of each value)."""
        return {name: getattr(self, name) for name in _RECORD_FIELDS}

    @classmethod
    def from_json(cls, doc: dict[str, Any]) -> "RunRecord":
        """From a record document; keys it does not know (older or newer writers) are ignored."""
        known = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in doc.items() if k in known}
        values.setdefault("traceback", "")
        values.setdefault("wall_s", float("nan"))
        values.setdefault("finished", "")
        if values.get("wall_s") is None:  # JSON has no NaN in strict readers; None stands in
            values["wall_s"] = float("nan")
        return cls(**values)


_RECORD_FIELDS = tuple(f.name for f in dataclasses.fields(RunRecord))
RUN_COLUMNS = [name for name in _RECORD_FIELDS if name != "traceback"]


@dataclass(frozen=True)
class StoredRun:
    """A finished run as stored in run.json: its record and its events and metrics rows.

    Attributes
    ----------
    record : RunRecord
    events : Columns or None
        Rows of ``events.parquet`` for this run (None: no events).
    metrics : Columns or None
        Rows of ``metrics.parquet`` for this run (None: no metrics).
    """

    record: RunRecord
    events: Columns | None = None
    metrics: Columns | None = None

    def to_json(self) -> dict[str, Any]:
        return {"format": FORMAT, "record": self.record.to_json(), "events": self.events,
                "metrics": self.metrics}

    @classmethod
    def from_json(cls, doc: dict[str, Any]) -> "StoredRun":
        """Read a run.json document (format 2, or format 1 with ``_events``/``_metrics``)."""
        if doc.get("format") == FORMAT:
            return cls(RunRecord.from_json(doc["record"]), doc.get("events"), doc.get("metrics"))
        return cls(RunRecord.from_json(doc), doc.get("_events"), doc.get("_metrics"))

    @staticmethod
    def is_legacy_without_tables(doc: dict[str, Any]) -> bool:
        """A format-1 document written before run.json held the tables (they are Parquet parts)."""
        return doc.get("format") != FORMAT and "_events" not in doc
