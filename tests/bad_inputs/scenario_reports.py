"""A scenario with reports: a live run cannot write them, and says so before it starts."""

from des_robot import Scenario, navigator


def report(prepared, out):
    return []


scenario = Scenario(name="reports", model="../../models/labmate.py", clients=[navigator()],
                    until=1.0, reports=[report])
