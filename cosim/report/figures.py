"""PNG figures of a report, drawn with matplotlib's Figure API on the Agg backend (no pyplot).

Drawing is kept cheap for a report rendered after every ``cosim run``: fixed margins,
widened only when a label would stick out (matplotlib's constrained layout drew each
figure several times over, about a second), and a signal with far more samples than
pixel columns drawn from its per-column extrema (:mod:`cosim.report.decimate`).

Every kind of :data:`cosim.pipeline.report_spec.FIGURE_KINDS` is a function
``(results, config) -> Figure``; :func:`render_figure` draws one and writes the PNG.
Ensembles (several ok runs of a variant) are drawn as the mean with a band.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from cosim.errors import ConfigError
from cosim.metrics import settling_time
from cosim.pipeline.report_spec import FigureConfig
from cosim.report.decimate import decimate, decimate_band
from cosim.report.resultset import ResultSet, label

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]
_WIDTH, _PANEL_HEIGHT = 8.0, 2.6
#: margins in inches: left (tick labels and y label), right, bottom (x label), top (title), between panels
_LEFT, _RIGHT, _BOTTOM, _TOP, _GAP = 0.9, 0.3, 0.55, 0.5, 0.3
_PAD = 0.05  # inches kept free around what is drawn
_DEFAULT_RUNS = {"signals": "first", "inter_event": "first"}
_DEFAULT_SPREAD = {"ensemble": "std"}


_TITLES = {"response": "Output vs reference", "error": "Tracking error", "input": "Control input",
           "inter_event": "Inter-event times", "transmissions": "Cumulative transmissions",
           "norm": "Norm", "signals": "Signals", "ensemble": "Ensemble mean and spread",
           "histogram": "Distribution", "xy": "Phase plot"}


def figure_title(cfg: FigureConfig) -> str:
    """The figure's title: ``cfg.title`` or one made from its kind and what it shows."""
    if cfg.title:
        return cfg.title
    what = ", ".join(cfg.signals) if cfg.signals else (cfg.metric or "")
    if cfg.kind in ("inter_event", "transmissions"):
        what = f"{cfg.component or 'all components'}, {cfg.event_kind}"
    return f"{_TITLES[cfg.kind]}: {what}" if what else _TITLES[cfg.kind]


def _variants(r: ResultSet, cfg: FigureConfig) -> list[str]:
    chosen = cfg.variants or r.variants
    unknown = [v for v in chosen if v not in r.variants]
    if unknown:
        raise ConfigError(f"figure {cfg.kind}: unknown variant(s) {', '.join(unknown)}; "
                          f"variants: {', '.join(r.variants)}")
    return [v for v in chosen if r.run_ids(v)]


def _new(panels: int, title: str) -> tuple[Figure, list]:
    height = 1.0 + _PANEL_HEIGHT * panels
    fig = Figure(figsize=(_WIDTH, height))
    FigureCanvasAgg(fig)
    panel = (height - _TOP - _BOTTOM - _GAP * (panels - 1)) / panels
    fig.subplots_adjust(left=_LEFT / _WIDTH, right=1 - _RIGHT / _WIDTH, bottom=_BOTTOM / height,
                        top=1 - _TOP / height, hspace=_GAP / panel)
    axes = fig.subplots(panels, 1, sharex=True, squeeze=False)[:, 0].tolist()
    fig.suptitle(title, y=1 - 0.12 / height, va="top")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return fig, axes


def _fit(fig: Figure) -> None:
    """Widen the margins where a label sticks out of the figure (long tick labels or titles).

    Measuring the extents lays the text out without drawing anything; the draw that
    follows reuses that layout, so a figure that fits costs nothing more.
    """
    w, h = fig.get_size_inches()
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    out = {"left": _PAD - box.x0, "right": box.x1 - (w - _PAD), "bottom": _PAD - box.y0,
           "top": box.y1 - (h - _PAD)}
    if max(out.values()) <= 0:
        return
    sp = fig.subplotpars
    fig.subplots_adjust(left=sp.left + max(out["left"], 0) / w, right=sp.right - max(out["right"], 0) / w,
                        bottom=sp.bottom + max(out["bottom"], 0) / h, top=sp.top - max(out["top"], 0) / h)


def _finish(fig: Figure, axes: list, cfg: FigureConfig, xlabel: str = "time [s]") -> Figure:
    axes[-1].set_xlabel(xlabel)
    labels = [ax.get_legend_handles_labels()[1] for ax in axes]
    same = all(lab == labels[0] for lab in labels)  # then one legend is enough
    for i, ax in enumerate(axes):
        if cfg.log:
            ax.set_yscale("log")
        if labels[i] and (i == 0 or not same):
            ax.legend(fontsize="small", loc="best")
    if xlabel.startswith("time") and (cfg.t_from is not None or cfg.t_to is not None):
        axes[-1].set_xlim(cfg.t_from, cfg.t_to)
    _fit(fig)
    return fig


