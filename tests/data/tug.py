"""Tug: a rectangular tow robot with eight sonars in an uneven fan and three logical sensors.

A test robot for the studies on any robot (issue 21, item 5), unlike the LABMATE and the
Scout: a 0.7 m x 0.45 m rectangle, a differential drive, eight transducers whose axes are
not evenly spaced (a front fan of four 20 degrees apart, two flank transducers 40 degrees
further out, one straight to each side, none behind), its own command and state names, three
logical sensors (ahead, port, starboard) and its own first-match reaction table.
"""

import math

from des_robot import (
    Arg,
    Automaton,
    Bands,
    Body,
    Bumpers,
    ClientKind,
    ClientSpec,
    CommandSet,
    CommandSpec,
    DecisionTable,
    Drive,
    Event,
    Feed,
    LogicalSensor,
    Model,
    Reaction,
    Robot,
    SonarRing,
)

COMMANDS = CommandSet([
    CommandSpec("ROLL", Arg("d", "m", minimum=0, default=0, meaning="0 = until told"),
                "roll ahead"),
    CommandSpec("BACKUP", Arg("d", "m", minimum=0, default=0, meaning="0 = until told"),
                "roll back"),
    CommandSpec("PIVOT-PORT", Arg("a", "deg", minimum=0, strict=True, default=30,
                                  meaning="angle"), "pivot counter-clockwise"),
    CommandSpec("PIVOT-STBD", Arg("a", "deg", minimum=0, strict=True, default=30,
                                  meaning="angle"), "pivot clockwise"),
    CommandSpec("BRAKE", description="stop"),
    CommandSpec("REARM", description="clear a bumper fault"),
    CommandSpec("PING-POSE", description="report the pose"),
])

MOTION = {"ROLLING": "ROLL", "BACKING": "BACKUP", "PIVOT-P": "PIVOT-PORT",
          "PIVOT-S": "PIVOT-STBD"}
STATES = ("PARKED", *MOTION, "HALTED")
transitions = []
for state, cmd in MOTION.items():
    transitions.append(("PARKED", cmd, state))
    transitions.append((state, cmd, state))
    transitions += [(state, other, "PARKED") for other in MOTION.values() if other != cmd]
    transitions += [(state, "BRAKE", "PARKED"), (state, "FINISHED", "PARKED"),
                    (state, "KNOCK", "HALTED")]
transitions += [("PARKED", "BRAKE", "PARKED"), ("HALTED", "REARM", "PARKED")]
transitions += [(s, "PING-POSE", s) for s in STATES]

tug_fsm = Automaton(
    "tug",
    states={"PARKED": {"initial": True, "marked": True}, **{s: {} for s in MOTION},
            "HALTED": {"fault": True}},
    events=[*COMMANDS.events(),
            Event("FINISHED", controllable=False, description="a bounded motion ended"),
            Event("KNOCK", controllable=False, description="the bumper touched")],
    transitions=transitions,
    complete_over=list(COMMANDS),
    ignored={"PARKED": ["REARM"], **{s: ["REARM"] for s in MOTION},
             "HALTED": [*MOTION.values(), "BRAKE"]},
)

# 0: starboard beam, 1: starboard flank, 2-5: the front fan (20 degrees apart), 6: port
# flank, 7: port beam
AXES_DEG = (-90.0, -50.0, -30.0, -10.0, 10.0, 30.0, 50.0, 90.0)
ROBOT = Robot(
    "tug",
    body=Body.rectangle(0.7, 0.45),
    drive=Drive("differential", speed=0.3, turn_rate=math.radians(50.0), stop_time=0.2,
                track=0.4),
    sonar=SonarRing(n=8, angles=tuple(math.radians(a) for a in AXES_DEG), mount_radius=0.36,
                    theta=math.radians(12.5), y_min=0.1, y_max=5.0, firing_groups=2),
    bumpers=Bumpers(sides=("front", "back"), event="KNOCK"),
    bindings={"ROLL": "forward", "BACKUP": "backward", "PIVOT-PORT": "turn-left",
              "PIVOT-STBD": "turn-right", "BRAKE": "stop", "REARM": "reset",
              "PING-POSE": "get-position"},
    done_event="FINISHED",
)

SENSORS = {
    "SEE-AHEAD": LogicalSensor("SEE-AHEAD", (2, 3, 4, 5)),
    "SEE-PORT": LogicalSensor("SEE-PORT", (6, 7)),
    "SEE-STBD": LogicalSensor("SEE-STBD", (0, 1)),
}
BANDS = Bands("tight-open", [("tight", 0.1, 0.7), ("open", 0.7, 5.0)], range=(0.1, 5.0),
              hysteresis=0.05)

TI, OP = "tight", "open"
steer = DecisionTable.wide(
    "steer",
    description="Tug's reaction: ahead, port, starboard",
    inputs={"ahead": (TI, OP), "port": (TI, OP), "stbd": (TI, OP)},
    split="state", values=("ROLLING",),
    commands=COMMANDS,
    rows=[
        # ahead port stbd   ROLLING
        (OP, OP, OP, "-"),
        (OP, OP, TI, "PIVOT-PORT 20"),
        (OP, TI, OP, "PIVOT-STBD 20"),
        (OP, TI, TI, "-"),
        (TI, OP, OP, "PIVOT-PORT 90|PIVOT-STBD 90"),
        (TI, OP, TI, "PIVOT-PORT 90"),
        (TI, TI, OP, "PIVOT-STBD 90"),
        (TI, TI, TI, "BACKUP 0.3"),
    ],
)

model = Model(
    "tug",
    automaton=tug_fsm,
    commands=COMMANDS,
    tables={"steer": steer},
    interpretations={"tight-open": BANDS},
    sensors=SENSORS,
    clients={
        "collision-avoidance": ClientSpec("collision-avoidance",
                                          ClientKind.COMMANDING_SENSOR, 1),
        "navigator": ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9),
    },
    robot=ROBOT,
    wiring={"steer": {"ahead": Feed("SEE-AHEAD", "tight-open"), "port": Feed("SEE-PORT"),
                      "stbd": Feed("SEE-STBD")}},
    reactions={"collision-avoidance": Reaction("steer", left="port", right="stbd",
                                               ahead={"ROLLING": "ahead"})},
)
