"""Run one variant of a shipped paper-002 pipeline in-process (real FMU, real master)."""

from __future__ import annotations

from pathlib import Path

from cosim.master import simulate
from cosim.master.experiment import SimulationResult
from cosim.pipeline.build import build_experiment, build_system
from cosim.pipeline.engine import prepare
from cosim.pipeline.model import ExperimentSpec, SystemSpec

PIPELINES = Path(__file__).resolve().parents[3] / "pipelines"


def run_variant(pipeline: str, variant: str, sets: list[str] | None = None) -> SimulationResult:
    """Simulate ``variant`` of ``pipelines/<pipeline>`` with ``--set`` style overrides."""
    _spec, runs = prepare(PIPELINES / pipeline, sets or [])
    run = next(r for r in runs if r.variant == variant)
    system = build_system(SystemSpec.model_validate(run.system), Path(run.base_dir))
    return simulate(system, build_experiment(ExperimentSpec.model_validate(run.experiment)))


def column(res: SimulationResult, name: str):
    """The recorded column ``name`` (e.g. 'ctrl.W[0]')."""
    return res.values[:, res.names.index(name)]
