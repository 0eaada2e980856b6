"""Load-time validation: everything ``cosim check`` and ``cosim run`` verify before any FMU steps.

One function, :func:`check_runs`, is called by :func:`cosim.pipeline.engine.prepare`, which
both commands use, so that ``run`` performs exactly the checks of ``check``. It
instantiates every distinct component of every run (FMU values against the model
description, FMU libraries loaded, blocks built with their parameters converted), builds
every distinct system graph, resolves the recorded, metric and figure signals against it
and checks the time grid. Each problem is placed at the key that causes it, in the file
that holds that key (a base file of ``extends:``, a variant, a sweep entry, ``seeds:``)
or at the ``--set`` override that wrote it.

Decisions (documented in the README's pipeline section):

- the span ``stop - start`` must be a whole number of steps within a relative
  :data:`SPAN_TOLERANCE` (1e-9): ``0.2 / 0.01`` is 20.000000000000004 and passes,
  ``0.26 / 0.1`` does not (the grid would overrun or stop short);
- at most :data:`MAX_RUNS` runs per pipeline (variants x sweep points x seeds, counted
  before anything is expanded; ``--max-runs`` raises it).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cosim.blocks import block_class
from cosim.errors import ConfigError, ConfigErrors, CosimError, FmuError, SystemDefinitionError
from cosim.fmi import check_value, describe, resolve_fmu
from cosim.pipeline.loader import Pos, _key_path, _locate
from cosim.pipeline.model import FmuComponentSpec, PipelineSpec
from cosim.pipeline.overrides import Overrides, resolve_path
from cosim.pipeline.runs import RunSpec, connection_origins
from cosim.system import FmuComponent, System
from cosim.system.fmu_component import attach_readouts, unconnected_inputs

#: most runs a pipeline may expand to unless ``--max-runs`` says otherwise
MAX_RUNS = 100_000
#: relative tolerance of "stop - start is a whole number of steps"
SPAN_TOLERANCE = 1e-9

Path_ = tuple[str | int, ...]


@dataclass
class Placer:
    """Turns (run, key path in the run document, message) into a positioned ConfigError."""

    spec: PipelineSpec
    pos: dict[tuple, Pos]
    file: str
    overrides: Overrides
    seen: set[str] = field(default_factory=set)
    errors: list[ConfigError] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # FMU inputs left unconnected (cosim check lists them)

    def at(self, path: Path_, message: str, label: str = "") -> None:
        """A problem at a key path of the pipeline file itself (``label`` follows the key)."""
        f, ln, col = _locate(self.pos, path, self.file)
        self._add(ConfigError(message, file=f, line=ln, column=col, key=(_key_path(path) + label) or None))

    def in_run(self, run: RunSpec | None, path: Path_, message: str, label: str = "") -> None:
        """A problem at a key path of a run's resolved document, placed where it was written."""
        origin = self._origin(run, path) if run is not None else path
        if isinstance(origin, str):  # a --set override
            self._add(ConfigError(message, key=origin + label))
        else:
            self.at(origin, message, label)

    def _add(self, err: ConfigError) -> None:
        if str(err) not in self.seen:
            self.seen.add(str(err))
            self.errors.append(err)

    def raise_any(self) -> None:
        if self.errors:
            raise ConfigErrors(self.errors)

    def _origin(self, run: RunSpec, path: Path_) -> Path_ | str:
        doc = {"system": run.system}

        def covers(key: str) -> bool:
            try:
                target = tuple(resolve_path(doc, key))
            except ConfigError:
                return False
            return path[:len(target)] == target

        for o in reversed(self.overrides.items):
            if covers(o.key):
                return f"--set {o.key}"
        sweep = self.spec.sweep
        for key in run.point:
            if covers(key) and sweep is not None:
                section = ("grid",) if key in sweep.grid else ("zip",) if key in sweep.zip else ("random", "parameters")
                return ("sweep", *section, key)
        if run.seed is not None and path[:2] == ("system", "components") and path[-2:] == ("parameters", "seed"):
            return ("seeds",)
        variant = self.spec.variants.get(run.variant)
        if variant is not None:
            for key in reversed(list(variant.set)):
                if covers(key):
                    return ("variants", run.variant, "set", key)
            if path[:2] == ("system", "components") and len(path) > 2 and path[2] in variant.components:
                return ("variants", run.variant, "components", *path[2:])
            if path[:2] == ("system", "connections") and len(path) > 2 and isinstance(path[2], int):
                origins = connection_origins(self.spec, run.variant)
                if path[2] < len(origins):
                    return origins[path[2]]
        return path


