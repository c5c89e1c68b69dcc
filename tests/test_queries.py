import pytest

from des_robot import Automaton, Path, Step, left_only_by, passes_through, reachable, shortest_path


@pytest.fixture
def robot():
    return Automaton(
        "r",
        states={"IDLE": {"initial": True, "marked": True}, "FORWARD": {}, "LEFT": {},
                "FAULT": {"fault": True}, "LOST": {}},
        events=["go", "left", "stop", "bump", "reset"],
        transitions=[("IDLE", "go", "FORWARD"), ("FORWARD", "stop", "IDLE"),
                     ("IDLE", "left", "LEFT"), ("LEFT", "stop", "IDLE"),
                     ("FORWARD", "bump", "FAULT"), ("FAULT", "reset", "IDLE"),
                     ("LOST", "stop", "IDLE")],
    )


def test_reachable_returns_a_shortest_witness(robot):
    path = reachable(robot, "FAULT")
    assert path == Path([Step("IDLE", "go", "FORWARD"), Step("FORWARD", "bump", "FAULT")])
    assert str(path) == "IDLE --go--> FORWARD --bump--> FAULT"
    assert path.states == ["IDLE", "FORWARD", "FAULT"]
    assert reachable(robot, "LOST") is None
    assert reachable(robot, "IDLE") == Path()


def test_shortest_path_between_states(robot):
    assert str(shortest_path(robot, "FAULT", "LEFT")) == "FAULT --reset--> IDLE --left--> LEFT"
    with pytest.raises(ValueError, match="no path from 'IDLE' to 'LOST'"):
        shortest_path(robot, "IDLE", "LOST")
    with pytest.raises(ValueError, match=r"unknown states \['NOWHERE'\]"):
        shortest_path(robot, "IDLE", "NOWHERE")


def test_passes_through_holds_and_fails_with_counterexample(robot):
    motion = {"FORWARD", "LEFT"}
    assert passes_through(robot, motion, motion, via={"IDLE"}) is None
    bad = Automaton("b", states={"IDLE": {"initial": True}, "FORWARD": {}, "LEFT": {}},
                    events=["go", "left", "stop"],
                    transitions=[("IDLE", "go", "FORWARD"), ("FORWARD", "left", "LEFT"),
                                 ("LEFT", "stop", "IDLE")])
    path = passes_through(bad, motion, motion, via={"IDLE"})
    assert str(path) == "FORWARD --left--> LEFT"


def test_passes_through_finds_long_bypasses(robot):
    a = Automaton("b", states={"I": {"initial": True}, "F": {}, "X": {}, "L": {}},
                  events=["a", "b", "c"],
                  transitions=[("I", "a", "F"), ("F", "b", "X"), ("X", "c", "L"),
                               ("L", "a", "I")])
    assert str(passes_through(a, {"F", "L"}, {"F", "L"}, via={"I"})) == "F --b--> X --c--> L"


def test_left_only_by(robot):
    assert left_only_by(robot, "FAULT", ["reset"]) is None
    assert str(left_only_by(robot, "FORWARD", ["stop"])) == "FORWARD --bump--> FAULT"
    with pytest.raises(ValueError, match="unknown events"):
        left_only_by(robot, "FAULT", ["reboot"])
