"""Figures of the paper redrawn from the model: sonar grouping, reaction cases, tolerance."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from des_robot.core.model import Model
from des_robot.core.table import Command, NoCommand, OneOf
from des_robot.errors import writing
from des_robot.trace.figures import new_figure

__all__ = ["plot_reaction_cases", "plot_sensor_groups", "plot_tolerance_curves"]

def plot_sensor_groups(model: Model, path: Path) -> Path:
    """Figure 14: the ring's transducers, their cones, and the logical sensors.

    The robot drawing of ``des-robot render`` (:func:`~des_robot.paper.robot_figure.
    paint_robot`), so the report and the render show one picture of the robot.
    """
    from des_robot.paper.robot_figure import paint_robot

    (written,) = paint_robot(model, [path])
    return written


def _arrow(out: Any, state: str, mirror: bool) -> tuple[str, float]:
    """A text label and an arrow direction (degrees, 0 = forward) for a table output."""
    if isinstance(out, NoCommand):
        return "—", math.nan
    if isinstance(out, OneOf):
        return "TURN-L/R", math.nan
    assert isinstance(out, Command)
    name = out.name
    if mirror and name in ("TURN-LEFT", "TURN-RIGHT"):
        name = "TURN-RIGHT" if name == "TURN-LEFT" else "TURN-LEFT"
    direction = {"GO-FRWD": 0.0, "GO-BKWD": 180.0, "STOP": math.nan}.get(name)
    if direction is None:  # a turn: the new way of travel in this state
        sign = 1.0 if name == "TURN-LEFT" else -1.0
        direction = sign * 45.0 if state == "FORWARD" else 180.0 + sign * 45.0
    return name, direction


def plot_reaction_cases(model: Model, table_name: str, path: Path, *, mirror: bool) -> Path:
    """Figures 15 and 16: the robot in every close/far case and the reaction for each state."""
    from matplotlib.patches import Rectangle

    table = model.tables[table_name]
    cols = ("d_right", "d_left", "d_frwd", "d_bkwd")
    combos = list(table.combinations())
    states = table.domains["state"]
    cases = sorted({c[1:] for c in combos})
    fig = new_figure(13, 1.6 * len(states) + 0.5)
    for row, state in enumerate(states):
        for k, case in enumerate(cases):
            ax = fig.add_subplot(len(states), len(cases), row * len(cases) + k + 1)
            values = dict(zip(cols, case, strict=True))
            sides = {"d_frwd": (0.35, -0.35, 0.35, 0.35), "d_bkwd": (-0.35, -0.35, -0.35, 0.35),
                     "d_left": (-0.35, 0.35, 0.35, 0.35), "d_right": (-0.35, -0.35, 0.35, -0.35)}
            ax.add_patch(Rectangle((-0.3, -0.3), 0.6, 0.6, facecolor="#f0f0f0",
                                   edgecolor="#888888"))
            for col, (x0, y0, x1, y1) in sides.items():
                close = values[col] == "c"
                # robot frame: forward is up, left is left
                ax.plot([-y0, -y1], [x0, x1], color="#d62728" if close else "#2ca02c",
                        lw=4 if close else 1.5)
            label, direction = _arrow(table.lookup({"state": state, **values}), state, mirror)
            if not math.isnan(direction):
                rad = math.radians(direction)
                ax.annotate("", xy=(-0.28 * math.sin(rad), 0.28 * math.cos(rad)), xytext=(0, 0),
                            arrowprops={"arrowstyle": "->", "lw": 1.5})
            ax.set_title(label, fontsize=6)
            ax.set_xlim(-0.5, 0.5)
            ax.set_ylim(-0.5, 0.5)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            if k == 0:
                ax.set_ylabel(state, fontsize=8)
    how = "turns mirrored, as the simulated client executes them" if mirror else "as printed"
    fig.suptitle(f"Table 1 case by case ({how}); red = close, green = far; forward is up",
                 fontsize=9)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path


def plot_tolerance_curves(path: Path, params: Any = None) -> Path:
    """Section 4: the tolerance one sensor gives with distance, and what each strategy gains.

    ``params`` are the :class:`~des_robot.analysis.tolerance.SonarParams` of the robot
    (the defaults if omitted).
    """
    from des_robot.analysis.tolerance import SonarParams, min_width, region_width, ring, sideways

    p = params if params is not None else SonarParams()
    ys = np.linspace(p.y_min, 6.0, 200)
    fig = new_figure(7.5, 4.5)
    ax = fig.add_subplot()
    ax.plot(ys, [region_width(p, y) for y in ys], label="one reading: 2 y tan(theta)")
    wide = ys[2 * ys * math.tan(p.theta) > 0.2]  # the cones overlap only beyond this
    # the two curves below differ by 2 (0.1 - 0.5 tan(theta)), a few millimetres: the first
    # is drawn wide and pale under the second, dashed, so that both stay visible
    ax.plot(wide, [sideways(p, y, 0.2).overlap for y in wide], lw=6, alpha=0.35,
            label="after moving 20 cm sideways: overlap of the two cones (wide)")
    near = ys[ys > p.y_min + 0.5]
    ax.plot(near, [region_width(p, y - 0.5) for y in near], ls="--", lw=1.6,
            label="after approaching 0.5 m: 2 (y - 0.5) tan(theta) (dashed; within "
                  f"{abs(2 * (0.1 - 0.5 * math.tan(p.theta))) * 1000:.0f} mm of the one above)")
    ring_y = ys[ys > 1.0]
    ax.plot(ring_y, [ring(p, y, 24).overlap for y in ring_y],
            label="two neighbours on a 24-sonar ring, overlap")
    ax.axhline(min_width(p), color="grey", ls="--", lw=0.8,
               label="best possible: 2 y_min tan(theta)")
    ax.set_xlabel("range y (m)")
    ax.set_ylabel("tolerance: width of the region (m)")
    ax.set_title("Sonar tolerance (cone half-angle 11 degrees); derivations in docs/tolerance.md",
                 fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path
