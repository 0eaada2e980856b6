"""The block API: ports, parameters, states and the calls the master makes.

A block is a Python object the master steps together with the FMUs. Its life:

1. ``__init__(name, **parameters)`` validates parameters against the class's
   :class:`Param` declarations and fixes the port sizes (``inputs``/``outputs``).
2. The master binds ``self.u`` and ``self.y``: attribute namespaces of float64
   numpy views, one per port (``self.u.e``, ``self.y.force``), and ``self.x``,
   the continuous state vector (length ``n_continuous``).
3. ``start(t0)`` resets discrete state; ``initial_state()`` gives ``x(t0)``.
4. Each communication step at a sample hit: ``output(t)`` writes ``self.y`` from
   ``self.u``, ``self.x`` and discrete state; after every block has produced its
   outputs and the signals are recorded, ``update(t)`` advances discrete state.
5. Between grid points the master integrates ``derivatives(t, x)`` with the inputs
   held, for blocks with continuous states.

Rollback: the master calls ``snapshot()`` before a step and ``restore(snap)`` when
it repeats the step (event location). The default copies the attributes named in
``state_fields``; blocks with other mutable state override both. Event location's probe
pass snapshots and restores only the blocks whose ``output`` it runs (a block's output
changes at most its own state); a block may spare it that where it knows the call leaves
its state alone (``output_keeps_state``) or changes nothing at all (``output_is_idle``).

Events: a block with a continuous-time condition overrides ``event_indicator(t)``
(returns a float that is < 0 while nothing happens and >= 0 once the condition
holds); the master locates the crossing inside the step and calls ``output`` at
the located time, where the block acts (e.g. transmits) and calls ``emit``.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar

import numpy as np

from cosim.errors import ConfigError


@dataclass(frozen=True)
class Port:
    """An input or output of a block.

    Parameters
    ----------
    name : str
        Port name, a Python identifier.
    size : int
        Number of float64 elements.
    unit : str
        Unit of every element ('' if dimensionless or mixed).
    doc : str
        One line of documentation.
    """

    name: str
    size: int = 1
    unit: str = ""
    doc: str = ""


_MISSING = object()


@dataclass(frozen=True)
class Param:
    """A typed, documented block parameter.

    Parameters
    ----------
    name : str
        Parameter name as written in a pipeline.
    kind : str
        One of ``float``, ``int``, ``bool``, ``str``, ``vector`` (1-D float array),
        ``matrix`` (2-D float array), ``any`` (left as given, e.g. nested lists).
    default : Any
        Default value; omit for a required parameter.
    doc : str
        What it means, with its unit.
    unit : str
        Unit, '' if dimensionless.
    choices : tuple, optional
        Allowed values for ``str`` (and ``int``) parameters.
    """

    name: str
    kind: str = "float"
    default: Any = _MISSING
    doc: str = ""
    unit: str = ""
    choices: tuple | None = None

    @property
    def required(self) -> bool:
        return self.default is _MISSING

    def convert(self, value: Any, where: str) -> Any:
        """Convert ``value`` to this parameter's kind, or raise ConfigError."""
        try:
            if self.kind == "float":
                if isinstance(value, bool):
                    raise TypeError("bool given")
                out: Any = float(value)
            elif self.kind == "int":
                if isinstance(value, bool) or float(value) != int(value):
                    raise TypeError("not an integer")
                out = int(value)
            elif self.kind == "bool":
                if not isinstance(value, (bool, np.bool_)):
                    raise TypeError("not true/false")
                out = bool(value)
            elif self.kind == "str":
                if not isinstance(value, str):
                    raise TypeError("not a string")
                out = value
            elif self.kind == "vector":
                out = np.atleast_1d(np.asarray(value, dtype=float))
                if out.ndim != 1:
                    raise TypeError(f"expected a 1-D list, got shape {out.shape}")
            elif self.kind == "matrix":
                out = np.asarray(value, dtype=float)
                if out.ndim == 0:
                    out = out.reshape(1, 1)
                elif out.ndim == 1:
                    out = out.reshape(1, -1)
                if out.ndim != 2:
                    raise TypeError(f"expected a 2-D list, got shape {out.shape}")
            elif self.kind == "any":
                out = value
            else:  # pragma: no cover - programming error in a block declaration
                raise TypeError(f"unknown parameter kind {self.kind!r}")
        except (TypeError, ValueError) as exc:
            raise ConfigError(
                f"parameter '{self.name}' expects {self.kind}, got {value!r} ({exc})", key=where
            ) from None
        if self.choices is not None and out not in self.choices:
            raise ConfigError(
                f"parameter '{self.name}' must be one of {list(self.choices)}, got {out!r}",
                key=where,
            )
        return out


