"""The co-simulation master algorithm over a checked System."""

from cosim.master.algorithm import Master, NonFiniteValue, simulate
from cosim.master.experiment import Event, Experiment, SimulationResult

__all__ = ["Event", "Experiment", "Master", "NonFiniteValue", "SimulationResult", "simulate"]
