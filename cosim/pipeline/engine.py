"""Run a whole pipeline: expand, skip finished runs, execute, store, consolidate."""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from cosim.errors import ConfigError, OutputError
from cosim.fmi import describe, fmu_hash
from cosim.pipeline.checks import MAX_RUNS, Placer, check_runs, check_spec, count_runs, resolve_fmus
from cosim.pipeline.loader import Pos, _locate, apply_overrides, load_pipeline
from cosim.pipeline.model import FmuComponentSpec, PipelineSpec
from cosim.pipeline.overrides import Overrides
from cosim.pipeline.runs import RunSpec, expand_runs
from cosim.pipeline.units import signal_units

if TYPE_CHECKING:  # imported where runs execute: `cosim check` needs no pandas nor pyarrow (about 1 s)
    from cosim.pipeline.execute import RunOutcome
    from cosim.results import ResultStore, RunRecord, StoredRun


@dataclass
class PipelineRun:
    """Summary of one pipeline execution."""

    name: str
    out_dir: Path
    total: int
    ran: int = 0
    skipped: int = 0
    failed: list[RunRecord] = field(default_factory=list)
    wall_s: float = 0.0
    interrupted: bool = False

    @property
    def exit_code(self) -> int:
        return 3 if self.failed else 0

    def summary(self) -> dict[str, Any]:
        return {"pipeline": self.name, "out": str(self.out_dir), "runs": self.total, "ran": self.ran,
                "skipped": self.skipped, "failed": len(self.failed),
                "failures": [{"run_id": f.run_id, "variant": f.variant, "error": f.error}
                             for f in self.failed],
                "wall_s": round(self.wall_s, 3), "interrupted": self.interrupted}


def prepare(path: str | Path | PipelineSpec, sets: list[str] | Overrides | None = None,
            variants: list[str] | None = None,
            base_dir: str | Path | None = None,
            max_runs: int = MAX_RUNS) -> tuple[PipelineSpec, list[RunSpec]]:
    """Load, validate, expand and check a pipeline (this also builds the FMUs it names).

    ``sets`` are ``--set`` strings (parsed here, once) or already parsed :class:`Overrides`.
    ``path`` may also be an already loaded pipeline; its relative FMU paths resolve
    against ``base_dir`` (default: the working folder). ``variants`` keeps only the
    named variants (``base`` names the base system of a pipeline without variants).
    ``max_runs`` limits the number of runs, counted before they are expanded.

    Every configuration check happens here (see :mod:`cosim.pipeline.checks`), so that
    ``cosim check`` and ``cosim run`` find the same mistakes, before any FMU steps.
    """
    spec, runs, _ = _load_checked(path, sets, variants, base_dir, max_runs)
    return spec, runs


def _load_checked(path: str | Path | PipelineSpec, sets: list[str] | Overrides | None,
                  variants: list[str] | None, base_dir: str | Path | None,
                  max_runs: int, on_counted: Callable[[int, PipelineSpec], None] | None = None,
                  ) -> tuple[PipelineSpec, list[RunSpec], tuple[int, list[str]]]:
    """:func:`prepare`, the number of distinct systems it built and the FMU inputs left unconnected.

    ``on_counted(n, spec)`` is called with the number of runs once it is known, before the
    FMUs are built and the systems instantiated (the slow part of the checks).
    """
    overrides = Overrides.parse(sets)
    pos: dict[tuple, Pos] = {}
    if isinstance(path, PipelineSpec):
        spec = apply_overrides(path, overrides)
        # _expand takes the pipeline file for its folder; a pipeline held in memory has none
        path = Path(base_dir if base_dir is not None else Path.cwd()) / f"{spec.name}.yaml"
        file = spec.name
    else:
        path = Path(path)
        spec, pos = load_pipeline(path, overrides)
        file = str(path)
    if variants is not None:
        spec = _only_variants(spec, variants)
    placer = Placer(spec, pos, file, overrides)
    check_spec(spec, placer, max_runs)
    if on_counted is not None:
        on_counted(count_runs(spec)[0], spec)
    fmus = resolve_fmus(spec, path.resolve().parent, placer)
    runs = _expand(spec, path, overrides, fmus, placer)
    systems = check_runs(spec, runs, fmus, placer)
    return spec, runs, (systems, placer.notes)


