"""Setting inputs and reading outputs of a Model Exchange FMU: the same calls as Co-Simulation.

The leading Float64 scalars go through one SetReal/GetReal (SetFloat64/GetFloat64) call
with arguments built once; every other type, FMI 3.0 arrays and recorded variables
through the C stepper's typed groups (:class:`~cosim.fmi.stepper.SingleFmu`), converted
in C with the Co-Simulation rules (round half to even, out of range refused).
"""

from __future__ import annotations

from collections.abc import Callable
from ctypes import POINTER, c_double, c_size_t, c_uint
from typing import Any

import numpy as np

from cosim.errors import FmiCallError

from .description import FmuInterface
from .me_calls import OdeCalls
from .slave import FastPath
from .stepper import SingleFmu, c_groups
from .typed_groups import leading_float64, typed_groups


class MePorts:
    """The set and get calls of one Model Exchange instance's bound port buffers.

    Parameters
    ----------
    dll : ctypes.CDLL
        The FMU's library.
    itf : FmuInterface
    o : OdeCalls
        The instance's raw calls (its instance pointer and time).
    note : callable
        ``note(status)``: told of every status above Warning (the state machine).
    """

    def __init__(self, dll: Any, itf: FmuInterface, o: OdeCalls, note: Callable[[int], None]) -> None:
        self._dll, self._itf, self._o, self._note = dll, itf, o, note
        self._is3 = itf.fmi_version == "3.0"
        self._single: SingleFmu | None = None
        self._groups: tuple[Any, ...] = ((), ())

    def bind(self, inputs: np.ndarray, outputs: np.ndarray, output_names: list[str], output_types: list[str],
             output_refs: list[int]) -> None:
        """Prepare the calls for these buffers (outputs: the outputs and the recorded variables)."""
        itf, o = self._itf, self._o
        names_in, types_in, refs_in = list(itf.input_names), list(itf.input_types), list(itf.input_refs)
        self._inputs, self._outputs = inputs, outputs
        self._single = None
        n_in = leading_float64(types_in, names_in, itf.elements)
        n_out = leading_float64(output_types, output_names, itf.elements)
        in_vr = (c_uint * max(n_in, 1))(*refs_in[:n_in])
        out_vr = (c_uint * max(n_out, 1))(*output_refs[:n_out])
        in_ptr = inputs.ctypes.data_as(POINTER(c_double))
        out_ptr = outputs.ctypes.data_as(POINTER(c_double))
        name = o.instance_name
        in_groups = typed_groups(self._dll, itf.fmi_version, name, names_in, types_in, refs_in, n_in, "Set",
                                 itf.elements)
        out_groups = typed_groups(self._dll, itf.fmi_version, name, output_names, output_types, output_refs,
                                  n_out, "Get", itf.elements)
        c_in, keep_in = c_groups(in_groups)
        c_out, keep_out = c_groups(out_groups)
        self._groups = (in_groups, out_groups, c_in, c_out, in_vr, out_vr, keep_in, keep_out, (n_in, n_out))
        extra = (c_size_t(n_in),) if self._is3 else ()
        self._set_args = (o.c, in_vr, c_size_t(n_in), in_ptr, *extra)
        extra = (c_size_t(n_out),) if self._is3 else ()
        self._get_args = (o.c, out_vr, c_size_t(n_out), out_ptr, *extra)
        self._set_fn, self._get_fn = o.fn["set"], o.fn["get"]

    def start(self) -> None:
        """After instantiation (the instance pointer exists): bind the typed groups, if any."""
        if self._groups[0] or self._groups[1]:
            in_groups, out_groups, c_in, c_out, in_vr, out_vr, _, _, (n_in, n_out) = self._groups
            o = self._o
            # the C stepper's set and get phases; it never steps this FMU (step_fn unused)
            fp = FastPath(o.instance_name, 3 if self._is3 else 2, int(o.c.value or 0),
                          self._set_fn, self._set_fn, self._get_fn, o.names["set"], "", o.names["get"],
                          in_vr, out_vr, self._inputs, self._outputs, c_double(0.0), c_double(0.0),
                          n_in, n_out, tuple(g for g, *_ in in_groups), tuple(g for g, *_ in out_groups),
                          c_in, c_out)
            self._single = SingleFmu(fp)

    def stop(self) -> None:
        """The instance is gone: no more calls."""
        self._single = None

    def set_inputs(self) -> None:
        """Write the bound input buffer into the FMU."""
        if self._single is not None:
            try:
                self._single.set_inputs(self._o.time)
            except FmiCallError as exc:
                self._note(exc.status)
                raise
            return
        status = self._set_fn(*self._set_args)
        if status:
            self._o.status(status, "set", self._o.time)

    def get_outputs(self) -> None:
        """Read the FMU outputs (and recorded variables) into the bound output buffer."""
        if self._single is not None:
            try:
                self._single.get_outputs(self._o.time)
            except FmiCallError as exc:
                self._note(exc.status)
                raise
            return
        status = self._get_fn(*self._get_args)
        if status:
            self._o.status(status, "get", self._o.time)
