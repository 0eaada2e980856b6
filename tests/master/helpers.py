"""Small builders for master tests: a MassSpringDamper loop as a System."""

from __future__ import annotations

from typing import Any

from cosim.blocks import block_class
from cosim.system import FmuComponent, System


def block(kind: str, name: str, **params: Any):
    return block_class(kind)(name, **params)


def msd_state_feedback(fmu, K, plant: dict | None = None, fmu_name: str = "plant") -> System:
    """plant (MassSpringDamper) with u = -K x through a gain block; no reference."""
    p = {"m": 1.0, "c": 0.5, "k": 2.0, "x0": 1.0, "v0": 0.0}
    p.update(plant or {})
    comps = {
        fmu_name: FmuComponent(fmu_name, fmu, p),
        "ctrl": block("gain", "ctrl", K=[[-K[0], -K[1]]]),
    }
    return System(comps, [f"{fmu_name}.x -> ctrl.u[0]", f"{fmu_name}.v -> ctrl.u[1]",
                          f"ctrl.y -> {fmu_name}.F"])


def msd_matrices(m=1.0, c=0.5, k=2.0):
    import numpy as np

    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    B = np.array([[0.0], [1.0 / m]])
    return A, B
