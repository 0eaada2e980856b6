"""Advance every FMU of a system by one communication step with one ctypes call.

Each Python-to-C crossing costs about 0.3–0.5 µs, far more than the FMI calls
themselves; a communication step of N FMUs needs 3N of them (SetReal, DoStep,
GetReal). :class:`FmuStepper` hands the function pointers, instance pointers,
value references and bound buffers of all FMUs to a small C routine
(``csrc/stepper.c``, compiled with the FMU toolchain on first use and cached by
its source hash) that makes all 3N calls in one crossing: set every FMU's inputs,
step every FMU, read every FMU's outputs. It is the only path in cosim that
calls doStep; its outcome is interpreted by :func:`cosim.fmi.status.check_status`.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import tempfile
from ctypes import POINTER, Structure, byref, c_double, c_int, c_int32, c_uint, c_uint64, c_void_p
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cosim.errors import CosimError
from cosim.fmi.build import compile_shared
from cosim.fmi.locations import cache_dir
from cosim.fmi.status import check_status

if TYPE_CHECKING:
    from cosim.fmi.slave import FmuSlave

_SOURCE = Path(__file__).with_name("csrc") / "stepper.c"
_LIB: ctypes.CDLL | None = None


class _CosimFmu(Structure):
    _fields_ = [
        ("version", c_int32), ("pad", c_int32), ("component", c_void_p),
        ("set_fn", c_void_p), ("step_fn", c_void_p), ("get_fn", c_void_p),
        ("in_vr", POINTER(c_uint)), ("in_values", c_void_p), ("n_in", c_uint64),
        ("out_vr", POINTER(c_uint)), ("out_values", c_void_p), ("n_out", c_uint64),
        ("t_cell", POINTER(c_double)), ("h_cell", POINTER(c_double)),
    ]


class _Outcome(Structure):
    """``CosimOutcome`` of csrc/stepper.c: the reported call's status and doStep flags."""

    _fields_ = [("status", c_int32), ("flags", c_int32), ("last_time", c_double)]


class _MemberOutcome(Structure):
    """``CosimMemberOutcome`` of csrc/stepper.c: one member's reported call."""

    _fields_ = [("where", c_int32), ("status", c_int32), ("flags", c_int32), ("pad", c_int32),
                ("last_time", c_double)]


def _library() -> ctypes.CDLL:
    """The compiled stepper (built once per source hash, atomically)."""
    global _LIB
    if _LIB is not None:
        return _LIB
    code = _SOURCE.read_bytes()
    digest = hashlib.sha256(code + os.environ.get("CC", "gcc").encode()).hexdigest()[:16]
    out_dir = cache_dir() / "builds"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"stepper-{digest}.so"
    if not target.is_file():
        fd, tmp = tempfile.mkstemp(prefix=".stepper-", suffix=".so", dir=out_dir)
        os.close(fd)
        try:
            compile_shared([_SOURCE], [], Path(tmp), "cosim stepper")
            os.replace(tmp, target)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    lib = ctypes.CDLL(str(target))
    lib.cosim_advance.restype = c_int
    lib.cosim_advance_grid.restype = c_int
    lib.cosim_advance_members.restype = c_int
    _LIB = lib
    return lib


def _fn_address(fn: object) -> int:
    return ctypes.cast(fn, c_void_p).value  # type: ignore[arg-type]


