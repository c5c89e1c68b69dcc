"""A fleet scenario (two robots): a live run is one robot, and says fleets do not run live."""

from pathlib import Path

from des_robot import Scenario, collision_avoidance
from des_robot.experiments.fleet import lab_fleet
from des_robot.geometry import load_world

HERE = Path(__file__).parent
world, members = lab_fleet(load_world(HERE / "../../sim/worlds/lab.json"), 2)

scenario = Scenario(name="fleet2", model="../../models/labmate.py", world=world,
                    clients=[collision_avoidance()], robots=members, until=1.0)
