"""FmuSlave: the hot-path adapter for FMI 2.0 and 3.0 Co-Simulation FMUs.

FMPy reads the model description and loads the library, once per FMU per
process (:mod:`cosim.fmi.library`: every instance of the FMU shares the loaded
binary and one table of raw function objects; each has its own FMI instance).
Set-up and the per-call exchanges (``set_inputs``, ``get_outputs``) go straight
to the C function pointers with arguments built once in :meth:`FmuSlave.bind`.
The function objects have no ``argtypes`` (ctypes then skips per-argument
conversion); every argument passed is therefore already a ctypes object of
the exact C type.  Stepping goes through the C stepper only
(:class:`~cosim.fmi.stepper.FmuStepper`, fed by :meth:`FmuSlave.fast_path`);
every FMI status is interpreted by :func:`~cosim.fmi.status.check_status`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from ctypes import byref, c_double, c_size_t, c_uint, c_void_p
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from cosim.errors import ConfigError, FmiCallError, FmuError, FmuTerminated

from .library import FmuLibrary, SetupCallFailed, shared_library
from .opening import (_WARNED, _model_description, extracted, open_interface,  # noqa: F401 (re-exported)
                      release_instance)
from .parameters import set_start_values
from .readouts import Readouts
from .status import check_status
from .stepper import FmuStepper, SingleFmu, TypedGroup, c_groups
from .typed_groups import leading_float64, typed_groups

log = logging.getLogger(__name__)

Value = float | int | bool | str


@dataclass(frozen=True, eq=False)
class FastPath:
    """What the C stepper needs to call one set-up, bound FMU without Python in between.

    Attributes
    ----------
    instance_name : str
        For messages.
    version : int
        FMI major version, 2 or 3.
    component : int
        The FMI instance pointer.
    set_fn, step_fn, get_fn
        Raw ctypes function objects of SetReal/SetFloat64, DoStep, GetReal/GetFloat64.
    set_name, step_name, get_name : str
        Their FMI names, for messages.
    in_vr, out_vr
        ctypes ``unsigned int`` arrays of the input and output value references.
    inputs, outputs : ndarray, float64
        The bound buffers (shapes (n_in,), (n_out,)).
    t_cell, h_cell : c_double
        The adapter's record of the last step [t, t + h] in s, written by the stepper.
    n_in_f64, n_out_f64 : int
        How many leading elements of ``inputs`` / ``outputs`` are Float64 scalars (one
        SetReal/GetReal call with ``in_vr`` / ``out_vr``); the rest are typed groups.
    in_groups, out_groups : tuple of TypedGroup
        The typed setter / getter calls, in the order the C stepper makes them.
    c_in_groups, c_out_groups
        Their ``CosimGroup`` ctypes arrays (None when there are none).
    """

    instance_name: str
    version: int
    component: int
    set_fn: Any
    step_fn: Any
    get_fn: Any
    set_name: str
    step_name: str
    get_name: str
    in_vr: Any
    out_vr: Any
    inputs: np.ndarray
    outputs: np.ndarray
    t_cell: c_double
    h_cell: c_double
    n_in_f64: int = -1
    n_out_f64: int = -1
    in_groups: tuple[TypedGroup, ...] = ()
    out_groups: tuple[TypedGroup, ...] = ()
    c_in_groups: Any = None
    c_out_groups: Any = None

    def __post_init__(self) -> None:
        # a fast path of Float64 ports only (e.g. built by another adapter) sets none of these
        if self.n_in_f64 < 0:
            object.__setattr__(self, "n_in_f64", int(self.inputs.size))
        if self.n_out_f64 < 0:
            object.__setattr__(self, "n_out_f64", int(self.outputs.size))



class FmuSlave(Readouts):
    """One instance of a Co-Simulation FMU, stepped through raw ctypes calls.

    Parameters
    ----------
    path : Path or str
        The ``.fmu`` file (extracted into the cache, keyed by its hash).
    instance_name : str
        Name of this instance (used in errors and log messages).
    parameters : mapping, optional
        Parameter (or input start) values by variable name, applied in :meth:`setup`.
    tolerance : float, optional
        Relative tolerance passed to ``fmi2SetupExperiment`` / ``fmi3EnterInitializationMode``
        (for FMUs with a variable-step solver inside); None: the FMU's default experiment
        tolerance, else none is passed.
    validate : bool
        False runs an FMU whose modelDescription breaks the standard (one warning line).

    Notes
    -----
    Life cycle: ``__init__`` (load) -> :meth:`bind` -> :meth:`setup` -> per step
    :meth:`do_step` (or a shared :class:`~cosim.fmi.stepper.FmuStepper`) ->
    :meth:`terminate`.  Status Warning is logged and ignored; Discard, Error and
    Fatal raise :class:`~cosim.errors.FmiCallError`; an FMI 3.0 request to terminate
    raises :class:`~cosim.errors.FmuTerminated`, and :meth:`after_failure` tells an
    FMI 2.0 request to terminate (Discard with ``fmi2Terminated``) from a failure.
    After Error, :meth:`terminate` only frees the instance; after Fatal it makes no
    FMI call at all (the standard allows none in that state).
    """

    def __init__(self, path: Path | str, instance_name: str,
                 parameters: Mapping[str, Value] | None = None, tolerance: float | None = None,
                 validate: bool = True) -> None:
        md = open_interface(self, path, instance_name, parameters, tolerance, validate, "co_simulation")
        itf = self.interface
        #: the FMU declares canBeInstantiatedOnlyOncePerProcess (then one instance per process)
        self.once_per_process = bool(getattr(md.coSimulation, "canBeInstantiatedOnlyOncePerProcess", False))
        # one loaded binary and function table per FMU per process (FMPy's wrappers cost ms)
        self._lib: FmuLibrary = shared_library(self._unzip, itf, self.once_per_process, instance_name)
        self._is3 = self.fmi_version == "3.0"
        p = "fmi3" if self._is3 else "fmi2"
        dll = self._lib  # raw function objects without argtypes, shared by the instances
        self._set_fn = dll[f"{p}SetFloat64" if self._is3 else "fmi2SetReal"]
        self._get_fn = dll[f"{p}GetFloat64" if self._is3 else "fmi2GetReal"]
        self._step_fn = dll[f"{p}DoStep"]
        self._getst_fn = dll[f"{p}GetFMUState" if self._is3 else "fmi2GetFMUstate"]
        self._setst_fn = dll[f"{p}SetFMUState" if self._is3 else "fmi2SetFMUstate"]
        self._freest_fn = dll[f"{p}FreeFMUState" if self._is3 else "fmi2FreeFMUstate"]
        self._set_name = f"{p}SetFloat64" if self._is3 else "fmi2SetReal"
        self._get_name = f"{p}GetFloat64" if self._is3 else "fmi2GetReal"
        self._step_name = f"{p}DoStep"
        self._c = c_void_p()
        self._t = c_double(0.0)
        self._h = c_double(0.0)
        self._inputs: np.ndarray | None = None
        self._outputs: np.ndarray | None = None
        self._set_args: tuple[Any, ...] = ()
        self._get_args: tuple[Any, ...] = ()
        self._states: dict[int, tuple[c_void_p, float]] = {}
        self._keep: list[Any] = []
        self._instantiated = False
        self._failed_status = 0  # worst status above Discard returned so far (Error 3, Fatal 4)
        self._loaded = True
        self._own_stepper: FmuStepper | None = None  # for do_step(); built on first use
        self._in_groups: list[tuple[TypedGroup, int, Any, list[int]]] = []
        self._out_groups: list[tuple[TypedGroup, int, Any, list[int]]] = []
        self._c_in_groups: Any = None
        self._c_out_groups: Any = None
        self._single: SingleFmu | None = None  # set/get through typed groups, when there are any

    # ---- binding --------------------------------------------------------------------
    def bind(self, inputs: np.ndarray, outputs: np.ndarray) -> None:
        """Bind the float64 buffers that the per-step calls read and write.

        Parameters
        ----------
        inputs : ndarray, shape (len(input_names),), float64, C-contiguous
            Read by :meth:`set_inputs`; may be a view into a larger buffer.
        outputs : ndarray, shape (len(output_names),), float64, C-contiguous
            Written by :meth:`get_outputs`.
        """
        for label, arr, names in (("inputs", inputs, self.input_names),
                                  ("outputs", outputs, self.output_names)):
            if not isinstance(arr, np.ndarray) or arr.dtype != np.float64 or arr.ndim != 1 \
                    or not arr.flags.c_contiguous or arr.shape[0] != len(names):
                raise FmuError(
                    f"FMU '{self.instance_name}': {label} buffer must be a C-contiguous float64 "
                    f"1-D array of length {len(names)} ({', '.join(names)})")
        if not outputs.flags.writeable:
            raise FmuError(f"FMU '{self.instance_name}': outputs buffer is read-only")
        self._inputs, self._outputs = inputs, outputs
        self._own_stepper = None
        self._single = None
        n_in, n_out, in_vr, out_vr, self._in_groups, self._out_groups = self._plan()
        self._c_in_groups, keep_in = c_groups(self._in_groups)
        self._c_out_groups, keep_out = c_groups(self._out_groups)
        # the buffers' addresses (the arrays are kept in _inputs/_outputs)
        in_ptr = c_void_p(inputs.__array_interface__["data"][0])
        out_ptr = c_void_p(outputs.__array_interface__["data"][0])
        self._keep = [in_vr, out_vr, in_ptr, out_ptr, keep_in, keep_out]
        self._n_f64 = (n_in, n_out)
        if self._is3:
            self._set_args = (self._c, in_vr, c_size_t(n_in), in_ptr, c_size_t(n_in))
            self._get_args = (self._c, out_vr, c_size_t(n_out), out_ptr, c_size_t(n_out))
        else:
            self._set_args = (self._c, in_vr, c_size_t(n_in), in_ptr)
            self._get_args = (self._c, out_vr, c_size_t(n_out), out_ptr)

    def _plan(self) -> tuple[int, int, Any, Any, list[Any], list[Any]]:
        """Float64 counts, value-reference arrays and typed groups of this slave's ports, once per
        port list per library: the members of an ensemble share them (the FMU only reads them)."""
        key = (tuple(self.input_names), tuple(self.input_types), tuple(self._input_refs),
               tuple(self.output_names), tuple(self.output_types), tuple(self._output_refs))
        plan = self._lib.plans.get(key)
        if plan is None:
            elements = self.interface.elements
            n_in = leading_float64(self.input_types, self.input_names, elements)
            n_out = leading_float64(self.output_types, self.output_names, elements)
            in_vr = (c_uint * max(n_in, 1))(*self._input_refs[:n_in])
            out_vr = (c_uint * max(n_out, 1))(*self._output_refs[:n_out])
            in_groups = typed_groups(self._lib, self.fmi_version, self.instance_name, self.input_names,
                                     self.input_types, self._input_refs, n_in, "Set", elements)
            out_groups = typed_groups(self._lib, self.fmi_version, self.instance_name, self.output_names,
                                      self.output_types, self._output_refs, n_out, "Get", elements)
            plan = self._lib.plans[key] = (n_in, n_out, in_vr, out_vr, in_groups, out_groups)
        return plan

    # ---- life cycle -----------------------------------------------------------------
    def setup(self, start_time: float, stop_time: float | None = None,
              tolerance: float | None = None) -> None:
        """Instantiate, initialize and read the initial outputs.

        Parameters
        ----------
        start_time : float
            Start of the simulation in s.
        stop_time : float, optional
            End of the simulation in s, passed to the FMU when given.
        tolerance : float, optional
            The experiment's relative tolerance; used when this instance has none of its
            own (the one given at construction wins, then this, then the FMU's default).
        """
        tol = self._own_tolerance if self._own_tolerance is not None else (
            tolerance if tolerance is not None else self.interface.default_tolerance)
        if self._inputs is None:
            raise FmuError(f"FMU '{self.instance_name}': bind() must be called before setup()")
        lib, c = self._lib, self._c
        self._own_stepper = None
        self._loaded = True
        try:
            self._c.value = lib.instantiate(self.instance_name, self._once_message())
            self._instantiated = True
            start = float(start_time)
            if self._is3:
                set_start_values(lib.call, c, self.interface, self.parameters)
                lib.enter_initialization(c, tol, start, stop_time)
            else:
                lib.initialize(c, tol, start, stop_time)
                set_start_values(lib.call, c, self.interface, self.parameters)
                lib.enter_initialization(c, tol, start, stop_time)
            self._set_time(start)
            if self._in_groups or self._out_groups:
                self._single = SingleFmu(self.fast_path())
            if self.input_names:
                self.set_inputs()
            lib.exit_initialization(c)
        except SetupCallFailed as exc:
            self._note(exc.status)
            raise FmiCallError(self.instance_name, exc.function, float(start_time), exc.status) from exc
        except (ConfigError, FmuError):
            raise
        except Exception as exc:  # e.g. a value ctypes cannot convert
            raise FmuError(f"FMU '{self.instance_name}': setup failed: {exc}") from exc
        self.get_outputs()

    def _once_message(self) -> str:
        return (f"FMU '{self.instance_name}' ({self.model_name}) declares canBeInstantiatedOnlyOncePerProcess "
                f"and was already instantiated in this process; its runs need a process each "
                f"(the ensemble path and the local executor give them one)")

    def _status(self, status: int, function: str, time: float) -> None:
        self._note(status)
        check_status(self.instance_name, function, time, status)

    def _note(self, status: int) -> None:
        if status >= 3 and status != 5:  # Error, Fatal (Pending leaves the state machine as is)
            self._failed_status = max(self._failed_status, status)

    def after_failure(self, exc: FmuError) -> FmuTerminated | None:
        """Classify an error raised while this FMU was called; the request to stop, if it is one.

        Records an Error or Fatal status so that :meth:`terminate` respects the FMI state
        machine. An FMI 2.0 ``fmi2DoStep`` that returned Discard with
        ``fmi2GetBooleanStatus(fmi2Terminated)`` true is the FMU asking to end the
        simulation, as is an FMI 3.0 :class:`~cosim.errors.FmuTerminated`.

        Returns
        -------
        FmuTerminated or None
            The request to end the simulation (``time``: the communication point the
            failed step started from, s), or None when ``exc`` is a failure.
        """
        if isinstance(exc, FmuTerminated):
            return exc
        if not isinstance(exc, FmiCallError):
            return None
        self._note(exc.status)
        if exc.status != 2 or exc.function != "fmi2DoStep" or self._is3 or not self._instantiated:
            return None
        try:
            from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

            if not self._lib.fmi2_status(self._c, fmi2Terminated, real=False):
                return None
            try:
                last = float(self._lib.fmi2_status(self._c, fmi2LastSuccessfulTime, real=True))
            except SetupCallFailed:  # optional for the FMU; the request stands without it
                last = float("nan")
        except SetupCallFailed:  # fmi2GetBooleanStatus not supported: a plain Discard
            return None
        return FmuTerminated(self.instance_name, "fmi2DoStep Discard with fmi2Terminated", exc.time, last)

    # ---- hot path -------------------------------------------------------------------
    def set_inputs(self) -> None:
        """Write the bound input buffer into the FMU (one SetReal/SetFloat64 call, and one per
        other type, converted in C)."""
        if self._single is not None:
            self._single.set_inputs(self.time)
            return
        status = self._set_fn(*self._set_args)
        if status:
            self._status(status, self._set_name, self.time)

    def get_outputs(self) -> None:
        """Read the FMU outputs into the bound output buffer (one GetReal/GetFloat64 call, and one
        per other type, converted in C)."""
        if self._single is not None:
            self._single.get_outputs(self.time)
            return
        status = self._get_fn(*self._get_args)
        if status:
            self._status(status, self._get_name, self.time)

    def do_step(self, t: float, h: float) -> None:
        """Set the inputs, advance from t to t + h (both in s) and read the outputs.

        One crossing into the C stepper, the only path that steps an FMU, so a
        direct call and a master run handle every FMI outcome alike. For FMI 3.0,
        ``eventHandlingNeeded`` is ignored (Co-Simulation without event mode has
        nothing to handle).

        Raises
        ------
        FmiCallError
            A call returned Discard, Error, Fatal or Pending.
        FmuTerminated, FmuEarlyReturn
            The FMU asked to terminate, or returned before t + h.
        """
        if self._own_stepper is None:
            self._own_stepper = FmuStepper([self])
        try:
            self._own_stepper.advance(t, h)
        except FmiCallError as exc:
            self._note(exc.status)
            raise

    def fast_path(self) -> FastPath:
        """What :class:`cosim.fmi.stepper.FmuStepper` needs to call this FMU from C.

        Only valid after :meth:`bind` and :meth:`setup` (and until the next of either).
        """
        if not self._instantiated or self._inputs is None or self._outputs is None:
            raise FmuError(f"FMU '{self.instance_name}': fast_path() needs bind() and setup() first")
        return FastPath(self.instance_name, 3 if self._is3 else 2, int(self._c.value or 0),
                        self._set_fn, self._step_fn, self._get_fn,
                        self._set_name, self._step_name, self._get_name,
                        self._keep[0], self._keep[1], self._inputs, self._outputs, self._t, self._h,
                        self._n_f64[0], self._n_f64[1], tuple(g for g, *_ in self._in_groups),
                        tuple(g for g, *_ in self._out_groups), self._c_in_groups, self._c_out_groups)

    @property
    def instantiated_in_process(self) -> bool:
        """True when an instance of this FMU was made in this process already (by any slave)."""
        return self._lib.instantiated > 0

    @property
    def time(self) -> float:
        """Time in s the FMU has reached (end of the last step, as far as this adapter knows)."""
        return self._t.value + self._h.value

    def share_time_cells(self, cells: np.ndarray, row: int) -> None:
        """Keep this adapter's record of the last step [t, t + h] in ``cells[row]`` (float64,
        shape (rows, 2), C-contiguous), so an ensemble stepper writes every instance's record
        into one contiguous array instead of cells scattered over the heap. Call before
        :meth:`fast_path` (its cells are the ones the stepper writes)."""
        t, h = self._t.value, self._h.value
        self._t = c_double.from_buffer(cells, 16 * row)
        self._h = c_double.from_buffer(cells, 16 * row + 8)
        self._t.value, self._h.value = t, h

    def _set_time(self, t: float) -> None:
        self._t.value = t
        self._h.value = 0.0

    # ---- FMU state ------------------------------------------------------------------
    def get_state(self, into: c_void_p | None = None) -> c_void_p:
        """Snapshot the FMU state.

        Parameters
        ----------
        into : handle, optional
            A handle from an earlier call, overwritten in place (no allocation).

        Returns
        -------
        handle
            Opaque; pass to :meth:`set_state`, release with :meth:`free_state`.
        """
        if not self.can_rollback:
            raise FmuError(f"FMU '{self.instance_name}' cannot get and set its state")
        handle = into if into is not None else c_void_p()
        status = self._getst_fn(self._c, byref(handle))
        if status:
            self._status(status, "fmi3GetFMUState" if self._is3 else "fmi2GetFMUstate", self.time)
        self._states[id(handle)] = (handle, self.time)
        return handle

    def set_state(self, handle: c_void_p) -> None:
        """Restore a state from :meth:`get_state` (also restores :attr:`time`)."""
        status = self._setst_fn(self._c, handle)
        if status:
            self._status(status, "fmi3SetFMUState" if self._is3 else "fmi2SetFMUstate", self.time)
        entry = self._states.get(id(handle))
        if entry is not None:
            self._set_time(entry[1])

    def free_state(self, handle: c_void_p) -> None:
        """Release a state handle."""
        if self._states.pop(id(handle), None) is None or not handle:
            return
        status = self._freest_fn(self._c, byref(handle))
        if status:
            self._status(status, "fmi3FreeFMUState" if self._is3 else "fmi2FreeFMUstate", self.time)

    def terminate(self) -> None:
        """Terminate and free the instance; idempotent.

        The FMI state machine is respected as in :func:`release_instance`; the library
        stays loaded for the other instances of this process (see :mod:`cosim.fmi.library`).
        """
        if not self._loaded:
            return
        try:
            lib, c = self._lib, self._c
            release_instance(self, [entry[0] for entry in self._states.values()],
                             lambda: lib.terminate(c), lambda: lib.free_instance(c))
        finally:
            self._own_stepper = None
            self._single = None
            self._instantiated = False
            self._loaded = False
            self._states.clear()

    def __enter__(self) -> FmuSlave:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.terminate()

    def __repr__(self) -> str:
        return f"FmuSlave({self.instance_name!r}, {self.model_name!r}, FMI {self.fmi_version})"
