"""The LABMATE of the paper: commands, the state diagram (Figure 13), Table 1, logical sensors.

Units: command arguments are typed as the paper does (inches, degrees); every other figure
here is SI (metres, seconds, radians). Load it with ``des-robot check models/labmate.py``.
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
    checks,
)

# -- commands (paper Section 5.1) -----------------------------------------------------------
COMMANDS = CommandSet([
    CommandSpec("GO-FRWD", Arg("d", "in", minimum=0, default=0,
                               meaning="distance; 0 = until another command"),
                "move forward d inches"),
    CommandSpec("GO-BKWD", Arg("d", "in", minimum=0, default=0,
                               meaning="distance; 0 = until another command"),
                "move backward d inches"),
    CommandSpec("TURN-RIGHT", Arg("a", "deg", minimum=0, strict=True, default=15,
                                  meaning="angle"), "turn right a degrees"),
    CommandSpec("TURN-LEFT", Arg("a", "deg", minimum=0, strict=True, default=15,
                                 meaning="angle"), "turn left a degrees"),
    CommandSpec("STOP", description="stop moving or turning"),
    CommandSpec("RESET", description="restart operation after a fault"),
    CommandSpec("READ-SONAR", description="read the sonar ring"),
    CommandSpec("GET-POSITION", description="get the robot's position"),
])

# -- the state diagram (Figure 13) -------------------------------------------------------
MOTION = {"FORWARD": "GO-FRWD", "BACKWARD": "GO-BKWD", "RIGHT": "TURN-RIGHT",
          "LEFT": "TURN-LEFT"}
QUERIES = ("READ-SONAR", "GET-POSITION")
STATES = ("IDLE", *MOTION, "FAULT")

transitions = []
for state, cmd in MOTION.items():
    transitions.append(("IDLE", cmd, state))          # start a motion
    transitions.append((state, cmd, state))           # repeating it keeps the state
    transitions += [(state, other, "IDLE")            # a different one stops first
                    for other in MOTION.values() if other != cmd]
    transitions.append((state, "STOP", "IDLE"))
    transitions.append((state, "DONE", "IDLE"))       # the motion finished
    transitions.append((state, "BUMP", "FAULT"))      # a bumper hit
transitions.append(("IDLE", "STOP", "IDLE"))
transitions.append(("FAULT", "RESET", "IDLE"))
transitions += [(s, q, s) for s in STATES for q in QUERIES]

labmate = Automaton(
    "labmate",
    description="LABMATE command/state diagram (paper Figure 13)",
    states={"IDLE": {"initial": True, "marked": True}, **{s: {} for s in MOTION},
            "FAULT": {"fault": True}},
    events=[*COMMANDS.events(),
            Event("DONE", controllable=False, description="the motion finished"),
            Event("BUMP", controllable=False, description="a bumper touched an obstacle")],
    transitions=transitions,
    complete_over=list(COMMANDS),
    ignored={"IDLE": ["RESET"], **{s: ["RESET"] for s in MOTION},
             "FAULT": [*MOTION.values(), "STOP"]},
)

# -- Table 1: reaction control for FORWARD and BACKWARD (paper Section 5.2) --------------
# Printed as in the paper: right, left, front, back in {c, f}; outputs for FORWARD, BACKWARD.
# TURN-L/R becomes the alternatives TURN-LEFT|TURN-RIGHT; "-" is no command. The paper gives
# no turning angle; 45 degrees is ours (see docs/simulation.md for how it was chosen).
TR, TL, LR = "TURN-RIGHT 45", "TURN-LEFT 45", "TURN-LEFT 45|TURN-RIGHT 45"
table1 = DecisionTable.wide(
    "table1",
    description="An example of a decision function for reaction control (paper Table 1)",
    inputs={"d_right": ("c", "f"), "d_left": ("c", "f"), "d_frwd": ("c", "f"),
            "d_bkwd": ("c", "f")},
    split="state", values=("FORWARD", "BACKWARD"),
    commands=COMMANDS,
    rows=[
        ("c", "c", "c", "c", "STOP", "STOP"),
        ("c", "c", "c", "f", "GO-BKWD", "-"),
        ("c", "c", "f", "c", "-", "GO-FRWD"),
        ("c", "c", "f", "f", "-", "-"),
        ("c", "f", "c", "c", TR, TL),
        ("c", "f", "c", "f", TR, TL),
        ("c", "f", "f", "c", TR, TL),
        ("c", "f", "f", "f", TR, TL),
        ("f", "c", "c", "c", TL, TR),
        ("f", "c", "c", "f", TL, TR),
        ("f", "c", "f", "c", TL, TR),
        ("f", "c", "f", "f", TL, TR),
        ("f", "f", "c", "c", LR, LR),
        ("f", "f", "c", "f", LR, "-"),
        ("f", "f", "f", "c", "-", LR),
        ("f", "f", "f", "f", "-", "-"),
    ],
)

# -- sensors (paper Figure 14) ------------------------------------------------------------
# 24 transducers, 15 degrees apart, transducer i at 7.5 + 15 i degrees counter-clockwise from
# the heading, so that each group of six is symmetric about its side.
N_SONARS = 24
FIRST_ANGLE_DEG = 7.5
SENSORS = {
    "LS-FRWD": LogicalSensor("LS-FRWD", (21, 22, 23, 0, 1, 2)),
    "LS-LEFT": LogicalSensor("LS-LEFT", (3, 4, 5, 6, 7, 8)),
    "LS-BKWD": LogicalSensor("LS-BKWD", (9, 10, 11, 12, 13, 14)),
    "LS-RIGHT": LogicalSensor("LS-RIGHT", (15, 16, 17, 18, 19, 20)),
}
Y_MIN, Y_MAX = 0.15, 10.7  # metres
CLOSE_FAR = Bands("close-far", [("c", Y_MIN, 0.6), ("f", 0.6, Y_MAX)],
                  range=(Y_MIN, Y_MAX), hysteresis=0.05)

# -- the robot itself ---------------------------------------------------------------------
# Body: Transitions Research Corporation's LABMATE, a square platform of about 30 in
# (0.762 m) on a side (paper Section 5, Figures 11-12; the size is the manufacturer's).
# Drive: it translates or turns in place and "has to stop first before changing direction"
# (Section 5.1), which the drive declares (stop_before_change) as well as the automaton's
# shape (Figure 13 routes every change through IDLE); the paper gives no speeds, so 0.3 m/s,
# 45 deg/s and the 0.3 s stop are ours (docs/simulation.md). Sonar: 24 transducers
# (Section 5), cone half-angle 11 degrees (Section 4, Figure 4), Polaroid range 6 in to
# 35 ft (0.15-10.7 m); mounted 0.38 m from the centre, at the platform's edge; fired in four
# groups of six, 60 degrees apart, against crosstalk; t_m = 2 y_max / v_s (Section 3.4) with
# v_s = 343 m/s (dry air at 20 deg C).
ROBOT = Robot(
    "labmate",
    body=Body.rectangle(0.762, 0.762),
    drive=Drive("synchro", speed=0.3, turn_rate=math.radians(45.0), stop_time=0.3,
                stop_before_change=True),
    sonar=SonarRing(n=N_SONARS, first_angle=math.radians(FIRST_ANGLE_DEG),
                    mount_radius=0.38, theta=math.radians(11.0),
                    y_min=Y_MIN, y_max=Y_MAX, firing_groups=4,
                    speed_of_sound=343.0),
    bumpers=Bumpers(sides=("front", "back"), event="BUMP"),
    bindings={"GO-FRWD": "forward", "GO-BKWD": "backward", "TURN-LEFT": "turn-left",
              "TURN-RIGHT": "turn-right", "STOP": "stop", "RESET": "reset",
              "READ-SONAR": "read-sonar", "GET-POSITION": "get-position"},
    done_event="DONE",
)

# -- wiring: which logical sensor, read through T, feeds each column of Table 1 ---------------
WIRING = {"table1": {"d_right": Feed("LS-RIGHT", "close-far"),
                     "d_left": Feed("LS-LEFT", "close-far"),
                     "d_frwd": Feed("LS-FRWD", "close-far"),
                     "d_bkwd": Feed("LS-BKWD", "close-far")}}

# -- the collision-avoidance client's reaction: Table 1, with the roles of its inputs: which two
# are the sides (its open-side rule compares them) and which looks where the robot goes in each
# state (its balancing rows are those where that input reads far)
#
# mirror=True: the table's turns are read mirrored. The paper says what the side rows are for
# (Section 5.2): "The goal of the reactive control in this experiment is two fold: 1. Avoid
# obstacles. 2. Keep the robot in the middle of hallways", and, of Table 1, "we need to balance
# the distance to the left and to the right of the robot". Read with the usual meaning of left
# and right, the printed rows do the opposite: moving forward with the right side close
# (d_right = c, d_left = f) they say TURN-RIGHT, towards the close side. Mirroring the turns
# (the same as swapping the d_right and d_left headers) makes the table do what the paper says
# it does; in simulation the printed reading collided in every run of experiments 1 and 2 and
# the mirrored one in none (docs/model.md, docs/simulation.md). The table stays as printed.
REACTIONS = {"collision-avoidance": Reaction("table1", left="d_left", right="d_right",
                                             ahead={"FORWARD": "d_frwd",
                                                    "BACKWARD": "d_bkwd"},
                                             mirror=True)}

# -- clients and their priorities (paper Section 5.3-5.4; 1 is the highest) ---------------
CLIENTS = {
    "collision-avoidance": ClientSpec("collision-avoidance", ClientKind.COMMANDING_SENSOR, 1),
    "goal-directed": ClientSpec("goal-directed", ClientKind.GENERAL_CONTROLLER, 5),
    "navigator": ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9),
}

fsm = labmate
model = Model(
    "labmate",
    automaton=labmate,
    commands=COMMANDS,
    tables={"table1": table1},
    interpretations={"close-far": CLOSE_FAR},
    sensors=SENSORS,
    clients=CLIENTS,
    robot=ROBOT,
    wiring=WIRING,
    reactions=REACTIONS,
    checks=[
        checks.passes_through(fsm, MOTION, MOTION, via={"IDLE"},
                              name="every direction change passes IDLE"),
        checks.left_only_by(fsm, "FAULT", {"RESET"}, name="FAULT is left only by RESET"),
        checks.leads_to(fsm, MOTION, "BUMP", "FAULT",
                        name="a bumper hit leads to FAULT from every motion state"),
        checks.leads_to(fsm, MOTION, "DONE", "IDLE",
                        name="finishing a motion returns to IDLE"),
        checks.enabled_everywhere(fsm, QUERIES,
                                  name="READ-SONAR and GET-POSITION are accepted everywhere"),
        checks.reachable(fsm, "FAULT"),
    ],
)


# =============================================================================================
# -- supervisors (issue 12): specifications on the LABMATE, synthesised with supcon -----------
# Kept in this block at the end of the file. Each specification is an automaton over the
# plant's events; the supervisor is the supremal controllable and nonblocking sublanguage of
# the plant's behaviour within it (BUMP and DONE cannot be disabled). See docs/supervisory.md.
import dataclasses  # noqa: E402

from des_robot.supervisory import Supervisor  # noqa: E402

_EVENTS = list(labmate.events.values())
_OTHERS = [e.name for e in _EVENTS]


def _spec(name, states, moves, description):
    """A specification: ``moves[state] = {event: target}``; other events loop in place."""
    transitions = []
    for s in states:
        for e in _OTHERS:
            target = moves.get(s, {}).get(e, s)
            if target is not None:
                transitions.append((s, e, target))
    return Automaton(name, description=description,
                     states={s: {"initial": i == 0, "marked": True}
                             for i, s in enumerate(states)},
                     events=_EVENTS, transitions=transitions)


# after a bump, no backward motion until a RESET and then a forward move
no_back_after_bump = _spec(
    "no-back-after-bump", ("CLEAR", "BUMPED", "RESET"),
    {"CLEAR": {"BUMP": "BUMPED"},
     "BUMPED": {"GO-BKWD": None, "RESET": "RESET"},
     "RESET": {"GO-BKWD": None, "GO-FRWD": "CLEAR", "BUMP": "BUMPED"}},
    "after BUMP, no GO-BKWD until RESET and then GO-FRWD")

# at most two turn commands in a row without a forward move: the robot cannot spin in place.
# A command is counted once: a change of direction steps the automaton twice (through IDLE),
# so the specification follows the plant's state and counts the steps that end turning.
TURNS = ("TURN-RIGHT", "TURN-LEFT")
_spin_states = [f"{x}/{k}" for k in range(3) for x in labmate.states]
_spin_moves = []
for _x, _e, _y in labmate.transitions():
    for _k in range(3):
        _n = (_k + 1 if _e in TURNS and _y in ("RIGHT", "LEFT")
              else 0 if _e == "GO-FRWD" and _y == "FORWARD" else _k)
        if _n <= 2:
            _spin_moves.append((f"{_x}/{_k}", _e, f"{_y}/{_n}"))
no_spin = Automaton(
    "at-most-two-turns", description="at most two turn commands in a row without GO-FRWD",
    states={s: {"initial": s == "IDLE/0", "marked": True} for s in _spin_states},
    events=_EVENTS, transitions=_spin_moves)

SUPERVISORS = {
    "no-back-after-bump": Supervisor("no-back-after-bump", labmate, no_back_after_bump,
                                     no_back_after_bump.description),
    "at-most-two-turns": Supervisor("at-most-two-turns", labmate, no_spin,
                                    no_spin.description),
}
model = dataclasses.replace(model, supervisors=SUPERVISORS)
