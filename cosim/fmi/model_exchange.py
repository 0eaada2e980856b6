"""ModelExchangeSlave: a Model Exchange FMU (FMI 2.0 or 3.0) as a co-simulation slave.

The FMU gives derivatives and event indicators; cosim integrates it over each
communication step [t, t + h] with CVode (:mod:`cosim.fmi.cvode`, the SUNDIALS
build inside FMPy), the way ``fmpy.simulate_fmu`` drives Model Exchange:

- inputs are set at t and held over the step (as a Co-Simulation FMU holds
  them); a change of inputs restarts CVode at t, and an event indicator whose
  sign the new inputs flipped is an event at t; a change of a discrete input
  (Integer, Boolean, Enumeration, every non-float type) is an event at t, the
  inputs set in event mode, where the standard allows setting them;
- CVode runs with a stop time at the next time event (``nextEventTime``) or at
  t + h, whichever is first, and finds roots of the event indicators (state
  events); ``completedIntegratorStep`` may ask for a step event;
- at every event: event mode, ``newDiscreteStates`` / ``updateDiscreteStates``
  until no new discrete states are needed, continuous-time mode, CVode restarted;
- the step ends exactly at t + h, where the outputs are read.

Ports of every numeric and Boolean type, FMI 3.0 arrays and recorded variables
(:meth:`ModelExchangeSlave.add_readouts`) go through the C stepper's typed groups
as on the Co-Simulation path (same conversion: round half to even, a value out of
the type's range refused naming FMU, variable and time).

The adapter has the interface of :class:`~cosim.fmi.slave.FmuSlave` (bind,
setup, set_inputs, get_outputs, do_step, FMU state, terminate, after_failure);
:class:`~cosim.fmi.stepper.FmuStepper` advances it through :meth:`do_step`.
Relative tolerance: the component's ``tolerance:``, else ``experiment.tolerance``,
else the FMU's ``DefaultExperiment`` tolerance, else :data:`DEFAULT_TOLERANCE`;
absolute tolerance per state: the relative one times the state's nominal value.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from ctypes import POINTER, byref, c_double, c_void_p
from pathlib import Path
from types import TracebackType

import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model

from cosim.errors import ConfigError, FmiCallError, FmuError, FmuTerminated

from .callbacks import fmi2_callbacks, fmi3_log_callback
from .cvode import CV_ROOT_RETURN, Cvode, CvodeError
from .me_calls import OdeCalls
from .parameters import set_start_values
from .readouts import Readouts
from .me_ports import MePorts
from .slave import open_interface, release_instance

log = logging.getLogger(__name__)

DEFAULT_TOLERANCE = 1e-6  # CVode rtol when neither the pipeline nor the FMU gives one
_EPS = 1e-12  # relative: two times this close are one instant (a time event at t + h is at t + h)
_MAX_EVENTS = 1000  # events at one instant before the FMU is declared stuck

Value = float | int | bool | str


class SolverError(FmuError):
    """CVode failed while integrating a Model Exchange FMU.

    Attributes
    ----------
    fmu, function : str
        Instance name, and ``"CVode"``.
    time : float
        Start of the integration that failed (the step's start or its last event), s.
    """

    def __init__(self, fmu: str, time: float, step_start: float, detail: str) -> None:
        self.fmu, self.function, self.time = fmu, "CVode", time
        super().__init__(f"FMU '{fmu}': CVode failed at t={time:.9g} s in the step from "
                         f"t={step_start:.9g} s: {detail}")


class ModelExchangeSlave(Readouts):
    """One instance of a Model Exchange FMU, integrated by cosim with CVode.

    Parameters
    ----------
    path, instance_name, parameters, tolerance, validate
        As for :class:`~cosim.fmi.slave.FmuSlave`; ``tolerance`` is CVode's relative
        tolerance (also passed to the FMU's set-up).
    """

    model_exchange = True  # FmuStepper calls do_step() instead of the C stepper

    def __init__(self, path: Path | str, instance_name: str,
                 parameters: Mapping[str, Value] | None = None, tolerance: float | None = None,
                 validate: bool = True) -> None:
        md = open_interface(self, path, instance_name, parameters, tolerance, validate, "model_exchange")
        itf = self.interface
        self._nx = int(md.numberOfContinuousStates)
        self._nz = int(md.numberOfEventIndicators or 0)
        self._completed_step = bool(md.modelExchange.needsCompletedIntegratorStep)
        self._is3 = self.fmi_version == "3.0"
        cls = FMU3Model if self._is3 else FMU2Model
        try:
            self._fmu = cls(guid=itf.token, unzipDirectory=str(self._unzip),
                            modelIdentifier=itf.model_identifier, instanceName=instance_name)
        except Exception as exc:  # FMPy raises bare Exception for load failures
            raise FmuError(f"FMU '{instance_name}': cannot load library: {exc}") from exc
        self._o = OdeCalls(self._fmu.dll, self._is3, instance_name, self._nx, self._nz, self.can_rollback,
                           self._note)
        self._last_in = np.zeros(len(self.input_names))
        self._changed = np.zeros(len(self.input_names), dtype=bool)
        # discrete inputs (every type but Float64) may change in event mode only
        self._discrete = np.array([t not in ("Real", "Float64") for t in self.input_types], dtype=bool)
        self._discrete_changed = np.zeros_like(self._discrete)
        self._has_discrete = bool(self._discrete.any())
        self._ports = MePorts(self._fmu.dll, itf, self._o, self._note)
        self._solver: Cvode | None = None
        self._restart = True
        self._next_event: float | None = None
        self._step_start = 0.0
        self._inputs: np.ndarray | None = None
        self._outputs: np.ndarray | None = None
        self._states: dict[int, tuple[c_void_p, float, float | None]] = {}
        self._instantiated = False
        self._failed_status = 0
        self._loaded = True

    # ---- binding --------------------------------------------------------------------
    def bind(self, inputs: np.ndarray, outputs: np.ndarray) -> None:
        """Bind the float64 buffers of the inputs and outputs (see ``FmuSlave.bind``)."""
        for label, arr, names in (("inputs", inputs, self.input_names),
                                  ("outputs", outputs, self.output_names)):
            if not isinstance(arr, np.ndarray) or arr.dtype != np.float64 or arr.ndim != 1 \
                    or not arr.flags.c_contiguous or arr.shape[0] != len(names):
                raise FmuError(
                    f"FMU '{self.instance_name}': {label} buffer must be a C-contiguous float64 "
                    f"1-D array of length {len(names)} ({', '.join(names)})")
        self._inputs, self._outputs = inputs, outputs
        self._ports.bind(inputs, outputs, self.output_names, self.output_types, self._output_refs)

    # ---- life cycle -----------------------------------------------------------------
    def _fmi_call(self, function: str, *args: object) -> int:
        """The FMI function ``function`` of this FMU; FMICallException above Warning (as FMPy's
        own wrappers raise)."""
        status = getattr(self._fmu.dll, function)(*args)
        if status > 1:
            raise FMICallException(function, status)
        return status

    def setup(self, start_time: float, stop_time: float | None = None,
              tolerance: float | None = None) -> None:
        """Instantiate, initialize, settle the initial event and read the initial outputs.

        Parameters are those of ``FmuSlave.setup`` (times in s).
        """
        tol = next((v for v in (self._own_tolerance, tolerance, self.interface.default_tolerance)
                    if v is not None), DEFAULT_TOLERANCE)
        self.rtol = float(tol)
        if self._inputs is None:
            raise FmuError(f"FMU '{self.instance_name}': bind() must be called before setup()")
        fmu = self._fmu
        t0 = float(start_time)
        o = self._o
        o.time = self._step_start = t0
        try:
            if self._is3:
                self._log3 = fmi3_log_callback(self.instance_name)
                fmu.instantiate(logMessage=self._log3)
                self._instantiated = True
                o.c.value = fmu.component
                set_start_values(self._fmi_call, o.c, self.interface, self.parameters)
                fmu.enterInitializationMode(tolerance=tol, startTime=t0, stopTime=stop_time)
            else:
                self._callbacks = fmi2_callbacks(self.instance_name)
                fmu.instantiate(callbacks=self._callbacks)
                self._instantiated = True
                o.c.value = fmu.component
                fmu.setupExperiment(tolerance=tol, startTime=t0, stopTime=stop_time)
                set_start_values(self._fmi_call, o.c, self.interface, self.parameters)
                fmu.enterInitializationMode()
            self._ports.start()
            if self.input_names:
                self.set_inputs()
                self._last_in[:] = self._inputs
            fmu.exitInitializationMode()
            self._settle(t0)  # the initialization event (the FMU is in event mode now)
            o.read_states()
            nominal = np.ones_like(o.x)
            if self._nx:
                fmu.getNominalsOfContinuousStates(nominal.ctypes.data_as(POINTER(c_double)), self._nx)
            self._solver = Cvode(len(o.x), self._nz, o.rhs, o.roots, t0, o.x,
                                 self.rtol, self.rtol * np.abs(nominal))
        except FMICallException as exc:
            status = int(getattr(exc, "status", 3))
            self._note(status)
            raise FmiCallError(self.instance_name, exc.function, t0, status) from exc
        except (ConfigError, FmuError):
            raise
        except Exception as exc:  # FMPy's instantiate raises bare Exception
            raise FmuError(f"FMU '{self.instance_name}': setup failed: {exc}") from exc
        self._restart = False
        self.get_outputs()

    # ---- hot path -------------------------------------------------------------------
    def set_inputs(self) -> None:
        """Write the bound input buffer into the FMU (one SetReal/SetFloat64 call, and one per
        other type, converted in C)."""
        self._ports.set_inputs()

    def get_outputs(self) -> None:
        """Read the FMU outputs at its current time into the bound output buffer."""
        self._ports.get_outputs()

    def do_step(self, t: float, h: float) -> None:
        """Set the inputs, integrate over [t, t + h] (s) with every event inside, read the outputs.

        Raises
        ------
        FmiCallError
            An FMI call returned Discard, Error, Fatal or Pending.
        SolverError
            CVode failed (names the FMU, the time and CVode's message).
        FmuTerminated
            The FMU asked to terminate the simulation at an event.
        """
        if self._solver is None:
            raise FmuError(f"FMU '{self.instance_name}': setup() must be called before do_step()")
        o = self._o
        self._step_start = t
        if t != o.time:
            # t_k + h and t_{k+1} = t0 + (k + 1) h may differ in the last bit: the same instant.
            # Anything further is a jump (a rollback): the solver's history is not this trajectory.
            if abs(t - o.time) > _EPS * max(1.0, abs(t)):
                self._restart = True
            o.set_time(t)
        if self.input_names and self._discrete_input_changed():
            # the standard lets discrete inputs change in event mode only: an event at t
            self._last_in[:] = self._inputs
            self._event(t, set_inputs=True)
        elif self.input_names:
            o.indicators(previous=True)
            self.set_inputs()
            np.not_equal(self._inputs, self._last_in, out=self._changed)
            if self._changed.any():
                self._last_in[:] = self._inputs
                self._restart = True
                o.indicators()
                if o.flipped():  # the new inputs cross a switching surface: an event at t
                    self._event(t)
        self._integrate(t, t + h)
        self.get_outputs()

    def _discrete_input_changed(self) -> bool:
        if not self._has_discrete:
            return False
        np.not_equal(self._inputs, self._last_in, out=self._changed)
        np.logical_and(self._changed, self._discrete, out=self._discrete_changed)
        return bool(self._discrete_changed.any())

    def _integrate(self, t: float, t_end: float) -> None:
        solver, o = self._solver, self._o
        assert solver is not None
        near = _EPS * max(1.0, abs(t_end))
        time, same = t, 0
        while True:
            nxt = self._next_event
            time_event = nxt is not None and nxt <= t_end + near
            # a time event within `near` of t + h is handled at t + h, one in the past at once
            t_stop = t_end if not time_event or nxt >= t_end - near else max(nxt, time)  # type: ignore[operator]
            state_event = False
            if t_stop - time > near:
                if self._restart:
                    o.read_states()
                    solver.x[:] = o.x
                    self._reinit(solver, time)
                try:
                    flag, reached = solver.advance(t_stop)
                except CvodeError as exc:
                    self._raise_solver(exc, time)
                state_event = flag == CV_ROOT_RETURN
                time = reached if state_event else t_stop
                time_event = time_event and time == t_stop
                o.set_time(time)
                o.x[:] = solver.x
                o.put_states()
                same = 0
            else:  # nothing to integrate over: the FMU's states stay as they are
                time = t_stop
                o.set_time(time)
            step_event = self._completed() if self._completed_step else False
            if state_event or time_event or step_event:
                same += 1
                if same > _MAX_EVENTS:
                    raise SolverError(self.instance_name, time, t, f"more than {_MAX_EVENTS} events at one "
                                      "instant (the FMU's next event time does not advance)")
                self._event(time)
            if time == t_end:
                return

    def _reinit(self, solver: Cvode, time: float) -> None:
        try:
            solver.reinit(time)
        except CvodeError as exc:
            self._raise_solver(exc, time)
        self._restart = False

    def _raise_solver(self, exc: CvodeError, time: float) -> None:
        o = self._o
        if o.fault is not None:
            (function, status), o.fault = o.fault, None
            self._note(status)
            raise FmiCallError(self.instance_name, function, o.time, status) from exc
        raise SolverError(self.instance_name, time, self._step_start, str(exc)) from exc

    # ---- events ---------------------------------------------------------------------
    def _event(self, time: float, set_inputs: bool = False) -> None:
        """Event mode at ``time`` (s) (the inputs set there with ``set_inputs``), the discrete
        states settled, back to continuous time."""
        try:
            self._fmu.enterEventMode()
            if set_inputs:
                self.set_inputs()
            self._settle(time)
        except FMICallException as exc:
            status = int(getattr(exc, "status", 3))
            self._note(status)
            raise FmiCallError(self.instance_name, exc.function, time, status) from exc
        self._restart = True

    def _settle(self, time: float) -> None:
        """Event iteration (the FMU is in event mode), then continuous-time mode."""
        fmu = self._fmu
        update = fmu.updateDiscreteStates if self._is3 else fmu.newDiscreteStates
        needed, terminate = True, False
        while needed and not terminate:
            needed, terminate, _, _, defined, nxt = update()
        if terminate:
            fn = "fmi3UpdateDiscreteStates" if self._is3 else "fmi2NewDiscreteStates"
            raise FmuTerminated(self.instance_name, fn, self._step_start, time)
        self._next_event = float(nxt) if defined else None
        fmu.enterContinuousTimeMode()

    def _completed(self) -> bool:
        try:
            enter, terminate = self._fmu.completedIntegratorStep()
        except FMICallException as exc:
            status = int(getattr(exc, "status", 3))
            self._note(status)
            raise FmiCallError(self.instance_name, exc.function, self._o.time, status) from exc
        if terminate:
            fn = "fmi3CompletedIntegratorStep" if self._is3 else "fmi2CompletedIntegratorStep"
            raise FmuTerminated(self.instance_name, fn, self._step_start, self._o.time)
        return bool(enter)

    def _note(self, status: int) -> None:
        if status >= 3 and status != 5:
            self._failed_status = max(self._failed_status, status)

    def after_failure(self, exc: FmuError) -> FmuTerminated | None:
        """The request to end the simulation that ``exc`` is, or None for a failure."""
        if isinstance(exc, FmuTerminated):
            return exc
        if isinstance(exc, FmiCallError):
            self._note(exc.status)
        return None

    @property
    def time(self) -> float:
        """Time in s the FMU has reached."""
        return self._o.time

    # ---- FMU state ------------------------------------------------------------------
    def get_state(self, into: c_void_p | None = None) -> c_void_p:
        """Snapshot the FMU state (reusing ``into`` when given); see ``FmuSlave.get_state``."""
        if not self.can_rollback:
            raise FmuError(f"FMU '{self.instance_name}' cannot get and set its state")
        handle = into if into is not None else c_void_p()
        status = self._o.fn["getst"](self._o.c, byref(handle))
        if status:
            self._o.status(status, "getst", self._o.time)
        self._states[id(handle)] = (handle, self._o.time, self._next_event)
        return handle

    def set_state(self, handle: c_void_p) -> None:
        """Restore a state from :meth:`get_state` (time and next time event too)."""
        status = self._o.fn["setst"](self._o.c, handle)
        if status:
            self._o.status(status, "setst", self._o.time)
        entry = self._states.get(id(handle))
        if entry is not None:
            self._o.time, self._next_event = entry[1], entry[2]
        self._restart = True  # CVode's history belongs to the abandoned trajectory

    def free_state(self, handle: c_void_p) -> None:
        """Release a state handle."""
        if self._states.pop(id(handle), None) is None or not handle:
            return
        status = self._o.fn["freest"](self._o.c, byref(handle))
        if status:
            self._o.status(status, "freest", self._o.time)

    def terminate(self) -> None:
        """Terminate, free the instance and unload the library; idempotent.

        After Error only the instance is freed, after Fatal no FMI call is made (as
        ``FmuSlave.terminate``).
        """
        if not self._loaded:
            return
        try:
            if self._solver is not None:
                self._solver.free()
            fmu = self._fmu
            release_instance(self, [entry[0] for entry in self._states.values()], fmu.terminate,
                             fmu.freeInstance, fmu.freeLibrary)
        finally:
            self._solver = None
            self._ports.stop()
            self._instantiated = False
            self._loaded = False
            self._states.clear()

    def __enter__(self) -> ModelExchangeSlave:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.terminate()

    def __repr__(self) -> str:
        return f"ModelExchangeSlave({self.instance_name!r}, {self.model_name!r}, FMI {self.fmi_version})"
