"""Build a third-party FMU for the tests: FMPy's container FMU around our plant.

The container's binary (``container_fmu.so``) ships inside the FMPy wheel, so it
is an FMU whose binary we did not write.  It exposes the plant's input ``F``,
outputs ``x``, ``v`` and parameters ``x0``, ``v0`` under the same names.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from fmpy import read_model_description
from fmpy.container_fmu.cli import create_container_fmu
from fmpy.container_fmu.config import Component, Configuration
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown


def make_container_fmu(plant_fmu: Path, out: Path, fmi_major: int = 3) -> Path:
    """Write a container FMU (FMI ``fmi_major``) wrapping ``plant_fmu`` to ``out``."""
    plant_md = read_model_description(str(plant_fmu))
    component = Component(name="plant", filename=Path(plant_fmu), modelDescription=plant_md)
    inner = {v.name: v for v in plant_md.modelVariables}
    md = ModelDescription()
    md.fmiVersion = f"{fmi_major}.0"
    md.modelName = "Container"
    md.instantiationToken = "{3c6f2d0b-0f0e-4c1b-9a55-5c3c1b1b0a01}"
    md.generationTool = "FMPy container"
    md.coSimulation = CoSimulation(modelIdentifier="container_fmu",
                                   canHandleVariableCommunicationStepSize=True)
    md.coSimulation.fixedInternalStepSize = 1e-3
    md.defaultExperiment = DefaultExperiment(startTime="0", stopTime="1", stepSize="1e-3")
    real = "Float64" if fmi_major == 3 else "Real"
    mappings = {}
    # The container reserves value reference 0 for the independent variable and
    # numbers the mapped variables 1, 2, ... in mapping order.
    time = ModelVariable(name="time", causality="independent", variability="continuous")
    time.type = real
    md.modelVariables.append(time)
    for name, causality, variability, start in (
        ("F", "input", "continuous", "0"),
        ("x", "output", "continuous", None),
        ("v", "output", "continuous", None),
        ("x0", "parameter", "fixed", "0"),
        ("v0", "parameter", "fixed", "0"),
    ):
        var = ModelVariable(name=name, causality=causality, variability=variability)
        var.type = real
        var.start = start
        if causality == "output":
            var.initial = "calculated"
        md.modelVariables.append(var)
        mappings[var] = [(component, inner[name])]
    for var in md.modelVariables:
        if var.causality == "output":
            md.outputs.append(Unknown(variable=var, dependencies=[]))
            md.initialUnknowns.append(Unknown(variable=var, dependencies=[]))
    config = Configuration(parallelDoStep=False, modelDescription=md, components=[component],
                           connections=[], variableMappings=mappings)
    with tempfile.TemporaryDirectory() as tmp:
        create_container_fmu(config, Path(tmp), out)
    return out
