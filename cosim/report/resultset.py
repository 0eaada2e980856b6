"""One pipeline's result folder read back for reporting (Parquet + pipeline.json only)."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from cosim.errors import ConfigError
from cosim.pipeline.model import PipelineSpec

_INDEXED = re.compile(r"^(?P<base>.+)\[(?P<i>\d+)\]$")


class ResultsMissing(ConfigError):
    """The folder is not a finished pipeline result (no runs.parquet / pipeline.json)."""


def is_result_dir(path: Path) -> bool:
    """Whether ``path`` holds a finished pipeline result."""
    return (path / "runs.parquet").is_file() and (path / "pipeline.json").is_file()


@dataclass
class ResultSet:
    """The tables of one result folder, with helpers to select runs and signals.

    Attributes
    ----------
    root : folder holding ``runs.parquet``, ``signals/``, ``events.parquet``, ...
    spec : the validated pipeline as stored in ``pipeline.json``
    source : path of the YAML file it came from (may no longer exist)
    runs, events, metrics : the tables; ``runs`` only lists runs of ``pipeline.json``
    """

    root: Path
    spec: PipelineSpec
    source: str
    runs: pd.DataFrame
    events: pd.DataFrame
    metrics: pd.DataFrame
    _columns: dict[str, list[str]] = field(default_factory=dict, repr=False)

    @classmethod
    def load(cls, root: str | Path) -> "ResultSet":
        root = Path(root)
        if not is_result_dir(root):
            raise ResultsMissing(f"{root}: not a pipeline result folder (needs runs.parquet and pipeline.json)")
        doc = json.loads((root / "pipeline.json").read_text())
        spec = PipelineSpec.model_validate(doc["spec"])
        runs = pd.read_parquet(root / "runs.parquet")
        ids = doc.get("run_ids")
        if ids:
            # the folder may hold runs of an older version of the pipeline; report the current ones
            order = {rid: i for i, rid in enumerate(ids)}
            runs = runs[runs["run_id"].isin(order)].copy()
            runs["_order"] = runs["run_id"].map(order)
            runs = runs.sort_values("_order").drop(columns="_order").reset_index(drop=True)
        ok = set(runs["run_id"])

        def table(name: str, columns: list[str]) -> pd.DataFrame:
            p = root / name
            df = pd.read_parquet(p) if p.is_file() else pd.DataFrame(columns=columns)
            return df[df["run_id"].isin(ok)].reset_index(drop=True)

        return cls(root, spec, str(doc.get("source", "")), runs,
                   table("events.parquet", ["run_id", "time", "component", "kind", "value", "localized"]),
                   table("metrics.parquet", ["run_id", "variant", "metric", "value"]))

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
        ids = list(self.ok_runs(variant)["run_id"])
        return ids[:1] if which == "first" else ids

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
        if run_id not in self._columns:
            p = self.root / "signals" / f"{run_id}.parquet"
            self._columns[run_id] = [c for c in pq.read_schema(p).names if c not in ("run_id", "time")] \
                if p.is_file() else []
        return self._columns[run_id]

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
        """``(t, values)`` of one run: t shape (n,), values shape (n, len(columns))."""
        p = self.root / "signals" / f"{run_id}.parquet"
        if not p.is_file():
            raise ConfigError(f"run {run_id} has no signals file")
        missing = [c for c in columns if c not in self.columns(run_id)]
        if missing:
            raise ConfigError(f"signal(s) {', '.join(missing)} not recorded in run {run_id}; "
                              f"recorded: {', '.join(self.columns(run_id))}")
        df = pd.read_parquet(p, columns=["time", *dict.fromkeys(columns)])
        return df["time"].to_numpy(np.float64), df[list(columns)].to_numpy(np.float64)

    def stacked(self, run_ids: list[str], columns: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """``(t, values)`` of several runs on the first run's grid: values shape (runs, n, m)."""
        t0, first = self.signal(run_ids[0], columns)
        out = [first]
        for rid in run_ids[1:]:
            t, v = self.signal(rid, columns)
            if t.shape != t0.shape or not np.allclose(t, t0):
                v = np.column_stack([np.interp(t0, t, v[:, j], left=np.nan, right=np.nan)
                                     for j in range(v.shape[1])])
            out.append(v)
        return t0, np.stack(out)

    def event_times(self, run_id: str, component: str | None, kind: str | None) -> np.ndarray:
        ev = self.events[self.events["run_id"] == run_id]
        if component is not None:
            ev = ev[ev["component"] == component]
        if kind is not None:
            ev = ev[ev["kind"] == kind]
        return np.sort(ev["time"].to_numpy(np.float64))

    # ------------------------------------------------------------ units
    @cached_property
    def _fmu_units(self) -> dict[str, str]:
        units: dict[str, str] = {}
        comps = dict(self.spec.system.components) if self.spec.system else {}
        for v in self.spec.variants.values():
            comps.update({k: c for k, c in v.components.items() if c is not None})
        for name, comp in comps.items():
            fmu = getattr(comp, "fmu", None)
            if not fmu:
                continue
            for var, unit in _model_units(fmu).items():
                units.setdefault(f"{name}.{var}", unit)
        # a block port wired to an FMU port carries that port's unit (ctrl.u -> plant.F: N)
        conns = list(self.spec.system.connections) if self.spec.system else []
        for conn in conns:
            src, _, dst = (s.strip() for s in conn.partition("->"))
            if "[" in src or "[" in dst:
                continue
            if src in units and dst not in units:
                units[dst] = units[src]
            elif dst in units and src not in units:
                units[src] = units[dst]
        return units

    def unit(self, signal: str) -> str:
        """Unit of a signal from ``report.units`` or the FMU's model description ('' if unknown)."""
        m = _INDEXED.match(signal)
        base = m["base"] if m else signal
        declared = self.spec.report.units
        for key in (signal, base):
            if key in declared:
                return declared[key]
        return self._fmu_units.get(base, "")


def _model_units(fmu: str) -> dict[str, str]:
    """Variable -> unit from ``fmus/<fmu>/modelDescription.xml`` (our plants; no build needed)."""
    try:
        from cosim.fmi import describe
        from cosim.fmi.locations import fmus_dir

        md = fmus_dir() / fmu / "modelDescription.xml"
        return describe(md).units if md.is_file() else {}
    except Exception:  # units are decoration; a missing or odd description must not stop a report
        return {}


def label(name: str, unit: str) -> str:
    """Axis label ``name [unit]`` (just ``name`` without a unit)."""
    return f"{name} [{unit}]" if unit else name


def describe_point(point: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in point.items())
