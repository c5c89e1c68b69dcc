# A world file that is not valid JSON (the world file's other checks are world_io's).
from des_robot import Scenario, collision_avoidance, custom, navigator

scenario = Scenario(name="bad", model="../../models/labmate.py", world="world_not_json.json",
                    clients=[navigator()])
