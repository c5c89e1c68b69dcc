"""The scout robot (models/scout.py) wandering with collision avoidance and a navigator that
always drives ahead, as experiment 1 does with the LABMATE:

    des-robot run sim/scout.py
    des-robot run sim/scout.py --world hallway
"""

from des_robot import Scenario, collision_avoidance, navigator

scenario = Scenario(
    name="scout",
    description="scout: collision avoidance over its own table + a navigator",
    model="../models/scout.py",
    world="lab",
    clients=[collision_avoidance(mirror=False, angle=None, ahead_angle=None), navigator()],
    until=600.0,
    seed=0,
)
