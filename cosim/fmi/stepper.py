"""Advance every FMU of a system by one communication step with one call into C.

Each Python-to-C crossing costs about 0.3–0.5 µs, far more than the FMI calls
themselves; a communication step of N FMUs needs 3N of them (SetReal, DoStep,
GetReal). :class:`FmuStepper` hands the function pointers, instance pointers,
value references and bound buffers of all FMUs to a small C routine
(``csrc/stepper.c``, compiled with the FMU toolchain on first use and cached by
its source hash) that makes all 3N calls in one crossing: set every FMU's inputs,
step every FMU, read every FMU's outputs. It is the only path in cosim that
calls doStep; its outcome is interpreted by :func:`cosim.fmi.status.check_status`.
The stepping entry points of every communication step are called through
``csrc/stepper_call.c``, a CPython extension that takes a plan of addresses made once
(a call costs about 0.1 µs instead of ctypes' 1.5-2 µs); the rest goes through ctypes.

Ports of other types than Float64 (and recorded variables that are no ports) are
*typed groups* of the FMU's record (:class:`TypedGroup`): the C code converts
between the float64 port buffers and a typed scratch buffer at the FMU boundary
(see ``csrc/stepper.c`` for the rounding rule of integer and Boolean inputs).
"""

from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, byref, c_double, c_int, c_int32, c_uint, c_uint64, c_void_p
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from cosim.errors import CosimError, FmuError
from cosim.native import cached_library, extension_module
from cosim.fmi.status import check_status

if TYPE_CHECKING:
    from cosim.fmi.slave import FmuSlave

_SOURCE = Path(__file__).with_name("csrc") / "stepper.c"
_LIB: ctypes.CDLL | None = None


RANGE = 100  # COSIM_RANGE of csrc/stepper.c: an input value does not fit its variable's type


class _CosimGroup(Structure):
    """``CosimGroup`` of csrc/stepper.c: one typed setter or getter call and its conversion."""

    _fields_ = [("kind", c_int32), ("pad", c_int32), ("fn", c_void_p), ("vr", POINTER(c_uint)),
                ("n_vr", c_uint64), ("n_values", c_uint64), ("pos", POINTER(ctypes.c_uint32)),
                ("scratch", c_void_p)]


class _CosimFmu(Structure):
    """``CosimFmu`` of csrc/stepper.c: everything one FMU's step needs, by pointer."""

    _fields_ = [
        ("version", c_int32), ("pad", c_int32), ("component", c_void_p),
        ("set_fn", c_void_p), ("step_fn", c_void_p), ("get_fn", c_void_p),
        ("in_vr", POINTER(c_uint)), ("in_values", c_void_p), ("n_in", c_uint64),
        ("out_vr", POINTER(c_uint)), ("out_values", c_void_p), ("n_out", c_uint64),
        ("t_cell", c_void_p), ("h_cell", c_void_p),  # double *, kept alive by the FastPath
        ("in_groups", POINTER(_CosimGroup)), ("n_in_groups", c_uint64),
        ("out_groups", POINTER(_CosimGroup)), ("n_out_groups", c_uint64),
    ]



# _CosimFmu as a numpy record (pointers as uint64), to fill many records at once
_RECORD = np.dtype({"names": [name for name, _ in _CosimFmu._fields_],
                    "formats": [np.int32 if ctype is c_int32 else np.uint64 for _, ctype in _CosimFmu._fields_],
                    "offsets": [getattr(_CosimFmu, name).offset for name, _ in _CosimFmu._fields_],
                    "itemsize": ctypes.sizeof(_CosimFmu)})


class _Outcome(Structure):
    """``CosimOutcome`` of csrc/stepper.c: the reported call's status and doStep flags."""

    _fields_ = [("status", c_int32), ("flags", c_int32), ("last_time", c_double),
                ("group", c_int32), ("element", c_int32)]



