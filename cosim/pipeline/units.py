"""The unit of each FMU port signal of a pipeline, stored in ``pipeline.json`` for the report.

The report labels axes and metric columns with units but reads only the result folder;
it must not open FMUs or parse model descriptions, so the units are collected here,
once per pipeline run, from the FMUs' interfaces.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from cosim.fmi import describe, resolve_fmu
from cosim.pipeline.model import FmuComponentSpec, PipelineSpec


@lru_cache(maxsize=64)
def _fmu_units(path: Path) -> tuple[tuple[str, str], ...]:
    units = describe(path, validate=False).units  # validated (or not, as asked) by the checks already
    return tuple((name, unit) for name, unit in units.items() if unit)


def signal_units(spec: PipelineSpec, base_dir: Path) -> dict[str, str]:
    """``comp.variable`` -> unit for the FMU variables of the base system and every variant.

    A block port wired to an FMU port in the base system's connections carries that
    port's unit (``ctrl.u -> plant.F``: ``ctrl.u`` is in N). Variables without a unit
    are left out. Indexed connection ends (``ctrl.x[0]``) are not propagated.

    Parameters
    ----------
    spec : the validated pipeline
    base_dir : folder that relative FMU paths resolve against
    """
    comps = dict(spec.system.components) if spec.system else {}
    for v in spec.variants.values():
        comps.update({k: c for k, c in v.components.items() if c is not None})
    units: dict[str, str] = {}
    for name, comp in comps.items():
        if isinstance(comp, FmuComponentSpec):
            for var, unit in _fmu_units(resolve_fmu(comp.fmu, base_dir)):
                units.setdefault(f"{name}.{var}", unit)
    for conn in spec.system.connections if spec.system else []:
        src, _, dst = (s.strip() for s in conn.partition("->"))
        if "[" in src or "[" in dst:
            continue
        if src in units and dst not in units:
            units[dst] = units[src]
        elif dst in units and src not in units:
            units[src] = units[dst]
    return units
