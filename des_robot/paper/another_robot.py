"""The report's section "the same tool, another robot": the scout, from its model file alone.

The LABMATE's sections are made from ``models/labmate.py``; these entries are made the same
way from ``models/scout.py`` and ``sim/scout.py``: its checks, its ring and logical sensors,
its reaction table, its tolerance figures and its runs in the shipped worlds. Nothing of the
package changes between the two robots.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

from des_robot.analysis.tolerance import SonarParams, measurement_time, region_width
from des_robot.core.loader import load_model
from des_robot.diagram import table_markdown
from des_robot.experiments.run import run_scenario
from des_robot.paper.entries import Entry
from des_robot.paper.figures import plot_sensor_groups
from des_robot.paper.inputs import input_file

__all__ = ["another_robot_entries"]

SECTION = "the same tool, another robot (ours)"


def another_robot_entries(out: Path, seed: int,
                          progress: Callable[[str], None] = lambda step: None) -> list[Entry]:
    """The scout's model, table, tolerance figures and runs in the lab and the hallway."""
    progress("another robot: the scout")
    model = load_model(input_file("models", "scout.py"))
    robot = model.robot
    if robot is None or robot.sonar is None or robot.drive is None:
        return [Entry("The same tool, another robot", SECTION,
                      missing="models/scout.py declares no robot with a ring and a drive")]
    ring, drive = robot.sonar, robot.drive
    results = model.run_checks()
    rows = "\n".join(f"| {r.subject} | {r.check} | {'pass' if r.passed else 'FAIL: ' + r.detail} "
                     f"|" for r in results)
    fans = ", ".join(f"{(math.degrees(a) + 180) % 360 - 180:.0f}" for a in ring.axes)
    entries = [Entry(
        "The same tool, another robot: the scout", SECTION,
        f"`models/scout.py` declares a robot unlike the LABMATE in every part: a round body "
        f"{2 * max(math.hypot(x, y) for x, y in robot.body.polygon) if robot.body else 0:.2f} m "
        f"across, a {drive.kind} drive ({drive.speed:g} m/s, "
        f"{math.degrees(drive.turn_rate):.0f} deg/s), {ring.n} sonars in two fans "
        f"(axes {fans} degrees from the heading), its own commands "
        f"({', '.join(model.commands)}), a rest state called {model.automaton.initial} and "
        f"its own reaction table over {len(model.sensors)} logical sensors. The same "
        f"`des-robot check`, `render`, `run` and `tolerance --model` read it; "
        f"{sum(r.passed for r in results)} of {len(results)} checks pass.",
        images=[plot_sensor_groups(model, out / "scout-sensors.png").name],
        markdown="| object | check | result |\n|---|---|---|\n" + rows + "\n")]
    table = model.tables[model.reactions.get("collision-avoidance", next(iter(model.tables)))]
    p = SonarParams.for_robot(robot)
    entries.append(Entry(
        f"The scout's reaction table ({table.name})", SECTION,
        "Inputs fed as the model's wiring says: "
        + ", ".join(f"{col} <- {feed.sensor}" for col, feed in
                    model.wiring[table.name].items() if hasattr(feed, "sensor"))
        + f". Its cone of {math.degrees(p.theta):.1f} degrees gives a region "
        f"{region_width(p, 2.0) * 100:.0f} cm wide at 2 m; a firing listens "
        f"t_m = {measurement_time(p) * 1e3:.1f} ms, {ring.firing_groups} groups a scan.",
        markdown=table_markdown(table)))
    for world in ("lab", "hallway"):
        progress(f"another robot in the {world}")
        folder = out / f"scout-{world}"
        s = run_scenario(input_file("sim", "scout.py"), folder, world=world, seed=seed).summary
        entries.append(Entry(
            f"The scout in the {world}", SECTION,
            f"Collision avoidance over its table and a navigator that drives ahead: "
            f"{s['simulated_time']:.0f} simulated seconds, {s['distance']:.1f} m travelled, "
            f"{s['selections']} selections, {s['collisions']} collisions, smallest clearance "
            f"{s['min_clearance']:.2f} m. The outline drawn at the start, the end and at each "
            f"takeover is the model's body.",
            images=[f"{folder.name}/trajectory.png"]))
    return entries
