"""Experiment 2 of the paper (Section 5.4): experiment 1 plus a goal-directed client
(priority 5) that steers towards a goal with obstacles between it and the start:

    des-robot run sim/experiment2.py
    des-robot run sim/experiment2.py --world hallway
"""

from des_robot import Scenario, collision_avoidance, goal_directed, navigator

scenario = Scenario(
    name="experiment2",
    description="collision avoidance + goal-directed client + simple navigator",
    model="../models/labmate.py",
    world="lab",
    clients=[collision_avoidance(), goal_directed(), navigator(period=0.7)],
    start="start",
    goal="goal",
    until=600.0,
    seed=0,
)
