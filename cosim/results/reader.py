"""Read a finished result folder back: runs, events, metrics, signals and ``pipeline.json``.

The one place that knows the folder layout on the reading side (the writing side is
:mod:`cosim.results.store`). A finished folder has ``runs.parquet`` (written last) and
``pipeline.json`` (the validated pipeline document, its source and the run ids of the
current expansion); anything else is optional: a pipeline without metrics or events
still reads as empty tables of the documented columns.
"""

from __future__ import annotations

import json
import os
from collections import OrderedDict
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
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


#: bytes of signal columns a :class:`SignalCache` keeps by default (128 MiB)
SIGNAL_CACHE_BYTES = 128 * 2**20

#: a file whose signal columns take at most this share of the budget is read whole
_WHOLE_FILE_SHARE = 8


def _wanted(columns: list[str]) -> list[str]:
    """``time`` and the distinct requested columns, in the order asked."""
    return ["time", *dict.fromkeys(c for c in columns if c != "time")]


class SignalCache:
    """The signal columns of a result folder's runs as numpy arrays, each file read once.

    A run's file is read whole when its signal columns fit in an eighth of the budget,
    else only the columns asked for (more are added when asked). Runs are dropped least
    recently used first once the arrays held exceed ``budget`` bytes; the run just read
    is always kept, so one request never reads its file twice. A file whose size or
    modification time changed since it was read is read again.

    Parameters
    ----------
    root : the result folder
    budget : bytes of arrays to keep (the one run just read may exceed it)

    Attributes
    ----------
    nbytes : bytes of the arrays held now
    reads : signal files read so far (whole or in part)
    """

    def __init__(self, root: Path, budget: int = SIGNAL_CACHE_BYTES) -> None:
        self.root = Path(root)
        self.budget = int(budget)
        self.nbytes = 0
        self.reads = 0
        self._runs: OrderedDict[str, tuple[tuple[int, int], dict[str, np.ndarray]]] = OrderedDict()
        self._names: dict[str, list[str]] = {}
        self._paths: dict[str, Path] = {}
        self._open: tuple[str, pq.ParquetFile] | None = None  # the file names() opened last

    def __len__(self) -> int:
        return len(self._runs)

    def path(self, run_id: str) -> Path:
        """Where the signals of ``run_id`` are stored (:func:`signals_path`)."""
        p = self._paths.get(run_id)
        if p is None:
            p = self._paths[run_id] = signals_path(self.root, run_id)
        return p

    def names(self, run_id: str) -> list[str]:
        """The recorded signal columns of one run, from its file's schema ([] without a file).

        The file stays open for the read that usually follows. Raises what
        ``pq.read_schema`` raises for a file that does not read back.
        """
        if run_id not in self._names:
            p = self.path(run_id)
            if not p.is_file():
                self._names[run_id] = []
                return []
            pf = pq.ParquetFile(p)
            self._open = (run_id, pf)
            self._names[run_id] = [n for n in pf.schema_arrow.names if n not in _SIGNAL_KEYS]
        return self._names[run_id]

    def columns(self, run_id: str, columns: list[str]) -> dict[str, np.ndarray]:
        """``time`` [s] and ``columns`` of one run (read-only arrays of the stored dtype).

        Raises
        ------
        SignalsMissing
            The run has no signals file, or it lacks a column.
        SignalsUnreadable
            The file does not read back (the message is that of :func:`read_signals`).
        """
        want = _wanted(columns)
        p = self.path(run_id)
        try:
            st = os.stat(p)
        except FileNotFoundError:
            raise SignalsMissing(f"run {run_id} has no signals file in {self.root}") from None
        stamp = (st.st_size, st.st_mtime_ns)
        entry = self._runs.get(run_id)
        if entry is not None and entry[0] != stamp:
            self._drop(run_id)
            entry = None
        held = entry[1] if entry is not None else {}
        missing = [c for c in want if c not in held]
        if missing:
            held = {**held, **self._read(run_id, p, missing)}
            self._put(run_id, stamp, held)
        else:
            self._runs.move_to_end(run_id)
        return held

    def _read(self, run_id: str, p: Path, want: list[str]) -> dict[str, np.ndarray]:
        """The columns ``want`` (or every signal column of a small file) of one run's file."""
        self.reads += 1
        opened, self._open = self._open, None
        try:
            pf = opened[1] if opened is not None and opened[0] == run_id else pq.ParquetFile(p)
            names = [n for n in pf.schema_arrow.names if n != "run_id"]
        except (OSError, ValueError, pa.ArrowException):
            return self._read_as_before(run_id, want)
        self._names[run_id] = [n for n in names if n not in _SIGNAL_KEYS]
        absent = [c for c in want if c not in names]
        if absent:
            raise SignalsMissing(f"signal(s) {', '.join(absent)} not recorded in run {run_id}; "
                                 f"recorded: {', '.join(self._names[run_id]) or 'none'}")
        whole = pf.metadata.num_rows * len(names) * 8 * _WHOLE_FILE_SHARE <= self.budget
        try:
            table = pf.read(columns=names if whole else want, use_threads=False)
        except (OSError, ValueError, pa.ArrowException):
            return self._read_as_before(run_id, want)
        return {n: _readonly(c.to_numpy()) for n, c in zip(table.column_names, table.columns)}

    def _read_as_before(self, run_id: str, want: list[str]) -> dict[str, np.ndarray]:
        """``want`` read as :func:`read_signals` reads them, so that a file that does not read
        back fails as it always did (a column the whole read needed may be the bad one)."""
        df = read_signals(self.root, run_id, want)
        return {n: _readonly(df[n].to_numpy()) for n in want}

    def _put(self, run_id: str, stamp: tuple[int, int], held: dict[str, np.ndarray]) -> None:
        self._drop(run_id)
        self._runs[run_id] = (stamp, held)
        self.nbytes += _nbytes(held)
        while self.nbytes > self.budget and len(self._runs) > 1:
            self._drop(next(iter(self._runs)))

    def _drop(self, run_id: str) -> None:
        entry = self._runs.pop(run_id, None)
        if entry is not None:
            self.nbytes -= _nbytes(entry[1])

    def clear(self) -> None:
        """Forget every array held."""
        self._runs.clear()
        self._open = None
        self.nbytes = 0


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _nbytes(held: dict[str, np.ndarray]) -> int:
    return sum(a.nbytes for a in held.values())