def _only_variants(spec: PipelineSpec, names: list[str]) -> PipelineSpec:
    known = list(spec.variants) or ["base"]
    unknown = [n for n in names if n not in known]
    if unknown or not names:
        raise ConfigError(f"unknown variant(s) {', '.join(unknown) or '(none named)'}; "
                          f"variants: {', '.join(known)}", key="variants")
    if not spec.variants:
        return spec
    return spec.model_copy(update={"variants": {n: spec.variants[n] for n in known if n in names}})


def check_pipeline(path: str | Path, sets: list[str] | Overrides | None = None,
                   max_runs: int = MAX_RUNS) -> dict[str, Any]:
    """Validate a pipeline and instantiate every distinct system of its runs, without running.

    The checks are those of :func:`run_pipeline` before it executes anything.

    Returns
    -------
    dict
        pipeline, runs, variants (sorted), systems_checked, unconnected (one line per FMU
        input no connection drives, with the start value it keeps).
    """
    spec, runs, (systems, unconnected) = _load_checked(Path(path), sets, None, None, max_runs)
    return {"pipeline": spec.name, "runs": len(runs), "variants": sorted({r.variant for r in runs}),
            "systems_checked": systems, "unconnected": unconnected}


def _expand(spec: PipelineSpec, path: Path, overrides: Overrides, fmus: dict[str, Path],
            placer: Placer) -> list[RunSpec]:
    """Every run of a loaded pipeline, with FMU hashes and FMU parameter names resolved."""
    base_dir = path.resolve().parent
    hashes = {ref: fmu_hash(p) for ref, p in sorted(fmus.items())}
    params = {}
    comps = dict(spec.system.components) if spec.system else {}
    for v in spec.variants.values():
        comps.update({k: c for k, c in v.components.items() if c is not None})
    for name, c in comps.items():
        if isinstance(c, FmuComponentSpec) and c.fmu in fmus:
            params[name] = set(describe(fmus[c.fmu], validate=c.validate_).settable)

    def where(key: tuple) -> dict[str, Any]:
        f, ln, col = _locate(placer.pos, key, placer.file)
        return {"file": f, "line": ln, "column": col}

    return expand_runs(spec, base_dir, overrides, hashes, params, where)


