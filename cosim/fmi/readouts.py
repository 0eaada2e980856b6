"""Recording variables that are no outputs: the part both slaves share (CS and ME).

A recorded local, state, parameter (or an FMI 3.0 array of them) is read with the
outputs after every step: its elements are appended to the slave's output list, so
the output buffer is longer and the same C call reads them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .description import readout_elements

if TYPE_CHECKING:
    from .description import FmuInterface


class Readouts:
    """``add_readouts`` for a slave with ``interface``, ``instance_name``, ``output_names``,
    ``output_types``, ``_output_refs``, ``readouts`` and ``units``."""

    interface: FmuInterface
    instance_name: str
    output_names: list[str]
    output_types: list[str]
    _output_refs: list[int]
    readouts: list[str]
    units: dict[str, str]

    def add_readouts(self, names: list[str]) -> None:
        """Read these variables (locals, states, parameters, ...) with the outputs, after every step.

        They are appended to :attr:`output_names` (so the output buffer given to
        ``bind`` is longer; an FMI 3.0 array as its elements ``name[0]``, ``name[1]``,
        ...) and read through the same C call as the outputs. Call before ``bind``.

        Raises
        ------
        ConfigError
            A name is no variable of the FMU, or one whose type cannot be carried as a number.
        """
        for name in names:
            if name in self.output_names or self.interface.element_names(name)[0] in self.output_names:
                continue
            for element, fmi_type, vr in readout_elements(self.interface, self.instance_name, name):
                self.output_names.append(element)
                self.output_types.append(fmi_type)
                self._output_refs.append(vr)
                self.readouts.append(element)
                if element not in self.units:
                    self.units[element] = ""