def _span(t: np.ndarray, cfg: FigureConfig) -> tuple[float, float] | None:
    """The visible time range when the axis is limited, for :func:`decimate`."""
    if cfg.t_from is None and cfg.t_to is None or t.size == 0:
        return None
    return (float(t[0]) if cfg.t_from is None else cfg.t_from, float(t[-1]) if cfg.t_to is None else cfg.t_to)


def _draw(ax, t: np.ndarray, v: np.ndarray, color: str, name: str, cfg: FigureConfig,
          steps: bool = False) -> None:
    """Draw runs ``v`` (shape (runs, n)) of one variant: mean + band, first run, or all runs."""
    mode = cfg.runs or _DEFAULT_RUNS.get(cfg.kind, "mean")
    draw = "steps-post" if steps else "default"
    span = _span(t, cfg)
    if mode == "first" or v.shape[0] == 1:
        ax.plot(*decimate(t, v[0], span), color=color, label=name, drawstyle=draw, lw=1.3)
        return
    if mode == "all":
        for i, run in enumerate(v):
            ax.plot(*decimate(t, run, span), color=color, alpha=0.35, lw=0.8, drawstyle=draw,
                    label=f"{name} ({v.shape[0]} runs)" if i == 0 else None)
        return
    with np.errstate(invalid="ignore"):
        mean = np.nanmean(v, axis=0)
        spread = cfg.spread or _DEFAULT_SPREAD.get(cfg.kind, "quantile")
        if spread == "std":
            sd = np.nanstd(v, axis=0, ddof=1)
            lo, hi, what = mean - sd, mean + sd, "± 1 std"
        elif spread == "minmax":
            lo, hi, what = np.nanmin(v, axis=0), np.nanmax(v, axis=0), "min–max"
        elif spread == "quantile":
            q0, q1 = cfg.quantiles
            quantile = np.nanquantile if np.isnan(v).any() else np.quantile  # nanquantile is slow
            lo, hi = quantile(v, q0, axis=0), quantile(v, q1, axis=0)
            what = f"{q0 * 100:g}–{q1 * 100:g} %"
        else:
            lo = hi = None
    ax.plot(*decimate(t, mean, span), color=color, lw=1.4, drawstyle=draw, label=f"{name} mean of {v.shape[0]}")
    if lo is not None:
        ax.fill_between(*decimate_band(t, lo, hi, span), color=color, alpha=0.2, lw=0, step="post" if steps else None,
                        label=f"{name} {what}")


def _references(r: ResultSet, cfg: FigureConfig, signals: list[str], rid: str) -> list[str | float]:
    ref = cfg.reference
    if ref is None:
        return []
    if isinstance(ref, (int, float)):
        return [float(ref)] * len(signals)
    refs = r.expand([ref] if isinstance(ref, str) else list(ref), rid)
    if len(refs) == 1:
        return refs * len(signals)
    if len(refs) != len(signals):
        raise ConfigError(f"figure {cfg.kind}: {len(refs)} reference column(s) for {len(signals)} signal(s)")
    return refs


def _runs_of(r: ResultSet, variant: str, cfg: FigureConfig) -> list[str]:
    mode = cfg.runs or _DEFAULT_RUNS.get(cfg.kind, "mean")
    return r.run_ids(variant, "first" if mode == "first" else "all")


def _error_runs(r: ResultSet, variant: str, cfg: FigureConfig, sig: str, ref: str | float):
    t, v = r.stacked(_runs_of(r, variant, cfg), [sig] + ([ref] if isinstance(ref, str) else []))
    e = v[:, :, 0] - (v[:, :, 1] if isinstance(ref, str) else ref)
    return t, e, v


def fig_signal_panels(r: ResultSet, cfg: FigureConfig) -> Figure:
    """``signals``, ``ensemble``, ``response`` and ``input``: one panel per signal, lines per variant."""
    variants = _variants(r, cfg)
    rid = r.run_ids(variants[0])[0]
    signals = r.expand(cfg.signals, rid) if cfg.signals else r.columns(rid)[:8]
    refs = _references(r, cfg, signals, rid) if cfg.kind == "response" else []
    fig, axes = _new(len(signals), figure_title(cfg))
    for i, (ax, sig) in enumerate(zip(axes, signals)):
        for c, variant in enumerate(variants):
            t, v = r.stacked(_runs_of(r, variant, cfg), [sig])
            _draw(ax, t, v[:, :, 0], COLORS[c % len(COLORS)], variant, cfg, steps=cfg.kind == "input")
        if refs:
            ref = refs[i]
            if isinstance(ref, str):
                t, v = r.signal(rid, [ref])
                ax.plot(*decimate(t, v[:, 0], _span(t, cfg)), "k--", lw=1.0, label=f"reference {ref}")
            else:
                ax.axhline(ref, color="k", ls="--", lw=1.0, label=f"reference {ref:g}")
        ax.set_ylabel(cfg.ylabel or label(sig, cfg.unit or r.unit(sig)))
    return _finish(fig, axes, cfg)


