"""Experiment 2 of the paper (Section 5.4): experiment 1 plus a goal-directed client
(priority 5) that steers towards a goal with obstacles between it and the start:

    des-robot run sim/experiment2.py
    des-robot run sim/experiment2.py --world hallway

The sonar noise, collision avoidance's figures and the server's window are experiment 1's
(sim/experiment1.py, docs/simulation.md).
"""

from des_robot import Scenario, collision_avoidance, goal_directed, navigator
from des_robot.geometry.sonar import Dropout, ProportionalGaussian

SONAR_NOISE = [ProportionalGaussian(0.01), Dropout(0.01)]
AVOIDANCE = {"close": {"d_left": 0.5, "d_right": 0.5}, "balance_by": "answer"}
TIMING = {"server_window": 0.05}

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
