"""One loaded binary per extracted FMU per process, shared by every instance of it.

FMPy's ``FMU2Slave``/``FMU3Slave`` constructor loads the library and wraps every FMI
function in an inspect-built Python wrapper: about 6 ms, paid once per instance when
each :class:`~cosim.fmi.FmuSlave` made its own. An :class:`FmuLibrary` is made once per
extracted FMU (the folder is named by the FMU's hash) and Co-Simulation interface in a
process; its instances share the loaded binary and one table of raw ctypes function
objects. Each instance still gets its own ``fmi2Instantiate`` /
``fmi3InstantiateCoSimulation`` (its own component pointer), start values and state;
the life-cycle calls below take the component and check the status themselves, so
creating and setting up an instance costs a few ctypes calls, not milliseconds.

The library stays loaded until the process ends (an instance's end frees the instance
only): a binary that another instance of this process may use is never unloaded
under it.
"""

from __future__ import annotations

import logging
import threading
from ctypes import byref, c_bool, c_double, c_int, c_size_t, c_void_p
from pathlib import Path
from typing import Any

from fmpy.fmi2 import FMU2Slave, fmi2CoSimulation
from fmpy.fmi3 import FMU3Slave, fmi3IntermediateUpdateCallback

from cosim.errors import FmiCallError, FmuError

from .callbacks import shared_fmi2_callbacks, shared_fmi3_log_callback
from .description import FmuInterface

log = logging.getLogger(__name__)

_LIBRARIES: dict[tuple[str, str], "FmuLibrary"] = {}
_LOCK = threading.Lock()


class SetupCallFailed(Exception):
    """A life-cycle call returned a status above Warning (turned into FmiCallError by the caller,
    who knows the time of the call)."""

    def __init__(self, function: str, status: int) -> None:
        super().__init__(f"{function} returned status {status}")
        self.function = function
        self.status = status