# ------------------------------------------------------------------ before expansion
def count_runs(spec: PipelineSpec) -> tuple[int, Path_]:
    """Number of runs the pipeline expands to, and the key of its largest factor."""
    points = 1
    if spec.sweep is not None:
        parts = []
        if spec.sweep.grid:
            parts.append(math.prod(len(v) for v in spec.sweep.grid.values()))
        if spec.sweep.zip:
            parts.append(len(next(iter(spec.sweep.zip.values()))))
        if spec.sweep.random is not None:
            parts.append(spec.sweep.random.samples)
        points = math.prod(parts) if parts else 1
    seeds = spec.seeds if isinstance(spec.seeds, int) else len(spec.seeds or [None])
    factors = [(("variants",), len(spec.variants) or 1), (("sweep",), points), (("seeds",), seeds)]
    return math.prod(n for _, n in factors), max(factors, key=lambda f: f[1])[0]


def check_spec(spec: PipelineSpec, placer: Placer, max_runs: int = MAX_RUNS) -> None:
    """Checks of the pipeline as written, before its runs are expanded."""
    if isinstance(spec.seeds, list):
        first: dict[int, int] = {}
        for i, s in enumerate(spec.seeds):
            if s in first:
                placer.at(("seeds", i), f"seed {s} listed twice (first at position {first[s]})")
            first.setdefault(s, i)
    if spec.sweep is not None:
        for section in ("grid", "zip"):
            for key, values in getattr(spec.sweep, section).items():
                if not values:
                    placer.at(("sweep", section, key), "empty list: a sweep entry needs at least one value")
        if spec.sweep.random is not None:
            for key, dist in spec.sweep.random.parameters.items():
                if getattr(dist, "choice", None) == []:
                    placer.at(("sweep", "random", "parameters", key, "choice"), "empty list of choices")
    total, biggest = count_runs(spec)
    if total > max_runs:
        placer.at(biggest, f"the pipeline expands to {total} runs (variants x sweep points x seeds), more "
                           f"than the limit of {max_runs}; raise it with --max-runs")
    placer.raise_any()


def resolve_fmus(spec: PipelineSpec, base_dir: Path, placer: Placer) -> dict[str, Path]:
    """FMU reference -> its .fmu file, each found, built and its description read.

    The description is validated against the standard unless the component says
    ``validate: false`` (then it is read anyway, with one warning naming its first problem).
    """
    where: list[tuple[str, bool, Path_]] = []
    if spec.system is not None:
        where += [(c.fmu, c.validate_, ("system", "components", n, "fmu"))
                  for n, c in spec.system.components.items() if isinstance(c, FmuComponentSpec)]
    for v, variant in spec.variants.items():
        where += [(c.fmu, c.validate_, ("variants", v, "components", n, "fmu"))
                  for n, c in variant.components.items() if isinstance(c, FmuComponentSpec)]
    found: dict[str, Path] = {}
    seen: set[tuple[str, bool]] = set()
    for ref, validate, path in where:
        if (ref, validate) in seen:
            continue
        seen.add((ref, validate))
        try:
            fmu = found[ref] if ref in found else resolve_fmu(ref, base_dir)
            describe(fmu, validate=validate)
            found[ref] = fmu
        except (FmuError, ConfigError, OSError) as exc:  # ConfigError: an interface cosim does not run
            placer.at(path, _one_line(exc))
    placer.raise_any()
    return found


# ------------------------------------------------------------------ after expansion
@dataclass
class _Cache:
    """What has been checked already: one check per distinct component, system and recording."""

    components: dict[str, Any] = field(default_factory=dict)
    systems: dict[str, System | None] = field(default_factory=dict)
    recorded: dict[str, list[str] | None] = field(default_factory=dict)
    experiments: set[str] = field(default_factory=set)
    # a figure draws some variants: its signal must exist in one of them, not in every run
    figure_found: set[Path_] = field(default_factory=set)
    figure_missing: dict[Path_, str] = field(default_factory=dict)


