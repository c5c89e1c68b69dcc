"""A scenario function with declared parameters (for the --set cases)."""

from des_robot import Scenario, navigator


def scenario(robots: int = 2, spacing: float = 1.5, label: str = "x", verbose: bool = False
             ) -> Scenario:
    return Scenario(name=f"params-{label}", model="../../models/labmate.py",
                    clients=[navigator()], until=1.0)
