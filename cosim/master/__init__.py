"""The co-simulation master algorithm over a checked System."""

from cosim.master.algorithm import Master, simulate
from cosim.master.experiment import Event, Experiment, SimulationResult

__all__ = ["Event", "Experiment", "Master", "SimulationResult", "simulate"]
