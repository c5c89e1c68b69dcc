import pytest

from des_robot import Automaton, InvalidModel
from des_robot.core.rules import RULES, problems


def make(transitions, states=None, **kw):
    states = states or {"A": {"initial": True, "marked": True}, "B": {}, "C": {}}
    return Automaton("m", states=states, events=["e", "f", "g"], transitions=transitions, **kw)


GOOD = [("A", "e", "B"), ("B", "f", "C"), ("C", "g", "A")]


def test_a_good_model_passes_every_rule():
    make(GOOD).validate()
    assert problems(make(GOOD)) == {}


def test_nondeterminism_names_state_event_and_targets():
    a = make([*GOOD, ("A", "e", "C")])
    with pytest.raises(InvalidModel, match=r"Nondeterministic transitions: \["
                                           r"\"A --e--> \['B', 'C'\]\"\]"):
        a.validate()


def test_unreachable_states_are_listed():
    a = make([("A", "e", "A"), ("B", "f", "A"), ("C", "g", "A")])
    assert problems(a)["unreachable"] == "States unreachable from 'A': ['B', 'C']"


def test_trap_state_unless_terminal():
    a = make([("A", "e", "B"), ("B", "f", "C"), ("C", "g", "C"), ("B", "e", "A")])
    assert problems(a)["trap"] == ("States with no way out (declare terminal=True if meant): "
                                   "['C']")
    states = {"A": {"initial": True, "marked": True}, "B": {}, "C": {"terminal": True,
                                                                    "marked": True}}
    a2 = make([("A", "e", "B"), ("B", "f", "C"), ("B", "e", "A")], states=states)
    assert "trap" not in problems(a2)


def test_blocking_states_have_no_path_to_a_marked_state():
    states = {"A": {"initial": True, "marked": True}, "B": {}, "C": {}}
    a = make([("A", "e", "B"), ("B", "f", "C"), ("C", "g", "B")], states=states)
    assert problems(a)["blocking"] == "Blocking states (no path to a marked state): ['B', 'C']"


def test_no_marked_state_is_a_blocking_problem():
    states = {"A": {"initial": True}, "B": {}}
    a = make([("A", "e", "B"), ("B", "f", "A")], states=states)
    assert "No marked state" in problems(a)["blocking"]


def test_completeness_over_alphabet_with_ignored_events():
    a = make(GOOD, complete_over=["e", "f"])
    msg = problems(a)["completeness"]
    assert "A: ['f']" in msg
    assert "B: ['e']" in msg
    assert "C: ['e', 'f']" in msg
    a2 = make(GOOD, complete_over=["e", "f"],
              ignored={"A": ["f"], "B": ["e"], "C": ["e", "f"]})
    assert "completeness" not in problems(a2)


def test_every_problem_is_collected_into_one_error():
    a = make([("A", "e", "B"), ("A", "e", "C"), ("B", "f", "B")],
             states={"A": {"initial": True, "marked": True}, "B": {}, "C": {}, "D": {}})
    with pytest.raises(InvalidModel) as info:
        a.validate()
    names = [p.split("]")[0].strip("[") for p in info.value.problems]
    assert names == ["nondeterminism", "unreachable", "trap", "blocking"]


@pytest.mark.parametrize("rule", sorted(RULES))
def test_each_rule_can_be_switched_off(rule):
    a = make([("A", "e", "B"), ("A", "e", "C"), ("B", "f", "B")],
             states={"A": {"initial": True, "marked": True}, "B": {}, "C": {}, "D": {}},
             complete_over=["g"], rules_off=[rule])
    assert rule not in problems(a)
    assert len(problems(a)) == len(RULES) - 1