class PortViews:
    """Attribute access to the numpy views of a block's ports (``self.u.e``)."""

    def __init__(self, views: dict[str, np.ndarray]) -> None:
        self.__dict__.update(views)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.__dict__[name]

    def names(self) -> list[str]:
        return list(self.__dict__)


EmitFn = Callable[[str, str, float, float], None]


class Block:
    """Base class of every cosim block. See the module docstring for the protocol.

    Class attributes to declare
    ---------------------------
    kind : str
        Registry name, e.g. ``"trigger.beets"``.
    params : tuple of Param
        Declared parameters.
    state_fields : tuple of str
        Attributes that make up the discrete state (copied by ``snapshot``).

    Instance attributes the subclass sets in ``setup``
    -------------------------------------------------
    inputs, outputs : tuple of Port
    period : float or None
        Sample period in s (a multiple of the communication step), None = every step.
    feedthrough : bool
        True if some output depends on the current inputs (used for the
        Gauss–Seidel order and algebraic-loop detection).
    n_continuous : int
        Number of continuous states integrated by the master.
    """

    kind: ClassVar[str] = ""
    params: ClassVar[tuple[Param, ...]] = ()
    state_fields: ClassVar[tuple[str, ...]] = ()
    # the master's list of end requests while it runs this block (see end_run)
    _end_requests: list[tuple[str, float, str]] | None = None

    def __init__(self, name: str, **parameters: Any) -> None:
        self.name = name
        self.p = self._resolve_parameters(parameters)
        self.inputs: tuple[Port, ...] = ()
        self.outputs: tuple[Port, ...] = ()
        self.period: float | None = None
        self.feedthrough: bool = True
        self.n_continuous: int = 0
        self.u = PortViews({})
        self.y = PortViews({})
        self.x = np.zeros(0)
        self._emit: EmitFn | None = None
        self._time = 0.0
        self.setup()
        self._check_ports()

    # ----------------------------------------------------------- declaration
    def setup(self) -> None:
        """Set ports, period, feedthrough and n_continuous from ``self.p``."""

    @classmethod
    def describe(cls) -> str:
        """First line of the class docstring."""
        doc = (cls.__doc__ or "").strip().splitlines()
        return doc[0] if doc else ""

    def _resolve_parameters(self, given: dict[str, Any]) -> dict[str, Any]:
        declared = {p.name: p for p in self.params}
        unknown = sorted(set(given) - set(declared))
        if unknown:
            raise ConfigError(
                f"block '{self.name}' ({self.kind}) has no parameter {', '.join(map(repr, unknown))}; "
                f"parameters are: {', '.join(declared) or '(none)'}",
                key=f"{self.name}.parameters.{unknown[0]}",
            )
        out: dict[str, Any] = {}
        for name, spec in declared.items():
            where = f"{self.name}.parameters.{name}"
            if name in given:
                out[name] = spec.convert(given[name], where)
            elif spec.required:
                raise ConfigError(
                    f"block '{self.name}' ({self.kind}) needs parameter '{name}': {spec.doc}",
                    key=where,
                )
            elif spec.default is None:
                out[name] = None
            else:
                out[name] = spec.convert(copy.deepcopy(spec.default), where)
        return out

    def _check_ports(self) -> None:
        names = [p.name for p in self.inputs] + [p.name for p in self.outputs]
        dup = {n for n in names if names.count(n) > 1}
        if dup:  # pragma: no cover - programming error in a block
            raise TypeError(f"block {self.kind}: duplicate port names {sorted(dup)}")
        for port in (*self.inputs, *self.outputs):
            if port.size < 1:
                raise ConfigError(
                    f"block '{self.name}' ({self.kind}): port '{port.name}' has size {port.size}",
                    key=f"{self.name}",
                )

    def input_port(self, name: str) -> Port | None:
        return next((p for p in self.inputs if p.name == name), None)

    def output_port(self, name: str) -> Port | None:
        return next((p for p in self.outputs if p.name == name), None)

    def may_leave_unconnected(self, port: str) -> bool:
        """Whether input ``port`` may stay unconnected (blocks: never)."""
        return False

    # ----------------------------------------------------------- master calls
    def bind(
        self,
        inputs: dict[str, np.ndarray],
        outputs: dict[str, np.ndarray],
        emit: EmitFn | None = None,
    ) -> None:
        """Called by the master with the port views (and the event sink)."""
        self.u = PortViews(inputs)
        self.y = PortViews(outputs)
        self._emit = emit

    def start(self, t0: float) -> None:
        """Reset discrete state at the start time t0 (s)."""

    def initial_state(self) -> np.ndarray:
        """Continuous state at t0, shape (n_continuous,)."""
        return np.zeros(self.n_continuous)

    def output(self, t: float) -> None:
        """Write ``self.y`` at time t (s) from ``self.u``, ``self.x`` and discrete state."""

    def update(self, t: float) -> None:
        """Advance discrete state at the sample hit t (s), after all outputs."""

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt at time t for continuous state x (inputs held), shape (n_continuous,)."""
        return np.zeros(self.n_continuous)

    def derivatives_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        """Write ``derivatives(t, x)`` into ``out`` (shape (n_continuous,)), as the one-run
        integrator asks for it; a block may override it to skip the allocation of the result
        (with the same arithmetic, so the values stay bitwise the same)."""
        out[...] = self.derivatives(t, x)

    def derivatives_held_into(self, t: float, x: np.ndarray, out: np.ndarray) -> None:
        """:meth:`derivatives_into` at a later stage of the same integration step: the
        inputs are still those of the last ``derivatives_into`` call (held over the step),
        so a block may reuse what it read from them. The default is ``derivatives_into``."""
        self.derivatives_into(t, x, out)

    def held_integrator(self, scheme: str) -> Callable[[float, float, int], None] | None:
        """A callable ``advance(t, h, substeps)`` that integrates this block's own continuous
        state ``self.x`` from t over h s in place, inputs held, with the arithmetic of
        :func:`cosim.master.integrate.integrate` for ``scheme`` (bitwise the same numbers,
        and where a derivative raises, the same exception with ``x`` as that leaves it),
        or None: the master's stage loop calls :meth:`derivatives_into` then. The one-run
        master asks every block with continuous states for it (at the first step, the
        ports bound); the blocks without one go through its stage loop."""
        return None

    def one_run_kernel(self, name: str) -> Callable[..., None] | None:
        """A compiled stand-in for the one-run method ``name`` (``output``), or None.

        Asked once per run by the one-run master (:class:`cosim.master.Master`), after
        :meth:`bind` and after ``x`` is set, and called by its run loop in place of
        ``one_run_call(name)``: it must write the same doubles to the same places (and
        raise nothing the method would not). It points into the port views and ``x``, so it
        is made per run and never stored on the block (a block is copied and pickled)."""
        return None

    def event_indicator(self, t: float) -> float | None:
        """Continuous-time event condition: < 0 idle, >= 0 fire. None: no such condition."""
        return None

    def one_run_call(self, name: str) -> Callable[..., Any]:
        """The bound method ``name`` (``output``, ``update``, ``derivatives_into``, ...) as the
        one-run master calls it, looked up once before the run.

        The default is the method itself; a mixin that dispatches each call on ``members``
        (:class:`~cosim.blocks.member_rows.MemberRows`) returns the one-run law directly.
        """
        return getattr(self, name)

    def defines_update(self) -> bool:
        """Whether the one-run ``update`` of this block does anything (is not Block's no-op)."""
        return getattr(self.one_run_call("update"), "__func__", None) is not Block.update

    has_event_indicator: ClassVar[bool] = False
    """Set True by blocks that override ``event_indicator`` (the master checks it once)."""

    vectorised: ClassVar[bool] = False
    """Set True by blocks whose calls also serve an ensemble of N members in one call.

    The ensemble master then makes one extra instance of the block, sets its
    ``members`` to N, binds ``self.u.*`` and ``self.y.*`` as arrays of shape
    (N, size), one row per member (column slices of the ensemble's bus: not
    contiguous), and ``self.x`` as the (N, n_continuous) view of every member's
    continuous state; then ``start``, ``output``, ``update``, ``derivatives(t, x)``
    (x and the result of shape (N, n_continuous)) and ``event_indicator`` (an (N,)
    array, or None) are called once for all members. Such a block must

    * compute each row as the one-run path computes it (bitwise where the
      arithmetic is element-wise: use :mod:`cosim.blocks.vmath` for exp, tanh, ...);
    * keep its discrete state (``state_fields``) with a leading axis of length N
      when ``members`` is set, so that :meth:`member_state` and
      :meth:`set_member_state` move one member's state to and from a one-run
      instance (the master locates that member's events on its own, there);
    * emit a member's events with :meth:`emit_member`.

    Used where the block's parameters are equal in every member of the batch;
    otherwise, and for any block that is not vectorised, the master runs one
    instance per member.
    """

    members: int | None = None
    """N when this instance serves an ensemble's N members (see ``vectorised``)."""

    member_params: ClassVar[tuple[str, ...]] = ()
    """Parameters that may differ between the members one vectorised instance serves.

    Members whose parameters differ only in these share the instance; the master then
    calls :meth:`bind_member_parameters` with the members' one-run instances.
    """

    def bind_member_parameters(self, singles: list["Block"]) -> None:
        """Take the per-member values of ``member_params`` from the one-run instances
        ``singles`` (one per member, in member order), e.g. as (N,) arrays."""

    def member_shape(self, *shape: int) -> tuple[int, ...]:
        """``shape`` with the member axis in front when this instance serves an ensemble."""
        return shape if self.members is None else (self.members, *shape)

    def member_state(self, m: int) -> Any:
        """Member m's discrete state as :meth:`snapshot` of a one-run instance returns it."""
        return tuple(_row(getattr(self, f), m) for f in self.state_fields)

    def set_member_state(self, m: int, snap: Any) -> None:
        """Write a one-run instance's :meth:`snapshot` into member m's rows."""
        for f, v in zip(self.state_fields, snap):
            getattr(self, f)[m] = v

    def emit_member(self, m: int, t: float, kind: str, value: float = float("nan")) -> None:
        """Record an event of member m (an instance serving an ensemble)."""
        self._member_emits[m](self.name, kind, float(t), float(value))

    _member_emits: list[EmitFn] = []

    member_time: ClassVar[bool] = False
    """Set True by vectorised blocks whose calls also take per-member times.

    The ensemble master then locates the events of several members together: ``t``
    of ``output``, ``derivatives`` and ``event_indicator`` may be an (N, 1) array of
    member times (row m: member m's time, s) instead of a float; each row must be
    computed as the one-run path computes it at that row's time (use
    :func:`member_t` to get one member's time, e.g. for an event).
    """

    def restore_members(self, snap: Any, idx: np.ndarray) -> None:
        """Put back the rows ``idx`` (member indices) of a full :meth:`snapshot`; other rows stay.

        The default serves blocks whose ``state_fields`` all carry the member axis
        (arrays of leading length N); others go through :meth:`member_state`.
        """
        if rows_only(self):
            for f, v in zip(self.state_fields, snap):
                getattr(self, f)[idx] = v[idx]
            return
        current = self.snapshot()
        self.restore(snap)
        rows = [self.member_state(m) for m in idx.tolist()]
        self.restore(current)
        for m, row in zip(idx.tolist(), rows):
            self.set_member_state(m, row)

    def merge_members(self, snap: Any, idx: np.ndarray) -> Any:
        """``snap`` (a full :meth:`snapshot`) with its rows ``idx`` replaced by the current
        state's (in place where it can; use the returned snapshot)."""
        if rows_only(self):
            for f, v in zip(self.state_fields, snap):
                v[idx] = getattr(self, f)[idx]
            return snap
        current = self.snapshot()
        self.restore(snap)
        self.restore_members(current, idx)
        out = self.snapshot()
        self.restore(current)
        return out

    def finish(self, t: float) -> None:
        """Called once after the last step (release resources)."""

    # ----------------------------------------------------------- rollback
    def snapshot(self) -> Any:
        """Copy of the discrete state (the attributes in ``state_fields``)."""
        out = []
        for f in self.state_fields:  # _copy_value, with its common cases inline (every rollback runs it)
            v = getattr(self, f)
            kind = type(v)
            if kind is np.ndarray:
                v = v.copy()
            elif kind not in _IMMUTABLE:
                v = _copy_value(v)
            out.append(v)
        return tuple(out)

    def restore(self, snap: Any) -> None:
        """Put back a state returned by ``snapshot``."""
        for f, v in zip(self.state_fields, snap):
            kind = type(v)
            if kind is np.ndarray:
                v = v.copy()
            elif kind not in _IMMUTABLE:
                v = _copy_value(v)
            setattr(self, f, v)

    def output_keeps_state(self, indicator: float | None = None) -> bool:
        """Whether an ``output`` call now (this state, these inputs) would leave the discrete
        state, what :meth:`snapshot` holds, as it is.

        The probe pass of event location (:meth:`cosim.master.events.EventLocator.probe`)
        runs output calls at trial times and puts back the state of every block whose
        output it ran; it takes no snapshot of a block that answers True just before its
        output call. The default, False, is always right; a block overrides it only where
        the answer is certain (and cheap).

        Parameters
        ----------
        indicator : float or None
            For a block with a continuous-time condition: what its ``event_indicator(t)``
            just returned at the time and inputs of the coming output call (a value < 0:
            the condition does not hold). None otherwise.
        """
        return False

    def output_is_idle(self, indicator: float | None = None) -> bool:
        """Whether an ``output`` call now (this state, these inputs) would change nothing at
        all: no state, no output value (bit for bit), no event, no exception.

        The probe pass of event location then leaves the call out. The default, False, is
        always right. ``indicator`` as for :meth:`output_keeps_state`.
        """
        return False

    # ----------------------------------------------------------- events
    def emit(self, t: float, kind: str, value: float = float("nan")) -> None:
        """Record an event (transmission, fault onset, detection, ...) at time t (s)."""
        if self._emit is not None:
            self._emit(self.name, kind, float(t), float(value))

    def end_run(self, t: float, reason: str) -> None:
        """Ask the master to end the run at this communication point.

        The master completes the point (outputs, record, updates), ends the run there
        and stores ``end_time = t`` and ``end_reason = reason`` with an ``ok`` status.

        Parameters
        ----------
        t : float
            Current time in s.
        reason : str
            Short snake_case reason, e.g. ``constraint_violated``.
        """
        if self._end_requests is None:
            raise RuntimeError(f"block '{self.name}': end_run({reason!r}) outside a master run")
        self._end_requests.append((self.name, float(t), str(reason)))

    def exposed(self) -> dict[str, str]:
        """Named quantities of interest a report may plot, mapped to output port names."""
        return {}


def member_t(t: Any, m: int) -> float:
    """Member m's time in s from a ``t`` that is a float or an (N, 1) array of member times."""
    return float(t) if np.ndim(t) == 0 else float(t[m, 0])


def rows_only(block: Block) -> bool:
    """Whether every state field of a member-axis instance is an array with the member axis
    (and snapshot/restore are the defaults), so rows can be copied by index."""
    cls = type(block)
    if cls.snapshot is not Block.snapshot or cls.restore is not Block.restore:
        return False
    return all(isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == block.members
               for v in (getattr(block, f) for f in block.state_fields))


def _row(v: Any, m: int) -> Any:
    row = v[m]
    if isinstance(row, np.ndarray):
        return row.copy()
    return row.item() if isinstance(row, np.generic) else row


def keeps_state(block: Block) -> bool:
    """Whether ``block`` has a discrete state to snapshot (``state_fields``, or its own
    ``snapshot``/``restore``): a rollback need not visit the others."""
    cls = type(block)
    return bool(block.state_fields) or cls.snapshot is not Block.snapshot or cls.restore is not Block.restore


_IMMUTABLE = frozenset({int, float, bool, str, type(None)})


def _copy_value(v: Any) -> Any:
    t = type(v)  # the common cases by type first: this runs for every field of every rollback
    if t is np.ndarray:
        return v.copy()
    if t in _IMMUTABLE:
        return v
    if isinstance(v, np.ndarray):
        return v.copy()
    if isinstance(v, (int, float, bool, str, type(None))):
        return v
    return copy.deepcopy(v)


@dataclass(frozen=True)
class BlockInfo:
    """What ``cosim blocks`` shows for one registered block."""

    kind: str
    cls: type[Block]
    summary: str
    params: tuple[Param, ...] = field(default=())
