# State data whose key is one of the state's own flags (any other key, `self` too, is fine).
from des_robot import Automaton

aut = Automaton("m", states={"A": {"initial": True, "data": {"self": 1, "initial": "yes"}}},
                events=["e"], transitions=[("A", "e", "A")])
