"""Experiment 3's outputs, from the trace alone: the map rebuilt, its accuracy, the picture."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from des_robot.geometry import FiringSchedule, Pose, SonarRing, World
from des_robot.studies.mapping.accuracy import accuracy
from des_robot.studies.mapping.clients import integrate
from des_robot.studies.mapping.grid import OccupancyGrid
from des_robot.trace.figures import new_figure, save_figure

__all__ = ["grid_from_records", "map_report", "monitor_log", "plot_map"]


def grid_from_records(records: Iterable[dict[str, Any]], ring: SonarRing) -> OccupancyGrid:
    """The map a builder made, rebuilt from its ``map_start`` and ``map_scan`` records.

    Raises
    ------
    ValueError
        If the records hold no ``map_start`` (no map builder ran).
    """
    grid: OccupancyGrid | None = None
    scans: list[tuple[list[Pose], np.ndarray]] = []
    for r in records:
        if r["kind"] == "map_start" and grid is None:
            keys = ("x0", "y0", "cell", "nx", "ny", "theta", "l_occ", "l_free", "clamp",
                    "max_range", "band")
            grid = OccupancyGrid(**{k: r[k] for k in keys})
        elif r["kind"] == "map_scan":
            scans.append(([Pose(*p) for p in r["poses"]], np.asarray(r["ranges"], float)))
    if grid is None:
        raise ValueError("the trace has no map_start record: no map builder ran")
    if scans:
        groups = FiringSchedule(n=ring.n, n_groups=len(scans[0][0])).groups
        integrate(grid, ring, groups, scans)
    return grid


def monitor_log(records: Iterable[dict[str, Any]]) -> str:
    """One line per ``monitor`` record, as the monitoring process would say it."""
    lines = [f"{'time (s)':>10}  message"]
    lines += [f"{r['t']:>10.3f}  {r['message']} ({r['sensor']}: {r['was']} -> {r['event']})"
              for r in records if r["kind"] == "monitor"]
    return "\n".join(lines) + "\n"


def plot_map(world: World, grid: OccupancyGrid, records: Sequence[dict[str, Any]],
             paths: Iterable[Path], *, title: str = "", scores: dict[str, Any] | None = None
             ) -> list[Path]:
    """The true world with the robot's path (left) beside the occupancy map (right)."""
    from matplotlib.patches import Polygon as MplPolygon

    from des_robot.trace.trajectory import path_segments

    x0, y0, x1, y1 = grid.bounds
    aspect = (y1 - y0) / max(x1 - x0, 1e-9)
    fig = new_figure(13, max(3.5, 6.2 * aspect) + 1.0)
    left, right = fig.subplots(1, 2, sharex=True, sharey=True)
    bx, by = world.boundary.exterior.xy
    left.fill(bx, by, color="#f7f7f2", zorder=0)
    for ax in (left, right):
        ax.plot(bx, by, color="black" if ax is left else "#d62728", lw=1.2 if ax is left
                else 0.6, zorder=3, alpha=1.0 if ax is left else 0.6)
        for ob in world.obstacles:
            ax.add_patch(MplPolygon(list(ob.polygon.exterior.coords), closed=True,
                                    facecolor="#bbbbbb" if ax is left else "none",
                                    edgecolor="#555555" if ax is left else "#d62728",
                                    lw=0.8 if ax is left else 0.6, zorder=3,
                                    alpha=1.0 if ax is left else 0.6))
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
    for xa, ya, xb, yb, _client in path_segments(records):
        left.plot([xa, xb], [ya, yb], color="#1f77b4", lw=1.2, zorder=4)
    left.set_ylabel("y (m)")
    left.set_title("true world and the robot's path", fontsize=10)
    shown = np.where(grid.seen > 0, grid.probability(), 0.5)
    image = right.imshow(shown, origin="lower", extent=(x0, x1, y0, y1), cmap="gray_r",
                         vmin=0.0, vmax=1.0, interpolation="nearest", zorder=1)
    fig.colorbar(image, ax=right, fraction=0.035, pad=0.02, label="P(occupied)")
    sub = "occupancy map from sonar arcs (red: true outlines)"
    if scores:
        sub += (f"\noccupied precision {scores['occupied_precision']:.2f}, recall "
                f"{scores['occupied_recall']:.2f}, free correct {scores['free_correct']:.2f}")
    right.set_title(sub, fontsize=10)
    left.set_xlim(x0, x1)
    left.set_ylim(y0, y1)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, paths)


def map_report(prepared: Any, out: Path) -> list[Path]:
    """Write ``map.png``, ``map.json`` (accuracy against the world) and ``monitor.log``."""
    records = prepared.sim.trace.records
    world, ring = prepared.world, prepared.sim.ring
    grid = grid_from_records(records, ring)
    scores = accuracy(grid, world)
    monitor = [r for r in records if r["kind"] == "monitor"]
    summary = {
        "scenario": prepared.scenario.name, "world": world.name, "seed": prepared.sim.seed,
        "grid": grid.settings(), "scans_used": sum(r["kind"] == "map_scan" for r in records),
        "scans": prepared.sim.bus.scans, "accuracy": scores,
        "monitor": {"messages": len(monitor),
                    "by_sensor": dict(Counter(f"{r['sensor']} {r['event']}" for r in monitor))},
    }
    js = out / "map.json"
    js.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    log = out / "monitor.log"
    log.write_text(monitor_log(records), encoding="utf-8")
    title = f"{prepared.scenario.name} in {world.name} (seed {prepared.sim.seed})"
    png = plot_map(world, grid, records, [out / "map.png"], title=title, scores=scores)
    return [*png, js, log]
