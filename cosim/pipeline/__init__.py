"""Pipelines: YAML -> validated model -> runs (variants x sweep x seeds) -> executors -> results."""

from cosim.pipeline.engine import PipelineRun, check_pipeline, prepare, run_pipeline
from cosim.pipeline.loader import load_pipeline

__all__ = ["PipelineRun", "check_pipeline", "load_pipeline", "prepare", "run_pipeline"]