def fig_error(r: ResultSet, cfg: FigureConfig) -> Figure:
    """Tracking error with the ±band·scale band and each variant's settling-time marker."""
    variants = _variants(r, cfg)
    rid = r.run_ids(variants[0])[0]
    signals = r.expand(cfg.signals, rid)
    refs = _references(r, cfg, signals, rid)
    fig, axes = _new(len(signals), figure_title(cfg))
    for ax, sig, ref in zip(axes, signals, refs):
        scale = cfg.reference_scale
        if scale is None:
            scale = abs(float(r.signal(rid, [ref])[1][-1, 0])) if isinstance(ref, str) else abs(float(ref))
        for c, variant in enumerate(variants):
            color = COLORS[c % len(COLORS)]
            t, e, _ = _error_runs(r, variant, cfg, sig, ref)
            if scale == 0:
                scale = float(np.nanmax(np.abs(e)))
            _draw(ax, t, e, color, variant, cfg)
            start = cfg.t_from if cfg.t_from is not None else t[0]
            window = t >= start
            with np.errstate(invalid="ignore"):
                ts = settling_time(t[window], np.nanmean(e, axis=0)[window], cfg.band, scale)
            if np.isfinite(ts):
                ax.axvline(t[window][0] + ts, color=color, ls=":", lw=1.5,
                           label=f"{variant}: settled after {ts:.3g} s")
        band = cfg.band * scale
        ax.axhspan(-band, band, color="0.5", alpha=0.18, lw=0, label=f"±{cfg.band * 100:g} % band")
        unit = cfg.unit or r.unit(sig)
        name = f"{sig} − {ref}" if isinstance(ref, str) else f"{sig} − {ref:g}"
        ax.set_ylabel(cfg.ylabel or label(f"error {name}" if len(name) < 28 else "error", unit))
    return _finish(fig, axes, cfg)


def fig_norm(r: ResultSet, cfg: FigureConfig) -> Figure:
    """2-norm per sample of the (expanded) signals, per variant."""
    variants = _variants(r, cfg)
    cols = r.expand(cfg.signals, r.run_ids(variants[0])[0])
    fig, axes = _new(1, figure_title(cfg))
    for c, variant in enumerate(variants):
        t, v = r.stacked(_runs_of(r, variant, cfg), cols)
        _draw(axes[0], t, np.linalg.norm(v, axis=2), COLORS[c % len(COLORS)], variant, cfg)
    unit = cfg.unit or r.unit(cols[0])
    axes[0].set_ylabel(cfg.ylabel or label(f"‖{', '.join(cfg.signals)}‖₂", unit))
    return _finish(fig, axes, cfg)


def fig_inter_event(r: ResultSet, cfg: FigureConfig) -> Figure:
    """Stem plot of inter-event times at each event's time, one panel per variant, minimum marked."""
    variants = _variants(r, cfg)
    fig, axes = _new(len(variants), figure_title(cfg))
    for c, (ax, variant) in enumerate(zip(axes, variants)):
        color = COLORS[c % len(COLORS)]
        times, gaps = [], []
        for rid in _runs_of(r, variant, cfg):
            t = r.event_times(rid, cfg.component, cfg.event_kind)
            times.append(t[1:])
            gaps.append(np.diff(t))
        t_all, g_all = np.concatenate(times), np.concatenate(gaps)
        if g_all.size == 0:
            ax.text(0.5, 0.5, f"{variant}: fewer than two events", transform=ax.transAxes, ha="center")
        else:
            markers, stems, base = ax.stem(t_all, g_all, linefmt="-", markerfmt="o", basefmt=" ")
            for artist in (markers, stems):
                artist.set_color(color)
            markers.set_markersize(2.5)
            stems.set_linewidth(0.7)
            markers.set_label(f"{variant}: {g_all.size} intervals")
            k = int(np.argmin(g_all))
            ax.plot(t_all[k], g_all[k], "v", color="k", ms=8,
                    label=f"min {g_all[k]:.3g} s at t = {t_all[k]:.3g} s")
        ax.set_ylabel(cfg.ylabel or "inter-event time [s]")
    return _finish(fig, axes, cfg)


