"""A warehouse AGV: a rectangular tugger with a front bumper only and a fan of sonars ahead.

A third robot for the same tool, of its own shape: a 0.8 m x 0.5 m rectangle on a
differential drive (0.5 m/s, with a start delay and a stop time), eight sonars in an uneven
ring (five across the front 20 degrees apart, one on each side, one at the back), a bumper on
its front face only, its own command names, an e-stop state that only an acknowledge command
leaves, its own bands and a first-match reaction table written to turn away from the close
side as printed (no mirroring). The figures are ours, plausible for a small warehouse tugger
(docs/agv.md). Check it with ``des-robot check models/agv.py``.
"""

import dataclasses
import math

from des_robot import (
    ANY,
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
    checks,
)
from des_robot.supervisory import Supervisor

# -- commands: distances in metres, angles in degrees ----------------------------------------
COMMANDS = CommandSet([
    CommandSpec("AHEAD", Arg("d", "m", minimum=0, default=0,
                             meaning="distance; 0 = until another command"), "drive ahead"),
    CommandSpec("REVERSE", Arg("d", "m", minimum=0, default=0,
                               meaning="distance; 0 = until another command"), "back up"),
    CommandSpec("PIVOT-L", Arg("a", "deg", minimum=0, strict=True, default=30,
                               meaning="angle"), "pivot counter-clockwise a degrees"),
    CommandSpec("PIVOT-R", Arg("a", "deg", minimum=0, strict=True, default=30,
                               meaning="angle"), "pivot clockwise a degrees"),
    CommandSpec("HALT", description="stop"),
    CommandSpec("ACK", description="acknowledge an e-stop (the operator's key)"),
    CommandSpec("WHERE", description="report the pose"),
])

# -- the automaton: every change of motion passes PARKED; the bumper latches ESTOP ------------
MOTION = {"DRIVING": "AHEAD", "REVERSING": "REVERSE", "PIVOTING-L": "PIVOT-L",
          "PIVOTING-R": "PIVOT-R"}
STATES = ("PARKED", *MOTION, "ESTOP")
transitions = []
for state, cmd in MOTION.items():
    transitions.append(("PARKED", cmd, state))
    transitions.append((state, cmd, state))
    transitions += [(state, other, "PARKED") for other in MOTION.values() if other != cmd]
    transitions += [(state, "HALT", "PARKED"), (state, "FINISHED", "PARKED"),
                    (state, "E-STOP", "ESTOP")]
transitions += [("PARKED", "HALT", "PARKED"), ("ESTOP", "ACK", "PARKED")]
transitions += [(s, "WHERE", s) for s in STATES]

fsm = Automaton(
    "agv",
    description="warehouse AGV command/state diagram",
    states={"PARKED": {"initial": True, "marked": True}, **{s: {} for s in MOTION},
            "ESTOP": {"fault": True}},
    events=[*COMMANDS.events(),
            Event("FINISHED", controllable=False, description="a bounded motion finished"),
            Event("E-STOP", controllable=False, description="the front bumper was pressed")],
    transitions=transitions,
    complete_over=list(COMMANDS),
    ignored={"PARKED": ["ACK"], **{s: ["ACK"] for s in MOTION},
             "ESTOP": [*MOTION.values(), "HALT"]},
)

# -- the robot ----------------------------------------------------------------------------------
# Sonar axes from the heading, counter-clockwise (degrees): 0-4 the front fan, right to left,
# 20 degrees apart; 5 looks left, 6 back, 7 right.
AXES_DEG = (-40, -20, 0, 20, 40, 90, 180, -90)
AXES = tuple(math.radians(a) for a in AXES_DEG)
# Where each sits (m, robot frame): the fan across the front face, 0.1 m apart; the others in
# the middle of their faces. Each points along its own axis, not away from the centre.
MOUNTS = ((0.4, -0.2), (0.4, -0.1), (0.4, 0.0), (0.4, 0.1), (0.4, 0.2),
          (0.0, 0.25), (-0.4, 0.0), (0.0, -0.25))
ROBOT = Robot(
    "agv",
    body=Body.rectangle(0.8, 0.5),
    # track 0.45 m: the turn rate may be at most 2 * 0.5 / 0.45 = 2.2 rad/s; 60 deg/s is 1.05
    drive=Drive("differential", speed=0.5, turn_rate=math.radians(60.0), stop_time=0.2,
                start_time=0.1, track=0.45),
    sonar=SonarRing(poses=[(x, y, a) for (x, y), a in zip(MOUNTS, AXES, strict=True)],
                    theta=math.radians(15.0), y_min=0.15, y_max=5.0, firing_groups=2,
                    speed_of_sound=343.0),
    bumpers=Bumpers(sides=("front",), event="E-STOP"),
    bindings={"AHEAD": "forward", "REVERSE": "backward", "PIVOT-L": "turn-left",
              "PIVOT-R": "turn-right", "HALT": "stop", "ACK": "reset",
              "WHERE": "get-position"},
    done_event="FINISHED",
)

