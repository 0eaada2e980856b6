"""Per-run wall-clock limits: which limit applies, and where a killed run was.

A run's limit is its ``experiment.timeout`` when set, else the executor's
``run_timeout``. An executor that has no explicit ``run_timeout`` applies
:data:`PIPELINE_RUN_TIMEOUT` to pipelines of more than one run and no limit to a
single run (an interactive run may take as long as it takes; Ctrl-C ends it).
The worker's master publishes its phase and time in a shared cell
(:mod:`cosim.master.progress`); the parent reads it when it kills the worker, so the
failure says where the run hung.
"""

from __future__ import annotations

import ctypes
import signal
import sys
from pathlib import Path
from typing import Any

from cosim.master import progress
from cosim.pipeline.runs import RunSpec

#: seconds; the default limit of one run in a pipeline of more than one run
PIPELINE_RUN_TIMEOUT = 600.0


def default_limit(run_timeout: float | None, n_runs: int) -> float | None:
    """The limit of a run without ``experiment.timeout``: ``run_timeout`` (0 = none), else
    :data:`PIPELINE_RUN_TIMEOUT` when there is more than one run, else none."""
    if run_timeout is None:
        return PIPELINE_RUN_TIMEOUT if n_runs > 1 else None
    return run_timeout if run_timeout > 0 else None


def run_limit(run: RunSpec, default: float | None) -> float | None:
    """The wall-clock limit of ``run`` in s (None: no limit)."""
    t = getattr(run.experiment, "timeout", None)
    return float(t) if t is not None else default


def _fmus(run: RunSpec) -> list[tuple[str, str]]:
    """(component, fmu reference) of the run's FMU components, in document order."""
    comps = run.system.get("components", {})
    return [(name, c["fmu"]) for name, c in comps.items() if isinstance(c, dict) and c.get("fmu")]


def _prefix(run: RunSpec) -> str:
    """``fmi2`` or ``fmi3`` for the run's first FMU (read only when a run is killed)."""
    fmus = _fmus(run)
    if not fmus:
        return "fmi2"
    try:
        from cosim.fmi import describe, resolve_fmu

        return "fmi3" if describe(resolve_fmu(fmus[0][1], Path(run.base_dir))).fmi_version.startswith("3") \
            else "fmi2"
    except Exception:  # noqa: BLE001 - only the wording of a message depends on it
        return "fmi2"


def where(run: RunSpec, cell: Any) -> str:
    """Where the run was, from its shared progress cell, e.g.
    ``in FMU 'plant' fmi2DoStep at t = 0.3 s``."""
    phase, t, in_fmu = progress.position(cell)
    names = [n for n, _ in _fmus(run)]
    fmus = (f"FMU '{names[0]}'" if len(names) == 1 else
            "FMUs " + ", ".join(f"'{n}'" for n in names)) if names else "the blocks"
    h = run.experiment.step
    if phase == "setup":
        return f"setting up {fmus} (instantiate / initialize) at t = {t:.9g} s"
    if phase in ("doStep", "event location"):
        if in_fmu:
            call = f"{_prefix(run)}DoStep" + (" (event location)" if phase == "event location" else "")
            return f"in {fmus} {call} at t = {t:.9g} s"
        return f"in the blocks at t = {t + h:.9g} s"
    if phase == "finish":
        return "finishing (blocks' finish / FMU terminate)"
    return "before the simulation started (building the system)"


def timeout_error(run: RunSpec, limit: float, cell: Any) -> str:
    """The failure message of a run killed after ``limit`` s."""
    return f"timed out after {limit:g} s {where(run, cell)}"


def die_with_parent() -> None:
    """Have the kernel kill this process when its parent dies (Linux), so a worker stuck
    in an FMU never outlives a parent killed with SIGKILL."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # pragma: no cover - not glibc
        pass
