"""The trike wandering in the shipped lab: collision avoidance over its table, and a navigator."""

from des_robot import Scenario, collision_avoidance, navigator

scenario = Scenario(
    name="trike",
    description="trike: collision avoidance over its own table + a navigator",
    model="trike.py",
    world="lab",
    clients=[collision_avoidance(), navigator()],
    until=120.0,
    seed=0,
)
