"""Reference sources: constant, step, sine and table (no inputs, output ``y``)."""

from __future__ import annotations

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.blocks.params import broadcast_vectors, param_error

_add, _multiply, _sin = np.add, np.multiply, np.sin


class Source(Block):
    """Base of the time sources: no inputs, one output ``y``, no feedthrough."""

    unit_doc = "reference value"

    def _set_output(self, size: int, unit: str = "") -> None:
        self.inputs = ()
        self.outputs = (Port("y", size, unit, self.unit_doc),)
        self.feedthrough = False
        self.period = None


@register
class Constant(Source):
    """Constant vector y = value."""

    kind = "constant"
    vectorised = True
    params = (Param("value", "vector", doc="output value, shape (n,)", unit=""),)

    def setup(self) -> None:
        self._value = self.p["value"].copy()
        self._set_output(len(self._value))

    def output(self, t: float) -> None:
        self.y.y[:] = self._value


@register
class Step(Source):
    """Step y = initial for t < time, final for t >= time."""

    kind = "step"
    vectorised = True
    params = (
        Param("initial", "vector", 0.0, "value before the step, shape (n,) or scalar", ""),
        Param("final", "vector", 1.0, "value from the step time on, shape (n,) or scalar", ""),
        Param("time", "float", 0.0, "step time (the output is 'final' at t = time)", "s"),
    )

    def setup(self) -> None:
        n, (self._initial, self._final) = broadcast_vectors(
            self, initial=self.p["initial"], final=self.p["final"]
        )
        self._t_step = self.p["time"]
        self._set_output(n)

    def output(self, t: float) -> None:
        self.y.y[:] = self._final if t >= self._t_step else self._initial


@register
class Sine(Source):
    """Sinusoid y = offset + amplitude sin(omega t + phase)."""

    kind = "sine"
    vectorised = True
    member_time = True  # t may be an (N, 1) array of member times: element-wise arithmetic
    params = (
        Param("amplitude", "vector", 1.0, "amplitude, shape (n,) or scalar", ""),
        Param("omega", "float", 1.0, "angular frequency", "rad/s"),
        Param("phase", "vector", 0.0, "phase at t = 0, shape (n,) or scalar", "rad"),
        Param("offset", "vector", 0.0, "constant added, shape (n,) or scalar", ""),
    )

    def setup(self) -> None:
        n, (self._amp, self._phase, self._offset) = broadcast_vectors(
            self, amplitude=self.p["amplitude"], phase=self.p["phase"], offset=self.p["offset"]
        )
        self._omega = self.p["omega"]
        self._set_output(n)
        self._arg = np.empty(n)  # scratch of the one-run output (s. output)
        self._member_scratch: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # by K, member times
        self._sin = np.empty(n)
        # a scalar sine's amplitude, phase and offset as floats (None: a vector)
        self._scalar = (float(self._amp[0]), float(self._phase[0]), float(self._offset[0])) if n == 1 else None

    def output(self, t: float) -> None:
        y = self.y.y
        if type(t) is np.ndarray and t.ndim == 2 and t.shape[1] == 1 and y.ndim == 2 and y.shape[0] == t.shape[0]:
            # member times (K, 1): np.sin(omega * t + phase, out=y); y *= amp; y += offset with
            # the same ufuncs (the sine from the same C-contiguous (K, n) argument into y), the
            # temporaries in scratch arrays kept per K instead of new arrays per call
            got = self._member_scratch.get(t.shape[0])
            if got is None:
                got = self._scratch_for(t.shape[0], y.shape[1])
            wt, arg = got
            _multiply(self._omega, t, wt)  # omega t (the operands in the order of omega * t)
            _add(wt, self._phase, arg)  # omega t + phase, (K, n)
            _sin(arg, y)
            _multiply(y, self._amp, arg)
            _add(arg, self._offset, y)
            return
        if self.members is None and type(t) is float:
            arg, sin = self._arg, self._sin
            scalar = self._scalar
            if scalar is not None:
                # one element: the additions and products on floats (the same IEEE operations),
                # the sine still numpy's on an array, as below
                amp, phase, offset = scalar
                arg[0] = self._omega * t + phase
                _sin(arg, sin)
                y[0] = sin.item(0) * amp + offset
                return
            # the ufuncs below, each into a buffer that is none of its inputs (a ufunc
            # writing over its own input costs twice as much): the same operations
            _add(self._omega * t, self._phase, arg)  # omega t + phase
            _sin(arg, sin)
            _multiply(sin, self._amp, arg)
            _add(arg, self._offset, y)
            return
        np.sin(self._omega * t + self._phase, out=y)
        y *= self._amp
        y += self._offset

    def _scratch_for(self, k: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The scratch of the member-time output for K = ``k`` rows: omega t (K, 1) and the
        (K, n) argument, C-contiguous (made once per K)."""
        got = self._member_scratch[k] = (np.empty((k, 1)), np.empty((k, n)))
        return got


@register
class Table(Source):
    """Tabulated signal: linear or previous-value interpolation, held outside the table."""

    kind = "table"
    vectorised = True
    params = (
        Param("times", "vector", doc="breakpoints, non-decreasing (repeat one for a jump)", unit="s"),
        Param("values", "matrix", doc="values, shape (len(times), n); one row per breakpoint", unit=""),
        Param("interpolation", "str", "linear", "between breakpoints: linear | previous", "",
              choices=("linear", "previous")),
        Param("extrapolation", "str", "hold", "outside the table: hold the end value", "",
              choices=("hold",)),
    )

    def setup(self) -> None:
        times = self.p["times"]
        values = self.p["values"]
        if len(times) == 0:
            raise param_error(self, "times", "is empty")
        if np.any(~np.isfinite(times)) or np.any(np.diff(times) < 0):
            raise param_error(self, "times", "must be finite and non-decreasing")
        if values.shape[0] != len(times) and values.shape == (1, len(times)):
            values = values.T  # a flat list gives one scalar per breakpoint
        if values.shape[0] != len(times):
            raise param_error(
                self, "values", f"has {values.shape[0]} rows, expected one per time ({len(times)})"
            )
        self._times = times.copy()
        self._values = np.ascontiguousarray(values)
        dt = np.diff(times)
        dv = np.diff(values, axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            slopes = np.where(dt[:, None] > 0, dv / np.where(dt > 0, dt, 1.0)[:, None], 0.0)
        self._slopes = slopes
        self._linear = self.p["interpolation"] == "linear"
        self._set_output(values.shape[1])

    def output(self, t: float) -> None:
        times = self._times
        i = int(np.searchsorted(times, t, side="right")) - 1
        if i < 0:
            self.y.y[:] = self._values[0]
        elif i >= len(times) - 1 or not self._linear:
            self.y.y[:] = self._values[i]
        else:
            y = self.y.y
            np.multiply(self._slopes[i], t - times[i], out=y)
            y += self._values[i]