def writable_folder(folder: Path) -> None:
    """Create ``folder`` (and its parents) or say in plain words why it cannot be used.

    Raises
    ------
    OutputError
        A part of the path is a file, or the folder cannot be created or written.
    """
    for parent in (folder, *folder.parents):
        if parent.exists() and not parent.is_dir():
            raise OutputError(f"result folder '{folder}' cannot be created: '{parent}' is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"result folder '{folder}' cannot be created: {exc.strerror}") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"result folder '{folder}' is not writable (permission denied)")


def run_pipeline(path: str | Path | PipelineSpec, out: str | Path, sets: list[str] | Overrides | None = None,
                 force: bool = False,
                 executor: Callable[..., Any] | None = None,
                 on_result: Callable[[RunOutcome], None] | None = None,
                 verbose: bool = False,
                 on_start: Callable[[PipelineRun, int], None] | None = None,
                 variants: list[str] | None = None,
                 base_dir: str | Path | None = None,
                 max_runs: int = MAX_RUNS,
                 on_notice: Callable[[str], None] | None = None) -> PipelineRun:
    """Execute every run of the pipeline at ``path`` that is not stored yet.

    Parameters
    ----------
    path : pipeline YAML; out : result root (results go to ``out/<name>/``)
    sets : ``--set`` overrides; force : recompute finished runs
    executor : callable(runs, metrics, on_outcome, verbose) that executes runs
        (see :mod:`cosim.pipeline.executors`); serial in this process when None. Its
        optional ``warm_up(n_runs)`` is called as soon as the number of runs is known,
        before the FMUs are built and the systems checked.
    on_result : called in this process with each outcome, after it is stored
    on_start : called with the summary (total, skipped known) and the number of runs to execute
    variants, base_dir, max_runs : see :func:`prepare` (``path`` may be an already loaded pipeline)
    on_notice : called with each one-line notice, e.g. that a stored run whose signals do
        not read back is recomputed (default: printed on stderr)

    Every configuration mistake (those :func:`check_pipeline` reports) raises ConfigError
    before anything runs; an unusable ``out`` raises OutputError.

    Runs finished before an interruption (``KeyboardInterrupt`` or any error) are stored
    and consolidated before the exception propagates; the summary is then incomplete.
    """
    # e.g. start worker processes while this process checks the pipeline (one run: its worker)
    warm_up = getattr(executor, "warm_up", None)
    try:
        return _run(path, out, sets, force, executor, on_result, verbose, on_start, variants, base_dir,
                    max_runs, on_notice, warm_up)
    finally:  # e.g. a ConfigError: a worker that warm_up forked ahead gets no run
        release = getattr(executor, "release", None)
        if release is not None:
            release()


def _run(path: str | Path | PipelineSpec, out: str | Path, sets: list[str] | Overrides | None, force: bool,
         executor: Callable[..., Any] | None, on_result: Callable[[RunOutcome], None] | None, verbose: bool,
         on_start: Callable[[PipelineRun, int], None] | None, variants: list[str] | None,
         base_dir: str | Path | None, max_runs: int, on_notice: Callable[[str], None] | None,
         warm_up: Callable[..., None] | None) -> PipelineRun:
    from cosim.pipeline.execute import execute_run, metric_specs
    from cosim.results import ResultStore, write_json

    t0 = time.perf_counter()
    spec, runs, _ = _load_checked(path, sets, variants, base_dir, max_runs,
                                  on_counted=_warm_up_call(warm_up) if warm_up is not None else None)
    writable_folder(Path(out) / spec.name)
    in_memory = isinstance(path, PipelineSpec)
    folder = Path(base_dir if base_dir is not None else Path.cwd()) if in_memory else Path(path).resolve().parent
    store = ResultStore(Path(out) / spec.name)
    store.remove_temporaries()  # left by a writer that was killed mid-write
    summary = PipelineRun(spec.name, store.root, len(runs))
    todo = []
    metrics = metric_specs(spec.metrics)
    notice = on_notice if on_notice is not None else _to_stderr
    for r in runs:
        if force:
            store.discard_run(r.run_id)
        stored = store.run_done(r.run_id)
        if stored is None and r.run_id in store.damaged:  # its signals file does not read back
            from cosim.results.reader import signals_problem

            notice(f"run {r.run_id}: stored signals unreadable "
                   f"({signals_problem(store.root, r.run_id) or 'unreadable'}), recomputing")
        if stored is not None and stored.record.ok:
            from cosim.results.reader import SignalsUnreadable

            try:
                rec = _refresh_metrics(store, stored, metrics, r.variant)
            except SignalsUnreadable as exc:  # the footer read, the data did not
                notice(f"{exc}, recomputing")
                store.discard_run(r.run_id)  # an interruption must not leave it looking done
                todo.append(r)
                continue
            summary.skipped += 1
            if not rec.ok:
                summary.failed.append(rec)
        else:
            todo.append(r)
    # what `cosim report DIR` needs to re-render without the YAML file
    write_json({"spec": spec.model_dump(mode="json"), "source": "" if in_memory else str(Path(path).resolve()),
                "run_ids": [r.run_id for r in runs],
                "units": signal_units(spec, folder)},
               store.root / "pipeline.json", sort_keys=False)

    ids = [r.run_id for r in runs]
    labels = {r.run_id: {"pipeline": r.pipeline, "variant": r.variant, "seed": r.seed,
                         "params": r.params_json()} for r in runs}
    # the worker of a one-run pipeline encodes the tables: it has pyarrow loaded
    encoded = getattr(executor, "consolidated_files", None)

    def consolidate() -> None:
        files = encoded(store, ids, labels) if encoded is not None else None
        if files is not None:
            store.write_consolidated(files)
        else:
            store.finalize(ids, labels)

    # an executor without isolation (serial) has the results consolidated after every run,
    # so that a crash of the whole process keeps runs.parquet up to date
    each_run = bool(getattr(executor, "consolidates_each_run", False))

    def collect(outcome: RunOutcome) -> None:
        store.write_run(outcome.run, outcome.signals)
        if each_run:
            consolidate()
        summary.ran += 1
        if not outcome.record.ok:
            summary.failed.append(outcome.record)
        if on_result is not None:
            on_result(outcome)

    if on_start is not None:
        on_start(summary, len(todo))
    try:
        if executor is None:
            for r in todo:
                collect(execute_run(r, metrics, verbose))
        else:
            executor(todo, metrics, collect, verbose)
    except KeyboardInterrupt:
        summary.interrupted = True
        raise
    finally:
        consolidate()
        summary.wall_s = time.perf_counter() - t0
    return summary


def _warm_up_call(warm_up: Callable[..., None]) -> Callable[[int, PipelineSpec], None]:
    """``warm_up(n)``, with the modules the blocks of ``spec`` import for an executor that
    takes them (``preload``: a worker forked ahead of a single run, or a fork server,
    imports them early)."""
    takes = takes_preload(warm_up)

    def call(n: int, spec: PipelineSpec) -> None:
        if takes:
            warm_up(n, preload=block_imports(spec))
        else:
            warm_up(n)
    return call


def takes_preload(warm_up: Callable[..., None]) -> bool:
    """Whether an executor's ``warm_up`` takes ``preload=`` (modules to import ahead)."""
    import inspect

    try:
        return "preload" in inspect.signature(warm_up).parameters
    except (TypeError, ValueError):
        return False


def block_imports(spec: PipelineSpec) -> tuple[str, ...]:
    """Modules that building the blocks of ``spec`` imports beyond their own modules (a
    block class's ``preload_modules``, e.g. SciPy for the LQR design): registered kinds only,
    and nothing raised: an unknown kind is reported by the checks, in their order."""
    from cosim.blocks import block_class
    from cosim.pipeline.model import BlockComponentSpec

    comps = list(spec.system.components.values()) if spec.system else []
    for v in spec.variants.values():
        comps += [c for c in v.components.values() if c is not None]
    found: dict[str, None] = {}
    for c in comps:
        if not isinstance(c, BlockComponentSpec) or ":" in c.block:
            continue
        try:
            cls = block_class(c.block)
        except Exception:  # noqa: BLE001 - the checks report it, at its place
            continue
        found.update(dict.fromkeys(getattr(cls, "preload_modules", ())))
    return tuple(found)


def _to_stderr(message: str) -> None:
    print(message, file=sys.stderr)


def _refresh_metrics(store: ResultStore, stored: StoredRun, metrics: list[Any], variant: str) -> RunRecord:
    """Recompute a stored run's metrics from its stored signals when the metric list changed.

    The run id hashes the simulation, not the metrics, so adding a metric to a pipeline
    must not re-simulate; a metric that cannot be computed fails the run, as it would have.
    Returns the run's record as stored now.

    Raises
    ------
    SignalsUnreadable
        The stored signals do not read back: the run must be simulated again.
    """
    names = (stored.metrics or {}).get("metric", [])
    if list(dict.fromkeys(names)) == [m.name for m in metrics]:
        return stored.record
    import pandas as pd

    from cosim.errors import CosimError
    from cosim.pipeline.execute import run_metrics
    from cosim.results import EVENT_COLUMNS, StoredRun, table_columns

    rid = stored.record.run_id
    events = pd.DataFrame(stored.events or {c: [] for c in EVENT_COLUMNS})
    signals = store.signals(rid)  # SignalsUnreadable propagates: recomputed, not failed
    try:
        table = run_metrics(signals, events, metrics, variant)
    except (CosimError, OSError) as exc:
        failed = StoredRun(stored.record.failed(str(exc)), stored.events, None)
        store.write_run(failed)
        return failed.record
    store.write_run(StoredRun(stored.record, stored.events, table_columns(table)))
    return stored.record