class _MemberOutcome(Structure):
    """``CosimMemberOutcome`` of csrc/stepper.c: one member's reported call."""

    _fields_ = [("where", c_int32), ("status", c_int32), ("flags", c_int32), ("group", c_int32),
                ("last_time", c_double), ("element", c_int32), ("pad", c_int32)]


def _library() -> ctypes.CDLL:
    """The compiled stepper (built once per source hash, atomically)."""
    global _LIB
    if _LIB is not None:
        return _LIB
    target = cached_library(_SOURCE, "stepper", "cosim stepper", error=FmuError)
    lib = ctypes.CDLL(str(target))
    lib.cosim_advance.restype = c_int
    lib.cosim_advance_grid.restype = c_int
    lib.cosim_advance_members.restype = c_int
    lib.cosim_advance_members_at.restype = c_int
    lib.cosim_set_inputs.restype = c_int
    lib.cosim_get_outputs.restype = c_int
    lib.cosim_set_log_target.restype = None
    _LIB = lib
    return lib


_CALL_SOURCE = Path(__file__).with_name("csrc") / "stepper_call.c"
_CALL: ModuleType | None = None


def _caller() -> ModuleType:
    """``csrc/stepper_call.c``: the stepper's entry points called through a plan of addresses
    (a CPython extension call costs about 0.1 µs; a ctypes call of five to seven arguments
    1.5-2 µs, more than the doStep of ten small FMUs)."""
    global _CALL
    if _CALL is None:
        _CALL = extension_module(_CALL_SOURCE, "_stepper_call", "cosim stepper call", error=FmuError)
    return _CALL


def _plan(*addresses: int) -> bytes:
    """The plan of a stepper_call function: its addresses and counts as uint64, in order.

    Every address must stay valid while the plan is used: the stepper that makes a plan
    keeps the objects behind it."""
    return np.array(addresses, dtype=np.uint64).tobytes()


_ADDRESSES: dict[int, tuple[object, int]] = {}