def check_runs(spec: PipelineSpec, runs: list[RunSpec], fmus: dict[str, Path], placer: Placer) -> int:
    """Check every run of an expanded pipeline; raise ConfigErrors with every problem found.

    Returns
    -------
    int
        The number of distinct system graphs built.
    """
    cache = _Cache()
    for run in runs:
        _check_experiment(run, cache, placer)
        comps = {}
        for name, comp in run.system["components"].items():
            inst = _component(run, name, comp, fmus, cache, placer)
            if inst is not None:
                comps[name] = inst
        if len(comps) != len(run.system["components"]):
            continue
        system = _system(run, comps, cache, placer)
        if system is not None:
            placer.notes += [n for n in unconnected_inputs(system) if n not in placer.notes]
            _check_signals(spec, run, system, cache, placer)
    for path, message in cache.figure_missing.items():
        if path not in cache.figure_found:
            placer.at(path, message)
    placer.raise_any()
    return sum(1 for s in cache.systems.values() if s is not None)


def _check_experiment(run: RunSpec, cache: _Cache, placer: Placer) -> None:
    exp = run.experiment
    key = json.dumps([exp.start, exp.stop, exp.step], default=str)
    if key in cache.experiments:
        return
    cache.experiments.add(key)
    for name in ("start", "stop", "step"):
        value = getattr(exp, name)
        if not math.isfinite(value):
            placer.in_run(run, ("experiment", name), f"must be a finite number of seconds, got {value}")
            return
    span = exp.stop - exp.start
    if span <= 0:
        placer.in_run(run, ("experiment", "stop"), f"stop ({exp.stop:g} s) must be after start ({exp.start:g} s)")
    elif exp.step > span:
        placer.in_run(run, ("experiment", "step"), f"step ({exp.step:g} s) is longer than stop - start ({span:g} s)")
    else:
        n = round(span / exp.step)
        if abs(n * exp.step - span) > SPAN_TOLERANCE * span:
            placer.in_run(run, ("experiment", "stop"),
                          f"stop - start ({span:g} s) is not a multiple of step ({exp.step:g} s); "
                          f"the grid would end at {exp.start + n * exp.step:g} s")


def _component(run: RunSpec, name: str, comp: dict[str, Any], fmus: dict[str, Path], cache: _Cache,
               placer: Placer) -> Any:
    key = json.dumps([name, comp], sort_keys=True, default=str)
    if key in cache.components:
        return cache.components[key]
    cache.components[key] = None
    if "fmu" in comp:
        inst = _fmu_component(run, name, comp, fmus, cache, placer)
    else:
        inst = _block(run, name, comp, placer)
    cache.components[key] = inst
    return inst


def _fmu_component(run: RunSpec, name: str, comp: dict[str, Any], fmus: dict[str, Path], cache: _Cache,
                   placer: Placer) -> Any:
    at: Path_ = ("system", "components", name)
    path = fmus.get(comp["fmu"])
    if path is None:
        return None
    validate = comp.get("validate", True) is not False
    try:
        desc = describe(path, validate=validate)
    except FmuError as exc:  # a variant or --set turned validation back on for an FMU read without it
        placer.in_run(run, (*at, "fmu"), _one_line(exc))
        return None
    ok = True
    values: dict[str, Any] = {}
    for section in ("parameters", "start"):
        for pname, value in (comp.get(section) or {}).items():
            try:
                check_value(desc, pname, value, name)
                values[pname] = value
            except ConfigError as exc:
                placer.in_run(run, (*at, section, pname), exc.message)
                ok = False
    if not ok:
        return None
    # the library is loaded once per instance name and set of names given (values do not
    # change the ports); loading finds a missing binary or an unloadable library
    lkey = json.dumps(["fmu-load", name, comp["fmu"], sorted(values), comp.get("interface"), validate,
                       comp.get("tolerance")])
    if lkey in cache.components:
        return cache.components[lkey]
    try:
        # as the run builds it (cosim.pipeline.build), so that check refuses what the run would
        inst = FmuComponent(name, path, values, fmu_ref=comp["fmu"], interface=comp.get("interface"),
                            tolerance=comp.get("tolerance"), validate=validate)
    except ConfigError as exc:
        where = "interface" if exc.key == f"{name}.interface" else "fmu"
        placer.in_run(run, (*at, where), exc.message if where == "interface" else _one_line(exc))
        inst = None
    except CosimError as exc:
        placer.in_run(run, (*at, "fmu"), _one_line(exc))
        inst = None
    cache.components[lkey] = inst
    return inst


