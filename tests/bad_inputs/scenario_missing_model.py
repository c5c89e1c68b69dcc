# A model path that does not exist.
from des_robot import Scenario, collision_avoidance, custom, navigator

scenario = Scenario(name="bad", model="no_such_model.py",
                    world="../../sim/worlds/lab.json", clients=[navigator()])
