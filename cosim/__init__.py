"""cosim: FMI co-simulation and experiment pipelines for control research."""

__version__ = "0.1.0"
