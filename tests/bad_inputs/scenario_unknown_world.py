# A world file that is not there: the message names the scenario file.
from des_robot import Scenario, collision_avoidance, custom, navigator

scenario = Scenario(name="bad", model="../../models/labmate.py",
                    world="../../sim/worlds/atlantis.json", clients=[navigator()])
