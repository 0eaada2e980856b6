"""CVode (SUNDIALS, the build that ships inside FMPy) for one Model Exchange FMU.

FMPy's own ``CVodeSolver`` raises bare exceptions, swallows a failing FMI call
inside its right-hand side (an exception in a ctypes callback is printed and
ignored) and never sets a stop time, so it integrates past the end of a
communication step.  :class:`Cvode` drives the same library functions with a
stop time at every segment end, reports the failing call or CVode's own message,
and keeps its state vector as a NumPy view (no per-step allocation).
"""

from __future__ import annotations

from collections.abc import Callable
from ctypes import POINTER, byref, c_char_p, c_double, c_int, c_long, c_void_p
from typing import Any

import numpy as np

# CVode flags (cvode.h) by value, for messages
_FLAGS = {-1: "CV_TOO_MUCH_WORK", -2: "CV_TOO_MUCH_ACC", -3: "CV_ERR_FAILURE", -4: "CV_CONV_FAILURE",
          -5: "CV_LINIT_FAIL", -6: "CV_LSETUP_FAIL", -7: "CV_LSOLVE_FAIL", -8: "CV_RHSFUNC_FAIL",
          -9: "CV_FIRST_RHSFUNC_ERR", -10: "CV_REPTD_RHSFUNC_ERR", -11: "CV_UNREC_RHSFUNC_ERR",
          -12: "CV_RTFUNC_FAIL", -22: "CV_ILL_INPUT", -27: "CV_TOO_CLOSE"}
CV_ROOT_RETURN = 2
MAX_STEPS = 100_000  # internal steps per segment before CV_TOO_MUCH_WORK (FMPy: 500)

# (t, y data, ydot / g data) -> 0 ok, > 0 recoverable (retry a smaller step), < 0 fatal
Callback = Callable[[float, Any, Any], int]


class CvodeError(RuntimeError):
    """CVode returned a negative flag; ``flag`` its value, ``text`` what it said."""

    def __init__(self, flag: int, text: str) -> None:
        self.flag = flag
        self.text = text
        super().__init__(f"{_FLAGS.get(flag, 'flag')} ({flag}){': ' + text if text else ''}")