def _fn_address(fn: object) -> int:
    # the instances of one FMU share their function objects: one cast (µs) per function
    hit = _ADDRESSES.get(id(fn))
    if hit is None or hit[0] is not fn:
        hit = _ADDRESSES[id(fn)] = (fn, ctypes.cast(fn, c_void_p).value)  # type: ignore[arg-type]
    return hit[1]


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
        self._outcome = _Outcome()
        # cosim_advance(array, n, t, h, &outcome), called through stepper_call
        self._call_plan = _plan(_fn_address(_library().cosim_advance), ctypes.addressof(self._array), self._n,
                                ctypes.addressof(self._outcome))
        self._system = _caller().system

    def start_grid(self, t0: float, step: float) -> None:
        """Fix the grid used by :meth:`advance_grid`: t_k = t0 + k * step (s)."""
        self._t0 = c_double(t0)
        self._H = c_double(step)
        # cosim_advance_grid(array, n, &t0, &H, k, &outcome), called through stepper_call
        self._grid_plan = _plan(_fn_address(_library().cosim_advance_grid), ctypes.addressof(self._array),
                                self._n, ctypes.addressof(self._t0), ctypes.addressof(self._H),
                                ctypes.addressof(self._outcome))
        self._grid = _caller().grid

    def advance_grid(self, k: int) -> None:
        """Advance every FMU over grid step k, [t0 + k H, t0 + (k + 1) H]."""
        where = self._grid(self._grid_plan, k) if self._n else -1
        if where >= 0:
            self._raise(where, self._t0.value + k * self._H.value)
        for s in self._me:
            s.do_step(self._t0.value + k * self._H.value, self._H.value)

    def advance(self, t: float, h: float) -> None:
        """Set inputs of, step and read outputs of every FMU over [t, t + h] (s)."""
        where = self._system(self._call_plan, t, h) if self._n else -1
        if where >= 0:
            self._raise(where, t)
        for s in self._me:
            s.do_step(t, h)

    def _raise(self, where: int, t: float) -> None:
        """Interpret the call the C stepper reported (raises unless it was a Warning)."""
        out = self._outcome
        report(self._paths[where // 4], where % 4, t, int(out.status), int(out.flags), float(out.last_time),
               int(out.group), int(out.element))


def report(fp: Any, phase: int, t: float, status: int, flags: int = 0, last_time: float = float("nan"),
           group: int = -1, element: int = -1) -> None:
    """Interpret one reported call of the C stepper (raises unless it was a Warning).

    Parameters
    ----------
    fp : FastPath
        The FMU the call was made to.
    phase : int
        0 set, 1 doStep, 2 get.
    t : float
        Time of the call in s.
    status, flags, last_time, group, element
        As the C outcome records them (``group`` -1: the Float64 call).
    """
    if phase == 1:
        function = fp.step_name
    else:
        groups = fp.in_groups if phase == 0 else fp.out_groups
        function = (fp.set_name if phase == 0 else fp.get_name) if group < 0 else groups[group].function
    if status == RANGE:
        g = fp.in_groups[group]
        position = g.positions[element]
        value = float(fp.inputs[position])
        raise FmuError(f"FMU '{fp.instance_name}': input '{g.names[element]}' ({g.type}) cannot take "
                       f"{value!r} at t={t:.9g} s: not finite or outside the range of {g.type} "
                       f"(values are rounded half to even)")
    check_status(fp.instance_name, function, t, status, flags, last_time)


def _address(a: np.ndarray) -> int:
    """The address of a float64 buffer's first element (a third of ``__array_interface__``'s cost)."""
    try:
        return ctypes.addressof(ctypes.c_char.from_buffer(a))
    except (TypeError, ValueError, BufferError):  # read-only or not contiguous: the general way
        return a.__array_interface__["data"][0]


def _same_refs(a: Any, b: Any, n: int) -> bool:
    return a is b or (len(a) == len(b) and a[:n] == b[:n])


def _fill(rec: _CosimFmu, fp: Any) -> None:
    rec.version = fp.version
    rec.component = fp.component
    rec.set_fn = _fn_address(fp.set_fn)
    rec.step_fn = _fn_address(fp.step_fn)
    rec.get_fn = _fn_address(fp.get_fn)
    rec.in_vr = fp.in_vr
    rec.in_values = fp.inputs.ctypes.data
    rec.n_in = fp.n_in_f64
    rec.out_vr = fp.out_vr
    rec.out_values = fp.outputs.ctypes.data
    rec.n_out = fp.n_out_f64
    rec.t_cell = ctypes.addressof(fp.t_cell)
    rec.h_cell = ctypes.addressof(fp.h_cell)
    if fp.in_groups:
        rec.in_groups = fp.c_in_groups
        rec.n_in_groups = len(fp.in_groups)
    if fp.out_groups:
        rec.out_groups = fp.c_out_groups
        rec.n_out_groups = len(fp.out_groups)


@dataclass(frozen=True, eq=False)
class TypedGroup:
    """One typed setter or getter call of an FMU's port buffer (or recorded variables).

    Attributes
    ----------
    type : str
        FMI type of its variables (``Integer``, ``Boolean``, ``Int8``, ``Float32``, ...).
    function : str
        The FMI function called, e.g. ``fmi2GetInteger``, for messages.
    names : tuple of str
        The variables, one per element.
    positions : tuple of int
        Position of each element in the float64 port buffer.
    """

    type: str
    function: str
    names: tuple[str, ...]
    positions: tuple[int, ...]


def c_groups(groups: list[tuple[TypedGroup, int, Any, list[int]]]) -> tuple[Any, list[Any]]:
    """The ``CosimGroup`` array of ``(group, kind, function, value references)`` and what it points to.

    Returns the ctypes array (None when empty) and the buffers to keep alive with it.
    """
    if not groups:
        return None, []
    arr = (_CosimGroup * len(groups))()
    keep: list[Any] = [arr]
    for rec, (g, kind, fn, refs) in zip(arr, groups):
        n = len(g.positions)
        vr = (c_uint * max(len(refs), 1))(*refs)
        pos = (ctypes.c_uint32 * n)(*g.positions)
        scratch = ctypes.create_string_buffer(8 * n)  # room for n elements of any type
        rec.kind, rec.fn = kind, _fn_address(fn)
        # an FMI 3.0 array is one value reference and several values
        rec.vr, rec.n_vr, rec.n_values = vr, len(refs), n
        rec.pos, rec.scratch = pos, ctypes.cast(scratch, c_void_p)
        keep += [vr, pos, scratch]
    return arr, keep


class SingleFmu:
    """One FMU's set or get phase alone, through the C stepper's conversion (typed groups).

    Parameters
    ----------
    fp : FastPath
        The set-up, bound FMU.
    """

    def __init__(self, fp: Any) -> None:
        self._fp = fp
        self._rec = _CosimFmu()
        _fill(self._rec, fp)
        self._ref = byref(self._rec)
        self._out = _Outcome()
        self._out_ref = byref(self._out)
        lib = _library()
        self._set, self._get = lib.cosim_set_inputs, lib.cosim_get_outputs

    def set_inputs(self, t: float) -> None:
        """Write the input buffer into the FMU; ``t`` (s) names the time in errors."""
        if self._set(self._ref, self._out_ref):
            self._report(0, t)

    def get_outputs(self, t: float) -> None:
        """Read the FMU's outputs into the output buffer."""
        if self._get(self._ref, self._out_ref):
            self._report(2, t)

    def _report(self, phase: int, t: float) -> None:
        out = self._out
        report(self._fp, phase, t, int(out.status), 0, float("nan"), int(out.group), int(out.element))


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
        # every instance's [t, h] record in one array, written by the C loop member after member
        self._times = np.zeros((max(self.n * F, 1), 2))
        for m, slaves in enumerate(members):
            for f, s in enumerate(slaves or ()):
                if hasattr(s, "share_time_cells"):
                    s.share_time_cells(self._times, m * F + f)
        self._paths = [[s.fast_path() for s in m] if m is not None else [] for m in members]
        self._fill_records(F)
        self.active = np.array([m is not None for m in members], dtype=np.uint8)
        self._outs = (_MemberOutcome * max(self.n, 1))()
        for out in self._outs:  # the C loop writes a member's record only when it reports
            out.where = -1
        self._args = (self._array, self.n, self.per_member,
                      self.active.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)))
        # cosim_advance_members(array, n, per_member, active, t, h, outs), called through stepper_call
        self._call_plan = _plan(_fn_address(_library().cosim_advance_members), ctypes.addressof(self._array),
                                self.n, self.per_member, self.active.ctypes.data, ctypes.addressof(self._outs))
        self._members = _caller().members
        # advance_at: which members, and each one's t and h (s), preallocated
        self.select = np.zeros(self.n, dtype=np.uint8)
        self.t_at = np.zeros(self.n)
        self.h_at = np.zeros(self.n)
        self._at_fn = _library().cosim_advance_members_at
        self._at_args = (*self._args, self.select.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)),
                         self.t_at.ctypes.data_as(POINTER(c_double)),
                         self.h_at.ctypes.data_as(POINTER(c_double)), self._outs)

    def _fill_records(self, F: int) -> None:
        """Fill the C records; an instance like the first member's (same functions and value
        references, no typed groups) is a copy of that record with its own instance, buffer
        and time-cell addresses, set for all such instances at once."""
        first_m = next((m for m, p in enumerate(self._paths) if p), None)
        if first_m is None:
            return
        first = self._paths[first_m]
        rows: list[int] = []
        templates: list[int] = []
        comps, ins, outs, t_cells, h_cells = [], [], [], [], []
        for m, paths in enumerate(self._paths):
            for f, fp in enumerate(paths):
                t = first[f]
                if m != first_m and not (fp.in_groups or fp.out_groups or t.in_groups or t.out_groups) \
                        and fp.version == t.version and fp.set_fn is t.set_fn and fp.step_fn is t.step_fn \
                        and fp.get_fn is t.get_fn and fp.n_in_f64 == t.n_in_f64 and fp.n_out_f64 == t.n_out_f64 \
                        and _same_refs(fp.in_vr, t.in_vr, fp.n_in_f64) \
                        and _same_refs(fp.out_vr, t.out_vr, fp.n_out_f64):
                    rows.append(m * F + f)
                    templates.append(first_m * F + f)
                    comps.append(fp.component)
                    ins.append(_address(fp.inputs))
                    outs.append(_address(fp.outputs))
                    t_cells.append(ctypes.addressof(fp.t_cell))
                    h_cells.append(ctypes.addressof(fp.h_cell))
                    continue
                rec = self._array[m * F + f]
                _fill(rec, fp)
                # the members' instances of one FMU read the same variables: one copy of the
                # value references serves them all (fewer cache lines per member-step)
                if m != first_m and _same_refs(fp.in_vr, t.in_vr, fp.n_in_f64):
                    rec.in_vr = t.in_vr
                if m != first_m and _same_refs(fp.out_vr, t.out_vr, fp.n_out_f64):
                    rec.out_vr = t.out_vr
        if not rows:
            return
        view = np.frombuffer(self._array, dtype=_RECORD)
        at = np.array(rows, dtype=np.intp)
        view[at] = view[np.array(templates, dtype=np.intp)]
        view["component"][at] = np.array(comps, dtype=np.uint64)
        view["in_values"][at] = np.array(ins, dtype=np.uint64)
        view["out_values"][at] = np.array(outs, dtype=np.uint64)
        view["t_cell"][at] = np.array(t_cells, dtype=np.uint64)
        view["h_cell"][at] = np.array(h_cells, dtype=np.uint64)

    def advance(self, t: float, h: float) -> list[tuple[int, CosimError]]:
        """Advance every active member over [t, t + h] (s).

        Returns
        -------
        list of (int, CosimError)
            The members whose call failed (or asked to stop), with the typed error
            the one-run path raises; empty when all went on. A Warning is logged.
        """
        reported = self._members(self._call_plan, t, h)
        if not reported:
            return []
        failed: list[tuple[int, CosimError]] = []
        for m in range(self.n):
            out = self._outs[m]
            if not self.active[m] or out.where < 0:
                continue
            where = int(out.where)
            out.where = -1
            try:
                report(self._paths[m][where // 4], where % 4, t, int(out.status), int(out.flags),
                       float(out.last_time), int(out.group), int(out.element))
            except CosimError as exc:
                failed.append((m, exc))
        return failed

    def advance_at(self) -> list[tuple[int, CosimError]]:
        """Advance each active member m with ``select[m]`` set over [t_at[m], t_at[m] + h_at[m]] (s).

        The caller fills :attr:`select`, :attr:`t_at` and :attr:`h_at` (shape (N,)) first;
        each selected member sees the calls :meth:`advance` makes. Returns as :meth:`advance`.
        """
        if not self._at_fn(*self._at_args):
            return []
        failed: list[tuple[int, CosimError]] = []
        t = self.t_at
        for m in np.flatnonzero(self.select & self.active).tolist():
            out = self._outs[m]
            if out.where < 0:
                continue
            where = int(out.where)
            out.where = -1
            try:
                report(self._paths[m][where // 4], where % 4, float(t[m]), int(out.status), int(out.flags),
                       float(out.last_time), int(out.group), int(out.element))
            except CosimError as exc:
                failed.append((m, exc))
        return failed

