"""A robot drawing as plain SVG text: no plotting library, the same bytes for the same model.

The writer places the shapes of a :class:`~des_robot.diagram.robot.RobotDrawing` on a page
as a plan of the world is drawn: the robot's x (its heading) to the right, its y (its left)
up. A scale bar and a legend below say what the cones' length and colours mean. Numbers are
written with fixed decimals and nothing depends on the clock or the process, so two renders
of one model are byte-identical.
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence

from des_robot.core.model import Model
from des_robot.diagram.robot import (
    Point,
    RobotDrawing,
    legend,
    metres,
    robot_drawing,
    scale_length,
)

__all__ = ["robot_svg"]

SPAN = 520.0
"""Pixels the longer side of the drawing spans."""
MARGIN = 30.0
LINE = 16.0
MIN_WIDTH = 640.0
FONT = "Helvetica, Arial, sans-serif"


def robot_svg(model: Model | RobotDrawing, *, cone_length: float | None = None) -> str:
    """The robot drawing of ``model`` (or of a drawing made already) as SVG text.

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> svg = robot_svg(load_model("models/labmate.py"))
    >>> svg.count('class="cone"'), svg.count('class="footprint"')
    (24, 1)
    """
    d = model if isinstance(model, RobotDrawing) else robot_drawing(model,
                                                                      cone_length=cone_length)
    xmin, ymin, xmax, ymax = d.bounds
    pad = 0.04 * max(xmax - xmin, ymax - ymin)
    xmin, ymin, xmax, ymax = xmin - pad, ymin - pad, xmax + pad, ymax + pad
    s = SPAN / max(xmax - xmin, ymax - ymin)
    top = MARGIN + 24.0
    draw_w = (xmax - xmin) * s
    width = max(MIN_WIDTH, draw_w + 4 * MARGIN)  # room for labels centred on the edge
    left = (width - draw_w) / 2
    bottom = top + (ymax - ymin) * s
    lines = legend(d)
    height = bottom + 36.0 + LINE * len(lines) + MARGIN / 2

    def at(p: Sequence[float]) -> tuple[float, float]:
        return left + (p[0] - xmin) * s, top + (ymax - p[1]) * s

    def xy(p: Sequence[float]) -> str:
        x, y = at(p)
        return f"{x:.2f},{y:.2f}"

    def pts(ps: Iterable[Point]) -> str:
        return " ".join(xy(p) for p in ps)

    def text(p: Point, body: str, extra: str = "") -> str:
        x, y = at(p)
        return f'<text x="{x:.2f}" y="{y:.2f}" {extra}>{html.escape(body)}</text>'

    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="{FONT}">',
        f"<title>{html.escape(d.name)}: the robot</title>",
        f'<rect width="{width:.0f}" height="{height:.0f}" fill="white"/>',
        f'<text x="{width / 2:.2f}" y="{MARGIN:.2f}" text-anchor="middle" font-size="15" '
        f'font-weight="bold">{html.escape(d.name)}</text>',
        '<g class="cones">',
    ]
    out += [f'<polygon class="cone" data-index="{c.index}" points="{pts(c.polygon)}" '
            f'fill="{c.colour}" fill-opacity="0.22" stroke="{c.colour}" stroke-opacity="0.7" '
            f'stroke-width="0.6"/>' for c in d.cones]
    out.append("</g>")
    out.append(f'<polygon class="footprint" points="{pts(d.footprint)}" fill="#eeeeee" '
               f'stroke="#333333" stroke-width="1.5"/>')
    out += [f'<polyline class="bumper" data-name="{html.escape(b.name)}" '
            f'points="{pts(b.points)}" fill="none" stroke="#111111" stroke-width="5" '
            f'stroke-linecap="round" stroke-linejoin="round"/>' for b in d.bumpers]
    (x0, _y0), (x1, y1) = d.heading
    head = 0.25 * (x1 - x0)
    out.append(f'<polyline class="heading" points="{pts(d.heading)}" fill="none" '
               f'stroke="black" stroke-width="2"/>')
    tip = [(x1 + head * 0.4, y1), (x1 - head * 0.3, y1 + head * 0.3),
           (x1 - head * 0.3, y1 - head * 0.3)]
    out.append(f'<polygon class="arrowhead" points="{pts(tip)}" fill="black"/>')
    out += [f'<circle class="transducer" cx="{at(c.pose)[0]:.2f}" cy="{at(c.pose)[1]:.2f}" '
            f'r="2.5" fill="{c.colour}" stroke="#333333" stroke-width="0.5"/>' for c in d.cones]
    out += [text(c.label_at, str(c.index), 'font-size="8" text-anchor="middle" '
                 'dominant-baseline="central" fill="#333333"') for c in d.cones]
    out += [text(p, g.name, f'class="group" font-size="12" font-weight="bold" '
                 f'text-anchor="middle" dominant-baseline="central" fill="{g.colour}"')
            for g in d.groups for p in g.labels_at]
    bar = scale_length(xmax - xmin)
    bx, by = left, bottom + 14.0
    out.append(f'<line class="scale" x1="{bx:.2f}" y1="{by:.2f}" x2="{bx + bar * s:.2f}" '
               f'y2="{by:.2f}" stroke="black" stroke-width="2"/>')
    out.append(f'<text x="{bx + bar * s + 6:.2f}" y="{by + 4:.2f}" font-size="11">'
               f"{metres(bar)} m</text>")
    y = by + 22.0
    for colour, body in lines:
        lx = MARGIN
        if colour is not None:
            out.append(f'<rect x="{lx:.2f}" y="{y - 9:.2f}" width="12" height="10" '
                       f'fill="{colour}" fill-opacity="0.6"/>')
            lx += 18
        out.append(f'<text x="{lx:.2f}" y="{y:.2f}" font-size="11">{html.escape(body)}</text>')
        y += LINE
    out.append("</svg>")
    return "\n".join(out) + "\n"
