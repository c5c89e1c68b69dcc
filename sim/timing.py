"""The timing study (paper Sections 1 and 5): a central controller against the distributed
scheme, as the number of sonar transducers and processors grows.

    des-robot timing sim/timing.py --vary sensors=8,12,24,48 --vary processors=1,2,4 \
        --vary io=serial,parallel --replications 5 --until 300 --out out/timing

``des-robot run sim/timing.py`` runs the distributed scheme once, like any scenario.
"""

from des_robot import Scenario
from des_robot.studies.timing import SCHEMES, SensorCosts, distributed

# Per transducer: 2 ms to fetch a raw reading (I/O), 3 ms to interpret it (computing); the
# reads go over one serial link shared by every reader, for both schemes alike
# (`--vary io=serial,parallel` compares them).
costs = SensorCosts(read=0.002, interpret=0.003, io="serial")
schemes = SCHEMES  # "centralized" and "distributed"

scenario = Scenario(
    name="timing",
    description="distributed scheme: four logical sensors in parallel + navigator",
    model="../models/labmate.py",
    world="lab",
    clients=distributed(costs),
    until=300.0,
    seed=0,
)