def _horizon(r: ResultSet) -> tuple[float, float]:
    exp = r.spec.experiment
    if exp is not None:
        return exp.start, exp.stop
    t = r.events["time"]
    return (float(t.min()), float(t.max())) if len(t) else (0.0, 1.0)


def fig_transmissions(r: ResultSet, cfg: FigureConfig) -> Figure:
    """Cumulative number of events against the periodic scheme with period T."""
    variants = _variants(r, cfg)
    t0, t1 = _horizon(r)
    grid = np.linspace(t0, t1, 1000)
    fig, axes = _new(1, figure_title(cfg))
    ax = axes[0]
    for c, variant in enumerate(variants):
        counts = np.stack([np.searchsorted(r.event_times(rid, cfg.component, cfg.event_kind), grid, side="right")
                           for rid in _runs_of(r, variant, cfg)]).astype(float)
        _draw(ax, grid, counts, COLORS[c % len(COLORS)], f"{variant} ({counts[:, -1].mean():.0f})", cfg,
              steps=True)
    period = float(cfg.period)
    periodic = np.floor((grid - t0) / period + 1e-9) + 1
    ax.plot(grid, periodic, "k--", lw=1.0, label=f"periodic, T = {period:g} s ({periodic[-1]:.0f})")
    ax.set_ylabel(cfg.ylabel or "transmissions")
    return _finish(fig, axes, cfg)


def fig_histogram(r: ResultSet, cfg: FigureConfig) -> Figure:
    """Histogram of one metric's values across runs, one colour per variant."""
    variants = _variants(r, cfg)
    m = r.metrics[r.metrics["metric"] == cfg.metric]
    if m.empty:
        raise ConfigError(f"figure histogram: metric '{cfg.metric}' not in the results; "
                          f"metrics: {', '.join(sorted(set(r.metrics['metric']))) or 'none'}")
    finite = m["value"].to_numpy(np.float64)
    finite = finite[np.isfinite(finite)]
    edges = np.histogram_bin_edges(finite if finite.size else [0.0, 1.0], bins=cfg.bins)
    fig, axes = _new(1, figure_title(cfg))
    for c, variant in enumerate(variants):
        vals = m.loc[m["variant"] == variant, "value"].to_numpy(np.float64)
        vals = vals[np.isfinite(vals)]
        axes[0].hist(vals, bins=edges, alpha=0.55, color=COLORS[c % len(COLORS)],
                     label=f"{variant} (n={vals.size})")
    from cosim.report.tables import metric_unit  # tables imports nothing of figures

    axes[0].yaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0].set_ylabel(cfg.ylabel or "runs")
    return _finish(fig, axes, cfg, xlabel=label(cfg.metric or "", cfg.unit or metric_unit(r, cfg.metric or "")))


def fig_xy(r: ResultSet, cfg: FigureConfig) -> Figure:
    """signals[1] against signals[0] for the first run of each variant (e.g. u(v) against v)."""
    if len(cfg.signals) != 2:
        raise ConfigError(f"figure xy needs exactly two signals [x, y], got {cfg.signals}")
    variants = _variants(r, cfg)
    fig, axes = _new(1, figure_title(cfg))
    x_name, y_name = cfg.signals
    for c, variant in enumerate(variants):
        rid = r.run_ids(variant)[0]
        _t, v = r.stacked([rid], [x_name, y_name])
        # points, not a line: a held input jumps, and a line would draw chords across the jumps
        axes[0].plot(v[0, :, 0], v[0, :, 1], ls="none", marker=".", ms=2.5, color=COLORS[c % len(COLORS)],
                     label=variant)
    axes[0].set_ylabel(cfg.ylabel or label(y_name, r.unit(y_name)))
    return _finish(fig, axes, cfg, xlabel=label(x_name, r.unit(x_name)))


FIGURES: dict[str, Callable[[ResultSet, FigureConfig], Figure]] = {
    "response": fig_signal_panels, "input": fig_signal_panels, "signals": fig_signal_panels,
    "ensemble": fig_signal_panels, "error": fig_error, "norm": fig_norm,
    "inter_event": fig_inter_event, "transmissions": fig_transmissions, "histogram": fig_histogram,
    "xy": fig_xy,
}
"""Figure kind -> drawing function."""


def draw_figure(results: ResultSet, cfg: FigureConfig) -> Figure:
    """The matplotlib Figure of one figure entry (raises ConfigError when it cannot be drawn)."""
    if not _variants(results, cfg):
        raise ConfigError(f"figure {cfg.kind}: no successful runs to draw")
    return FIGURES[cfg.kind](results, cfg)


def render_figure(results: ResultSet, cfg: FigureConfig, path: Path) -> Path:
    """Draw ``cfg`` and write it as PNG to ``path`` (atomically)."""
    fig = draw_figure(results, cfg)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, format="png")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; a figure is for everyone
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
