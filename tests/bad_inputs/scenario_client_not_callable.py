# A custom client whose process is not a function: refused in the scenario file, not blamed on
# the runtime.
from des_robot import Scenario, collision_avoidance, custom, navigator

scenario = Scenario(name="bad", model="../../models/labmate.py",
                    world="../../sim/worlds/lab.json",
                    clients=[collision_avoidance(), custom("probe", 42, priority=5)])
