"""A timed model file: UPPAAL's dimmable lamp, two timed specs (the second one fails).

A press turns the lamp on dim and starts its clock ``y``; a second press within 5 time
units makes it bright, a later one turns it off; left dim, it goes off by itself after 10.
The user cannot press twice within 1 time unit (clock ``z``). ``des-robot verify`` and
``des-robot check`` read the two specs:

* ``lamp`` holds: bright is reachable, never less than 1 after the first press, dim lasts
  at most 10, and dim is left within 10;
* ``lamp-double-press`` claims that bright needs 2 time units between the presses; it does
  not hold, and the witness schedule shows two presses 1 apart.
"""

from des_robot.analysis.timed import Edge, Location, Network, TimedAutomaton
from des_robot.analysis.timed.spec import TimedSpec

lamp = TimedAutomaton(
    "lamp", clocks=["y"], initial="off",
    locations=[Location("off"), Location("low", invariant="y <= 10"), Location("bright")],
    edges=[Edge("off", "low", sync="press?", reset=["y"], label="press"),
           Edge("low", "bright", guard="y < 5", sync="press?", label="press quickly"),
           Edge("low", "off", guard="y >= 5", sync="press?", label="press slowly"),
           Edge("low", "off", guard="y == 10", label="time out"),
           Edge("bright", "off", sync="press?", label="press")])

user = TimedAutomaton(
    "user", clocks=["z"], initial="idle", locations=[Location("idle")],
    edges=[Edge("idle", "idle", guard="z >= 1", sync="press!", reset=["z"], label="press")])

NETWORK = Network([lamp, user], channels={"press": "binary"})

SPECS = [
    TimedSpec("lamp", NETWORK, [
        "E<> lamp.bright",
        "A[] !lamp.bright || y >= 1",
        "sup{lamp.low}: y <= 10",
        "lamp.low --> lamp.off || lamp.bright within 10",
    ]),
    TimedSpec("lamp-double-press", NETWORK, ["A[] !lamp.bright || y >= 2"]),
]
