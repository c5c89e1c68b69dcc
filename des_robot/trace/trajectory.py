"""Trajectory plots: the world, the path coloured by the client moving the robot, events.

A world's movers (moving obstacles) are drawn from their ``mover`` records: each one's
path as it was walked (dashed), its outline where it ended.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from des_robot.geometry import Body, Pose, World, footprint
from des_robot.trace.figures import new_figure, save_plan

__all__ = ["mover_paths", "path_segments", "plot_trajectory"]

COLOURS = {"collision-avoidance": "#d62728", "goal-directed": "#1f77b4", "navigator": "#2ca02c"}
OTHER = ("#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")


def path_segments(records: Iterable[dict[str, Any]]) -> list[tuple[float, float, float, float,
                                                                   str | None]]:
    """Straight pieces ``(x0, y0, x1, y1, client)`` of the path, from ``motion`` records.

    Between two motion records the robot translates along a line or turns in place, so
    joining the successive positions is the exact path.
    """
    moves = [r for r in records if r["kind"] == "motion" or (r["kind"] == "end" and "x" in r)]
    out = []
    for a, b in itertools.pairwise(moves):
        if (a["x"], a["y"]) != (b["x"], b["y"]):
            out.append((a["x"], a["y"], b["x"], b["y"], a.get("client")))
    return out


def mover_paths(records: Iterable[dict[str, Any]]) -> dict[str, list[tuple[float, float]]]:
    """Each mover's walked path: its corner points, from its ``mover`` records, in order.

    A mover walks in a straight line at constant speed between two of its records, so the
    points are exact; the last is where it was at the run's ``end`` record (or its last
    record, if there is no end).

    Examples
    --------
    >>> recs = [{"t": 0.0, "kind": "mover", "mover": "cart", "x": 0.0, "y": 0.0,
    ...          "heading": 0.0, "v": 0.5},
    ...         {"t": 4.0, "kind": "end", "state": "IDLE", "x": 9.0, "y": 9.0}]
    >>> mover_paths(recs)
    {'cart': [(0.0, 0.0), (2.0, 0.0)]}
    """
    last: dict[str, dict[str, Any]] = {}
    out: dict[str, list[tuple[float, float]]] = {}
    end = None
    for r in records:
        if r["kind"] == "mover":
            pts = out.setdefault(r["mover"], [])
            if not pts or pts[-1] != (r["x"], r["y"]):
                pts.append((r["x"], r["y"]))
            last[r["mover"]] = r
        elif r["kind"] == "end":
            end = r["t"]
    if end is not None:
        for name, r in last.items():
            if r.get("v"):
                dt = end - r["t"]
                h = float(r.get("heading", 0.0))
                p = (r["x"] + r["v"] * dt * math.cos(h), r["y"] + r["v"] * dt * math.sin(h))
                if p != out[name][-1]:
                    out[name].append(p)
    return out


def plot_trajectory(world: World, records: Sequence[dict[str, Any]], paths: Iterable[Path],
                    *, title: str = "", goal: tuple[float, float] | None = None,
                    body: Body | None = None) -> list[Path]:
    """Draw the run into each of ``paths`` (PNG, SVG, ... by suffix) and return them.

    With ``body`` (the model's robot, :func:`~des_robot.geometry.robot.body_for`) the
    robot's footprint is drawn at the start, at the end and where collision avoidance
    takes over.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon as MplPolygon

    fig = new_figure(9, 9 * _aspect(world))
    ax = fig.add_subplot()
    bx, by = world.boundary.exterior.xy
    ax.fill(bx, by, color="#f7f7f2", zorder=0)
    ax.plot(bx, by, color="black", lw=1.5, zorder=2)
    for hole in world.boundary.interiors:
        hx, hy = hole.xy
        ax.fill(hx, hy, color="#bbbbbb", zorder=1)
    for ob in world.obstacles:
        ax.add_patch(MplPolygon(list(ob.polygon.exterior.coords), closed=True,
                                facecolor="#bbbbbb", edgecolor="#555555", lw=0.8, zorder=1))
    colours: dict[str | None, str] = {}
    extra = iter(OTHER)
    for x0, y0, x1, y1, client in path_segments(records):
        if client not in colours:
            colours[client] = COLOURS.get(client or "", next(extra, "#333333"))
        ax.plot([x0, x1], [y0, y1], color=colours[client], lw=2.0, solid_capstyle="round",
                zorder=3)
    takeovers = _takeovers(records)
    if body is not None:
        for n, (pose, colour) in enumerate(_footprint_poses(records, takeovers)):
            outline = list(footprint(pose, body).exterior.coords)
            ends = n < 2  # start and end stand out; takeovers stay faint, there are many
            ax.add_patch(MplPolygon(outline, closed=True, facecolor="none", edgecolor=colour,
                                    lw=1.4 if ends else 0.5, alpha=0.9 if ends else 0.3,
                                    zorder=4))
    if takeovers:
        ax.scatter([p[0] for p in takeovers], [p[1] for p in takeovers], marker="o",
                   s=16, facecolors="none", edgecolors="#d62728", linewidths=0.8, alpha=0.7,
                   zorder=4)
    walked = mover_paths(records)
    outlines = {m.name: m for m in getattr(world, "movers", ())}
    for name, pts in walked.items():
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color="#555555", lw=1.2, ls="--",
                zorder=2)
        mover = outlines.get(name)
        if mover is not None:
            ax.add_patch(MplPolygon(list(mover.outline(*pts[-1]).exterior.coords),
                                    closed=True, facecolor="#d9c9a3", edgecolor="#555555",
                                    lw=0.8, zorder=2))
            ax.annotate(name, pts[-1], fontsize=7, ha="center", va="center", zorder=6)
    hits = [r for r in records if r["kind"] == "collision"]
    if hits:
        ax.scatter([r["x"] for r in hits], [r["y"] for r in hits], marker="X", s=120,
                   color="black", zorder=5)
    start = next((r for r in records if r["kind"] == "start"), None)
    if start is not None:
        ax.scatter([start["x"]], [start["y"]], marker="s", s=90, color="#ff7f0e", zorder=5)
    if goal is not None:
        ax.scatter([goal[0]], [goal[1]], marker="*", s=260, color="#ffbf00",
                   edgecolors="black", zorder=5)
    handles = [Line2D([0], [0], color=c, lw=2, label=str(k or "?")) for k, c in colours.items()]
    handles += [Line2D([0], [0], marker="o", ls="", markerfacecolor="none",
                       markeredgecolor="#d62728", label="collision avoidance takes over")]
    handles += [Line2D([0], [0], marker="s", ls="", color="#ff7f0e", label="start")]
    if goal is not None:
        handles.append(Line2D([0], [0], marker="*", ls="", color="#ffbf00", markersize=12,
                              label="goal"))
    if hits:
        handles.append(Line2D([0], [0], marker="X", ls="", color="black", label="collision"))
    if walked:
        handles.append(Line2D([0], [0], color="#555555", lw=1.2, ls="--",
                              label="mover's path (outline where it ended)"))
    ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.9)
    return save_plan(fig, ax, title, paths)


