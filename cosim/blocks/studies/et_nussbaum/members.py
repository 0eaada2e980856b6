"""``controller.nussbaum_dsc`` on a member axis: the design law for N members at once.

Each function mirrors its one-run counterpart in :mod:`.controller` expression by
expression, with (N,) arrays where that one has floats, so that every member's
numbers are the one-run path's bitwise: the arithmetic is element-wise in the same
order and the transcendental functions are :mod:`math`'s (:mod:`cosim.blocks.vmath`).

:func:`output` and :func:`derivatives` run the same law in C over the members
(``nb_law`` of ``cosim/blocks/csrc/member_math.c``, one call for all of them: a numpy
pass costs about a hundred small-array operations per call, which is what event
location, calling the law on a few members again and again, paid). The numpy
functions below stay as the readable reference of the member-axis law, and serve
where the C law does not (more than ``NB_MAX`` stages).

The one-run block uses the same C law with one member (:func:`output_one`,
:func:`derivatives_into_one`, :class:`HeldIntegrator`), and raises what its Python law
(``NussbaumDSC._law``, the readable reference, still used where the C law does not
serve or ``c_law`` is False) raises: ``OverflowError`` where ``math.exp`` overflows,
``ValueError`` where ``math.cos`` is given an infinity, at the same point.
Keep the four in step when the law changes (tests/blocks/test_vectorised.py and
tests/blocks/test_member_law.py compare them).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from cosim.blocks import vmath
from cosim.blocks.member_c import NB_MAX, NbConst, library

if TYPE_CHECKING:  # pragma: no cover
    from cosim.blocks.studies.et_nussbaum.controller import NussbaumDSC

Array = np.ndarray


def exp_cos(xi: Array) -> Array:
    """:func:`.nussbaum_functions.exp_cos` of every element."""
    return vmath.exp(xi * xi) * vmath.cos(0.5 * math.pi * xi)


def sq_cos(xi: Array) -> Array:
    """:func:`.nussbaum_functions.sq_cos` of every element."""
    return xi * xi * vmath.cos(xi)


NUSSBAUM_MEMBERS: dict[str, Callable[[Array], Array]] = {"exp_cos": exp_cos, "sq_cos": sq_cos}


def ft_term(b: "NussbaumDSC", v: Array) -> Array:
    """``_ft_term`` of every member."""
    mag = vmath.power(np.abs(v), b._p_ft)
    if b._smooth:
        return mag * vmath.tanh(v / b._eps_s)
    return np.where(v != 0.0, np.copysign(mag, v), 0.0)


def s2(b: "NussbaumDSC", x: list[Array], v: Array) -> Array:
    """``_s2`` of every member: the nodes' exponentials in one (N, nodes) pass, summed in
    node order (``cumsum`` adds sequentially, as the one-run loop does; ``sum`` would not)."""
    zz = v * v
    zs = v
    for xk in x:
        zz = zz + xk * xk
        zs = zs + xk
    c2, dc2, neg_k2 = _node_arrays(b)
    e = vmath.exp(neg_k2 * (zz[:, None] - c2 * zs[:, None] + dc2))
    return np.cumsum(e, axis=1)[:, -1]


def _node_arrays(b: "NussbaumDSC") -> tuple[Array, Array, Array]:
    """(2 c_j, (n+1) c_j², -k2_j) of the RBF nodes, each shape (nodes,); cached on the block."""
    cached = b.__dict__.get("_member_nodes")
    if cached is None:
        cached = (np.array([2.0 * c for c, _, _ in b._nodes]), np.array([d for _, d, _ in b._nodes]),
                  np.array([-k2 for _, _, k2 in b._nodes]))
        b.__dict__["_member_nodes"] = cached
    return cached


def law(b: "NussbaumDSC", xp: Array, s: Array, yd: Array) -> dict[str, Any]:
    """``_law`` of every member: plant states ``xp`` (N, n), controller states ``s`` (N, 3n),
    reference ``yd`` (N,); lists of (N,) arrays, one per stage."""
    n = b.n
    x = [xp[:, i] for i in range(n)]
    xc = [s[:, i] for i in range(b._sl_xc.start, b._sl_xc.stop)]
    q = [s[:, i] for i in range(b._sl_q.start, b._sl_q.stop)] if b._comp else [0.0] * n
    theta = s[:, b._i_th]
    xi = [s[:, i] for i in range(b._sl_xi.start, b._sl_xi.stop)]
    z = [x[0] - yd] + [x[i] - xc[i - 1] for i in range(1, n)]
    v = [z[i] - q[i] for i in range(n)]
    v3 = [vi * vi * vi for vi in v]
    s2s = [s2(b, x, v[i]) if b._nn[i] else 0.0 for i in range(n)]
    abar = [(b._k[i] + 0.75) * v[i] + theta * b._inv2a2[i] * v3[i] * s2s[i]
            + b._c[i] * ft_term(b, v[i]) for i in range(n)]
    nfun = NUSSBAUM_MEMBERS[b.p["nussbaum"]]
    nx = [nfun(xi_i) for xi_i in xi]
    alpha = [nx[i] * abar[i] for i in range(n)]
    mu0, iota, o = b._mu0, b._iota, b._o
    robust = iota * vmath.tanh(v3[-1] * iota / o)
    xi_drive = list(abar)
    if b._literal:
        a_n = alpha[-1]
        varpi = -(1.0 + mu0) * (a_n * vmath.tanh(v3[-1] * a_n / o) + robust)
    else:
        ab = abar[-1]
        wbar = (1.0 + mu0) * (ab * vmath.tanh(v3[-1] * ab / o) + robust)
        varpi = nx[-1] * wbar
        xi_drive[-1] = wbar
    return {"z": z, "v": v, "v3": v3, "s2": s2s, "alpha": alpha, "N": nx, "varpi": varpi,
            "xi_drive": xi_drive, "q": q, "xc": xc, "theta": theta, "xi": xi}


_GAINS = ("_k", "_c", "_gamma", "_kappa", "_l", "_inv2a2")
_NUSSBAUM_CODES = {"exp_cos": 0, "sq_cos": 1}


class _NotCopied:
    """A cache tied to this process and to the block's current arrays: a copy or a pickle of
    it is None (the copy of the block looks it up again)."""

    __slots__ = ()

    def __deepcopy__(self, memo: dict) -> None:
        return None

    def __copy__(self) -> None:
        return None

    def __reduce__(self) -> tuple:
        return (type(None), ())


class _CConstants(_NotCopied):
    """The packed ``NbConst`` and the arrays its pointers point to (kept alive here).

    A copy or a pickle of the block must not carry the raw pointers: both give None,
    and the copy packs its own on first use."""

    __slots__ = ("members", "raw", "keep")

    def __init__(self, members: int, raw: bytes | None, keep: list[Array]) -> None:
        self.members, self.raw, self.keep = members, raw, keep


def _constants(b: "NussbaumDSC", n_members: int) -> bytes | None:
    """The ``NbConst`` of the C law for ``n_members`` members (bytes), or None where the C
    law does not serve; cached on the block until its gains are rebound (the cache is
    dropped by ``bind_member_parameters``)."""
    cached = b.__dict__.get("_member_c")  # NussbaumDSC.bind_member_parameters drops it
    if cached is not None and cached.members == n_members:
        return cached.raw
    gains = tuple(getattr(b, g) for g in _GAINS)
    if b.n > NB_MAX or b.p["nussbaum"] not in _NUSSBAUM_CODES:
        b.__dict__["_member_c"] = _CConstants(n_members, None, [])
        return None
    c2, dc2, neg_k2 = _node_arrays(b)
    keep = [np.ascontiguousarray(a, dtype=float) for a in (c2, dc2, neg_k2)]
    keep.append(np.array(b._nn, dtype=float))
    keep.append(np.array(b._tau if b._tau else [1.0], dtype=float))
    for g in gains:  # (n, N): stage i's gain of every member
        keep.append(np.ascontiguousarray(np.stack([np.broadcast_to(np.asarray(gi, dtype=float), (n_members,))
                                                   for gi in g])))
    addr = [a.ctypes.data for a in keep]
    const = NbConst(b.n, len(b._nodes), int(b._comp), int(b._literal), int(b._smooth),
                    _NUSSBAUM_CODES[b.p["nussbaum"]], b._p_ft, b._eps_s, b._mu0, b._iota, b._o, b._beta,
                    b._lam, b._sigma, *addr)
    raw = bytes(const)
    b.__dict__["_member_c"] = _CConstants(n_members, raw, keep)
    return raw


def _c_outputs(b: "NussbaumDSC", const: bytes, x: Array, yd: Array) -> Array:
    """The C law's outputs of every member, (N, 6n + 2): [varpi, z, v, xi, N, alpha, q, theta]."""
    out = np.empty((x.shape[0], 6 * b.n + 2))
    library().nb_law(0, const, x.shape[0], b.u.x, x, yd, out)
    return out


