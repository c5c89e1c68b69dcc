"""The timing study on the warehouse AGV (models/agv.py): its central controller against the
distributed scheme built from its own model (one process per logical sensor it wires into its
table, four of 3, 2, 2 and 1 transducers, and the decider), in the warehouse:

    des-robot timing sim/agv_timing.py --vary scheme=centralized,distributed \
        --replications 5 --until 300 --out out/agv-timing

The AGV's ring is uneven (a front fan), so `--vary sensors=` is refused; every other
`--vary` of the study works as on the LABMATE (docs/timing.md).
"""

from des_robot import Scenario
from des_robot.studies.timing import SCHEMES, SensorCosts, distributed

costs = SensorCosts(read=0.002, interpret=0.003, io="serial")
"""The LABMATE study's per-transducer costs (sim/timing.py): 2 ms to read, 3 ms to interpret."""
schemes = SCHEMES

scenario = Scenario(
    name="agv-timing",
    description="AGV, distributed scheme: a process per logical sensor + navigator",
    model="../models/agv.py",
    world="warehouse",
    start="start",
    clients=distributed(costs),
    until=300.0,
    seed=0,
)
