"""The trike: a triangular robot with four sonars, a skirt bumper and a start delay.

The model file the tutorial (docs/tutorial.md) builds: ``des-robot check trike.py``.
"""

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
    Robot,
    SonarRing,
    checks,
)
from des_robot.supervisory import Supervisor

# -- commands: what a client may send, with the paper's units --------------------------------
COMMANDS = CommandSet([
    CommandSpec("ROLL", Arg("d", "m", minimum=0, default=0,
                            meaning="distance; 0 = until another command"), "roll ahead"),
    CommandSpec("VEER-LEFT", Arg("a", "deg", minimum=0, strict=True, default=45,
                                 meaning="angle"), "turn counter-clockwise a degrees"),
    CommandSpec("VEER-RIGHT", Arg("a", "deg", minimum=0, strict=True, default=45,
                                  meaning="angle"), "turn clockwise a degrees"),
    CommandSpec("HOLD", description="stop"),
    CommandSpec("RESUME", description="clear a bumper fault"),
    CommandSpec("LOCATE", description="report the pose"),
])

# -- the automaton: a change of motion passes WAITING, a knock leads to STUCK ----------------
MOTION = {"ROLLING": "ROLL", "VEERING-L": "VEER-LEFT", "VEERING-R": "VEER-RIGHT"}
STATES = ("WAITING", *MOTION, "STUCK")
transitions = [("WAITING", "HOLD", "WAITING"), ("STUCK", "RESUME", "WAITING")]
for state, command in MOTION.items():
    transitions += [("WAITING", command, state), (state, command, state),
                    (state, "HOLD", "WAITING"), (state, "SETTLED", "WAITING"),
                    (state, "KNOCK", "STUCK")]
    transitions += [(state, other, "WAITING") for other in MOTION.values() if other != command]
transitions += [(s, "LOCATE", s) for s in STATES]

trike = Automaton(
    "trike",
    description="the trike's command/state diagram",
    states={"WAITING": {"initial": True, "marked": True}, **{s: {} for s in MOTION},
            "STUCK": {"fault": True}},
    events=[*COMMANDS.events(),
            Event("SETTLED", controllable=False, description="a bounded motion finished"),
            Event("KNOCK", controllable=False, description="the skirt bumper touched")],
    transitions=transitions,
    complete_over=list(COMMANDS),
    ignored={"WAITING": ["RESUME"], **{s: ["RESUME"] for s in MOTION},
             "STUCK": [*MOTION.values(), "HOLD"]},
)

# -- the robot: a triangle pointing ahead, a sonar at the nose, one on each front face, one
# looking back; a bumper skirt all round; 0.3 s from a command to moving (start_time) ---------
NOSE, PORT, STBD, TAIL = (0.3, 0.0, 0.0), (0.075, 0.13, math.radians(60)), \
    (0.075, -0.13, math.radians(-60)), (-0.15, 0.0, math.pi)
ROBOT = Robot(
    "trike",
    body=Body(((0.3, 0.0), (-0.15, 0.26), (-0.15, -0.26))),
    drive=Drive("differential", speed=0.3, turn_rate=math.radians(90.0), stop_time=0.1,
                start_time=0.3, track=0.3),
    sonar=SonarRing(poses=[NOSE, PORT, STBD, TAIL], theta=math.radians(15.0), y_min=0.1,
                    y_max=4.0, firing_groups=1, speed_of_sound=343.0),
    bumpers=Bumpers(sides=(), arcs={"skirt": (-math.pi, math.pi)}, event="KNOCK"),
    bindings={"ROLL": "forward", "VEER-LEFT": "turn-left", "VEER-RIGHT": "turn-right",
              "HOLD": "stop", "RESUME": "reset", "LOCATE": "get-position"},
    done_event="SETTLED",
)

# -- logical sensors and the interpretation T: one band pair for every sonar ------------------
SENSORS = {name: LogicalSensor(name, (i,))
           for i, name in enumerate(("LS-NOSE", "LS-PORT", "LS-STBD", "LS-TAIL"))}
CLOSE_OPEN = Bands("close-open", [("close", 0.1, 0.6), ("open", 0.6, 4.0)],
                   range=(0.1, 4.0), hysteresis=0.05)

# -- the reaction table F, first match: veer away from the close side while rolling ----------
CL, OP = "close", "open"
react = DecisionTable(
    "react",
    description="the trike's reaction table: state, nose, port face, starboard face",
    inputs={"state": STATES, "nose": (CL, OP), "port": (CL, OP), "stbd": (CL, OP)},
    commands=COMMANDS,
    first_match=True,
    rows=[
        (("ROLLING", CL, CL, CL), "HOLD"),
        (("ROLLING", CL, OP, ANY), "VEER-LEFT 90"),
        (("ROLLING", CL, CL, OP), "VEER-RIGHT 90"),
        (("ROLLING", OP, CL, OP), "VEER-RIGHT 30"),
        (("ROLLING", OP, OP, CL), "VEER-LEFT 30"),
        ((ANY, ANY, ANY, ANY), "-"),
    ],
)

# -- a supervisor: after a knock and RESUME, veer before rolling again -------------------------
_EVENTS = list(trike.events.values())
_moves = {"FREE": {"KNOCK": "KNOCKED"}, "KNOCKED": {"RESUME": "RESUMED"},
          "RESUMED": {"ROLL": None, "VEER-LEFT": "FREE", "VEER-RIGHT": "FREE",
                      "KNOCK": "KNOCKED"}}
veer_first = Automaton(
    "veer-after-knock", description="after KNOCK and RESUME, no ROLL before a VEER",
    states={s: {"initial": s == "FREE", "marked": True} for s in _moves},
    events=_EVENTS,
    transitions=[(s, e.name, moves.get(e.name, s)) for s, moves in _moves.items()
                 for e in _EVENTS if moves.get(e.name, s) is not None],
)

model = Model(
    "trike",
    automaton=trike,
    commands=COMMANDS,
    tables={"react": react},
    interpretations={"close-open": CLOSE_OPEN},
    sensors=SENSORS,
    clients={
        "collision-avoidance": ClientSpec("collision-avoidance",
                                          ClientKind.COMMANDING_SENSOR, 1),
        "navigator": ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 8),
    },
    robot=ROBOT,
    wiring={"react": {"nose": Feed("LS-NOSE", "close-open"), "port": Feed("LS-PORT"),
                      "stbd": Feed("LS-STBD")}},
    reactions={"collision-avoidance": "react"},
    supervisors={"veer-after-knock": Supervisor("veer-after-knock", trike, veer_first,
                                                veer_first.description)},
    checks=[
        checks.passes_through(trike, MOTION, MOTION, via={"WAITING"},
                              name="every change of motion passes WAITING"),
        checks.left_only_by(trike, "STUCK", {"RESUME"}, name="STUCK is left only by RESUME"),
        checks.leads_to(trike, MOTION, "KNOCK", "STUCK",
                        name="a knock leads to STUCK from every motion state"),
    ],
)
