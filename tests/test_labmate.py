import itertools
import math

import pytest

from des_robot import Automaton, Command, InvalidModel, OneOf, checks
from des_robot.analysis.queries import passes_through

MOTION = ("FORWARD", "BACKWARD", "RIGHT", "LEFT")
CMD = {"FORWARD": "GO-FRWD", "BACKWARD": "GO-BKWD", "RIGHT": "TURN-RIGHT", "LEFT": "TURN-LEFT"}

# Table 1 of the paper, transcribed row by row: right, left, front, back -> FORWARD, BACKWARD.
PAPER_TABLE_1 = """
c c c c STOP STOP
c c c f GO-BKWD -
c c f c - GO-FRWD
c c f f - -
c f c c TURN-RIGHT TURN-LEFT
c f c f TURN-RIGHT TURN-LEFT
c f f c TURN-RIGHT TURN-LEFT
c f f f TURN-RIGHT TURN-LEFT
f c c c TURN-LEFT TURN-RIGHT
f c c f TURN-LEFT TURN-RIGHT
f c f c TURN-LEFT TURN-RIGHT
f c f f TURN-LEFT TURN-RIGHT
f f c c TURN-L/R TURN-L/R
f f c f TURN-L/R -
f f f c - TURN-L/R
f f f f - -
"""


def names(output):
    if isinstance(output, OneOf):
        return "TURN-L/R" if {c.name for c in output.options} == {"TURN-LEFT",
                                                                   "TURN-RIGHT"} else "?"
    if isinstance(output, Command):
        return output.name
    return "-"


def test_model_validates_and_every_declared_check_passes(labmate):
    results = labmate.run_checks()
    assert len(results) >= 8
    failed = [r for r in results if not r.passed]
    assert failed == []
    declared = {c.name for c in labmate.checks}
    assert {"every direction change passes IDLE", "FAULT is left only by RESET"} <= declared


def test_states_and_commands_as_the_paper(labmate):
    aut = labmate.automaton
    assert list(aut.states) == ["IDLE", *MOTION, "FAULT"]
    assert aut.initial == "IDLE"
    assert list(labmate.commands) == ["GO-FRWD", "GO-BKWD", "TURN-RIGHT", "TURN-LEFT", "STOP",
                                      "RESET", "READ-SONAR", "GET-POSITION"]
    assert not aut.events["BUMP"].controllable
    assert not aut.events["DONE"].controllable
    assert all(aut.events[c].controllable for c in labmate.commands)
    assert aut.states["FAULT"].fault


def test_command_arguments_are_typed(labmate):
    cmds = labmate.commands
    assert cmds["GO-FRWD"](0).si == 0.0  # 0 = until another command
    assert cmds["GO-BKWD"](39.37).si == pytest.approx(1.0, abs=1e-4)
    with pytest.raises(ValueError, match="GO-FRWD: d must be >= 0 in"):
        cmds["GO-FRWD"](-1)
    with pytest.raises(ValueError, match="TURN-RIGHT: a must be > 0 deg"):
        cmds["TURN-RIGHT"](0)


def test_figure_13_transitions(labmate):
    aut = labmate.automaton
    for state, cmd in CMD.items():
        assert aut.step("IDLE", cmd) == state
        assert aut.step(state, cmd) == state  # repeating keeps the state
        for other in CMD.values():
            if other != cmd:
                assert aut.step(state, other) == "IDLE"  # a change stops first
        assert aut.step(state, "BUMP") == "FAULT"
        assert aut.step(state, "DONE") == "IDLE"
    for s in aut.states:
        assert aut.step(s, "READ-SONAR") == s
        assert aut.step(s, "GET-POSITION") == s
    leaving = {ev for _, v, ev in aut.graph.out_edges("FAULT", keys=True) if v != "FAULT"}
    assert leaving == {"RESET"}


def test_a_direct_direction_change_is_caught(labmate):
    aut = labmate.automaton
    broken = Automaton("broken", states={n: {"initial": s.initial, "marked": s.marked,
                                             "fault": s.fault} for n, s in aut.states.items()},
                       events=list(aut.events.values()),
                       transitions=[t for t in aut.transitions()
                                    if t != ("FORWARD", "TURN-LEFT", "IDLE")]
                       + [("FORWARD", "TURN-LEFT", "LEFT")])
    result = checks.passes_through(broken, MOTION, MOTION, via={"IDLE"}).run()
    assert not result.passed
    assert result.detail == "FORWARD --TURN-LEFT--> LEFT bypasses IDLE"
    assert str(passes_through(broken, MOTION, MOTION, ["IDLE"])) == "FORWARD --TURN-LEFT--> LEFT"


def test_table_1_exactly_as_printed(labmate):
    t = labmate.tables["table1"]
    t.validate()
    rows = [line.split() for line in PAPER_TABLE_1.strip().splitlines()]
    assert len(rows) == 16
    for r, lf, fr, bk, out_f, out_b in rows:
        ctx = {"d_right": r, "d_left": lf, "d_frwd": fr, "d_bkwd": bk}
        assert names(t.lookup(state="FORWARD", **ctx)) == out_f, ctx
        assert names(t.lookup(state="BACKWARD", **ctx)) == out_b, ctx


def test_table_1_ignores_front_and_back_when_the_sides_differ(labmate):
    # The paper's remark under Table 1: with d_left != d_right, d_frwd and d_bkwd don't matter.
    t = labmate.tables["table1"]
    for state in ("FORWARD", "BACKWARD"):
        for r, lf in (("c", "f"), ("f", "c")):
            outs = {str(t.lookup(state=state, d_right=r, d_left=lf, d_frwd=fr, d_bkwd=bk))
                    for fr, bk in itertools.product("cf", repeat=2)}
            assert len(outs) == 1


def test_logical_sensors_split_the_ring_into_four_symmetric_groups(labmate):
    groups = {n: s.sensors for n, s in labmate.sensors.items()}
    assert set(groups) == {"LS-FRWD", "LS-BKWD", "LS-RIGHT", "LS-LEFT"}
    assert all(len(g) == 6 for g in groups.values())
    assert sorted(i for g in groups.values() for i in g) == list(range(24))
    first = labmate.parameters["first_angle"]

    def mean_direction(idx):
        xs = sum(math.cos(first + 2 * math.pi * i / 24) for i in idx)
        ys = sum(math.sin(first + 2 * math.pi * i / 24) for i in idx)
        return math.degrees(math.atan2(ys, xs))

    assert mean_direction(groups["LS-FRWD"]) == pytest.approx(0, abs=1e-9)
    assert mean_direction(groups["LS-LEFT"]) == pytest.approx(90)
    assert abs(mean_direction(groups["LS-BKWD"])) == pytest.approx(180)
    assert mean_direction(groups["LS-RIGHT"]) == pytest.approx(-90)


def test_client_priorities_of_the_experiments(labmate):
    pr = {n: c.priority for n, c in labmate.clients.items()}
    assert pr == {"collision-avoidance": 1, "goal-directed": 5, "navigator": 9}


def test_close_far_interpretation(labmate):
    cf = labmate.interpretations["close-far"]
    assert cf.labels == ("c", "f")
    assert cf.classify(0.3) == "c"
    assert cf.classify(2.0) == "f"


def test_the_automaton_itself_passes_every_rule(labmate):
    try:
        labmate.automaton.validate()
    except InvalidModel as exc:  # pragma: no cover - shows the problems if it ever fails
        pytest.fail(str(exc))
