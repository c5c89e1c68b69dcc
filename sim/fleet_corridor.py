"""Two LABMATEs meet head on in a corridor, each with experiment 1's clients (collision
avoidance, Table 1, and the simple navigator). The corridor is ``width`` wide: at 1.6 m
neither can pass the other, and each sees the other ahead and the walls on both sides, which
is the paper's deadlock (all sides close). docs/fleet.md shows what happens.

    des-robot run sim/fleet_corridor.py
    des-robot run sim/fleet_corridor.py --set width=3.0
"""

from pathlib import Path

import shapely

from des_robot import Scenario, collision_avoidance, navigator
from des_robot.core.loader import load_file
from des_robot.experiments.scenario import Member
from des_robot.geometry import World

TUNED = load_file(Path(__file__).parent / "tuned.py").TUNED
"""Collision avoidance's tuned figures (sim/tuned.py), as in experiment 1."""

def scenario(width: float = 1.6, length: float = 16.0, until: float = 300.0, seed: int = 0
             ) -> Scenario:
    """Robots ``east`` and ``west`` start 8 m apart, facing each other, mid-corridor."""
    corridor = World(f"corridor-{width:g}m", shapely.box(0.0, 0.0, length, width))
    mid = width / 2
    return Scenario(
        name="fleet-corridor",
        description="two robots head on in a corridor",
        model="../models/labmate.py",
        world=corridor,
        clients=[collision_avoidance(**TUNED), navigator(period=0.7)],
        robots=[Member("east", (length / 2 - 4.0, mid, 0.0)),
                Member("west", (length / 2 + 4.0, mid, 180.0))],
        until=until,
        seed=seed,
    )
