"""PNG figures: valid, not blank, and drawing what they claim (markers, steps, minima)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

from cosim.errors import ConfigError
from cosim.metrics import settling_time
from cosim.pipeline.report_spec import FigureConfig

KINDS = ["response", "error", "input", "inter_event", "transmissions", "norm", "ensemble", "histogram", "signals",
         "xy"]


@pytest.mark.parametrize("name", KINDS)
def test_png_is_valid_and_not_blank(ensemble_report, name: str) -> None:
    path = ensemble_report.path.parent / "figures" / f"{name}.png"
    assert path in ensemble_report.figures
    assert path.stat().st_size > 5000
    img = imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 500
    ink = (img[..., :3] < 0.9).any(axis=2).mean()  # share of pixels that are not near-white
    assert 0.01 < ink < 0.9, ink
    assert f"](figures/{name}.png)" in ensemble_report.path.read_text()
    assert not ensemble_report.problems


def test_no_pyplot_in_report_package() -> None:
    import cosim.report

    for src in Path(cosim.report.__file__).parent.glob("*.py"):
        text = src.read_text()
        assert "import matplotlib.pyplot" not in text and "from matplotlib import pyplot" not in text, src


def _results(ensemble_dir: Path):
    from cosim.report.resultset import ResultSet

    return ResultSet.load(ensemble_dir)


def test_error_figure_marks_settling_time_of_the_mean_error(ensemble_dir: Path) -> None:
    from cosim.report.figures import draw_figure

    r = _results(ensemble_dir)
    cfg = FigureConfig(kind="error", signals=["plant.x[0]"], reference="ref.y[0]", band=0.05, t_from=0.2)
    ax = draw_figure(r, cfg).axes[0]
    markers = {ln.get_label().split(":")[0]: ln.get_xdata()[0] for ln in ax.lines if "settled" in ln.get_label()}
    assert set(markers) == {"fine", "coarse"}
    for variant, x in markers.items():
        t, v = r.stacked(r.run_ids(variant), ["plant.x[0]", "ref.y[0]"])
        e = (v[:, :, 0] - v[:, :, 1]).mean(axis=0)
        w = t >= 0.2
        assert x == pytest.approx(t[w][0] + settling_time(t[w], e[w], 0.05, 1.0), abs=1e-12)
    band = [p for p in ax.patches if "band" in p.get_label()] or \
           [c for c in ax.collections if "band" in str(c.get_label())]
    assert band, "settling band drawn"


def test_input_is_drawn_as_steps(ensemble_dir: Path) -> None:
    from cosim.report.figures import draw_figure

    ax = draw_figure(_results(ensemble_dir), FigureConfig(kind="input", signals=["ctrl.u"])).axes[0]
    assert ax.lines and all(ln.get_drawstyle() == "steps-post" for ln in ax.lines)
    assert ax.get_ylabel() == "ctrl.u[0] [N]"


def test_inter_event_marks_the_minimum(ensemble_dir: Path) -> None:
    from cosim.report.figures import draw_figure

    r = _results(ensemble_dir)
    fig = draw_figure(r, FigureConfig(kind="inter_event", component="tx"))
    ev = pd.read_parquet(ensemble_dir / "events.parquet")
    for ax, variant in zip(fig.axes, ["fine", "coarse"]):
        rid = r.run_ids(variant)[0]
        t = np.sort(ev.loc[(ev.run_id == rid) & (ev.component == "tx"), "time"].to_numpy())
        mark = next(ln for ln in ax.lines if ln.get_label().startswith("min"))
        assert mark.get_ydata()[0] == pytest.approx(np.diff(t).min(), rel=1e-12)


def test_transmissions_periodic_line(ensemble_dir: Path) -> None:
    from cosim.report.figures import draw_figure

    ax = draw_figure(_results(ensemble_dir), FigureConfig(kind="transmissions", component="tx", period=0.05)).axes[0]
    periodic = next(ln for ln in ax.lines if ln.get_label().startswith("periodic"))
    assert periodic.get_ydata()[-1] == pytest.approx(3.0 / 0.05 + 1)


def test_unknown_signal_is_a_config_error(ensemble_dir: Path) -> None:
    from cosim.report.figures import draw_figure

    with pytest.raises(ConfigError, match="not recorded"):
        draw_figure(_results(ensemble_dir), FigureConfig(kind="signals", signals=["nope.y"]))
    with pytest.raises(ConfigError, match="unknown variant"):
        draw_figure(_results(ensemble_dir), FigureConfig(kind="signals", variants=["nope"]))


def test_figure_config_rejects_missing_inputs() -> None:
    with pytest.raises(ValueError, match="needs signals, reference"):
        FigureConfig(kind="response")
    with pytest.raises(ValueError, match="needs period"):
        FigureConfig(kind="transmissions")
    with pytest.raises(ValueError):
        FigureConfig(kind="signals", colour="red")