# -- logical sensors: the middle of the fan, each flank (an outer fan beam and the side one),
# and the tail
SENSORS = {
    "LS-FAN": LogicalSensor("LS-FAN", (1, 2, 3)),
    "LS-PORT": LogicalSensor("LS-PORT", (4, 5)),
    "LS-STBD": LogicalSensor("LS-STBD", (0, 7)),
    "LS-TAIL": LogicalSensor("LS-TAIL", (6,)),
}
# ahead: pivot below 0.7 m (1.4 s at full speed); a flank: tight below 0.35 m (a flank reading
# is taken 0.15 m outside the body's side, see the ring above), free beyond 1.2 m (in an
# aisle the racks read "near" on both flanks)
AHEAD_BANDS = Bands("ahead", [("stop", 0.15, 0.7), ("go", 0.7, 5.0)],
                    range=(0.15, 5.0), hysteresis=0.05)
FLANK_BANDS = Bands("flank", [("tight", 0.15, 0.35), ("near", 0.35, 1.2), ("free", 1.2, 5.0)],
                    range=(0.15, 5.0), hysteresis=0.05)

# -- the reaction table, first match: turn away from the close side, as written ---------------
S, G, T, N, F = "stop", "go", "tight", "near", "free"
react = DecisionTable(
    "react",
    description="AGV reaction table: state, ahead, port flank, starboard flank, tail",
    inputs={"state": STATES, "ahead": (S, G), "port": (T, N, F), "stbd": (T, N, F),
            "tail": (T, N, F)},
    commands=COMMANDS,
    first_match=True,
    rows=[
        # state       ahead port stbd tail
        (("DRIVING", S, T, T, T), "HALT"),             # boxed in all round: wait
        (("DRIVING", S, T, T, ANY), "REVERSE 0.4"),    # boxed in ahead: back out
        (("DRIVING", S, F, F, ANY), "PIVOT-L 90|PIVOT-R 90"),
        (("DRIVING", S, F, ANY, ANY), "PIVOT-L 90"),   # blocked: to the free flank,
        (("DRIVING", S, ANY, F, ANY), "PIVOT-R 90"),
        (("DRIVING", S, T, ANY, ANY), "PIVOT-R 90"),   # else away from a tight one
        (("DRIVING", S, ANY, T, ANY), "PIVOT-L 90"),
        (("DRIVING", S, ANY, ANY, ANY), "PIVOT-L 90|PIVOT-R 90"),
        (("DRIVING", ANY, T, T, ANY), "-"),            # squeezing through: straight on
        (("DRIVING", ANY, T, ANY, ANY), "PIVOT-R 15"),  # ease off a tight flank
        (("DRIVING", ANY, ANY, T, ANY), "PIVOT-L 15"),
        (("REVERSING", ANY, ANY, ANY, T), "HALT"),     # no rear bumper: stop short
        ((ANY, ANY, ANY, ANY, ANY), "-"),
    ],
)

WIRING = {"react": {"ahead": Feed("LS-FAN", "ahead"), "port": Feed("LS-PORT", "flank"),
                    "stbd": Feed("LS-STBD", "flank"), "tail": Feed("LS-TAIL", "flank")}}
REACTIONS = {"collision-avoidance": Reaction("react", left="port", right="stbd",
                                             ahead={"DRIVING": "ahead", "REVERSING": "tail"})}
CLIENTS = {
    "collision-avoidance": ClientSpec("collision-avoidance", ClientKind.COMMANDING_SENSOR, 1),
    "goal-directed": ClientSpec("goal-directed", ClientKind.GENERAL_CONTROLLER, 4),
    "navigator": ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 8),
}

model = Model(
    "agv",
    automaton=fsm,
    commands=COMMANDS,
    tables={"react": react},
    interpretations={"ahead": AHEAD_BANDS, "flank": FLANK_BANDS},
    sensors=SENSORS,
    clients=CLIENTS,
    robot=ROBOT,
    wiring=WIRING,
    reactions=REACTIONS,
    checks=[
        checks.passes_through(fsm, MOTION, MOTION, via={"PARKED"},
                              name="every change of motion passes PARKED"),
        checks.left_only_by(fsm, "ESTOP", {"ACK"}, name="ESTOP is left only by ACK"),
        checks.leads_to(fsm, MOTION, "E-STOP", "ESTOP",
                        name="the bumper latches ESTOP from every motion state"),
        checks.leads_to(fsm, MOTION, "FINISHED", "PARKED",
                        name="finishing a motion parks the AGV"),
        checks.enabled_everywhere(fsm, ["WHERE"], name="WHERE is accepted everywhere"),
        checks.reachable(fsm, "ESTOP"),
    ],
)

# -- a supervisor: after an e-stop, back away before driving ahead again ------------------------
# The bumper is on the front, so what stopped the AGV is ahead of it: once ACK is given, AHEAD
# is disabled until a REVERSE has been commanded. E-STOP and FINISHED cannot be disabled.
_EVENTS = list(fsm.events.values())
_spec_moves = {"FREE": {"E-STOP": "LATCHED"},
               "LATCHED": {"ACK": "BACK-OFF"},
               "BACK-OFF": {"AHEAD": None, "REVERSE": "FREE", "E-STOP": "LATCHED"}}
back_off = Automaton(
    "back-off-after-estop",
    description="after an E-STOP and its ACK, no AHEAD before a REVERSE",
    states={s: {"initial": s == "FREE", "marked": True} for s in _spec_moves},
    events=_EVENTS,
    transitions=[(s, e.name, moves.get(e.name, s)) for s, moves in _spec_moves.items()
                 for e in _EVENTS if moves.get(e.name, s) is not None],
)
SUPERVISORS = {"back-off-after-estop": Supervisor("back-off-after-estop", fsm, back_off,
                                                  back_off.description)}
model = dataclasses.replace(model, supervisors=SUPERVISORS)