def as_matrix(held: dict[str, np.ndarray], columns: list[str]) -> np.ndarray:
    """``columns`` of ``held`` as one float64 array of shape (n, len(columns)).

    Laid out as ``DataFrame.to_numpy`` lays out the same columns (column by column), so
    that reductions over it add in the same order.
    """
    n = held["time"].shape[0]
    out = np.empty((len(columns), n), dtype=np.float64)
    for j, c in enumerate(columns):
        out[j] = held[c]
    return out.T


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
        return self.signal_cache.path(run_id).is_file()

    def signal_names(self, run_id: str) -> list[str]:
        """The recorded signal columns of one run (from the Parquet schema; [] without a file)."""
        return self.signal_cache.names(run_id)

    def signals(self, run_id: str, columns: list[str] | None = None) -> pd.DataFrame:
        """The signals of one run: ``time`` [s] and one column per signal (all or ``columns``).

        Read from the file on every call (see :meth:`signal_arrays` for cached arrays).

        Raises
        ------
        SignalsMissing
            The run is not in this result, has no signals file, or lacks a column.
        """
        self._check_signals(run_id, columns)
        return read_signals(self.root, run_id, columns)

    @cached_property
    def _run_ids(self) -> frozenset[str]:
        return frozenset(self._runs["run_id"])

    def _check_signals(self, run_id: str, columns: list[str] | None) -> None:
        """SignalsMissing when the run is not in this result or lacks one of ``columns``."""
        if run_id not in self._run_ids:
            raise SignalsMissing(f"run {run_id} is not a run of {self.pipeline} in {self.root}")
        if columns is not None:
            have = self.signal_names(run_id) if self.has_signals(run_id) else None
            missing = [c for c in columns if have is not None and c != "time" and c not in have]
            if missing:
                raise SignalsMissing(f"signal(s) {', '.join(missing)} not recorded in run {run_id}; "
                                     f"recorded: {', '.join(have or []) or 'none'}")

    @cached_property
    def signal_cache(self) -> SignalCache:
        """The signal arrays read so far (at most :data:`SIGNAL_CACHE_BYTES` of them)."""
        return SignalCache(self.root)

    def signal_arrays(self, run_id: str, columns: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """``(t, values)`` of one run, each file read once (:class:`SignalCache`).

        Returns
        -------
        t : np.ndarray
            Sample times [s], shape (n,), float64, read-only (shared with later calls).
        values : np.ndarray
            ``columns`` as float64, shape (n, len(columns)), read-only; the same numbers,
            in the same layout, as ``signals(run_id, columns)[columns].to_numpy(np.float64)``.

        Raises
        ------
        SignalsMissing
            As :meth:`signals` (SignalsUnreadable when the file does not read back).
        """
        columns = list(columns)
        self._check_signals(run_id, columns)
        held = self.signal_cache.columns(run_id, columns)
        t = held["time"]
        if t.dtype != np.float64:
            t = _readonly(t.astype(np.float64))
        return t, _readonly(as_matrix(held, columns))
