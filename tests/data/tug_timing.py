"""The timing study on the tug (tests/data/tug.py), written as a scenario function."""

from des_robot import Scenario
from des_robot.studies.timing import SensorCosts, distributed

costs = SensorCosts(read=0.002, interpret=0.003)


def scenario(until: float = 10.0, world: str = "lab") -> Scenario:
    """Both schemes' study on the tug; ``des-robot run`` runs its distributed scheme."""
    return Scenario(name="tug-timing", model="tug.py", world=world,
                    clients=distributed(costs), until=until, seed=0)
