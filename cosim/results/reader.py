"""Read a finished result folder back: runs, events, metrics, signals and ``pipeline.json``.

The one place that knows the folder layout on the reading side (the writing side is
:mod:`cosim.results.store`). A finished folder has ``runs.parquet`` (written last) and
``pipeline.json`` (the validated pipeline document, its source and the run ids of the
current expansion); anything else is optional: a pipeline without metrics or events
still reads as empty tables of the documented columns.
"""

from __future__ import annotations

import json
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from cosim.errors import ConfigError
from cosim.results.store import (EVENT_COLUMNS, EVENTS_FILE, METRIC_COLUMNS, METRICS_FILE, PIPELINE_FILE,
                                 RUNS_FILE, SIGNALS_DIR)

_SIGNAL_KEYS = ("run_id", "time")

_DTYPES = {"time": "float64", "value": "float64", "localized": "bool", "wall_s": "float64"}


class ResultsMissing(ConfigError):
    """The folder is not a finished pipeline result (no runs.parquet / pipeline.json)."""


class SignalsMissing(ConfigError):
    """A run has no stored signals, or not the signal asked for."""


def is_result_dir(path: str | Path) -> bool:
    """Whether ``path`` holds a finished pipeline result (runs.parquet and pipeline.json)."""
    path = Path(path)
    return (path / RUNS_FILE).is_file() and (path / PIPELINE_FILE).is_file()


def empty_table(columns: list[str]) -> pd.DataFrame:
    """A table with ``columns`` and no rows, typed as the stored tables are."""
    return pd.DataFrame({c: pd.Series(dtype=_DTYPES.get(c, "object")) for c in columns})


def read_table(path: Path, columns: list[str] | None = None) -> pd.DataFrame:
    """One Parquet table; a missing file reads as an empty table of ``columns``."""
    if path.is_file():
        return pd.read_parquet(path)
    if columns is None:
        raise ResultsMissing(f"{path}: no such result table")
    return empty_table(columns)


def signals_path(root: Path, run_id: str) -> Path:
    """Where the signals of ``run_id`` are stored below the result folder ``root``."""
    return root / SIGNALS_DIR / f"{run_id}.parquet"


class SignalsUnreadable(SignalsMissing):
    """A run's signals file exists but does not read back (truncated, corrupted)."""


def signals_problem(root: Path, run_id: str) -> str | None:
    """Why the signals file of ``run_id`` does not read back, in a few words; None when its
    Parquet footer reads (a file cut short loses its footer first)."""
    try:
        pq.read_metadata(signals_path(root, run_id))
    except FileNotFoundError:
        return "no signals file"
    except (OSError, ValueError, pa.ArrowException) as exc:
        return _first_line(exc)
    return None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def read_signals(root: Path, run_id: str, columns: list[str] | None = None) -> pd.DataFrame:
    """The stored signals table of one run (run_id, time, one column per signal).

    Parameters
    ----------
    root : the result folder
    run_id : the run
    columns : signal names to read (``time`` is always read); None reads every column

    Raises
    ------
    SignalsMissing
        The run has no signals file.
    SignalsUnreadable
        The file does not read back as Parquet (the message says why).
    """
    p = signals_path(root, run_id)
    if not p.is_file():
        raise SignalsMissing(f"run {run_id} has no signals file in {root}")
    try:
        if columns is None:
            return pd.read_parquet(p)
        return pd.read_parquet(p, columns=["time", *dict.fromkeys(c for c in columns if c != "time")])
    except (OSError, pa.ArrowException) as exc:  # ArrowInvalid is also a ValueError
        raise SignalsUnreadable(f"run {run_id}: stored signals unreadable ({_first_line(exc)})") from None


