# A model file with a syntax error on line 3.
from des_robot import Automaton
aut = Automaton("m", states={"A": {"initial": True}
