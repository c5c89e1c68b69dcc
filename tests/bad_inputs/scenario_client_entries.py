# Client entries that are not recipes: a bare name and a number.
from des_robot import Scenario, collision_avoidance, custom, navigator

scenario = Scenario(name="bad", model="../../models/labmate.py",
                    world="../../sim/worlds/lab.json", clients=["navigator", 42])
