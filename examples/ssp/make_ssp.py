"""Build ``plant_loop.ssp``: two of our FMUs as an SSP 1.0 system (run: ``python examples/ssp/make_ssp.py``).

The system: a two-state nonlinear plant (``plant``, our AffineNonlinear2) whose first state
``x[1]`` drives a first-order lag (``lag``, our LagWithStop), whose output is the plant's
input ``u``. The plant's initial state ``x0[1]`` and its (unconnected) fault input ``u_f``
are bound through a parameter file (``resources/plant.ssv``), ``lag.t_stop`` inline in the
``.ssd``. The SSP connector ``x[1]`` is element 0 of cosim's port ``plant.x``. The FMUs are built
from ``fmus/`` by cosim (``cosim fmus build``) and copied into the archive's ``resources/``.

The archive is generated rather than shipped: it holds compiled binaries of this machine.
The functions are also what ``tests/pipeline/test_ssp.py`` builds its archives with.
"""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

SSD_NS = 'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'
SSV_NS = 'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'

#: component -> (plant model under fmus/, connectors as (name, kind))
COMPONENTS = {
    "plant": ("AffineNonlinear2", (("u", "input"), ("u_f", "input"), ("x[1]", "output"), ("x[2]", "output"),
                                   ("x0[1]", "parameter"))),
    "lag": ("LagWithStop", (("u", "input"), ("y", "output"), ("t_stop", "parameter"))),
}
CONNECTIONS = (("plant", "x[1]", "lag", "u"), ("lag", "y", "plant", "u"))
#: plant values bound through resources/plant.ssv
PLANT_VALUES = {"x0[1]": 0.5, "u_f": 0.0}
#: lag.t_stop, bound inline: past the experiment's stop, so the lag never asks to end the run
LAG_T_STOP = 100.0


def parameter_set(values: dict[str, float], name: str = "parameters", root: bool = True) -> str:
    """An ``ssv:ParameterSet`` of Real values (a whole ``.ssv`` file when ``root``)."""
    params = "".join(f'\n      <ssv:Parameter name="{k}"><ssv:Real value="{v!r}"/></ssv:Parameter>'
                     for k, v in values.items())
    head = '<?xml version="1.0" encoding="UTF-8"?>\n' if root else ""
    return (f'{head}<ssv:ParameterSet {SSV_NS} version="1.0" name="{name}">\n'
            f'    <ssv:Parameters>{params}\n    </ssv:Parameters>\n</ssv:ParameterSet>\n')


def _inline_binding(values: dict[str, float], name: str, indent: str) -> str:
    inner = parameter_set(values, name, root=False)
    return (f"{indent}<ssd:ParameterBindings>\n{indent}  <ssd:ParameterBinding>\n"
            f"{indent}    <ssd:ParameterValues>\n{inner}{indent}    </ssd:ParameterValues>\n"
            f"{indent}  </ssd:ParameterBinding>\n{indent}</ssd:ParameterBindings>\n")


def system_structure(components: dict = COMPONENTS, connections: tuple = CONNECTIONS,
                     plant_ssv: str | None = "resources/plant.ssv",
                     lag_inline: dict[str, float] | None = None,
                     system_values: dict[str, float] | None = None) -> str:
    """The ``SystemStructure.ssd`` text (FMUs at ``resources/<component>.fmu``).

    ``system_values`` (``component.parameter`` -> value) are bound on the system itself.
    """
    lag_inline = {"t_stop": LAG_T_STOP} if lag_inline is None else lag_inline
    elements = []
    for name, (_, connectors) in components.items():
        conns = "".join(f'\n          <ssd:Connector name="{c}" kind="{k}"/>' for c, k in connectors)
        binding = ""
        if name == "plant" and plant_ssv:
            binding = (f'\n        <ssd:ParameterBindings>\n          <ssd:ParameterBinding '
                       f'type="application/x-ssp-parameter-set" source="{plant_ssv}"/>\n'
                       f'        </ssd:ParameterBindings>')
        elif name == "lag" and lag_inline:
            binding = "\n" + _inline_binding(lag_inline, "lag", "        ").rstrip("\n")
        elements.append(f'\n      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" '
                        f'source="resources/{name}.fmu">\n        <ssd:Connectors>{conns}\n'
                        f'        </ssd:Connectors>{binding}\n      </ssd:Component>')
    links = "".join(f'\n      <ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" '
                    f'endConnector="{d}"/>' for a, b, c, d in connections)
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<ssd:SystemStructureDescription {SSD_NS} version="1.0" name="plant_loop">\n'
            '  <ssd:System name="loop">\n'
            + (_inline_binding(system_values, "system", "    ") if system_values else '')
            +             f'    <ssd:Elements>{"".join(elements)}\n    </ssd:Elements>\n'
            + (f'    <ssd:Connections>{links}\n    </ssd:Connections>\n' if links else '')
            + '  </ssd:System>\n</ssd:SystemStructureDescription>\n')


def write_ssp(target: Path, ssd: str | None = None, plant_ssv: str | None = None,
              components: dict = COMPONENTS) -> Path:
    """Write an ``.ssp`` archive: ``ssd`` (default :func:`system_structure`), ``plant_ssv``
    (default :data:`PLANT_VALUES`) and the FMUs, built from ``fmus/`` on first use."""
    from cosim.fmi import resolve_fmu

    target = Path(target)
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd if ssd is not None else system_structure(components))
        zf.writestr("resources/plant.ssv", plant_ssv if plant_ssv is not None else parameter_set(PLANT_VALUES))
        for name, (model, _) in components.items():
            zf.write(resolve_fmu(model), f"resources/{name}.fmu")
    return target


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("plant_loop.ssp")
    print(write_ssp(out))
