"""FMU layer: build our C plants into FMUs, load any Co-Simulation FMU, step it fast;
integrate a Model Exchange FMU with CVode.

Public API
----------
check_value, resolve_fmu, build_fmu, build_all, list_models, fmu_hash, validate, extract_fmu, describe,
FmuDescription, FmuSlave, FmuStepper, ModelExchangeSlave, SolverError, choose_interface, open_slave
"""

from __future__ import annotations

from .archive import extract_fmu, fmu_hash
from .build import build_all, build_fmu, list_models, resolve_fmu
from .model_description import FmuDescription, Variable, describe
from .slave import FmuSlave
from .interface_choice import choose_interface, open_slave
from .model_exchange import ModelExchangeSlave, SolverError
from .stepper import EnsembleStepper, FmuStepper
from .validation import validate
from .value_limits import check_value

__all__ = [
    "FmuDescription",
    "FmuSlave",
    "EnsembleStepper",
    "FmuStepper",
    "ModelExchangeSlave",
    "SolverError",
    "choose_interface",
    "open_slave",
    "build_all",
    "check_value",
    "build_fmu",
    "describe",
    "extract_fmu",
    "fmu_hash",
    "list_models",
    "resolve_fmu",
    "validate",
    "Variable",
]
