"""``checks.leads_to`` takes one target state: a set there is refused, naming the argument.

docs/model.md writes ``leads_to(fsm, A, e, target)`` beside ``passes_through(fsm, A, B, via=C)``,
whose arguments are sets; a set given as ``target`` once made a check that failed with a witness
that explained nothing (issue 27).
"""

import pytest

from des_robot import Automaton, DeclarationError, Event, assert_check, checks

FSM = Automaton("m", states={"I": {"initial": True}, "F": {}, "X": {"fault": True}},
                events=["go", "stop", "reset", Event("bump", controllable=False)],
                transitions=[("I", "go", "F"), ("F", "stop", "I"), ("F", "bump", "X"),
                             ("X", "reset", "I")])


def test_one_target_state_passes():
    assert_check(checks.leads_to(FSM, {"F"}, "bump", "X"))


@pytest.mark.parametrize("target", [{"X"}, ["X"], ("X",)])
def test_a_collection_as_target_is_a_declaration_error_naming_it(target):
    with pytest.raises(DeclarationError, match="target must be one state name"):
        checks.leads_to(FSM, {"F"}, "bump", target)


def test_a_string_as_the_states_is_a_declaration_error_naming_it():
    with pytest.raises(DeclarationError, match="states must be a set of state names"):
        checks.leads_to(FSM, "F", "bump", "X")