def output(b: "NussbaumDSC") -> None:
    """``output`` of every member."""
    const = _constants(b, b.members)  # type: ignore[arg-type]
    if const is None:
        _output_numpy(b)
        return
    n = b.n
    yd = b.u.yd
    filters = b._filters_set
    if not filters.all():  # type: ignore[union-attr]
        pending = ~filters  # type: ignore[operator]
        for i in range(1, n):
            alpha = _c_outputs(b, const, b.x, yd)[:, 1 + 4 * n + i - 1]
            b.x[pending, i - 1] = alpha[pending]
        b._filters_set[pending] = True  # type: ignore[index]
    cols = _port_columns(b)
    if cols is not None:  # every output port at once, straight into the bus
        library().nb_law(2, const, b.x.shape[0], b.u.x, b.x, yd, cols)
        return
    out = _c_outputs(b, const, b.x, yd)
    y = b.y
    y.varpi[:, 0] = out[:, 0]
    y.z[:] = out[:, 1:1 + n]
    y.vc[:] = out[:, 1 + n:1 + 2 * n]
    y.xi[:] = out[:, 1 + 2 * n:1 + 3 * n]
    y.N[:] = out[:, 1 + 3 * n:1 + 4 * n]
    y.alpha[:] = out[:, 1 + 4 * n:1 + 5 * n]
    y.q[:] = out[:, 1 + 5 * n:1 + 6 * n]
    y.theta[:, 0] = out[:, -1]


