"""A plain scenario (no parameters), for --set refused."""

from des_robot import Scenario, navigator

scenario = Scenario(name="plain", model="../../models/labmate.py", clients=[navigator()],
                    until=1.0)
