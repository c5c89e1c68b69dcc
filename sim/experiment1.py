"""Experiment 1 of the paper (Section 5.4): collision avoidance (priority 1) and a simple
navigator that always sends GO-FRWD (priority 9). Run it in the lab and in the hallway:

    des-robot run sim/experiment1.py
    des-robot run sim/experiment1.py --world hallway
"""

from des_robot import Scenario, collision_avoidance, navigator

scenario = Scenario(
    name="experiment1",
    description="collision avoidance + simple navigator",
    model="../models/labmate.py",
    world="lab",
    clients=[collision_avoidance(), navigator(period=0.7)],
    until=600.0,
    seed=0,
)