_PORTS = ("varpi", "z", "vc", "xi", "N", "theta", "alpha", "q")


def _port_columns(b: "NussbaumDSC") -> Array | None:
    """The (N, 6n + 2) view of the bus that holds every output port in port order, where the
    ports are consecutive columns of one array (as the bus lays them out); else None.
    Cached on the block for its current port arrays."""
    y = b.y
    first = y.varpi
    cached = b.__dict__.get("_member_cols")
    if cached is not None and cached[0] is first:
        return cached[1]
    view = None
    base = first.base
    if isinstance(base, np.ndarray) and base.ndim == 2 and base.dtype == np.float64 and \
            base.flags.c_contiguous and first.strides == base.strides:
        start = (first.__array_interface__["data"][0] - base.__array_interface__["data"][0]) // 8
        width = 6 * b.n + 2
        off, ok = start, 0 <= start and start + width <= base.shape[1]
        for name in _PORTS:
            port = getattr(y, name)
            ok = ok and port.base is base and port.strides == base.strides and port.shape[0] == base.shape[0] \
                and port.__array_interface__["data"][0] == base.__array_interface__["data"][0] + 8 * off
            off += port.shape[1]
        if ok and off == start + width:
            view = base[:, start:start + width]
    b.__dict__["_member_cols"] = (first, view)
    return view


def derivatives(b: "NussbaumDSC", x: Array) -> Array:
    """``derivatives`` of every member, shape (N, 3n)."""
    const = _constants(b, x.shape[0])
    if const is None:
        return _derivatives_numpy(b, x)
    d = np.empty((x.shape[0], 3 * b.n))
    library().nb_law(1, const, x.shape[0], b.u.x, x, b.u.yd, d)
    return d


def integrate(b: "NussbaumDSC", x: Array, h: Array, substeps: int, scheme: str, rows: int | None = None) -> bool:
    """Advance every member's state ``x`` (N, 3n) in place over ``h`` ((N, 1), s) as
    :func:`cosim.master.integrate.integrate` does with :func:`derivatives` (inputs held),
    in one C call; False (nothing done) where the C law does not serve. ``rows``, where
    given (0 <= rows <= N), advances only the first ``rows`` members (the others are left
    as they are: padding rows whose results nothing reads)."""
    const = _constants(b, x.shape[0])
    if const is None or scheme not in ("rk4", "euler") or not x.flags.c_contiguous:
        return False
    n = x.shape[0]
    library().nb_integrate(const, n, b.u.x, x, b.u.yd, h, substeps, int(scheme == "euler"), 0,
                           n if rows is None else rows)
    return True


# ---------------------------------------------------------------------- one run (N = 1)
# error codes of the C law (NB_OVERFLOW, NB_DOMAIN of member_math.c): what CPython's math raises
_LAW_ERRORS = {1: (OverflowError, "math range error"), 2: (ValueError, "math domain error")}


def _raise(code: int) -> None:
    kind, text = _LAW_ERRORS[code]
    raise kind(text)


