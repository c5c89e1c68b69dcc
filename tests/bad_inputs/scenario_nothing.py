# A scenario file without `scenario = Scenario(...)`.
from des_robot import navigator

clients = [navigator()]