class Cvode:
    """BDF integration with dense direct linear solver and root finding.

    Parameters
    ----------
    nx : int
        Number of states (>= 1; a model without states passes a dummy one).
    nz : int
        Number of root functions (event indicators).
    rhs : callable
        ``rhs(t, y, ydot)`` with ctypes ``double*`` to the state and the derivative.
    roots : callable
        ``roots(t, y, g)``: writes ``nz`` root function values to ``g``.
    t0 : float
        Initial time in s.
    x0 : ndarray, shape (nx,)
        Initial state.
    rtol : float
        Relative tolerance.
    atol : ndarray, shape (nx,)
        Absolute tolerance per state (in the state's unit).
    """

    def __init__(self, nx: int, nz: int, rhs: Callback, roots: Callback, t0: float,
                 x0: np.ndarray, rtol: float, atol: np.ndarray) -> None:
        from fmpy.sundials import (CVRhsFn, CVRootFn, CVode as cvode_step, CVodeCreate,
                                   CVodeGetRootInfo, CVodeInit, CVodeReInit, CVodeRootInit,
                                   CVodeSetLinearSolver, CVodeSetMaxNumSteps, CVodeSetNoInactiveRootWarn,
                                   CVodeSVtolerances, CV_BDF, CV_NORMAL, N_VNew_Serial, NV_DATA_S,
                                   SUN_COMM_NULL, SUNContext, SUNContext_Create, SUNContext_PushErrHandler,
                                   SUNDenseMatrix, SUNErrHandlerFn, SUNLinSol_Dense)
        from fmpy.sundials.libraries import sundials_cvode

        self.nx, self.nz = nx, nz
        self.text = ""
        self._rhs_user, self._roots_user = rhs, roots
        self._data = NV_DATA_S
        self._ctx = SUNContext()
        _ok(SUNContext_Create(SUN_COMM_NULL, byref(self._ctx)), "SUNContext_Create")
        self._x = N_VNew_Serial(nx, self._ctx)
        self._atol = N_VNew_Serial(nx, self._ctx)
        self.x = np.ctypeslib.as_array(NV_DATA_S(self._x), (nx,))
        self.x[:] = x0
        np.ctypeslib.as_array(NV_DATA_S(self._atol), (nx,))[:] = atol
        self._mem = CVodeCreate(CV_BDF, self._ctx)
        self._rhs = CVRhsFn(self._rhs_cb)  # kept: the library holds only the pointer
        self._roots = CVRootFn(self._roots_cb)
        self._err = SUNErrHandlerFn(self._err_cb)
        _ok(CVodeInit(self._mem, self._rhs, t0, self._x), "CVodeInit")
        _ok(CVodeSVtolerances(self._mem, rtol, self._atol), "CVodeSVtolerances")
        _ok(CVodeRootInit(self._mem, nz, self._roots), "CVodeRootInit")
        self._A = SUNDenseMatrix(nx, nx, self._ctx)
        self._LS = SUNLinSol_Dense(self._x, self._A, self._ctx)
        _ok(CVodeSetLinearSolver(self._mem, self._LS, self._A), "CVodeSetLinearSolver")
        _ok(CVodeSetMaxNumSteps(self._mem, c_long(MAX_STEPS)), "CVodeSetMaxNumSteps")
        _ok(CVodeSetNoInactiveRootWarn(self._mem), "CVodeSetNoInactiveRootWarn")
        _ok(SUNContext_PushErrHandler(self._ctx, self._err, None), "SUNContext_PushErrHandler")
        # not bound by FMPy; a fresh function object with its own argtypes
        self._set_stop = sundials_cvode["CVodeSetStopTime"]
        self._set_stop.argtypes = [c_void_p, c_double]
        self._set_stop.restype = c_int
        self._step, self._reinit, self._root_info = cvode_step, CVodeReInit, CVodeGetRootInfo
        self._normal = CV_NORMAL
        self._tret = c_double(0.0)
        self._tret_ref = byref(self._tret)
        self.root_info = np.zeros(max(nz, 1), dtype=np.int32)
        self._root_ptr = self.root_info.ctypes.data_as(POINTER(c_int))

    # the library calls these; a Python exception would be printed and ignored there
    def _rhs_cb(self, t: float, y: Any, ydot: Any, user: Any) -> int:
        return self._rhs_user(t, self._data(y), self._data(ydot))

    def _roots_cb(self, t: float, y: Any, g: Any, user: Any) -> int:
        return self._roots_user(t, self._data(y), g)

    def _err_cb(self, line: int, func: c_char_p, file: c_char_p, msg: c_char_p, code: int,
                user: Any, ctx: Any) -> None:
        self.text = f"{msg.decode(errors='replace') if msg else ''} (in {func.decode() if func else '?'})"

    def reinit(self, t: float) -> None:
        """Restart at time t (s) from the values in :attr:`x` (after an event or a jump)."""
        _ok(self._reinit(self._mem, t, self._x), "CVodeReInit")

    def advance(self, t_stop: float) -> tuple[int, float]:
        """Integrate up to ``t_stop`` (s, never past it) or to the first root before it.

        Returns
        -------
        (flag, t) : (int, float)
            CVode's flag (:data:`CV_ROOT_RETURN`: a root, see :attr:`root_info`) and the
            time reached in s; :attr:`x` holds the state there.

        Raises
        ------
        CvodeError
            A negative flag (with CVode's message).
        """
        self.text = ""
        _ok(self._set_stop(self._mem, t_stop), "CVodeSetStopTime")
        flag = self._step(self._mem, t_stop, self._x, self._tret_ref, self._normal)
        if flag < 0:
            raise CvodeError(flag, self.text)
        if flag == CV_ROOT_RETURN:
            _ok(self._root_info(self._mem, self._root_ptr), "CVodeGetRootInfo")
        return flag, self._tret.value

    def free(self) -> None:
        """Release the solver memory (idempotent)."""
        if self._mem:
            from fmpy.sundials import CVodeFree

            CVodeFree(byref(c_void_p(self._mem)))
            self._mem = None

    def __del__(self) -> None:
        try:
            self.free()
        except Exception:  # interpreter shutdown: the library may be gone
            pass


def _ok(status: int, function: str) -> None:
    if status != 0:
        raise CvodeError(status, f"{function} failed")
