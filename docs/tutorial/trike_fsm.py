"""Tutorial step 2: the trike's command/state automaton and one declared check."""

from des_robot import Automaton, Event, checks

COMMANDS = ["ROLL", "VEER-LEFT", "VEER-RIGHT", "HOLD", "RESUME", "LOCATE"]
MOTION = {"ROLLING": "ROLL", "VEERING-L": "VEER-LEFT", "VEERING-R": "VEER-RIGHT"}

transitions = [("WAITING", "HOLD", "WAITING"), ("STUCK", "RESUME", "WAITING")]
for state, command in MOTION.items():
    transitions += [("WAITING", command, state), (state, command, state),
                    (state, "HOLD", "WAITING"), (state, "SETTLED", "WAITING"),
                    (state, "KNOCK", "STUCK")]
    transitions += [(state, other, "WAITING") for other in MOTION.values() if other != command]
transitions += [(s, "LOCATE", s) for s in ("WAITING", *MOTION, "STUCK")]

trike = Automaton(
    "trike",
    description="the trike's command/state diagram",
    states={"WAITING": {"initial": True, "marked": True}, **{s: {} for s in MOTION},
            "STUCK": {"fault": True}},
    events=[*COMMANDS,
            Event("SETTLED", controllable=False, description="a bounded motion finished"),
            Event("KNOCK", controllable=False, description="the skirt bumper touched")],
    transitions=transitions,
    complete_over=COMMANDS,
    ignored={"WAITING": ["RESUME"], **{s: ["RESUME"] for s in MOTION},
             "STUCK": [*MOTION.values(), "HOLD"]},
)

stuck_exit = checks.left_only_by(trike, "STUCK", {"RESUME"}, name="STUCK is left only by RESUME")
