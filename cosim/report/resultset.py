"""One pipeline's result folder as the report sees it: the validated spec and run selections.

Reading the folder is :class:`cosim.results.ResultFolder`'s job; this layer adds what
only a report needs (the pipeline model, variants in run order, sweep points, signals
stacked over runs, units for labels).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cosim.errors import ConfigError
from cosim.pipeline.model import PipelineSpec
from cosim.results import ResultFolder, ResultsMissing, is_result_dir

__all__ = ["ResultSet", "ResultsMissing", "describe_point", "is_result_dir", "label"]

_INDEXED = re.compile(r"^(?P<base>.+)\[(?P<i>\d+)\]$")


@dataclass
class ResultSet:
    """The tables of one result folder, with helpers to select runs and signals.

    Attributes
    ----------
    folder : the result folder read back (tables cached there)
    spec : the validated pipeline as stored in ``pipeline.json``
    """

    folder: ResultFolder
    spec: PipelineSpec

    @classmethod
    def load(cls, root: str | Path | ResultFolder) -> "ResultSet":
        """Read ``root`` (ResultsMissing if it is not a finished result folder)."""
        folder = root if isinstance(root, ResultFolder) else ResultFolder(root)
        return cls(folder, PipelineSpec.model_validate(folder.spec_data))

    @property
    def root(self) -> Path:
        return self.folder.root

    @property
    def source(self) -> str:
        """Path of the YAML file the results came from (may no longer exist)."""
        return self.folder.source

    @property
    def runs(self) -> pd.DataFrame:
        """The runs of ``pipeline.json``, in expansion order."""
        return self.folder.runs()

    @property
    def events(self) -> pd.DataFrame:
        return self.folder.events()

    @property
    def metrics(self) -> pd.DataFrame:
        return self.folder.metrics()

    @cached_property
    def metric_names(self) -> frozenset[str]:
        """Names of the metrics in the results."""
        return frozenset(self.metrics["metric"])

    def metric_per_run(self, metric: str) -> pd.Series:
        """run_id -> value of one metric (the last row of a run that has several)."""
        if metric not in self._per_run:
            m = self.metrics
            self._per_run[metric] = m[m["metric"] == metric].drop_duplicates("run_id", keep="last") \
                .set_index("run_id")["value"]
        return self._per_run[metric]

    @cached_property
    def _per_run(self) -> dict[str, pd.Series]:
        return {}

    # ------------------------------------------------------------ runs
    @cached_property
    def variants(self) -> list[str]:
        """Variants present in the results, in the order of the pipeline's runs."""
        # pipeline.json is written with sorted keys, so spec.variants lost the file's order;
        # run_ids keep the expansion order
        return list(dict.fromkeys(self.runs["variant"]))

    def ok_runs(self, variant: str | None = None) -> pd.DataFrame:
        r = self.runs[self.runs["status"] == "ok"]
        return r if variant is None else r[r["variant"] == variant]

    def run_ids(self, variant: str | None = None, which: str = "all") -> list[str]:
        """ok run ids of ``variant`` (None: every variant); ``which='first'`` keeps one."""
        if variant not in self._ok_ids:
            self._ok_ids[variant] = list(self.ok_runs(variant)["run_id"])
        ids = self._ok_ids[variant]
        return ids[:1] if which == "first" else list(ids)

    @cached_property
    def _ok_ids(self) -> dict[str | None, list[str]]:
        """variant -> ids of its ok runs, filled as asked (None: every variant)."""
        return {}

    @cached_property
    def points(self) -> pd.DataFrame:
        """run_id, variant, seed and one column per sweep key (from params['point'])."""
        rows = []
        for rid, var, seed, params in zip(self.runs["run_id"], self.runs["variant"],
                                          self.runs["seed"], self.runs["params"]):
            data = json.loads(params) if isinstance(params, str) else (params or {})
            point = data.get("point") or {}
            rows.append({"run_id": rid, "variant": var, "seed": seed,
                         **{k: json.dumps(v) if isinstance(v, (list, dict)) else v for k, v in point.items()}})
        return pd.DataFrame(rows, columns=None if rows else ["run_id", "variant", "seed"])

    @property
    def sweep_keys(self) -> list[str]:
        return [c for c in self.points.columns if c not in ("run_id", "variant", "seed")]

    # ------------------------------------------------------------ signals
    def columns(self, run_id: str) -> list[str]:
        """Recorded signal names of one run ([] when it has no signals file)."""
        return self.folder.signal_names(run_id)

    def expand(self, names: list[str], run_id: str | None = None) -> list[str]:
        """Signal names with ``comp.port`` (no index) replaced by every ``comp.port[i]``."""
        rid = run_id or next(iter(self.run_ids()), None)
        have = self.columns(rid) if rid else []
        out: list[str] = []
        for n in names:
            if n in have:
                out.append(n)
                continue
            matches = [c for c in have if _INDEXED.match(c) and _INDEXED.match(c)["base"] == n]
            if not matches:
                raise ConfigError(f"signal '{n}' is not recorded; recorded: {', '.join(have) or 'none'}")
            out.extend(sorted(matches, key=lambda c: int(_INDEXED.match(c)["i"])))
        return out

    def signal(self, run_id: str, columns: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """``(t, values)`` of one run: t shape (n,), values shape (n, len(columns)), read-only.

        Each run's file is read once per result set (:meth:`ResultFolder.signal_arrays`).
        """
        return self.folder.signal_arrays(run_id, list(columns))

    def stacked(self, run_ids: list[str], columns: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """``(t, values)`` of several runs on the first run's grid: values shape (runs, n, m)."""
        t0, first = self.signal(run_ids[0], columns)
        out = [first]
        for rid in run_ids[1:]:
            t, v = self.signal(rid, columns)
            if t.shape != t0.shape or not (np.array_equal(t, t0) or np.allclose(t, t0)):
                v = np.column_stack([np.interp(t0, t, v[:, j], left=np.nan, right=np.nan)
                                     for j in range(v.shape[1])])
            out.append(v)
        return t0, np.stack(out)

    @cached_property
    def _events_by_run(self) -> tuple[dict[str, int], dict[str, int],
                                      dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]]:
        """(component -> code, kind -> code, run_id -> (time [s], component codes, kind codes)),
        each run's events in the table's order (a missing name has code -1)."""
        ev = self.events
        if ev.empty:
            return {}, {}, {}
        time = ev["time"].to_numpy(np.float64)
        comp, comp_names = pd.factorize(ev["component"])
        kind, kind_names = pd.factorize(ev["kind"])
        runs = {rid: (time[idx], comp[idx], kind[idx])
                for rid, idx in ev.groupby("run_id", sort=False).indices.items()}
        return ({n: i for i, n in enumerate(comp_names)}, {n: i for i, n in enumerate(kind_names)}, runs)

    def event_times(self, run_id: str, component: str | None, kind: str | None) -> np.ndarray:
        """Sorted times [s] of the events of one run (of ``component`` and ``kind`` when given)."""
        components, kinds, runs = self._events_by_run
        got = runs.get(run_id)
        if got is None:
            return np.empty(0, dtype=np.float64)
        time, comp, knd = got
        keep = np.ones(time.shape, dtype=bool)
        if component is not None:
            keep &= comp == components.get(component, -2)  # -2: no event has it
        if kind is not None:
            keep &= knd == kinds.get(kind, -2)
        return np.sort(time[keep])

    # ------------------------------------------------------------ units
    def unit(self, signal: str) -> str:
        """Unit of a signal from ``report.units``, else as stored at run time ('' if unknown)."""
        m = _INDEXED.match(signal)
        base = m["base"] if m else signal
        declared = self.spec.report.units
        for key in (signal, base):
            if key in declared:
                return declared[key]
        return self.folder.units.get(base, "")


def label(name: str, unit: str) -> str:
    """Axis label ``name [unit]`` (just ``name`` without a unit)."""
    return f"{name} [{unit}]" if unit else name


def describe_point(point: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in point.items())
