"""Network channel: sampling, delay, packet loss and quantisation."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cosim.blocks.base import Block, Param, Port
from cosim.blocks.registry import register
from cosim.blocks.params import is_sample_hit, param_error

_DRAW_BLOCK = 1024  # packets whose loss draws are generated together


def loss_draws(seed: int, block: int) -> np.ndarray:
    """Uniform draws in [0, 1) for packets block*1024 ... block*1024 + 1023.

    Counter-based (Philox keyed on the seed, block index in the top word of the
    counter, so blocks never share counter values): the draw of packet k depends
    only on (seed, k), and a rolled-back and replayed step sees the same losses.
    """
    gen = np.random.Generator(np.random.Philox(key=seed, counter=[0, 0, 0, block]))
    return gen.random(_DRAW_BLOCK)


@register
class NetworkChannel(Block):
    """Sampled network channel with delay (in periods), packet loss and quantisation."""

    kind = "network.channel"
    vectorised = True  # per-member counters, ring and loss draws (each member's own seed)
    member_params: ClassVar[tuple[str, ...]] = ("seed",)
    params = (
        Param("period", "float", doc="sampling (packet) period, a multiple of the step", unit="s"),
        Param("delay", "int", 0, "transport delay as a whole number of periods", "periods"),
        Param("loss", "float", 0.0, "probability that a packet is lost, 0 <= loss <= 1", ""),
        Param("seed", "int", 0, "seed of the loss draws (>= 0)", ""),
        Param("quantization", "float", 0.0, "quantisation step applied to sent values; 0 = off", ""),
        Param("initial", "vector", 0.0, "output before the first packet arrives, shape (n,) or scalar", ""),
        Param("size", "int", 1, "signal size", ""),
    )
    state_fields: ClassVar[tuple[str, ...]] = ("_k", "_ring", "_last", "lost")

    def setup(self) -> None:
        p = self.p
        period, delay, loss, seed, q, n = (
            p["period"], p["delay"], p["loss"], p["seed"], p["quantization"], p["size"]
        )
        if not np.isfinite(period) or period <= 0:
            raise param_error(self, "period", f"must be > 0, got {period}")
        if delay < 0:
            raise param_error(self, "delay", f"must be >= 0, got {delay}")
        if not (0.0 <= loss <= 1.0):
            raise param_error(self, "loss", f"must lie in [0, 1], got {loss}")
        if seed < 0:
            raise param_error(self, "seed", f"must be >= 0, got {seed}")
        if not np.isfinite(q) or q < 0:
            raise param_error(self, "quantization", f"must be >= 0, got {q}")
        if n < 1:
            raise param_error(self, "size", f"must be >= 1, got {n}")
        initial = np.atleast_1d(np.asarray(p["initial"], dtype=float))
        if len(initial) not in (1, n):
            raise param_error(self, "initial", f"has {len(initial)} elements, expected {n}")
        self._initial = np.broadcast_to(initial, (n,)).astype(float)
        self._delay, self._loss, self._seed, self._q = delay, loss, seed, q
        self.inputs = (Port("u", n, "", "value offered to the sender"),)
        self.outputs = (Port("y", n, "", "last value received"),)
        self.period = period
        # With a delay the output at a hit comes from earlier packets only.
        self.feedthrough = delay == 0
        self._draw_block = -1
        self._draws = np.zeros(0)
        self.start(0.0)

    def bind_member_parameters(self, singles: list[Block]) -> None:
        """Each member draws its losses from its own seed, as its one-run instance does."""
        self._seeds = [int(b.p["seed"]) for b in singles]

    def start(self, t0: float) -> None:
        n = self.p["size"]
        self._t0 = t0
        if self.members is not None:
            N = self.members
            self._k = np.zeros(N, dtype=np.int64)
            self._ring = np.zeros((N, max(self._delay, 1), n))
            self._last = np.empty((N, n))
            self._last[:] = self._initial
            self.lost = np.zeros(N, dtype=np.int64)
            self.__dict__.setdefault("_seeds", [self._seed] * N)
            self._member_draws: tuple[int, np.ndarray] = (-1, np.zeros((N, 0)))
            self._rows_ix = np.arange(N)
            self._enc = np.zeros((N, n))
            return
        self._k = 0
        self._ring = np.zeros((max(self._delay, 1), n))
        self._last = self._initial.copy()
        self.lost = 0

    def is_lost(self, k: int) -> bool:
        """Whether packet k (0-based, sent at the k-th hit) is lost."""
        if self._loss <= 0.0:
            return False
        b = k // _DRAW_BLOCK
        if b != self._draw_block:
            self._draws = loss_draws(self._seed, b)
            self._draw_block = b
        return bool(self._draws[k % _DRAW_BLOCK] < self._loss)

    def _encode(self, u: np.ndarray, out: np.ndarray) -> None:
        if self._q > 0:
            np.divide(u, self._q, out=out)
            np.round(out, out=out)
            out *= self._q
        else:
            out[:] = u

    def _lost_members(self, sent: np.ndarray) -> np.ndarray:
        """Whether each member's packet sent[m] is lost, shape (N,); draws as :meth:`is_lost`."""
        out = np.zeros(sent.shape, dtype=bool)
        if self._loss <= 0.0:
            return out
        blocks = sent // _DRAW_BLOCK
        for b in np.unique(blocks).tolist():
            if self._member_draws[0] != b:
                self._member_draws = (b, np.stack([loss_draws(s, b) for s in self._seeds]))
            sel = blocks == b
            out[sel] = self._member_draws[1][sel, sent[sel] % _DRAW_BLOCK] < self._loss
        return out

    def _output_members(self, t: float) -> None:
        k, d = self._k, self._delay
        if is_sample_hit(t, self._t0, self.period):
            ready = k >= d
            sent = k - d
            lost = ready & self._lost_members(np.where(ready, sent, 0))
            for m in np.flatnonzero(lost).tolist():
                self.lost[m] += 1
                self.emit_member(m, t, "packet_lost", float(sent[m]))
            got = ready & ~lost
            if d == 0:
                self._encode(self.u.u, self._enc)
                self._last[got] = self._enc[got]
            elif got.any():
                self._last[got] = self._ring[got, k[got] % d]
        self.y.y[:] = self._last

    def output(self, t: float) -> None:
        if self.members is not None:
            self._output_members(t)
            return
        k, d = self._k, self._delay
        if not is_sample_hit(t, self._t0, self.period):
            pass  # between hits the receiver holds
        elif d == 0 or k >= d:
            sent = k - d
            if self.is_lost(sent):
                self.lost += 1
                self.emit(t, "packet_lost", float(sent))
            elif d == 0:
                self._encode(self.u.u, self._last)
            else:
                self._last[:] = self._ring[k % d]
        self.y.y[:] = self._last

    def update(self, t: float) -> None:
        if not is_sample_hit(t, self._t0, self.period):
            return
        if self.members is not None:
            if self._delay > 0:
                self._encode(self.u.u, self._enc)
                self._ring[self._rows_ix, self._k % self._delay] = self._enc
            self._k += 1
            return
        if self._delay > 0:
            # Sent after every output of this step, so u is this step's value.
            self._encode(self.u.u, self._ring[self._k % self._delay])
        self._k += 1
