"""The warehouse AGV (models/agv.py) wandering among the racks: collision avoidance over its
own table as written and a navigator that drives ahead, as sim/scout.py does with the scout:

    des-robot run sim/agv.py
    des-robot run sim/agv.py --seed 3 --until 120
    des-robot monitor out/agv/trace.jsonl --spec models/agv.py:fsm

The table turns away from the close side as it is printed, and collision avoidance reads a
table as written unless the model's Reaction declares otherwise (docs/agv.md).
"""

from des_robot import Scenario, collision_avoidance, navigator
from des_robot.geometry.sonar import Dropout, ProportionalGaussian

SONAR_NOISE = [ProportionalGaussian(0.01), Dropout(0.01)]
"""1 % range noise and 1 % lost echoes, as experiments 1-2 have."""

scenario = Scenario(
    name="agv",
    description="warehouse AGV: collision avoidance over its own table + a navigator",
    model="../models/agv.py",
    world="warehouse",
    clients=[collision_avoidance(), navigator()],
    start="start",
    noise=SONAR_NOISE,
    until=300.0,
    seed=0,
)
