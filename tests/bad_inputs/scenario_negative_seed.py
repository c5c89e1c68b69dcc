# A negative seed.
from des_robot import Scenario, collision_avoidance, custom, navigator

scenario = Scenario(name="bad", model="../../models/labmate.py",
                    world="../../sim/worlds/lab.json", clients=[navigator()], seed=-1)
