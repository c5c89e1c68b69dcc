"""A fleet: N LABMATEs, each with experiment 1's clients (collision avoidance and the simple
navigator), in N tiled copies of the lab joined by doorways (one robot to a lab, or
``per_lab`` to a lab for crowding). docs/fleet.md describes the run and its outputs.

    des-robot run sim/fleet.py --set robots=100
    des-robot run sim/fleet.py --set robots=1000 --until 60
    des-robot run sim/fleet.py --set robots=10 --set per_lab=10
"""

from pathlib import Path

from des_robot import Scenario
from des_robot.experiments.fleet import lab_fleet
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry import load_world

HERE = Path(__file__).parent
LAB = HERE / "worlds" / "lab.json"
EXPERIMENT1 = load_scenario(HERE / "experiment1.py")
"""Experiment 1 as it stands: each robot gets its clients, sonar noise and server window."""


def scenario(robots: int = 10, per_lab: int = 1, until: float = 600.0, seed: int = 0
             ) -> Scenario:
    """N LABMATEs running experiment 1 side by side (``per_lab`` of them in each lab)."""
    world, members = lab_fleet(load_world(LAB), robots, per_lab=per_lab, seed=seed)
    return Scenario(
        name="fleet",
        description=f"{robots} LABMATEs, experiment 1's clients, {per_lab} to a lab",
        model="../models/labmate.py",
        world=world,
        clients=EXPERIMENT1.clients,
        noise=EXPERIMENT1.noise,
        timing=EXPERIMENT1.timing,
        robots=members,
        until=until,
        seed=seed,
    )
