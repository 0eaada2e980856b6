"""Fault profiles and fault injection.

A fault profile f(t) is active inside its window, ``t_on < t <= t_off`` (t_on
itself is *not* inside: paper 002 writes u_f = 0 for t <= 5 and 8 cos(t/(2π))
for 5 < t <= 70), and zero outside. Inside the window the value is

    constant : offset + amplitude
    sine     : offset + amplitude sin(omega t + phase)
    cosine   : offset + amplitude cos(omega t + phase)
    piecewise: the last piece with t_start < t (zero before the first piece)
    none     : always zero, never active

with t the absolute simulation time (not the time since onset). A piece is
``[t_start, value]`` (a constant, scalar or list) or
``[t_start, {shape: sine|cosine|constant, amplitude, omega, phase, offset}]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.blocks.params import broadcast_vectors, param_error

_SHAPES = ("constant", "sine", "cosine", "piecewise", "none")
_WAVE_KEYS = {"shape", "amplitude", "omega", "phase", "offset"}


@dataclass(frozen=True)
class Wave:
    """offset + amplitude * {1, sin, cos}(omega t + phase); arrays of shape (n,) or (1,)."""

    shape: str
    amplitude: np.ndarray
    omega: float
    phase: float
    offset: np.ndarray

    def __post_init__(self) -> None:
        # the coefficients as Python floats and the wave function, for evaluate below
        object.__setattr__(self, "_amp", self.amplitude.tolist())
        object.__setattr__(self, "_off", self.offset.tolist())
        object.__setattr__(self, "_fn", None if self.shape == "constant"
                           else np.sin if self.shape == "sine" else np.cos)

    def evaluate(self, t: float, out: np.ndarray) -> None:
        """out[:] = amplitude * {1, sin, cos}(omega t + phase), then out += offset (broadcast).

        Element by element on Python floats: the same IEEE operations as the array
        expressions, with numpy's sin/cos (not math's) for the wave itself.
        """
        amp, off = self._amp, self._off
        n = out.shape[0] if out.ndim == 1 else -1
        na, no = len(amp), len(off)
        if n < 0 or na != 1 and na != n or no != 1 and no != n:
            self._evaluate_arrays(t, out)  # a size misfit: numpy's broadcasting decides (raises)
            return
        fn = self._fn
        if n == 1:
            out[0] = (amp[0] if fn is None else amp[0] * fn(self.omega * t + self.phase)) + off[0]
            return
        w = None if fn is None else fn(self.omega * t + self.phase)
        for i in range(n):
            a = amp[i if na > 1 else 0]
            out[i] = (a if w is None else a * w) + off[i if no > 1 else 0]

    def _evaluate_arrays(self, t: float, out: np.ndarray) -> None:
        if self.shape == "constant":
            out[:] = self.amplitude
        else:
            fn = np.sin if self.shape == "sine" else np.cos
            out[:] = self.amplitude * fn(self.omega * t + self.phase)
        out += self.offset


@dataclass(frozen=True)
class FaultProfile:
    """A time profile f(t) of size ``size`` with an activity window (t_on, t_off]."""

    size: int
    t_on: float
    t_off: float
    pieces: tuple[tuple[float, Wave], ...]  # (t_start, wave); one piece at -inf unless piecewise
    enabled: bool

    def __post_init__(self) -> None:
        # one piece of size 1 (the common case): what evaluate needs of it, for its short path
        start, wave = self.pieces[0]
        one = (start, wave._amp[0], wave._fn, wave.omega, wave.phase, wave._off[0]) \
            if self.enabled and len(self.pieces) == 1 and self.size == 1 and len(wave._amp) == 1 \
            and len(wave._off) == 1 else None
        object.__setattr__(self, "_one", one)

    def active(self, t: float) -> bool:
        """True for t_on < t <= t_off (and after the first piece of a piecewise profile)."""
        return self.enabled and self.t_on < t <= self.t_off and t > self.pieces[0][0]

    def evaluate(self, t: float, out: np.ndarray) -> bool:
        """Write f(t) into ``out`` (shape (size,)); return whether the fault is active.

        One piece of size 1 into one element: :meth:`active` and :meth:`Wave.evaluate`
        inline (the same window test and the same float operations)."""
        one = self._one
        if one is not None and out.ndim == 1 and out.shape[0] == 1:
            start, amp, fn, omega, phase, off = one
            if self.t_on < t <= self.t_off and t > start:
                out[0] = (amp if fn is None else amp * fn(omega * t + phase)) + off
                return True
            out[0] = 0.0
            return False
        return self.evaluate_pieces(t, out)

    def evaluate_pieces(self, t: float, out: np.ndarray) -> bool:
        """:meth:`evaluate` by the general path (the window, the piece, then its wave)."""
        if not self.active(t):
            out[:] = 0.0
            return False
        wave = self.pieces[0][1]
        for start, w in self.pieces:
            if t > start:
                wave = w
            else:
                break
        wave.evaluate(t, out)
        return True


PROFILE_PARAMS = (
    Param("shape", "str", "constant", "profile: constant | sine | cosine | piecewise | none", "",
          choices=_SHAPES),
    Param("amplitude", "vector", 0.0, "amplitude, shape (n,) or scalar", ""),
    Param("omega", "float", 0.0, "angular frequency of sine/cosine", "rad/s"),
    Param("phase", "float", 0.0, "phase of sine/cosine at t = 0", "rad"),
    Param("offset", "vector", 0.0, "constant added inside the window, shape (n,) or scalar", ""),
    Param("t_on", "float", 0.0, "onset: the fault is active for t > t_on (t_on excluded)", "s"),
    Param("t_off", "float", np.inf, "end: the fault is active up to and including t_off", "s"),
    Param("pieces", "any", None, "piecewise: list of [t_start, constant | {shape, amplitude, omega, phase, offset}]", ""),
)


def _wave(block: Block, spec: Any, where: str) -> Wave:
    if isinstance(spec, dict):
        unknown = set(spec) - _WAVE_KEYS
        if unknown:
            raise param_error(block, where, f"has unknown keys {sorted(unknown)}; allowed {sorted(_WAVE_KEYS)}")
        shape = spec.get("shape", "constant")
        if shape not in ("constant", "sine", "cosine"):
            raise param_error(block, where, f"shape must be constant | sine | cosine, got {shape!r}")
        amplitude, omega = spec.get("amplitude", 0.0), spec.get("omega", 0.0)
        phase, offset = spec.get("phase", 0.0), spec.get("offset", 0.0)
    else:
        shape, amplitude, omega, phase, offset = "constant", spec, 0.0, 0.0, 0.0
    try:
        amp = np.atleast_1d(np.asarray(amplitude, dtype=float))
        off = np.atleast_1d(np.asarray(offset, dtype=float))
        omega, phase = float(omega), float(phase)
    except (TypeError, ValueError) as exc:
        raise param_error(block, where, f"is not numeric ({exc})") from None
    if amp.ndim != 1 or off.ndim != 1:
        raise param_error(block, where, "amplitude and offset must be scalars or 1-D lists")
    return Wave(shape, amp, omega, phase, off)


def build_profile(block: Block, size: int = 0) -> FaultProfile:
    """The FaultProfile described by ``block.p`` (the PROFILE_PARAMS); ``size`` 0 = inferred."""
    p = block.p
    t_on, t_off = p["t_on"], p["t_off"]
    if np.isnan(t_on) or np.isnan(t_off) or t_off < t_on:
        raise param_error(block, "t_off", f"must be >= t_on (t_on={t_on}, t_off={t_off})")
    shape = p["shape"]
    if shape == "piecewise":
        raw = p["pieces"]
        if not isinstance(raw, (list, tuple)) or not raw:
            raise param_error(block, "pieces", "must be a non-empty list of [t_start, value] for shape 'piecewise'")
        pieces = []
        for i, item in enumerate(raw):
            if not isinstance(item, (list, tuple)) or len(item) != 2:
                raise param_error(block, "pieces", f"item {i} must be [t_start, value], got {item!r}")
            try:
                start = float(item[0])
            except (TypeError, ValueError):
                raise param_error(block, "pieces", f"item {i}: t_start {item[0]!r} is not a number") from None
            if pieces and start <= pieces[-1][0]:
                raise param_error(block, "pieces", f"item {i}: t_start values must increase")
            pieces.append((start, _wave(block, item[1], f"pieces[{i}]")))
    else:
        if p["pieces"] is not None:
            raise param_error(block, "pieces", f"is only used with shape 'piecewise', not {shape!r}")
        wave_shape = "constant" if shape == "none" else shape
        broadcast_vectors(block, amplitude=p["amplitude"], offset=p["offset"])  # names a misfit
        spec = {k: p[k] for k in ("amplitude", "omega", "phase", "offset")}
        pieces = [(-np.inf, _wave(block, {"shape": wave_shape, **spec}, "amplitude"))]
    sizes = {len(a) for _, w in pieces for a in (w.amplitude, w.offset)} - {1}
    if size:
        sizes -= {size}
        if sizes:
            raise param_error(block, "amplitude", f"profile sizes {sorted(sizes)} do not match the signal size {size}")
        n = size
    else:
        if len(sizes) > 1:
            raise param_error(block, "amplitude", f"profile sizes {sorted(sizes)} do not match")
        n = sizes.pop() if sizes else 1
    return FaultProfile(n, t_on, t_off, tuple(pieces), shape != "none")


class FaultBlock(Block):
    """Shared window bookkeeping: one 'fault_onset' and one 'fault_clear' event."""

    state_fields: ClassVar[tuple[str, ...]] = ("_phase",)
    _BEFORE, _ACTIVE, _CLEARED = 0, 1, 2

    def start(self, t0: float) -> None:
        self._phase = self._BEFORE if self.members is None else np.full(self.members, self._BEFORE)

    def track(self, t: float, active: bool) -> bool:
        """Update the window phase; True exactly at the call that sees the onset."""
        if active and self._phase == self._BEFORE:
            self._phase = self._ACTIVE
            return True
        if not active and self._phase == self._ACTIVE and t > self.profile.t_off:
            self._phase = self._CLEARED
            self.emit(t, "fault_clear", 0.0)
        return False


@register
class FaultProfileSource(FaultBlock):
    """Fault signal source y = f(t): constant, sine, cosine or piecewise inside (t_on, t_off]."""

    kind = "fault.profile"
    vectorised = True  # f(t) is the same for every member; the window phase is per member
    params = (*PROFILE_PARAMS, Param("size", "int", 0, "output size; 0 = from amplitude/offset", ""))

    def setup(self) -> None:
        if self.p["size"] < 0:
            raise param_error(self, "size", f"must be >= 0, got {self.p['size']}")
        self.profile = build_profile(self, self.p["size"])
        self.inputs = ()
        self.outputs = (Port("y", self.profile.size, "", "fault signal f(t)"),)
        self.feedthrough = False
        self._phase = self._BEFORE

    def output(self, t: float) -> None:
        if self.members is not None:
            self._output_members(t)
            return
        active = self.profile.evaluate(t, self.y.y)
        if self.track(t, active):
            self.emit(t, "fault_onset", float(np.linalg.norm(self.y.y)))

    def _output_members(self, t: float) -> None:
        buf = self.__dict__.setdefault("_row", np.zeros(self.profile.size))
        active = self.profile.evaluate(t, buf)
        self.y.y[:] = buf
        phase = self._phase
        if active:
            onset = np.flatnonzero(phase == self._BEFORE).tolist()
            if onset:
                phase[onset] = self._ACTIVE  # type: ignore[index]
                value = float(np.linalg.norm(buf))
                for m in onset:
                    self.emit_member(m, t, "fault_onset", value)
        elif t > self.profile.t_off:
            cleared = np.flatnonzero(phase == self._ACTIVE).tolist()
            if cleared:
                phase[cleared] = self._CLEARED  # type: ignore[index]
                for m in cleared:
                    self.emit_member(m, t, "fault_clear", 0.0)


@register
class FaultInject(FaultBlock):
    """Fault injection on a signal: additive, loss of effectiveness or stuck, inside (t_on, t_off]."""

    kind = "fault.inject"
    vectorised = True  # f(t) is the same for every member; window phase and stuck value per member
    params = (
        Param("mode", "str", "additive",
              "additive: y = u + f(t); loss_of_effectiveness: y = (1 - f(t)) u; stuck: y = value", "",
              choices=("additive", "loss_of_effectiveness", "stuck")),
        Param("value", "vector", None, "stuck: the stuck output; default the input at onset", ""),
        Param("size", "int", 0, "signal size; 0 = from the profile", ""),
        *PROFILE_PARAMS,
    )
    state_fields: ClassVar[tuple[str, ...]] = ("_phase", "_stuck")

    def setup(self) -> None:
        if self.p["size"] < 0:
            raise param_error(self, "size", f"must be >= 0, got {self.p['size']}")
        self.mode = self.p["mode"]
        value = self.p["value"]
        size = self.p["size"] or (len(value) if value is not None else 0)
        self.profile = build_profile(self, size)
        n = self.profile.size
        if value is not None:
            if self.mode != "stuck":
                raise param_error(self, "value", f"is only used with mode 'stuck', not {self.mode!r}")
            if len(value) not in (1, n):
                raise param_error(self, "value", f"has {len(value)} elements, expected {n}")
            value = np.broadcast_to(value, (n,)).astype(float)
        self._value = value
        self.inputs = (Port("u", n, "", "healthy signal"),)
        self.outputs = (Port("y", n, "", "faulty signal"),)
        self.feedthrough = True
        self._f = np.zeros(n)
        self._phase = self._BEFORE
        self._stuck = np.zeros(n)

    def start(self, t0: float) -> None:
        super().start(t0)
        self._stuck = np.zeros(self.member_shape(self.profile.size))

    def _apply(self, u: np.ndarray, f: np.ndarray, y: np.ndarray, capture: Any) -> None:
        """y = u under the fault of this mode, f the fault's value now (one run or (N, n) rows).

        ``capture``: the rows (a member list, or ``slice(None)`` for one run) whose stuck
        value is taken now, at their onset; None when no onset is due.
        """
        if self.mode == "additive":
            np.add(u, f, out=y)
        elif self.mode == "loss_of_effectiveness":
            np.subtract(1.0, f, out=y)
            y *= u
        else:
            if capture is not None:
                self._stuck[capture] = u[capture] if self._value is None else self._value
            y[:] = self._stuck

    def _output_members(self, t: float) -> None:
        u, y, f, phase = self.u.u, self.y.y, self._f, self._phase
        if not self.profile.evaluate(t, f):
            if t > self.profile.t_off:
                cleared = np.flatnonzero(phase == self._ACTIVE).tolist()
                if cleared:
                    phase[cleared] = self._CLEARED
                    for m in cleared:
                        self.emit_member(m, t, "fault_clear", 0.0)
            y[:] = u
            return
        onset = np.flatnonzero(phase == self._BEFORE).tolist()
        if onset:
            phase[onset] = self._ACTIVE
        stuck = self.mode == "stuck"
        self._apply(u, f, y, onset if onset else None)
        for m in onset:
            self.emit_member(m, t, "fault_onset", float(np.linalg.norm(self._stuck[m] if stuck else f)))

    def output(self, t: float) -> None:
        if self.members is not None:
            self._output_members(t)
            return
        u, y, f = self.u.u, self.y.y, self._f
        active = self.profile.evaluate(t, f)
        onset = self.track(t, active)
        if not active:
            y[:] = u
            return
        self._apply(u, f, y, slice(None) if onset else None)
        if onset:
            # The event value is the size of the fault: f, or the stuck output.
            self.emit(t, "fault_onset", float(np.linalg.norm(self._stuck if self.mode == "stuck" else f)))