class FmuStepper:
    """One-call advance of several set-up, bound FMUs.

    Parameters
    ----------
    slaves : list of FmuSlave or ModelExchangeSlave
        Already bound and set up (instance pointers exist). Model Exchange slaves
        (``model_exchange`` true) are advanced by their own ``do_step`` after the C call
        (a Jacobi step: the order among FMUs does not matter).
    """

    def __init__(self, slaves: list[FmuSlave]) -> None:
        self.slaves = list(slaves)
        self._me = [s for s in self.slaves if getattr(s, "model_exchange", False)]
        cs = [s for s in self.slaves if not getattr(s, "model_exchange", False)]
        self._n = len(cs)
        self._array = (_CosimFmu * max(self._n, 1))()
        self._paths = [s.fast_path() for s in cs]
        for rec, fp in zip(self._array, self._paths):
            _fill(rec, fp)
        self._fn = _library().cosim_advance
        self._outcome = _Outcome()
        self._status_ref = byref(self._outcome)
        self._t = c_double(0.0)
        self._h = c_double(0.0)

    def start_grid(self, t0: float, step: float) -> None:
        """Fix the grid used by :meth:`advance_grid`: t_k = t0 + k * step (s)."""
        self._t0 = c_double(t0)
        self._H = c_double(step)
        self._grid_args = (self._array, self._n, byref(self._t0), byref(self._H))
        self._grid_fn = _library().cosim_advance_grid

    def advance_grid(self, k: int) -> None:
        """Advance every FMU over grid step k, [t0 + k H, t0 + (k + 1) H]."""
        where = self._grid_fn(*self._grid_args, k, self._status_ref) if self._n else -1
        if where >= 0:
            self._raise(where, self._t0.value + k * self._H.value)
        for s in self._me:
            s.do_step(self._t0.value + k * self._H.value, self._H.value)

    def advance(self, t: float, h: float) -> None:
        """Set inputs of, step and read outputs of every FMU over [t, t + h] (s)."""
        self._t.value = t
        self._h.value = h
        where = self._fn(self._array, self._n, self._t, self._h, self._status_ref) if self._n else -1
        if where >= 0:
            self._raise(where, t)
        for s in self._me:
            s.do_step(t, h)

    def _raise(self, where: int, t: float) -> None:
        """Interpret the call the C stepper reported (raises unless it was a Warning)."""
        fp = self._paths[where // 4]
        function = (fp.set_name, fp.step_name, fp.get_name)[where % 4]
        out = self._outcome
        check_status(fp.instance_name, function, t, int(out.status), int(out.flags), float(out.last_time))


def _fill(rec: _CosimFmu, fp: object) -> None:
    rec.version = fp.version
    rec.component = fp.component
    rec.set_fn = _fn_address(fp.set_fn)
    rec.step_fn = _fn_address(fp.step_fn)
    rec.get_fn = _fn_address(fp.get_fn)
    rec.in_vr = fp.in_vr
    rec.in_values = fp.inputs.ctypes.data
    rec.n_in = fp.inputs.size
    rec.out_vr = fp.out_vr
    rec.out_values = fp.outputs.ctypes.data
    rec.n_out = fp.outputs.size
    rec.t_cell = ctypes.pointer(fp.t_cell)
    rec.h_cell = ctypes.pointer(fp.h_cell)


class EnsembleStepper:
    """One-call advance of the FMUs of every member of an ensemble.

    Member m's FMUs are advanced exactly as :class:`FmuStepper` advances one system
    (set all, step all, read all), so each instance sees the calls of the one-run
    path; a member whose call fails is reported alone and the others go on.

    Parameters
    ----------
    members : list of (list of FmuSlave or None)
        N members, each the same number F of set-up, bound FMUs, in the same order;
        None for a member that failed before the first step (never called).

    Attributes
    ----------
    active : ndarray of uint8, shape (N,)
        Members still running; the stepper skips a member whose entry is 0.
    """

    def __init__(self, members: list[list[FmuSlave] | None]) -> None:
        self.n = len(members)
        self.per_member = F = max((len(m) for m in members if m is not None), default=0)
        if any(m is not None and len(m) != F for m in members):
            raise ValueError("every member needs the same number of FMUs")
        self._array = (_CosimFmu * max(self.n * F, 1))()
        self._paths = [[s.fast_path() for s in m] if m is not None else [] for m in members]
        for m, paths in enumerate(self._paths):
            for f, fp in enumerate(paths):
                _fill(self._array[m * F + f], fp)
        self.active = np.array([m is not None for m in members], dtype=np.uint8)
        self._outs = (_MemberOutcome * max(self.n, 1))()
        self._fn = _library().cosim_advance_members
        self._args = (self._array, self.n, self.per_member,
                      self.active.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)))

    def advance(self, t: float, h: float) -> list[tuple[int, CosimError]]:
        """Advance every active member over [t, t + h] (s).

        Returns
        -------
        list of (int, CosimError)
            The members whose call failed (or asked to stop), with the typed error
            the one-run path raises; empty when all went on. A Warning is logged.
        """
        reported = self._fn(*self._args, c_double(t), c_double(h), self._outs)
        if not reported:
            return []
        failed: list[tuple[int, CosimError]] = []
        for m in range(self.n):
            out = self._outs[m]
            if not self.active[m] or out.where < 0:
                continue
            where = int(out.where)
            out.where = -1
            fp = self._paths[m][where // 4]
            function = (fp.set_name, fp.step_name, fp.get_name)[where % 4]
            try:
                check_status(fp.instance_name, function, t, int(out.status), int(out.flags),
                             float(out.last_time))
            except CosimError as exc:
                failed.append((m, exc))
        return failed
