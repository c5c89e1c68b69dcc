"""Experiment 2 of the paper (Section 5.4): experiment 1 plus a goal-directed client
(priority 5) that steers towards a goal with obstacles between it and the start:

    des-robot run sim/experiment2.py
    des-robot run sim/experiment2.py --world hallway

The sonar noise, collision avoidance's figures and the server's window are experiment 1's
(sim/experiment1.py, docs/simulation.md).
"""

from pathlib import Path

from des_robot import Scenario, collision_avoidance, goal_directed, navigator
from des_robot.core.loader import load_file

EXPERIMENT1 = load_file(Path(__file__).parent / "experiment1.py")
SONAR_NOISE, AVOIDANCE, TIMING = EXPERIMENT1.SONAR_NOISE, EXPERIMENT1.AVOIDANCE, EXPERIMENT1.TIMING

scenario = Scenario(
    name="experiment2",
    description="collision avoidance + goal-directed client + simple navigator",
    model="../models/labmate.py",
    world="lab",
    clients=[collision_avoidance(**AVOIDANCE), goal_directed(), navigator(period=0.5)],
    start="start",
    goal="goal",
    noise=SONAR_NOISE,
    timing=TIMING,
    until=600.0,
    seed=0,
)
