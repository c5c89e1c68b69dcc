"""Tutorial step 3, a mistake: a transition to a state never declared, and a bad flag."""

from des_robot import Automaton

trike = Automaton(
    "trike",
    states={"WAITING": {"initial": True}, "ROLLING": {}, "STUCK": {"fault": "yes"}},
    events=["ROLL", "HOLD"],
    transitions=[("WAITING", "ROLL", "ROLING"), ("ROLLING", "HOLD", "WAITING")],
)