def _block(run: RunSpec, name: str, comp: dict[str, Any], placer: Placer) -> Any:
    at: Path_ = ("system", "components", name)
    try:
        cls = block_class(comp["block"])
    except ConfigError as exc:
        placer.in_run(run, (*at, "block"), exc.message)
        return None
    try:
        return cls(name, **(comp.get("parameters") or {}))
    except ConfigError as exc:
        sub: Path_ = ("parameters",)
        prefix = f"{name}.parameters."
        if exc.key and exc.key.startswith(prefix):
            sub = ("parameters", exc.key[len(prefix):])
        placer.in_run(run, (*at, *sub), exc.message)
    except Exception as exc:  # noqa: BLE001 - python-control and numpy reject parameters with their own errors
        placer.in_run(run, (*at, "parameters"),
                      f"block '{name}' ({cls.kind}) rejects its parameters: {type(exc).__name__}: {_one_line(exc)}")
    return None


def _signature(name: str, comp: Any) -> list[Any]:
    """What of a component the graph checks depend on (not parameter values)."""
    if isinstance(comp, FmuComponent):
        return [name, "fmu", comp.fmu_ref, sorted(comp.parameters)]
    ports = [[p.name, p.size, p.unit] for p in (*comp.inputs, *comp.outputs)]
    return [name, comp.kind, [p.name for p in comp.inputs], ports, bool(comp.feedthrough), comp.period]


def _system(run: RunSpec, comps: dict[str, Any], cache: _Cache, placer: Placer) -> System | None:
    conns = list(run.system.get("connections") or [])
    key = json.dumps([[_signature(n, c) for n, c in comps.items()], conns], default=str)
    if key in cache.systems:
        return cache.systems[key]
    try:
        system = System(comps, conns)
    except SystemDefinitionError as exc:
        for p in exc.problems:
            placer.in_run(run, p.path, p.message, f" '{p.connection}'" if p.connection else "")
        system = None
    cache.systems[key] = system
    return system


def _check_signals(spec: PipelineSpec, run: RunSpec, system: System, cache: _Cache, placer: Placer) -> None:
    """Recorded signals exist; metric and figure signals exist and are recorded."""
    from cosim.master.bus import Bus

    record = list(run.experiment.record)
    key = json.dumps([id(system), record, run.variant])  # figures depend on the variant drawn
    if key in cache.recorded:
        return
    try:
        attach_readouts(system, record)  # recorded variables that are no ports, before the bus
    except ConfigError as exc:
        placer.in_run(run, ("experiment", "record"), exc.message)
        return
    bus = Bus(system)
    names: list[str] = []
    for i, text in enumerate(record):
        try:
            names += bus.record_indices((text,))[1]
        except ConfigError as exc:
            placer.in_run(run, ("experiment", "record", i), exc.message)
    if not record:
        names = bus.record_indices(())[1]
    cache.recorded[key] = names

    def problem(path: Path_, signal: Any, whole_ports: bool) -> str | None:
        if not isinstance(signal, str):
            return None
        if signal in names or (whole_ports and any(n.startswith(signal + "[") for n in names)):
            return None
        try:
            bus.record_indices((signal,))
        except ConfigError as exc:
            return exc.message.replace("cannot record", "no signal")
        return f"signal '{signal}' is not recorded; add it to experiment.record"

    def check(path: Path_, signal: Any, whole_ports: bool) -> None:
        message = problem(path, signal, whole_ports)
        if message is not None:
            placer.at(path, message)

    def check_figure(path: Path_, signal: Any, drawn: bool) -> None:
        if not drawn:
            return
        message = problem(path, signal, True)
        if message is None:
            cache.figure_found.add(path)
        else:
            cache.figure_missing.setdefault(path, message)

    for i, m in enumerate(spec.metrics):
        for field_ in ("signal", "reference"):
            value = getattr(m, field_)
            for j, s in enumerate(value if isinstance(value, list) else [value]):
                check(("metrics", i, field_) + ((j,) if isinstance(value, list) else ()), s, False)
    for i, fig in enumerate(spec.report.figures):
        drawn = fig.variants is None or run.variant in fig.variants
        for j, s in enumerate(fig.signals):
            check_figure(("report", "figures", i, "signals", j), s, drawn)
        refs = fig.reference if isinstance(fig.reference, list) else [fig.reference]
        for j, s in enumerate(refs):
            check_figure(("report", "figures", i, "reference") + ((j,) if isinstance(fig.reference, list) else ()),
                         s, drawn)


def _one_line(exc: BaseException) -> str:
    text = exc.message if isinstance(exc, ConfigError) else str(exc)
    return text.strip().splitlines()[0] if text.strip() else type(exc).__name__