class ResultFolder:
    """A finished result folder, read lazily; every table is read once and cached.

    Parameters
    ----------
    root : str or Path
        Folder holding ``runs.parquet``, ``pipeline.json``, ``signals/``, ...

    Raises
    ------
    ResultsMissing
        ``root`` is not a finished result folder, or its ``pipeline.json`` is unreadable.

    Notes
    -----
    ``runs`` lists only the runs named in ``pipeline.json`` (in expansion order): a folder
    keeps the runs of older versions of its pipeline for the cache, but they are not
    part of this result. ``events`` and ``metrics`` are restricted to the same runs.
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        if not self.root.is_dir():
            raise ResultsMissing(f"{self.root}: no such folder")
        if not is_result_dir(self.root):
            raise ResultsMissing(f"{self.root}: not a pipeline result folder "
                                 f"(needs {RUNS_FILE} and {PIPELINE_FILE})")
        self._columns: dict[str, list[str]] = {}

    def __repr__(self) -> str:
        return f"ResultFolder({str(self.root)!r})"

    # ------------------------------------------------------------ pipeline.json
    @cached_property
    def document(self) -> dict[str, Any]:
        """``pipeline.json``: ``spec`` (the validated pipeline as plain data), ``source``,
        ``run_ids`` and, when the run stored them, ``units`` (signal -> unit)."""
        p = self.root / PIPELINE_FILE
        try:
            doc = json.loads(p.read_text())
        except (OSError, ValueError) as exc:
            raise ResultsMissing(f"{p}: unreadable ({exc})") from None
        if not isinstance(doc, dict) or not isinstance(doc.get("spec"), dict):
            raise ResultsMissing(f"{p}: not a pipeline document (no 'spec' mapping)")
        return doc

    @property
    def spec_data(self) -> dict[str, Any]:
        """The pipeline as plain data (validate it with the pipeline layer's model)."""
        return self.document["spec"]

    @property
    def pipeline(self) -> str:
        """The pipeline's name."""
        return str(self.spec_data.get("name", self.root.name))

    @property
    def source(self) -> str:
        """Path of the YAML file the results came from (may no longer exist)."""
        return str(self.document.get("source", ""))

    @property
    def units(self) -> dict[str, str]:
        """Signal (``comp.port``) -> unit, as stored at run time ({} for older folders)."""
        return dict(self.document.get("units") or {})

    # ------------------------------------------------------------ tables
    @cached_property
    def _runs(self) -> pd.DataFrame:
        runs = pd.read_parquet(self.root / RUNS_FILE)
        ids = self.document.get("run_ids")
        if ids:
            # the folder may hold runs of an older version of the pipeline; keep the current ones
            order = {rid: i for i, rid in enumerate(ids)}
            runs = runs[runs["run_id"].isin(order)]
            runs = runs.iloc[runs["run_id"].map(order).argsort(kind="stable")]
        return runs.reset_index(drop=True)

    def _of_runs(self, name: str, columns: list[str]) -> pd.DataFrame:
        df = read_table(self.root / name, columns)
        return df[df["run_id"].isin(set(self._runs["run_id"]))].reset_index(drop=True)

    @cached_property
    def _events(self) -> pd.DataFrame:
        return self._of_runs(EVENTS_FILE, EVENT_COLUMNS)

    @cached_property
    def _metrics(self) -> pd.DataFrame:
        return self._of_runs(METRICS_FILE, METRIC_COLUMNS)

    def runs(self) -> pd.DataFrame:
        """One row per run of the pipeline (run_id, variant, seed, params, status, error, ...)."""
        return self._runs

    def events(self) -> pd.DataFrame:
        """run_id, time [s], component, kind, value, localized."""
        return self._events

    def metrics(self) -> pd.DataFrame:
        """Long metric table: run_id, variant, metric, value."""
        return self._metrics

    # ------------------------------------------------------------ signals
    def has_signals(self, run_id: str) -> bool:
        """Whether ``run_id`` has a stored signals file."""
        return signals_path(self.root, run_id).is_file()

    def signal_names(self, run_id: str) -> list[str]:
        """The recorded signal columns of one run (from the Parquet schema; [] without a file)."""
        if run_id not in self._columns:
            p = signals_path(self.root, run_id)
            self._columns[run_id] = [c for c in pq.read_schema(p).names if c not in _SIGNAL_KEYS] \
                if p.is_file() else []
        return self._columns[run_id]

    def signals(self, run_id: str, columns: list[str] | None = None) -> pd.DataFrame:
        """The signals of one run: ``time`` [s] and one column per signal (all or ``columns``).

        Raises
        ------
        SignalsMissing
            The run is not in this result, has no signals file, or lacks a column.
        """
        if run_id not in set(self._runs["run_id"]):
            raise SignalsMissing(f"run {run_id} is not a run of {self.pipeline} in {self.root}")
        if columns is not None:
            have = self.signal_names(run_id) if self.has_signals(run_id) else None
            missing = [c for c in columns if have is not None and c != "time" and c not in have]
            if missing:
                raise SignalsMissing(f"signal(s) {', '.join(missing)} not recorded in run {run_id}; "
                                     f"recorded: {', '.join(have or []) or 'none'}")
        return read_signals(self.root, run_id, columns)
