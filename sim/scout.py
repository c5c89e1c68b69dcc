"""The scout robot (models/scout.py) wandering with collision avoidance and a navigator that
always drives ahead, as experiment 1 does with the LABMATE. Collision avoidance answers
with the scout's own table as written (its turns, its angles, no tuned extras):

    des-robot run sim/scout.py
    des-robot run sim/scout.py --world hallway
"""

from des_robot import Scenario, collision_avoidance, navigator

scenario = Scenario(
    name="scout",
    description="scout: collision avoidance over its own table + a navigator",
    model="../models/scout.py",
    world="lab",
    clients=[collision_avoidance(), navigator()],
    until=600.0,
    seed=0,
)