def _aspect(world: World) -> float:
    x0, y0, x1, y1 = world.boundary.bounds
    return max(0.35, min(1.6, (y1 - y0) / max(x1 - x0, 1e-9)))


def _takeovers(records: Sequence[dict[str, Any]]) -> list[tuple[float, float, float]]:
    """Poses ``(x, y, heading)`` where collision avoidance's command starts moving the robot."""
    out = []
    prev = None
    for r in records:
        if r["kind"] == "motion" and (r.get("v") or r.get("w")):
            if r.get("client") == "collision-avoidance" and prev != "collision-avoidance":
                out.append((r["x"], r["y"], float(r.get("heading", 0.0))))
            prev = r.get("client")
    return out


def _footprint_poses(records: Sequence[dict[str, Any]],
                     takeovers: Sequence[tuple[float, float, float]]
                     ) -> list[tuple[Pose, str]]:
    """Where to draw the footprint, with its colour: start and end, then the takeovers."""
    out = []
    for kind, colour in (("start", "#ff7f0e"), ("end", "#333333")):
        r = next((r for r in records if r["kind"] == kind and "x" in r), None)
        if r is not None:
            out.append((Pose(r["x"], r["y"], float(r.get("heading", 0.0))), colour))
    out += [(Pose(x, y, h), "#d62728") for x, y, h in takeovers]
    return out
