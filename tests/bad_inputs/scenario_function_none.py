"""A scenario function that forgets to return its Scenario (the timing study calls it)."""

from des_robot import Scenario, navigator


def scenario(until: float = 1.0) -> Scenario:
    Scenario(name="forgotten", model="../../models/labmate.py", clients=[navigator()],
             until=until)
