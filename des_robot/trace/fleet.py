"""A fleet's outputs from its records: one summary per robot, the fleet's totals, the plot."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from des_robot.geometry import World
from des_robot.trace.figures import new_figure, save_plan
from des_robot.trace.trajectory import path_segments

__all__ = ["fleet_summary", "plot_fleet"]


def fleet_summary(per_robot: Mapping[str, dict[str, Any]],
                  records: Mapping[str, Sequence[dict[str, Any]]]) -> dict[str, Any]:
    """The fleet's totals from each robot's summary and records.

    A contact between two robots writes one ``collision`` record for each (naming the
    other): ``robot_robot`` counts the contacts once, ``robot_world`` the contacts with the
    world, ``pairs`` lists the robots of each contact with its time.
    """
    pairs: list[dict[str, Any]] = []
    world_hits = 0
    for name, recs in records.items():
        for r in recs:
            if r["kind"] != "collision":
                continue
            other = r.get("other")
            if other is None:
                world_hits += 1
            elif name < other:
                pairs.append({"t": r["t"], "robots": [name, other]})
    pairs.sort(key=lambda p: (p["t"], p["robots"]))
    stuck = {n: s["stuck_time"] for n, s in per_robot.items() if s["stuck_time"]}
    return {
        "robots": len(per_robot),
        "robot_robot": len(pairs),
        "robot_world": world_hits,
        "distance": round(sum(s["distance"] for s in per_robot.values()), 6),
        "stuck_robots": len(stuck),
        "stuck_time": round(sum(stuck.values()), 3),
        "selections": sum(s["selections"] for s in per_robot.values()),
        "goals_reached": sum(1 for s in per_robot.values() if s["goal_reached"]),
        "pairs": pairs,
    }


def plot_fleet(world: World, records: Mapping[str, Sequence[dict[str, Any]]],
               paths: Iterable[Path], *, title: str = "") -> list[Path]:
    """Every robot's path in one picture (one colour per robot), contacts marked."""
    from matplotlib import colormaps
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.patches import Polygon as MplPolygon

    x0, y0, x1, y1 = world.bounds
    size = 10.0 if len(records) < 200 else 16.0
    fig = new_figure(size, size * max(0.2, min(5.0, (y1 - y0) / max(x1 - x0, 1e-9))))
    ax = fig.add_subplot()
    bx, by = world.boundary.exterior.xy
    ax.plot(bx, by, color="black", lw=1.0, zorder=2)
    ax.add_collection(PatchCollection(
        [MplPolygon(list(ob.polygon.exterior.coords), closed=True) for ob in world.obstacles],
        facecolor="#bbbbbb", edgecolor="#777777", lw=0.3, zorder=1))
    cmap = colormaps["tab20"]
    lines, colours = [], []
    starts: list[tuple[float, float]] = []
    hits_world: list[tuple[float, float]] = []
    hits_robot: list[tuple[float, float]] = []
    for k, (_name, recs) in enumerate(records.items()):
        for xa, ya, xb, yb, _ in path_segments(recs):
            lines.append([(xa, ya), (xb, yb)])
            colours.append(cmap(k % 20))
        start = next((r for r in recs if r["kind"] == "start"), None)
        if start is not None:
            starts.append((start["x"], start["y"]))
        for r in recs:
            if r["kind"] == "collision":
                (hits_robot if "other" in r else hits_world).append((r["x"], r["y"]))
    lw = 1.2 if len(records) < 200 else 0.5
    ax.add_collection(LineCollection(lines, colors=colours, linewidths=lw, zorder=3))
    if starts:
        ax.scatter(*zip(*starts, strict=True), marker="s", s=10, color="#ff7f0e", zorder=4,
                   label="start")
    if hits_robot:
        ax.scatter(*zip(*hits_robot, strict=True), marker="X", s=40, color="#d62728",
                   zorder=5, label="robot-robot contact")
    if hits_world:
        ax.scatter(*zip(*hits_world, strict=True), marker="X", s=40, color="black",
                   zorder=5, label="robot-world contact")
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    return save_plan(fig, ax, title, paths)
