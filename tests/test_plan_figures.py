"""The figures of a plan read as they should: path.png shows its corner blends (in the legend
and on the path) and its tick labels clear of each other and of the axis labels."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

import asymbot
from asymbot import paths, plan, plan_figures


def _gap(a, b) -> float:
    """Pixels between two boxes (0 when they touch or overlap)."""
    return max(b.x0 - a.x1, a.x0 - b.x1, b.y0 - a.y1, a.y0 - b.y1, 0.0)


@pytest.fixture(scope="module", params=[((-0.1525, 0.0, 0.32), "x1"), ((0.0, -0.1525, 0.32), "x2")],
                ids=["along-x1", "along-x2"])
def drawn(request):
    at, axis = request.param
    best = plan.time_optimal(asymbot.Mechanism(), paths.adept_cycle(at, axis), tau_max=(60.0, 15.0, 15.0), grid=400)
    fig = plan_figures.path3d(best, best.sample(1e-3))
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return fig, canvas


def test_path_ticks_and_labels_do_not_overlap(drawn) -> None:
    fig, canvas = drawn
    renderer = canvas.get_renderer()
    a = fig.axes[0]
    for axis in (a.xaxis, a.yaxis, a.zaxis):
        lo, hi = sorted(axis.get_view_interval())
        shown = [t for loc, t in zip(axis.get_majorticklocs(), axis.get_ticklabels()) if lo <= loc <= hi]
        boxes = [t.get_window_extent(renderer) for t in shown]
        assert len(boxes) >= 2, axis.axis_name
        for b0, b1 in zip(boxes, boxes[1:]):
            assert _gap(b0, b1) >= 4.0, (axis.axis_name, [t.get_text() for t in shown])
        label = axis.label.get_window_extent(renderer)
        assert min(_gap(b, label) for b in boxes) >= 4.0, axis.label.get_text()


def test_path_shows_its_corner_blends(drawn) -> None:
    fig, canvas = drawn
    a = fig.axes[0]
    _, labels = a.get_legend_handles_labels()
    assert labels == ["corner blends", "start and end"]
    image = np.asarray(canvas.buffer_rgba())[..., :3].astype(int)
    red = np.abs(image - [214, 39, 40]).sum(axis=-1) < 60  # C3, the blends' colour
    legend = a.get_legend().get_window_extent()
    red[image.shape[0] - int(legend.y1) - 1:image.shape[0] - int(legend.y0) + 1,
        int(legend.x0):int(legend.x1) + 1] = False
    assert red.sum() > 100  # drawn on the path, not buried under its points