class _OneRunCache(_NotCopied):
    """What the one-run C law looked up for the block's bound ports: whether the inputs are
    usable rows, the scratch row of outputs, the bus slice of the output ports. Tied to
    those port arrays: a copy or a pickle of the block gives None (looked up again)."""

    __slots__ = ("x", "yd", "usable", "out", "first", "cols", "state", "cconst", "const", "law")

    def __init__(self, b: "NussbaumDSC") -> None:
        self.x, self.yd = b.u.x, b.u.yd
        self.usable = one_row(self.x) and one_row(self.yd)
        self.out = np.empty(6 * b.n + 2)
        self.first: Array | None = None
        self.cols: Array | None = None
        # what output_one_ready checks and uses, set by output_one once it wrote through cols:
        # the state row it checked, the _CConstants of the constants and the law
        self.state: Array | None = None
        self.cconst: _CConstants | None = None
        self.const: bytes | None = None
        self.law: Callable[..., int] | None = None


def _one_cache(b: "NussbaumDSC") -> _OneRunCache:
    cache = b.__dict__.get("_one_run")
    if cache is None or cache.x is not b.u.x or cache.yd is not b.u.yd:
        cache = b.__dict__["_one_run"] = _OneRunCache(b)
    return cache


def one_run_constants(b: "NussbaumDSC", x: Array) -> bytes | None:
    """The C law's constants for a call of the one-run block ``b`` (one member) on state
    ``x``, or None where its Python law serves: ``b.c_law`` False, more than ``NB_MAX``
    stages, or an input or ``x`` not one contiguous float64 row (the C law reads one row)."""
    if not b.c_law or not _one_cache(b).usable or not one_row(x):
        return None
    return _constants(b, 1)


def one_row(a: object) -> bool:
    """Whether ``a`` is one contiguous float64 row (1-D), as the one-run C law reads and writes."""
    return isinstance(a, np.ndarray) and a.dtype == np.float64 and a.ndim == 1 and a.flags.c_contiguous


def output_one(b: "NussbaumDSC", const: bytes) -> None:
    """``NussbaumDSC.output`` of the one-run block with the C law; the ports are written only
    once the law has succeeded, as the Python law writes them."""
    lib = library()
    n = b.n
    cache = _one_cache(b)
    out = cache.out
    if not b._filters_set:
        # x_{i,c}(0) = α_{i-1}(0), one filter after the other as the Python law sets them
        for i in range(1, n):
            err = lib.nb_law(0, const, 1, b.u.x, b.x, b.u.yd, out)
            if err:
                _raise(err)
            b.x[i - 1] = out[1 + 4 * n + i - 1]
        b._filters_set = True
    err = lib.nb_law(2, const, 1, b.u.x, b.x, b.u.yd, out)  # the ports' order
    if err:
        _raise(err)
    y = b.y
    if cache.first is not y.varpi:
        cache.first, cache.cols = y.varpi, _one_port_columns(b)
    if cache.cols is not None:
        cache.cols[:] = out
        if b._filters_set is True:
            cache.state, cache.cconst, cache.const, cache.law = b.x, b.__dict__.get("_member_c"), const, lib.nb_law
        return
    off = 0
    for name in _PORTS:
        port = getattr(y, name)
        port[:] = out[off:off + port.shape[0]]
        off += port.shape[0]


def output_one_ready(b: "NussbaumDSC") -> bool:
    """:func:`output_one` where every look-up of its last call still holds (the same input,
    state and output arrays, the same constants, the filters set, ``c_law``): the law in
    one C call into the output ports. False (nothing done) where one does not hold."""
    cache = b.__dict__.get("_one_run")
    if cache is None or cache.state is not b.x or b._filters_set is not True or not b.c_law:
        return False
    u = b.u
    if cache.x is not u.x or cache.yd is not u.yd or cache.first is not b.y.varpi or \
            b.__dict__.get("_member_c") is not cache.cconst:
        return False
    out = cache.out
    err = cache.law(2, cache.const, 1, cache.x, cache.state, cache.yd, out)  # type: ignore[misc]
    if err:
        _raise(err)
    cache.cols[:] = out  # type: ignore[index]
    return True


