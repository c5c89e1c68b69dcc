"""The paper's Figures 3-10 drawn from the code's own geometry, and the scene-model study.

Figure 3 (the control scheme) is drawn from the model's own declarations: its logical
sensors, its clients with their kinds and priorities, its automaton. Figures 4-10 (the sonar
cone and the tolerance of approaching, moving sideways and rotating) are drawn from the
functions of :mod:`des_robot.analysis.tolerance` that the planner uses, so the pictures
are the formulas' own numbers. :func:`geometry_entries` returns them as report entries;
:func:`scene_entry` adds the sideways promise measured under several scene models.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from des_robot.analysis.tolerance import (
    SonarParams,
    approach,
    approach_regions,
    footprint,
    half_width,
    overlap_start,
    rotate,
    rotation_footprints,
    sideways,
    sideways_regions,
)
from des_robot.analysis.tolerance.scenes import ASSUMPTIONS, scene_frequency
from des_robot.core.model import Model
from des_robot.core.sensors import ClientKind
from des_robot.diagram import query_events
from des_robot.errors import writing
from des_robot.paper.entry import Entry
from des_robot.trace.figures import new_figure

__all__ = ["SCENE_RUNS", "geometry_entries", "scene_entry"]

FIRST, SECOND, REGION, EDGE = "#1f77b4", "#d62728", "#2ca02c", "#000000"
Y, DY, DX, PHI = 2.0, 0.8, 0.2, math.radians(10.0)
"""The reading, approach, sideways move and rotation the figures draw (m, m, m, rad)."""


def _entry(title: str, section: str, text: str, image: str, markdown: str = "") -> Entry:
    return Entry(title, section, text, images=[image], markdown=markdown)


def _cone(ax: Any, apex: tuple[float, float], heading: float, theta: float, length: float,
          colour: str, label: str) -> None:
    """A sonar cone: apex, axis at ``heading`` from +y (counter-clockwise), half-angle."""
    from matplotlib.patches import Polygon

    pts = [apex]
    for a in (heading - theta, heading + theta):
        pts.append((apex[0] - length * math.sin(a), apex[1] + length * math.cos(a)))
    ax.add_patch(Polygon(pts, closed=True, alpha=0.12, color=colour, label=label))
    ax.add_patch(Polygon(pts, closed=True, fill=False, edgecolor=colour, lw=1.0))
    ax.plot([apex[0], apex[0] - length * math.sin(heading)],
            [apex[1], apex[1] + length * math.cos(heading)], color=colour, lw=0.6, ls=":")
    ax.plot(*apex, marker="o", color=colour, ms=5)


def _span(ax: Any, lo: float, hi: float, depth: float, colour: str, label: str | None,
          lw: float = 5.0, alpha: float = 0.8) -> None:
    ax.plot([lo, hi], [depth, depth], color=colour, lw=lw, alpha=alpha, solid_capstyle="butt",
            label=label)


def _finish(ax: Any, fig: Any, title: str, path: Path, *, legend: bool = True) -> Path:
    ax.set_aspect("equal")
    ax.set_xlabel("lateral x (m), positive to the right")
    ax.set_ylabel("depth y (m) along the first sensor's axis")
    ax.grid(alpha=0.25)
    ax.set_title(title, fontsize=9)
    if legend:
        ax.legend(fontsize=6.5, loc="lower left")
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path


# -- Figure 3: the control scheme, from the model --------------------------------------------


def plot_scheme(model: Model, path: Path) -> Path:
    """Figure 3: sensors, logical sensors, clients, multiplexer, controller, robot."""
    from matplotlib.patches import FancyBboxPatch

    fig = new_figure(10.0, 6.4)
    ax = fig.add_subplot()
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 6.3)
    ax.set_axis_off()

    def box(x: float, y: float, w: float, h: float, text: str, colour: str) -> None:
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05",
                                    facecolor=colour, edgecolor="#444444"))
        ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=7.5)

    def arrow(a: tuple[float, float], b: tuple[float, float], text: str = "",
              dashed: bool = False) -> None:
        ax.annotate("", xy=b, xytext=a, arrowprops={
            "arrowstyle": "->", "lw": 1.2, "ls": "--" if dashed else "-", "color": "#333333"})
        if text:
            ax.text((a[0] + b[0]) / 2, (a[1] + b[1]) / 2 + 0.08, text, fontsize=6.5,
                    ha="center", color="#333333")

    n = int(model.parameters.get("n_sensors", 24))
    box(0.2, 4.6, 2.0, 1.2, f"physical sensors\n{n} sonar transducers\n(dumb: raw readings)",
        "#eeeeee")
    sensors = "\n".join(f"{name}: {len(ls.sensors)}, "
                        f"{ls.fusion if isinstance(ls.fusion, str) else 'own'} fusion"
                        for name, ls in model.sensors.items())
    box(0.2, 2.3, 2.0, 1.9, "logical sensors\n(intelligent: events)\n" + sensors, "#dde8f6")
    arrow((1.2, 4.6), (1.2, 4.25), "readings")
    kinds = {ClientKind.COMMANDING_SENSOR: "commanding sensor",
             ClientKind.GENERAL_CONTROLLER: "general controller"}
    clients = [c for c in sorted(model.clients.values(), key=lambda c: c.priority)
               if c.kind in kinds]
    top = 5.8
    for c in clients:
        mid = top - 0.37
        box(3.0, top - 0.75, 2.2, 0.75, f"{c.name}\n{kinds[c.kind]}, priority {c.priority}",
            "#fdf0d5" if c.kind == ClientKind.COMMANDING_SENSOR else "#e6f4e6")
        arrow((5.2, mid + 0.12), (6.1, 3.55), "")
        arrow((6.1, 3.25), (5.2, mid - 0.12), "", dashed=True)
        arrow((2.2, 3.25), (3.0, mid), "")
        top -= 1.05
    ax.text(5.65, 5.75, "commands with signatures (solid);\nbroadcast of the selected command "
            "and state (dashed)", fontsize=6.5, ha="left")
    box(6.1, 2.9, 1.6, 1.0, "multiplexer (server)\nselects one command\nper window by "
        "priority", "#f3e0f3")
    arrow((6.9, 2.9), (6.9, 2.05), "selected")
    aut = model.automaton
    queries = ", ".join(query_events(aut))
    box(6.1, 1.05, 1.6, 1.0, f"low-level controller\nthe model's automaton:\n{len(aut.states)} "
        f"states, {len(aut.events)} events", "#eeeeee")
    box(8.3, 1.05, 1.5, 1.0, "physical system\nLABMATE\n(simulated driver)", "#eeeeee")
    arrow((7.7, 1.55), (8.3, 1.55), "instructions")
    # the sensor space changes: from the robot round the top back to the physical sensors
    ax.plot([9.05, 9.05, 1.2], [2.05, 6.05, 6.05], color="#333333", lw=1.2)
    arrow((1.2, 6.05), (1.2, 5.85))
    ax.text(7.5, 6.1, "the sensor space changes", fontsize=6.5, ha="center")
    box(3.0, 0.2, 2.2, 0.7, "emergency exit: the bumper\nBUMP bypasses the multiplexer",
        "#f9d6d5")
    arrow((5.2, 0.55), (6.1, 1.3), "")
    ax.text(0.2, 1.5, f"queries accepted in any state,\nthe state unchanged:\n{queries}",
            fontsize=6.5)
    ax.set_title(f"The control scheme (paper Figure 3), drawn from model {model.name!r}: "
                 f"its logical sensors, clients and automaton", fontsize=9)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path


# -- Figures 4-10: the sonar geometry -----------------------------------------------------------


def plot_one_sensor(p: SonarParams, path: Path, y: float = Y) -> Path:
    """Figure 4: the simplified sonar model, the cone and the tolerance region 2z."""
    fig = new_figure(5.5, 5.5)
    ax = fig.add_subplot()
    z = half_width(p, y)
    _cone(ax, (0.0, 0.0), 0.0, p.theta, 1.2 * y / math.cos(p.theta), FIRST, "the cone")
    lo, hi = footprint(p, y)
    _span(ax, lo, hi, y, REGION, f"tolerance region 2z = {2 * z:.3f} m")
    ax.plot(0.6 * z, y, marker="*", color=EDGE, ms=10, ls="", label="p: the closest point")
    ax.annotate(f"z = y tan(theta) = {z:.3f} m", (z, y), xytext=(z + 0.05, y - 0.35),
                fontsize=7, arrowprops={"arrowstyle": "->", "lw": 0.6})
    ax.text(0.02, y / 2, f"y = {y:g} m", fontsize=7)
    return _finish(ax, fig, f"One sensor: the point is somewhere on 2z\n(theta = "
                            f"{math.degrees(p.theta):g} deg)", path)


def plot_approach(p: SonarParams, path: Path, y: float = Y, dy: float = DY) -> Path:
    """Figure 5: translation in the y direction, the footprint narrower by dx each side."""
    a = approach(p, y, dy)
    fig = new_figure(5.5, 5.5)
    ax = fig.add_subplot()
    length = 1.2 * y / math.cos(p.theta)
    _cone(ax, (0.0, 0.0), 0.0, p.theta, length, FIRST, f"first reading y = {y:g} m")
    _cone(ax, (0.0, dy), 0.0, p.theta, length - dy, SECOND,
          f"after moving dy = {dy:g} m: y' = {a.y_new:g} m")
    z = half_width(p, y)
    _span(ax, -z, z, y + 0.04, FIRST, f"2z = {2 * z:.3f} m", lw=3)
    _span(ax, -(z - a.shrink), z - a.shrink, y - 0.04, SECOND,
          f"2z' = {a.width:.3f} m", lw=3)
    for lo, hi in ((-z, -z + a.shrink), (z - a.shrink, z)):
        _span(ax, lo, hi, y, REGION, None, lw=7, alpha=0.5)
    ax.plot([], [], color=REGION, lw=6, alpha=0.5,
            label=f"dx = dy tan(theta) = {a.shrink:.3f} m each side")
    return _finish(ax, fig, f"Approaching: tolerance narrower by 2 dx; time dy / v_r + t_d "
                            f"= {a.move_time:.2f} s", path)


def plot_edge_cases(p: SonarParams, path: Path, y: float = Y, dy: float = DY) -> Path:
    """Figure 6: a farther reading after approaching: an edge in the side strips."""
    a = approach(p, y, dy)
    z = half_width(p, y)
    (strips,) = approach_regions(p, y, dy, y + 0.5)
    (left, right) = strips.intervals
    cases = [("case 1: edge on the left", [(-1.5 * z, (left[0] + left[1]) / 2)]),
             ("case 2: edges on both sides (a door way)",
              [(-1.5 * z, (left[0] + left[1]) / 2), ((right[0] + right[1]) / 2, 1.5 * z)]),
             ("case 3: edge on the right", [((right[0] + right[1]) / 2, 1.5 * z)])]
    fig = new_figure(11.0, 4.2)
    for i, (name, walls) in enumerate(cases):
        ax = fig.add_subplot(1, 3, i + 1)
        length = 1.15 * y / math.cos(p.theta)
        _cone(ax, (0.0, 0.0), 0.0, p.theta, length, FIRST, "first cone")
        _cone(ax, (0.0, dy), 0.0, p.theta, length - dy, SECOND, "after approaching")
        for k, (lo, hi) in enumerate(walls):
            _span(ax, lo, hi, y, EDGE, "wall" if k == 0 else None, lw=2.5)
        for lo, hi in strips.intervals:
            _span(ax, lo, hi, y - 0.06, REGION, None, lw=6, alpha=0.5)
        ax.plot([], [], color=REGION, lw=6, alpha=0.5,
                label=f"where the edge is: 2 strips of dx = {a.shrink:.3f} m")
        _finish(ax, fig, f"{name}\nfirst reading {y:g} m, the second farther than "
                         f"{a.y_new:g} m", path, legend=i == 0)
        ax.set_xlim(-1.6 * z, 1.6 * z)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path


def _two_cones(ax: Any, p: SonarParams, y: float, dx: float) -> None:
    length = 1.25 * y / math.cos(p.theta)
    _cone(ax, (0.0, 0.0), 0.0, p.theta, length, FIRST, "first pose")
    _cone(ax, (dx, 0.0), 0.0, p.theta, length, SECOND, f"after moving dx = {dx:g} m")


def plot_sideways(p: SonarParams, path: Path, y: float = Y, dx: float = DX) -> Path:
    """Figure 7: translation in the x direction and the overlap 2z - dx."""
    s = sideways(p, y, dx)
    z = half_width(p, y)
    fig = new_figure(5.5, 5.5)
    ax = fig.add_subplot()
    _two_cones(ax, p, y, dx)
    _span(ax, -z, dx + z, y + 0.05, "#999999", f"union 2z + dx = {s.union:.3f} m", lw=3)
    _span(ax, dx - z, z, y, REGION, f"overlap 2z - dx = {s.overlap:.3f} m")
    ax.axhline(dx / (2 * math.tan(p.theta)), color="#666666", lw=0.6, ls="--",
               label=f"the cones overlap beyond dx / (2 tan theta) = "
                     f"{dx / (2 * math.tan(p.theta)):.3f} m")
    return _finish(ax, fig, f"Moving sideways (turn, drive, turn back): "
                            f"{s.move_time:.2f} s", path)


def plot_same_reading(p: SonarParams, path: Path, y: float = Y, dx: float = DX) -> Path:
    """Figure 8: the same reading after moving sideways, the point in or out of the overlap."""
    inside, outside = sideways_regions(p, y, dx)
    fig = new_figure(10.0, 4.8)
    for i, (reg, points, name) in enumerate([
            (inside, [(0.5 * (inside.intervals[0][0] + inside.intervals[0][1]), y)],
             "one point in the overlap, seen by both"),
            (outside, [(0.5 * sum(iv), y) for iv in outside.intervals],
             "two points outside it, one per cone, at the same depth")]):
        ax = fig.add_subplot(1, 2, i + 1)
        _two_cones(ax, p, y, dx)
        for k, (lo, hi) in enumerate(reg.intervals):
            _span(ax, lo, hi, y, REGION, f"{reg.label}: P = {reg.probability:.3f}"
                  if k == 0 else None)
        ax.plot(*zip(*points, strict=True), marker="*", color=EDGE, ms=10, ls="",
                label="measured point(s)")
        _finish(ax, fig, f"y' = y = {y:g} m:\n{name}", path)
    fig.suptitle("P assumes the echoing point uniform over the union of the two footprints "
                 "(see the scene-model entry)", fontsize=8)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path


def plot_different_readings(p: SonarParams, path: Path, y: float = Y, dx: float = DX) -> Path:
    """Figure 9: y' > y (an edge in the strip left behind) and y' < y (in the new strip)."""
    fig = new_figure(10.0, 4.8)
    for i, y2 in enumerate((y + 0.6, y - 0.5)):
        (reg,) = sideways_regions(p, y, dx, y2)
        ax = fig.add_subplot(1, 2, i + 1)
        _two_cones(ax, p, y, dx)
        z = half_width(p, y)
        if y2 > y:
            _span(ax, -z, reg.intervals[0][1] - 0.02, y, EDGE, "wall, ends in the strip",
                  lw=2.5)
            _span(ax, dx + half_width(p, y2) - 0.3, dx + half_width(p, y2), y2, EDGE, None,
                  lw=2.5)
        else:
            lo, hi = reg.intervals[0]
            _span(ax, lo + 0.3 * (hi - lo), hi + 0.15, y2, EDGE, "nearer object", lw=2.5)
        for k, (lo, hi) in enumerate(reg.intervals):
            _span(ax, lo, hi, reg.depth - 0.05, REGION,
                  f"{'edge' if y2 > y else 'object'} here: width {reg.width:.3f} m "
                  f"(certain)" if k == 0 else None, lw=6, alpha=0.5)
        where = "the left dx strip" if y2 > y else "the right dx strip, at depth y'"
        _finish(ax, fig, f"y' = {y2:g} m {'>' if y2 > y else '<'} y = {y:g} m:\n{where}",
                path)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path


def plot_rotation(p: SonarParams, path: Path, y: float = Y, phi: float = PHI) -> Path:
    """Figure 10: rotating the robot by phi, the exact footprints and where overlap starts."""
    rot = rotate(p, y, phi)
    f1, f2 = rotation_footprints(p, y, phi)
    fig = new_figure(5.8, 5.8)
    ax = fig.add_subplot()
    length = 1.25 * y / math.cos(p.theta)
    _cone(ax, (0.0, 0.0), 0.0, p.theta, length, FIRST, "first reading")
    s2 = (-p.r * math.sin(phi), -p.r * (1 - math.cos(phi)))
    _cone(ax, s2, phi, p.theta, length, SECOND, f"after rotating phi = "
                                               f"{math.degrees(phi):g} deg")
    ax.plot(0.0, -p.r, marker="+", color=EDGE, ms=10, ls="", label=f"robot centre, r = {p.r:g} m")
    lo, hi = max(f1[0], f2[0]), min(f1[1], f2[1])
    _span(ax, lo, hi, y, REGION, f"overlap {rot.overlap:.3f} m (P = {rot.probability:.3f})")
    ax.axhline(rot.d_o, color="#666666", lw=0.6, ls="--",
               label=f"overlap starts at d_o = {overlap_start(p, phi):.3f} m")
    return _finish(ax, fig, f"Rotating: exact footprints at y = {y:g} m; time |phi| / w_r + "
                            f"t_d = {rot.move_time:.2f} s", path)


def geometry_entries(out: Path, model: Model, params: SonarParams | None = None
                     ) -> list[Entry]:
    """Figures 3-10 as report entries, each captioned with its section, then the scenes."""
    p = params or SonarParams()
    deg = math.degrees(p.theta)
    robot_name = model.robot.name if model.robot is not None else "model"
    robot_p = (SonarParams.for_robot(model.robot, t_d=p.t_d)
               if model.robot is not None and model.robot.sonar is not None
               and model.robot.drive is not None else p)
    return [
        _entry("Figure 3: the control scheme", "Section 3.2",
               "Drawn from the model's declarations: the physical and logical sensors, the "
               "clients with their kinds and priorities, the multiplexer that selects one "
               "command per window, the low-level controller that enforces the model's "
               "automaton, the robot, and the emergency exit (the bumper) that bypasses the "
               "multiplexer.",
               plot_scheme(model, out / "figure03-scheme.png").name),
        _entry("Figure 4: the simplified sonar model", "Section 4.1",
               f"The cone of half-angle theta = {deg:g} deg: a reading y = {Y:g} m puts the "
               f"closest point somewhere on the region 2z = 2 y tan(theta) = "
               f"{2 * half_width(p, Y):.3f} m. Assumes no noise and no crosstalk, and the "
               f"reading as the point's depth along the axis (docs/tolerance.md, Section 2).",
               plot_one_sensor(p, out / "figure04-sonar.png").name),
        # each of Figures 5-10 twice: the analysis's defaults, then the model's robot
        *(e for pair in zip(
            _figures_5_10(out, p, DEFAULT_WHO, ""),
            _figures_5_10(out, robot_p, f"The simulated robot ({robot_name}: "
                          f"{_params(robot_p)}, from the model)", f"-{robot_name}"),
            strict=True) for e in pair),
        scene_entry(out, p),
    ]


DEFAULT_WHO = ("The analysis's default parameters (SonarParams(): the paper's theta = 11 deg with "
               "our r = 0.30 m, v_r = 0.3 m/s and w_r = 0.5 rad/s, docs/tolerance.md)")
"""Whose parameters the first drawing of Figures 5-10 uses, as its caption says."""


def _params(p: SonarParams) -> str:
    return (f"r = {p.r:g} m, v_r = {p.v_r:g} m/s, w_r = {math.degrees(p.w_r):g} deg/s, "
            f"theta = {math.degrees(p.theta):g} deg")


def _figures_5_10(out: Path, p: SonarParams, who: str, suffix: str) -> list[Entry]:
    """Figures 5-10 drawn for ``p``, each caption beginning with ``who``.

    ``suffix`` tells the drawings' files apart; a non-empty one also marks the titles as the
    simulated robot's (the report draws the figures for the analysis's defaults and for the
    model's robot).
    """
    a, s, r = approach(p, Y, DY), sideways(p, Y, DX), rotate(p, Y, PHI)
    tag = " for the simulated robot" if suffix else ""
    return [
        _entry(f"Figure 5{tag}: translation in the y direction", "Section 4.1",
               f"{who}: "
               f"Moving dy = {DY:g} m towards the point narrows the region by dx = dy "
               f"tan(theta) = {a.shrink:.3f} m on each side, to {a.width:.3f} m, in "
               f"dy / v_r + t_d = {a.move_time:.2f} s. Certain (probability 1) in a static "
               f"scene.", plot_approach(p, out / f"figure05-approach{suffix}.png").name),
        _entry(f"Figure 6{tag}: different situations when moving in the y direction", "Section 4.1",
               f"{who}: "
               "A second reading farther than y - dy: the wall seen first does not reach the "
               "narrower cone, so its edge is in one of the two strips of width dx (cases 1 "
               "and 3) or the wall has an edge in each (case 2, a door way). The strips are "
               "`approach_regions`' own. A nearer reading cannot happen in a static scene.",
               plot_edge_cases(p, out / f"figure06-edges{suffix}.png").name),
        _entry(f"Figure 7{tag}: translation in the x direction", "Section 4.1",
               f"{who}: "
               f"Two parallel cones dx = {DX:g} m apart: at y = {Y:g} m they overlap over "
               f"2z - dx = {s.overlap:.3f} m of a union 2z + dx = {s.union:.3f} m (the "
               f"printed y tan(theta) - 2 dx is corrected in docs/tolerance.md). The turn, "
               f"drive and turn back take {s.move_time:.2f} s.",
               plot_sideways(p, out / f"figure07-sideways{suffix}.png").name),
        _entry(f"Figure 8{tag}: moving in the x direction with y' = y", "Section 4.1",
               f"{who}: "
               f"Same reading: one point in the overlap, probability (2z - dx) / (2z + dx) = "
               f"{s.probability:.3f}, or one point per cone outside it. The probability "
               f"assumes the echoing point uniform over the union of the two footprints; "
               f"the scene-model entry below measures it under other scenes.",
               plot_same_reading(p, out / f"figure08-same{suffix}.png").name),
        _entry(f"Figure 9{tag}: moving in the x direction with y' != y", "Section 4.1",
               f"{who}: "
               "A farther second reading: the first point is in the strip of width dx the "
               "second cone left (the left dx region); a nearer one: an object in the strip "
               "only the second cone covers, at the new depth (the right dx region). Both "
               "certain in a static scene without noise.",
               plot_different_readings(p, out / f"figure09-different{suffix}.png").name),
        _entry(f"Figure 10{tag}: rotating the robot phi degrees", "Sections 4.1 and 4.2",
               f"{who}: "
               f"The sensor on the ring (radius r = {p.r:g} m) turned by phi = "
               f"{math.degrees(PHI):g} deg about the robot's centre: the exact footprints "
               f"overlap over {r.overlap:.3f} m at {Y:g} m (probability {r.probability:.3f}, "
               f"the union assumption), and only beyond d_o = {r.d_o:.3f} m (the printed "
               f"d_o is corrected in docs/tolerance.md). Neighbours on the ring (Section "
               f"4.2) are the same picture with phi = 360 / N.",
               plot_rotation(p, out / f"figure10-rotation{suffix}.png").name),
    ]


# -- the sideways promise under other scenes --------------------------------------------------

SCENE_RUNS: tuple[tuple[str, str, dict[str, float]], ...] = (
    ("union", "union (the formula's assumption)", {}),
    ("first-footprint", "one point on the first footprint", {}),
    ("scatterers", "point scatterers, 1 per m^2", {"density": 1.0}),
    ("scatterers", "point scatterers, 5 per m^2", {"density": 5.0}),
    ("plane", "plane at up to 30 deg", {"max_angle": math.radians(30.0)}),
    ("plane", "plane at up to 5 deg", {"max_angle": math.radians(5.0)}),
)
"""The scene models the report compares, with their labels and parameters."""


def _scene_table(rows: Sequence[tuple[str, str, Any]]) -> str:
    lines = ["| scene | assumes | agreed / scenes | in overlap (± 2 s.e.) | formula |",
             "|---|---|---|---|---|"]
    for scene, label, r in rows:
        f = "-" if not r.agreed else f"{r.frequency:.3f} ± {2 * r.stderr:.3f}"
        lines.append(f"| {label} | {ASSUMPTIONS[scene]} | {r.agreed} / {r.trials} | {f} | "
                     f"{r.formula:.3f} |")
    return "\n".join(lines) + "\n"


def plot_scenes(p: SonarParams, path: Path, y: float = Y, trials: int = 3000) -> Path:
    """The frequency of the sideways promise against dx under each scene model."""
    z = half_width(p, y)
    dxs = np.linspace(0.02, 1.8 * z, 10)
    fig = new_figure(7.5, 4.8)
    ax = fig.add_subplot()
    ax.plot(dxs, [sideways(p, y, d).probability for d in dxs], color=EDGE, lw=2.5,
            label="formula (2z - dx) / (2z + dx)")
    for i, (scene, label, kw) in enumerate(SCENE_RUNS):
        res = [scene_frequency(p, y, float(d), scene, trials=trials, seed=i, **kw)
               for d in dxs]
        ax.errorbar(dxs, [r.frequency for r in res], yerr=[2 * r.stderr for r in res],
                    marker="o", ms=3, capsize=2, lw=1, label=label)
    ax.set_xlabel(f"sideways move dx (m), at y = {y:g} m (2z = {2 * z:.3f} m)")
    ax.set_ylabel("share of agreeing readings with the point in the overlap")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("The sideways promise depends on the scene (Monte Carlo, 2 s.e. bars; no bar "
                 "where no reading agreed)", fontsize=9)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path)
    return path


def scene_entry(out: Path, params: SonarParams | None = None, trials: int = 10000) -> Entry:
    """The sideways probability measured under several scene models, with a table."""
    p = params or SonarParams()
    rows = [(scene, label, scene_frequency(p, Y, DX, scene, trials=trials, seed=100 + i, **kw))
            for i, (scene, label, kw) in enumerate(SCENE_RUNS)]
    image = plot_scenes(p, out / "tolerance-scenes.png").name
    formula = rows[0][2].formula
    measured = [r.frequency for _, _, r in rows[1:] if r.agreed]
    spread = (f"ranges from {min(measured):.2f} to {max(measured):.2f}" if measured
              else "is not measured (no scene gave agreeing readings)")
    return _entry(
        "The sideways probability under other scene models", "Section 4.1 (Figure 8)",
        f"The promise (2z - dx) / (2z + dx) = {formula:.3f} at y = {Y:g} m, dx = {DX:g} m "
        f"holds when the echoing point is uniform over the union of the two footprints; the "
        f"cone geometry alone does not give it. Under the other scenes (each sensor reading "
        f"its nearest point, readings equal within 1 cm; {trials} scenes each, fixed seeds) "
        f"the share of agreeing readings whose point lies in the overlap {spread}. Sparse "
        f"point scatterers make agreeing readings almost always one and the same point; a "
        f"tilted plane makes them rare (the readings differ by about dx tan(angle)) and, "
        f"when they agree, the echo comes from a cone edge, which is in the overlap for one "
        f"sign of the tilt only. The union model's Monte Carlo only checks the formula's "
        f"arithmetic.", image, markdown=_scene_table(rows))
