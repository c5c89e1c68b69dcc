"""The timing study on the trike: its central controller against the distributed scheme built
from its own model (one process per logical sensor wired into its table, and the decider)."""

from des_robot import Scenario
from des_robot.studies.timing import SCHEMES, SensorCosts, distributed

costs = SensorCosts(read=0.002, interpret=0.003, io="serial")
"""Per-transducer costs: 2 ms to read, 3 ms to interpret (the LABMATE study's)."""
schemes = SCHEMES

scenario = Scenario(
    name="trike-timing",
    description="trike, distributed scheme: a process per logical sensor + navigator",
    model="trike.py",
    world="lab",
    clients=distributed(costs),
    until=60.0,
    seed=0,
)
