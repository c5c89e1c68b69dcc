"""The robot drawing in PNG and PDF: the shapes of the diagram layer's drawing, painted.

The drawing's geometry and legend are computed once, in :mod:`des_robot.diagram.robot`; its
SVG is plain text written there (the diagram layer draws without a plotting library). PNG and
PDF need a rasteriser or a PDF writer, so this module paints the same shapes with matplotlib,
through :mod:`des_robot.trace.figures` (its own canvas, no date in the files).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from des_robot.core.model import Model
from des_robot.diagram.robot import RobotDrawing, legend, metres, robot_drawing, scale_length
from des_robot.trace.figures import new_figure, save_figure

__all__ = ["paint_robot"]


def paint_robot(model: Model | RobotDrawing, paths: Iterable[str | Path], *,
                cone_length: float | None = None) -> list[Path]:
    """Paint the robot drawing of ``model`` into each of ``paths`` (format from the suffix).

    Returns the paths written. ``cone_length`` is :func:`robot_drawing`'s.
    """
    from matplotlib.patches import Polygon

    d = model if isinstance(model, RobotDrawing) else robot_drawing(model,
                                                                      cone_length=cone_length)
    lines = legend(d)
    xmin, ymin, xmax, ymax = d.bounds
    pad = 0.04 * max(xmax - xmin, ymax - ymin)
    fig = new_figure(6.5, 6.5 + 0.2 * len(lines))
    ax = fig.add_axes((0.05, 0.03 * len(lines) + 0.05, 0.9, 0.88 - 0.03 * len(lines)))
    for c in d.cones:
        ax.add_patch(Polygon(c.polygon, closed=True, facecolor=c.colour, alpha=0.22,
                             edgecolor=c.colour, lw=0.5))
    ax.add_patch(Polygon(d.footprint, closed=True, facecolor="#eeeeee", edgecolor="#333333",
                         lw=1.5))
    for b in d.bumpers:
        ax.plot([p[0] for p in b.points], [p[1] for p in b.points], color="#111111", lw=4,
                solid_capstyle="round")
    (x0, y0), (x1, y1) = d.heading
    ax.annotate("", xy=(x1, y1), xytext=(x0, y0), arrowprops={"arrowstyle": "->", "lw": 2})
    for c in d.cones:
        ax.plot([c.pose[0]], [c.pose[1]], "o", ms=3, color=c.colour, mec="#333333", mew=0.5)
        ax.text(*c.label_at, str(c.index), ha="center", va="center", fontsize=6,
                color="#333333")
    for g in d.groups:
        for p in g.labels_at:
            ax.text(*p, g.name, ha="center", va="center", fontsize=9, fontweight="bold",
                    color=g.colour)
    bar = scale_length(xmax - xmin + 2 * pad)
    ax.plot([xmin, xmin + bar], [ymin - pad / 2] * 2, color="black", lw=2)
    ax.text(xmin + bar * 1.05, ymin - pad / 2, f"{metres(bar)} m", va="center", fontsize=8)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(d.name, fontsize=11, fontweight="bold")
    for k, (colour, body) in enumerate(lines):
        y = 0.03 * (len(lines) - k)
        if colour is not None:
            fig.text(0.04, y, "\u25a0", color=colour, fontsize=9, va="center")
        fig.text(0.07, y, body, fontsize=7.5, va="center")
    return save_figure(fig, paths)
