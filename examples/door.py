"""A ten-line model file: a door that can jam. Try `des-robot check examples/door.py`."""

from des_robot import Automaton, Event, checks

door = Automaton(
    "door",
    states={"CLOSED": {"initial": True, "marked": True}, "OPEN": {}, "JAMMED": {"fault": True}},
    events=["open", "close", "reset", Event("jam", controllable=False)],
    transitions=[("CLOSED", "open", "OPEN"), ("OPEN", "close", "CLOSED"),
                 ("OPEN", "jam", "JAMMED"), ("JAMMED", "reset", "CLOSED")],
)
jam_exit = checks.left_only_by(door, "JAMMED", ["reset"])