def _one_port_columns(b: "NussbaumDSC") -> Array | None:
    """The slice of the one-run bus that holds every output port in port order, where the
    ports are consecutive slices of one 1-D array (as the bus lays them out); else None."""
    y = b.y
    base = y.varpi.base
    if not (isinstance(base, np.ndarray) and base.ndim == 1 and base.dtype == np.float64
            and base.flags.c_contiguous):
        return None
    addr = base.__array_interface__["data"][0]
    start = (y.varpi.__array_interface__["data"][0] - addr) // 8
    off = start
    for name in _PORTS:
        port = getattr(y, name)
        if port.base is not base or port.ndim != 1 or port.strides != (8,) or \
                port.__array_interface__["data"][0] != addr + 8 * off:
            return None
        off += port.shape[0]
    return base[start:off] if start >= 0 and off == start + 6 * b.n + 2 <= base.shape[0] else None


def derivatives_into_one(b: "NussbaumDSC", const: bytes, x: Array, out: Array) -> None:
    """``NussbaumDSC.derivatives(t, x)`` of the one-run block into ``out`` (3n,), C law.
    ``x`` and ``out`` are contiguous 1-D float64 (the integrator's state and stage slices)."""
    err = library().nb_law(1, const, 1, b.u.x, x, b.u.yd, out)
    if err:
        _raise(err)


class HeldIntegrator:
    """The one-run block's state advanced over a step in one C call (``nb_integrate`` with
    one member, strict): the arithmetic of :func:`cosim.master.integrate.integrate`, the
    inputs held, and on a law error the state as the one-run integrator leaves it when a
    derivative raises (the substeps before it applied), then the Python law's exception.

    Holds the block's packed constants (and the arrays they point to) while it lives; it
    is made per run by ``NussbaumDSC.held_integrator`` and never copied or pickled."""

    __slots__ = ("_b", "_keep", "_const", "_h", "_euler", "_call")

    def __init__(self, b: "NussbaumDSC", const: bytes, scheme: str) -> None:
        self._b = b
        self._keep = b.__dict__["_member_c"]  # the arrays the constants point to
        self._const = const
        self._h = np.empty(1)
        self._euler = int(scheme == "euler")
        self._call = library().nb_integrate

    def __call__(self, t: float, h: float, substeps: int) -> None:
        """Advance the block's ``x`` from t over h s (the law does not depend on t)."""
        b = self._b
        self._h[0] = h
        err = self._call(self._const, 1, b.u.x, b.x, b.u.yd, self._h, substeps, self._euler, 1)
        if err:
            _raise(err)


def _output_numpy(b: "NussbaumDSC") -> None:
    """``output`` of every member with the numpy law."""
    yd = b.u.yd[:, 0]
    filters = b._filters_set
    if not filters.all():  # type: ignore[union-attr]
        pending = ~filters  # type: ignore[operator]
        for i in range(1, b.n):
            alpha = law(b, b.u.x, b.x, yd)["alpha"][i - 1]
            b.x[pending, i - 1] = alpha[pending]
        b._filters_set[pending] = True  # type: ignore[index]
    lw = law(b, b.u.x, b.x, yd)
    y = b.y
    y.varpi[:, 0] = lw["varpi"]
    for name in ("z", "vc", "xi", "N", "alpha", "q"):
        cols = lw["v" if name == "vc" else name]
        out = getattr(y, name)
        for i, col in enumerate(cols):
            out[:, i] = col
    y.theta[:, 0] = lw["theta"]


def _derivatives_numpy(b: "NussbaumDSC", x: Array) -> Array:
    """``derivatives`` of every member with the numpy law, shape (N, 3n)."""
    n = b.n
    lw = law(b, b.u.x, x, b.u.yd[:, 0])
    alpha, v3, s2s, xc = lw["alpha"], lw["v3"], lw["s2"], lw["xc"]
    d = np.zeros((x.shape[0], 3 * n))
    for i in range(n - 1):
        d[:, i] = (alpha[i] - xc[i]) / b._tau[i]
    if b._comp:
        q = lw["q"]
        off = n - 1
        for i in range(n):
            dq = -b._kappa[i] * q[i] - b._l[i] * np.copysign(vmath.power(np.abs(q[i]), b._beta), q[i])
            if i < n - 1:
                dq = dq + ((xc[i] - alpha[i]) + q[i + 1])
            d[:, off + i] = dq
    d[:, b._i_th] = sum(b._lam * b._inv2a2[i] * v3[i] * v3[i] * s2s[i] for i in range(n)) \
        - b._sigma * lw["theta"]
    drive = lw["xi_drive"]
    for i in range(n):
        d[:, b._i_th + 1 + i] = b._gamma[i] * v3[i] * drive[i]
    return d