class FmuLibrary:
    """The loaded binary of one extracted Co-Simulation FMU, and its raw FMI functions.

    Parameters
    ----------
    unzip : Path
        The extracted FMU.
    itf : FmuInterface
        Its Co-Simulation interface (identifier, token, version).
    once_per_process : bool
        The FMU declares ``canBeInstantiatedOnlyOncePerProcess``.

    Attributes
    ----------
    instantiated : int
        Instances made from this library in this process so far.
    """

    def __init__(self, unzip: Path, itf: FmuInterface, once_per_process: bool) -> None:
        self.unzip = unzip
        self.is3 = itf.fmi_version == "3.0"
        self.model_name = itf.model_name
        self.once_per_process = once_per_process
        self.instantiated = 0
        cls = FMU3Slave if self.is3 else FMU2Slave
        # FMPy loads the binary (changing into its folder, as some binaries need) once;
        # its wrapper object is never used for calls
        self._loader = cls(guid=itf.token, unzipDirectory=str(unzip), modelIdentifier=itf.model_identifier,
                           instanceName=itf.model_identifier)
        self.dll = self._loader.dll
        self._token = itf.token.encode("utf-8")
        self._resources = ((str(unzip / "resources") + "/") if self.is3 else
                           (unzip / "resources").as_uri()).encode("utf-8")
        self._fns: dict[str, Any] = {}
        #: what FmuSlave.bind derives from a port list (value references, typed groups), by port list
        self.plans: dict[tuple[Any, ...], Any] = {}
        void = {"fmi2FreeInstance", "fmi3FreeInstance"}
        pointer = {"fmi2Instantiate", "fmi3InstantiateCoSimulation"}
        for name in void | pointer:
            if hasattr(self.dll, name):
                fn = self.dll[name]
                fn.restype = None if name in void else c_void_p
                self._fns[name] = fn

    def __getitem__(self, name: str) -> Any:
        """The raw function object ``name`` (no ``argtypes``: every argument must already be a
        ctypes object of the exact C type), one per library."""
        fn = self._fns.get(name)
        if fn is None:
            fn = self._fns[name] = self.dll[name]
        return fn

    def instantiate(self, instance_name: str, once_message: str) -> int:
        """A new instance (its component pointer), with the shared logger of ``instance_name``.

        Raises
        ------
        FmuError
            The FMU returned no instance, or it may be instantiated only once per process
            and was already (``once_message`` says so).
        """
        if self.once_per_process and self.instantiated:
            raise FmuError(once_message)
        name = instance_name.encode("utf-8")
        if self.is3:
            c = self["fmi3InstantiateCoSimulation"](
                name, self._token, self._resources, c_bool(False), c_bool(False), c_bool(False),
                c_bool(False), None, c_size_t(0), None, shared_fmi3_log_callback(instance_name),
                fmi3IntermediateUpdateCallback())
        else:
            c = self["fmi2Instantiate"](name, c_int(fmi2CoSimulation), self._token, self._resources,
                                        byref(shared_fmi2_callbacks(instance_name)), c_int(0), c_int(0))
        self.instantiated += 1
        if not c:
            raise FmuError(f"FMU '{instance_name}': setup failed: Failed to instantiate "
                           f"{'FMU' if self.is3 else 'model'}")
        return int(c)

    def call(self, function: str, *args: Any) -> int:
        """Call ``function``; raise :class:`SetupCallFailed` above Warning (as FMPy did)."""
        status = self[function](*args)
        if status > 1:
            raise SetupCallFailed(function, status)
        return status

    def initialize(self, c: c_void_p, tolerance: float | None, start: float, stop: float | None) -> None:
        """``fmi2SetupExperiment`` (FMI 2.0; FMI 3.0: :meth:`enter_initialization`)."""
        self.call("fmi2SetupExperiment", c, c_int(tolerance is not None), c_double(tolerance or 0.0),
                  c_double(start), c_int(stop is not None), c_double(0.0 if stop is None else stop))

    def enter_initialization(self, c: c_void_p, tolerance: float | None, start: float,
                             stop: float | None) -> None:
        """Enter initialization mode (FMI 3.0 with the experiment's tolerance and times)."""
        if self.is3:
            self.call("fmi3EnterInitializationMode", c, c_bool(tolerance is not None), c_double(tolerance or 0.0),
                      c_double(start), c_bool(stop is not None), c_double(0.0 if stop is None else stop))
        else:
            self.call("fmi2EnterInitializationMode", c)

    def exit_initialization(self, c: c_void_p) -> None:
        self.call("fmi3ExitInitializationMode" if self.is3 else "fmi2ExitInitializationMode", c)

    def terminate(self, c: c_void_p) -> None:
        self.call("fmi3Terminate" if self.is3 else "fmi2Terminate", c)

    def free_instance(self, c: c_void_p) -> None:
        self["fmi3FreeInstance" if self.is3 else "fmi2FreeInstance"](c)

    def fmi2_status(self, c: c_void_p, kind: int, real: bool) -> float | bool:
        """``fmi2GetRealStatus`` / ``fmi2GetBooleanStatus`` of ``kind``; SetupCallFailed above Warning."""
        value = c_double() if real else c_int()
        self.call("fmi2GetRealStatus" if real else "fmi2GetBooleanStatus", c, c_int(kind), byref(value))
        return float(value.value) if real else bool(value.value)


def shared_library(unzip: Path, itf: FmuInterface, once_per_process: bool, instance_name: str) -> FmuLibrary:
    """The process's :class:`FmuLibrary` of the extracted FMU ``unzip`` (made on first use).

    Raises
    ------
    FmuError
        The library cannot be loaded (message names the instance and FMPy's reason).
    """
    key = (str(unzip), itf.model_identifier)
    lib = _LIBRARIES.get(key)
    if lib is not None:
        return lib
    with _LOCK:
        lib = _LIBRARIES.get(key)
        if lib is None:
            try:
                lib = FmuLibrary(unzip, itf, once_per_process)
            except Exception as exc:  # FMPy raises bare Exception for load failures
                raise FmuError(f"FMU '{instance_name}': cannot load library: {exc}") from exc
            _LIBRARIES[key] = lib
    return lib
