"""The report's section "the same tool, another robot": the scout and the AGV, from their files.

The LABMATE's sections are made from ``models/labmate.py``; these entries are made the same
way from ``models/scout.py`` and ``sim/scout.py``, then from ``models/agv.py`` and
``sim/agv.py``: each robot's checks, its ring and logical sensors, its reaction table, its
tolerance figures and its runs in the shipped worlds. Nothing of the package changes between
the three robots.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

from des_robot.analysis.tolerance import SonarParams, measurement_time, region_width
from des_robot.core.loader import load_model
from des_robot.core.model import Model
from des_robot.core.robot import Drive, Robot, SonarRing
from des_robot.diagram import table_markdown
from des_robot.experiments.run import run_scenario
from des_robot.paper.entries import Entry
from des_robot.paper.figures import plot_sensor_groups
from des_robot.paper.inputs import input_file

__all__ = ["another_robot_entries"]

SECTION = "the same tool, another robot (ours)"


def another_robot_entries(out: Path, seed: int,
                          progress: Callable[[str], None] = lambda step: None) -> list[Entry]:
    """The scout's and the AGV's model, table, tolerance figures and runs."""
    return (_robot_entries(out, seed, progress, "scout", ("lab", "hallway"), _scout_shape)
            + _robot_entries(out, seed, progress, "agv", ("warehouse",), _agv_shape))


def _scout_shape(model: Model, robot: Robot, ring: SonarRing, drive: Drive) -> str:
    across = 2 * max(math.hypot(x, y) for x, y in robot.body.polygon) if robot.body else 0
    return (f"a round body {across:.2f} m across, {_drive(drive)}, {ring.n} sonars in two "
            f"fans (axes {_axes(ring)} degrees from the heading)")


def _agv_shape(model: Model, robot: Robot, ring: SonarRing, drive: Drive) -> str:
    xs, ys = zip(*robot.body.polygon, strict=True) if robot.body else ((0.0,), (0.0,))
    faults = [s for s, info in model.automaton.states.items() if info.fault]
    return (f"a rectangular body {max(xs) - min(xs):.2f} m x {max(ys) - min(ys):.2f} m, "
            f"{_drive(drive)} with a {drive.start_time:g} s start delay, {ring.n} sonars in "
            f"an uneven ring (axes {_axes(ring)} degrees from the heading), a bumper on its "
            f"{' and '.join(robot.bumpers.sides)} only, a fault state "
            f"{' '.join(faults)} that its checks say only an acknowledge command leaves")


def _drive(drive: Drive) -> str:
    return (f"a {drive.kind} drive ({drive.speed:g} m/s, "
            f"{math.degrees(drive.turn_rate):.0f} deg/s)")


def _axes(ring: SonarRing) -> str:
    return ", ".join(f"{(math.degrees(a) + 180) % 360 - 180:.0f}" for a in ring.axes)


def _robot_entries(out: Path, seed: int, progress: Callable[[str], None], key: str,
                   worlds: tuple[str, ...],
                   shape: Callable[[Model, Robot, SonarRing, Drive], str]) -> list[Entry]:
    """One robot's entries, from ``models/KEY.py`` and ``sim/KEY.py``."""
    title = "AGV" if key == "agv" else key
    progress(f"another robot: the {title}")
    model = load_model(input_file("models", f"{key}.py"))
    robot = model.robot
    if robot is None or robot.sonar is None or robot.drive is None:
        return [Entry(f"The same tool, another robot: the {title}", SECTION,
                      missing=f"models/{key}.py declares no robot with a ring and a drive")]
    ring, drive = robot.sonar, robot.drive
    results = model.run_checks()
    rows = "\n".join(f"| {r.subject} | {r.check} | {'pass' if r.passed else 'FAIL: ' + r.detail} "
                     f"|" for r in results)
    entries = [Entry(
        f"The same tool, another robot: the {title}", SECTION,
        f"`models/{key}.py` declares a robot unlike the LABMATE in every part: "
        f"{shape(model, robot, ring, drive)}, its own commands "
        f"({', '.join(model.commands)}), a rest state called {model.automaton.initial} and "
        f"its own reaction table over {len(model.sensors)} logical sensors. The same "
        f"`des-robot check`, `render`, `run` and `tolerance --model` read it; "
        f"{sum(r.passed for r in results)} of {len(results)} checks pass.",
        images=[plot_sensor_groups(model, out / f"{key}-sensors.png").name],
        markdown="| object | check | result |\n|---|---|---|\n" + rows + "\n")]
    table = model.tables[model.reactions.get("collision-avoidance", next(iter(model.tables)))]
    p = SonarParams.for_robot(robot)
    entries.append(Entry(
        f"The {title}'s reaction table ({table.name})", SECTION,
        "Inputs fed as the model's wiring says: "
        + ", ".join(f"{col} <- {feed.sensor}" for col, feed in
                    model.wiring[table.name].items() if hasattr(feed, "sensor"))
        + f". Its cone of {math.degrees(p.theta):.1f} degrees gives a region "
        f"{region_width(p, 2.0) * 100:.0f} cm wide at 2 m; a firing listens "
        f"t_m = {measurement_time(p) * 1e3:.1f} ms, {ring.firing_groups} groups a scan.",
        markdown=table_markdown(table)))
    for world in worlds:
        progress(f"another robot in the {world}")
        folder = out / f"{key}-{world}"
        s = run_scenario(input_file("sim", f"{key}.py"), folder, world=world, seed=seed).summary
        entries.append(Entry(
            f"The {title} in the {world}", SECTION,
            f"Collision avoidance over its table and a navigator that drives ahead: "
            f"{s['simulated_time']:.0f} simulated seconds, {s['distance']:.1f} m travelled, "
            f"{s['selections']} selections, {s['collisions']} collisions, smallest clearance "
            f"{s['min_clearance']:.2f} m. The outline drawn at the start, the end and at each "
            f"takeover is the model's body.",
            images=[f"{folder.name}/trajectory.png"]))
    return entries
