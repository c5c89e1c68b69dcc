"""Scout: a round differential-drive robot with 16 sonars, eight ahead and eight behind.

A second robot for the same tool, unlike the LABMATE in every part the model declares: a
round body (0.4 m across), a differential drive, a ring that is not even (two fans of eight
transducers, 20 degrees apart, about the heading and about its opposite, none looking
straight sideways), its own command names, a rest state called REST, and its own reaction
table over five logical sensors. All figures are ours, chosen to be plausible for a small
indoor robot (see docs/robots.md). Check it with ``des-robot check models/scout.py``.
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
    Robot,
    SonarRing,
    checks,
)

# -- commands ------------------------------------------------------------------------------
COMMANDS = CommandSet([
    CommandSpec("DRIVE", Arg("d", "m", minimum=0, default=0,
                             meaning="distance; 0 = until another command"), "drive ahead"),
    CommandSpec("REVERSE", Arg("d", "m", minimum=0, default=0,
                               meaning="distance; 0 = until another command"), "drive back"),
    CommandSpec("SPIN-LEFT", Arg("a", "deg", minimum=0, strict=True, default=30,
                                 meaning="angle"), "spin counter-clockwise a degrees"),
    CommandSpec("SPIN-RIGHT", Arg("a", "deg", minimum=0, strict=True, default=30,
                                  meaning="angle"), "spin clockwise a degrees"),
    CommandSpec("HALT", description="stop"),
    CommandSpec("CLEAR", description="clear a bumper fault"),
    CommandSpec("WHERE", description="report the pose"),
])

# -- the automaton: every change of motion passes REST, a bump leads to JAMMED ------------------
MOTION = {"AHEAD": "DRIVE", "BACK": "REVERSE", "SPIN-L": "SPIN-LEFT", "SPIN-R": "SPIN-RIGHT"}
STATES = ("REST", *MOTION, "JAMMED")
transitions = []
for state, cmd in MOTION.items():
    transitions.append(("REST", cmd, state))
    transitions.append((state, cmd, state))
    transitions += [(state, other, "REST") for other in MOTION.values() if other != cmd]
    transitions += [(state, "HALT", "REST"), (state, "ARRIVED", "REST"),
                    (state, "HIT", "JAMMED")]
transitions += [("REST", "HALT", "REST"), ("JAMMED", "CLEAR", "REST")]
transitions += [(s, "WHERE", s) for s in STATES]

scout_fsm = Automaton(
    "scout",
    description="Scout command/state diagram",
    states={"REST": {"initial": True, "marked": True}, **{s: {} for s in MOTION},
            "JAMMED": {"fault": True}},
    events=[*COMMANDS.events(),
            Event("ARRIVED", controllable=False, description="a bounded motion finished"),
            Event("HIT", controllable=False, description="a bumper touched an obstacle")],
    transitions=transitions,
    complete_over=list(COMMANDS),
    ignored={"REST": ["CLEAR"], **{s: ["CLEAR"] for s in MOTION},
             "JAMMED": [*MOTION.values(), "HALT"]},
)

# -- the robot ---------------------------------------------------------------------------------
FAN = tuple(math.radians(a) for a in (-70, -50, -30, -10, 10, 30, 50, 70))
AXES = FAN + tuple(math.pi + a for a in FAN)  # 0-7 ahead (right to left), 8-15 behind
ROBOT = Robot(
    "scout",
    body=Body.regular(0.2, 16),
    drive=Drive("differential", speed=0.25, turn_rate=math.radians(60.0), stop_time=0.1,
                track=0.3),
    sonar=SonarRing(n=16, angles=AXES, mount_radius=0.2,
                    theta=math.radians(12.5), y_min=0.1, y_max=6.0,
                    firing_groups=2, speed_of_sound=343.0),
    bumpers=Bumpers(sides=("front", "back"), event="HIT"),
    bindings={"DRIVE": "forward", "REVERSE": "backward", "SPIN-LEFT": "turn-left",
              "SPIN-RIGHT": "turn-right", "HALT": "stop", "CLEAR": "reset",
              "WHERE": "get-position"},
    done_event="ARRIVED",
)

# -- logical sensors: the middle of the front fan, its two flanks, and the rear fan -------------
SENSORS = {
    "AHEAD": LogicalSensor("AHEAD", (2, 3, 4, 5)),
    "FLANK-R": LogicalSensor("FLANK-R", (0, 1)),
    "FLANK-L": LogicalSensor("FLANK-L", (6, 7)),
    "BEHIND": LogicalSensor("BEHIND", tuple(range(8, 16))),
}
NEAR_CLEAR = Bands("near-clear", [("near", 0.1, 0.5), ("clear", 0.5, 6.0)],
                   range=(0.1, 6.0), hysteresis=0.05)

# -- the reaction table: veer from a near flank, turn hard from a near front, back off boxed in
N, C = "near", "clear"
VL, VR = "SPIN-LEFT 30", "SPIN-RIGHT 30"
HL, HR, HLR = "SPIN-LEFT 90", "SPIN-RIGHT 90", "SPIN-LEFT 90|SPIN-RIGHT 90"
avoid = DecisionTable.wide(
    "avoid",
    description="Scout's reaction table: inputs ahead, left flank, right flank, behind",
    inputs={"front": (N, C), "left": (N, C), "right": (N, C), "rear": (N, C)},
    split="state", values=("AHEAD", "BACK"),
    commands=COMMANDS,
    rows=[
        # front left right rear    AHEAD        BACK
        (C, C, C, C, "-", "-"),
        (C, C, C, N, "-", "HALT"),
        (C, C, N, C, VL, "-"),
        (C, C, N, N, VL, "HALT"),
        (C, N, C, C, VR, "-"),
        (C, N, C, N, VR, "HALT"),
        (C, N, N, C, "-", "-"),
        (C, N, N, N, "-", "HALT"),
        (N, C, C, C, HLR, "-"),
        (N, C, C, N, HLR, "HALT"),
        (N, C, N, C, HL, "-"),
        (N, C, N, N, HL, "HALT"),
        (N, N, C, C, HR, "-"),
        (N, N, C, N, HR, "HALT"),
        (N, N, N, C, "REVERSE 0.3", "-"),
        (N, N, N, N, "SPIN-LEFT 90", "HALT"),  # hemmed in: a round robot can always spin
    ],
)

model = Model(
    "scout",
    automaton=scout_fsm,
    commands=COMMANDS,
    tables={"avoid": avoid},
    interpretations={"near-clear": NEAR_CLEAR},
    sensors=SENSORS,
    clients={
        "collision-avoidance": ClientSpec("collision-avoidance",
                                          ClientKind.COMMANDING_SENSOR, 1),
        "navigator": ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9),
    },
    robot=ROBOT,
    wiring={"avoid": {"front": Feed("AHEAD", "near-clear"), "left": Feed("FLANK-L"),
                      "right": Feed("FLANK-R"), "rear": Feed("BEHIND")}},
    reactions={"collision-avoidance": "avoid"},
    checks=[
        checks.passes_through(scout_fsm, MOTION, MOTION, via={"REST"},
                              name="every change of motion passes REST"),
        checks.left_only_by(scout_fsm, "JAMMED", {"CLEAR"}, name="JAMMED is left only by CLEAR"),
        checks.leads_to(scout_fsm, MOTION, "HIT", "JAMMED",
                        name="a bumper hit leads to JAMMED from every motion state"),
        checks.enabled_everywhere(scout_fsm, ["WHERE"], name="WHERE is accepted everywhere"),
    ],
)
