"""Experiment 3 (ours; the paper's text of it is lost): the sensors at three levels at once
(paper, Section 5.1). While collision avoidance (priority 1) and the simple navigator
(priority 9) drive the robot as in experiment 1, a monitoring process listens to the four
logical sensors as intelligent sensors only (close/far events, "obstacle close on the
left"), and a general controller builds an occupancy map from the raw ring (dumb sensors),
marking each reading's arc, its tolerance region, occupied and the cone before it free.

    des-robot run sim/experiment3.py
    des-robot run sim/experiment3.py --world hallway

Besides the standard outputs it writes map.png (the map beside the true world), map.json
(its accuracy against the world's geometry) and monitor.log.
"""

from pathlib import Path

from des_robot import Scenario, collision_avoidance, navigator
from des_robot.core.loader import load_file
from des_robot.studies.mapping.recipes import map_recipe, monitor_recipe
from des_robot.studies.mapping.reports import map_report

TUNED = load_file(Path(__file__).parent / "tuned.py").TUNED
"""Collision avoidance's tuned figures (sim/tuned.py), as in experiment 1."""

scenario = Scenario(
    name="experiment3",
    description="collision avoidance + navigator, a monitor and a map builder",
    model="../models/labmate.py",
    world="lab",
    clients=[collision_avoidance(**TUNED), navigator(period=0.7), monitor_recipe(),
             map_recipe()],
    until=600.0,
    seed=0,
    reports=[map_report],
)
