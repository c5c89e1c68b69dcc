"""Dynamic priorities (issue 23, item 6): experiment 2 with a goal-directed client whose
priority changes with the robot's state. Far from the goal it sends at its priority 5, as in
experiment 2; within 1.5 m of the goal it sends at priority 1, collision avoidance's, so that
its turns are no longer held off by a running reaction and tie with collision avoidance in a
window (the seeded draw decides) instead of losing:

    des-robot run sim/priorities.py
    des-robot run sim/priorities.py --world hallway

The paper lets each client set its priority with each command; the server log shows both
priorities of the goal-directed client (docs/ablations.md, "Dynamic priorities"). Everything
else is experiment 2's (sim/experiment2.py).
"""

from pathlib import Path

from des_robot import Scenario, collision_avoidance, goal_directed, navigator
from des_robot.core.loader import load_file

EXPERIMENT1 = load_file(Path(__file__).parent / "experiment1.py")
SONAR_NOISE, AVOIDANCE, TIMING = EXPERIMENT1.SONAR_NOISE, EXPERIMENT1.AVOIDANCE, EXPERIMENT1.TIMING
NEAR = 1.5
"""Metres from the goal within which the goal-directed client raises its priority."""
NEAR_PRIORITY = 1
"""Its priority there (collision avoidance's; far away it keeps the model's 5)."""

scenario = Scenario(
    name="priorities",
    description="experiment 2, the goal-directed client at priority 1 near the goal",
    model="../models/labmate.py",
    world="lab",
    clients=[collision_avoidance(**AVOIDANCE),
             goal_directed(near=NEAR, near_priority=NEAR_PRIORITY), navigator(period=0.5)],
    start="start",
    goal="goal",
    noise=SONAR_NOISE,
    timing=TIMING,
    until=600.0,
    seed=0,
)
