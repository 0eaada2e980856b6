"""The raw FMI calls that integrating a Model Exchange FMU makes many times per step.

Time, continuous states, derivatives and event indicators go straight to the C
function pointers (fresh handles without ``argtypes``, arguments prepared once),
as :class:`~cosim.fmi.slave.FmuSlave` does for SetReal/GetReal; FMPy's wrappers
would cost microseconds per call inside CVode's right-hand side.
"""

from __future__ import annotations

from collections.abc import Callable
from ctypes import POINTER, c_double, c_size_t, c_void_p
from typing import Any

import numpy as np

from .status import check_status


def function_names(is3: bool) -> dict[str, str]:
    """FMI function name by role, for FMI 3.0 (``is3``) or 2.0."""
    p = "fmi3" if is3 else "fmi2"
    return {"set": "fmi3SetFloat64" if is3 else "fmi2SetReal",
            "get": "fmi3GetFloat64" if is3 else "fmi2GetReal",
            "time": f"{p}SetTime", "set_x": f"{p}SetContinuousStates",
            "dx": "fmi3GetContinuousStateDerivatives" if is3 else "fmi2GetDerivatives",
            "z": f"{p}GetEventIndicators", "get_x": f"{p}GetContinuousStates",
            "getst": "fmi3GetFMUState" if is3 else "fmi2GetFMUstate",
            "setst": "fmi3SetFMUState" if is3 else "fmi2SetFMUstate",
            "freest": "fmi3FreeFMUState" if is3 else "fmi2FreeFMUstate"}


class OdeCalls:
    """Time, states and event indicators of one instantiated Model Exchange FMU.

    Parameters
    ----------
    dll : ctypes.CDLL
        The FMU's library (FMPy's ``fmu.dll``).
    is3 : bool
        FMI 3.0 (else 2.0).
    instance_name : str
        For messages.
    nx, nz : int
        Numbers of continuous states and event indicators.
    rollback : bool
        Bind the FMU state functions too (``canGetAndSetFMUstate``).
    note : callable
        ``note(status)``: told of every status above Warning (the state machine).

    Attributes
    ----------
    x : ndarray, shape (max(nx, 1),)
        States as last read or to be written (a model without states has a dummy one).
    z, z_prev : ndarray, shape (max(nz, 1),)
        Event indicators now and before the last change of inputs.
    fault : (str, int) or None
        The FMI call and status that failed inside a CVode callback.
    """

    def __init__(self, dll: Any, is3: bool, instance_name: str, nx: int, nz: int, rollback: bool,
                 note: Callable[[int], None]) -> None:
        self.names = function_names(is3)
        self.fn = {k: dll[n] for k, n in self.names.items()
                   if k not in ("getst", "setst", "freest") or rollback}
        self.instance_name = instance_name
        self.nx, self.nz = nx, nz
        self.c = c_void_p()
        self.time = 0.0
        self._note = note
        self._t_arg = c_double(0.0)  # the time argument of fmiXSetTime, reused
        self._nx_arg, self._nz_arg = c_size_t(nx), c_size_t(nz)
        self.x = np.zeros(max(nx, 1))
        self._x_ptr = self.x.ctypes.data_as(POINTER(c_double))
        self.z = np.zeros(max(nz, 1))
        self.z_prev = np.zeros_like(self.z)
        self._z_ptr = self.z.ctypes.data_as(POINTER(c_double))
        self._z_prev_ptr = self.z_prev.ctypes.data_as(POINTER(c_double))
        self.fault: tuple[str, int] | None = None

    def status(self, status: int, key: str, time: float) -> None:
        """Raise (or log) the outcome of the call ``key`` at ``time`` (s)."""
        if status >= 3 and status != 5:
            self._note(status)
        check_status(self.instance_name, self.names[key], time, status)

    def set_time(self, t: float) -> None:
        """``fmiXSetTime(t)``, t in s."""
        self.time = t
        self._t_arg.value = t
        status = self.fn["time"](self.c, self._t_arg)
        if status:
            self.status(status, "time", t)

    def read_states(self) -> None:
        """The FMU's continuous states into :attr:`x`."""
        if self.nx:
            status = self.fn["get_x"](self.c, self._x_ptr, self._nx_arg)
            if status:
                self.status(status, "get_x", self.time)
        else:
            self.x[:] = 1.0

    def put_states(self) -> None:
        """:attr:`x` into the FMU."""
        if self.nx:
            status = self.fn["set_x"](self.c, self._x_ptr, self._nx_arg)
            if status:
                self.status(status, "set_x", self.time)

    def indicators(self, previous: bool = False) -> None:
        """The event indicators into :attr:`z` (or :attr:`z_prev`)."""
        if self.nz:
            status = self.fn["z"](self.c, self._z_prev_ptr if previous else self._z_ptr, self._nz_arg)
            if status:
                self.status(status, "z", self.time)

    def flipped(self) -> bool:
        """True when an event indicator has another sign in :attr:`z` than in :attr:`z_prev`."""
        n = self.nz
        return bool(n) and bool(np.any(np.signbit(self.z[:n]) != np.signbit(self.z_prev[:n])))

    # CVode's callbacks; ctypes pointers to CVode's vectors. 0 ok, 1 retry smaller, -1 fail
    def rhs(self, t: float, y: Any, ydot: Any) -> int:
        """Derivatives at (t, y) into ydot."""
        if not self.nx:
            ydot[0] = 0.0
            return 0
        fn, c = self.fn, self.c
        self._t_arg.value = t
        status = fn["time"](c, self._t_arg)
        if status > 1:
            return self._failed("time", status)
        status = fn["set_x"](c, y, self._nx_arg)
        if status > 1:
            return self._failed("set_x", status)
        status = fn["dx"](c, ydot, self._nx_arg)
        if status > 1:
            return self._failed("dx", status)
        return 0

    def roots(self, t: float, y: Any, g: Any) -> int:
        """Event indicators at (t, y) into g."""
        fn, c = self.fn, self.c
        self._t_arg.value = t
        status = fn["time"](c, self._t_arg)
        if status > 1:
            return self._failed("time", status)
        if self.nx:
            status = fn["set_x"](c, y, self._nx_arg)
            if status > 1:
                return self._failed("set_x", status)
        status = fn["z"](c, g, self._nz_arg)
        if status > 1:
            return self._failed("z", status)
        return 0

    def _failed(self, key: str, status: int) -> int:
        self.fault = (self.names[key], status)
        return 1 if status == 2 else -1  # Discard: CVode retries with a smaller step
