import networkx as nx
import pytest

from des_robot import Automaton, DeclarationError, Event, State


def door(**kw):
    args = {
        "states": {"CLOSED": {"initial": True, "marked": True}, "OPEN": {}},
        "events": ["open", "close", Event("slam", controllable=False)],
        "transitions": [("CLOSED", "open", "OPEN"), ("OPEN", "close", "CLOSED"),
                     ("OPEN", "slam", "CLOSED")],
    }
    args.update(kw)
    return Automaton("door", **args)


def test_builds_a_multidigraph_with_attributes():
    a = door()
    g = a.graph
    assert isinstance(g, nx.MultiDiGraph)
    assert nx.is_frozen(g)
    assert g.nodes["CLOSED"]["initial"] is True
    assert g.nodes["OPEN"]["marked"] is False
    assert g.edges["OPEN", "CLOSED", "slam"]["controllable"] is False
    assert sorted(a.transitions()) == [("CLOSED", "open", "OPEN"), ("OPEN", "close", "CLOSED"),
                                       ("OPEN", "slam", "CLOSED")]


def test_step_and_targets():
    a = door()
    assert a.step("CLOSED", "open") == "OPEN"
    assert a.step("CLOSED", "close") is None
    assert a.enabled("OPEN") == ["close", "slam"]
    with pytest.raises(ValueError, match="unknown state 'AJAR'"):
        a.step("AJAR", "open")
    with pytest.raises(ValueError, match="unknown event 'kick'"):
        a.step("OPEN", "kick")


def test_state_objects_and_strings_are_accepted():
    a = Automaton("x", states=[State("A", initial=True, data={"colour": "red"}), "B"],
                  events=["e"], transitions=[("A", "e", "B")])
    assert a.graph.nodes["A"]["colour"] == "red"
    assert list(a.states) == ["A", "B"]


def test_no_initial_state_is_refused():
    with pytest.raises(DeclarationError, match="no initial state"):
        Automaton("x", states=["A"], events=[], transitions=[])


def test_two_initial_states_are_refused_by_name():
    with pytest.raises(DeclarationError, match=r"two or more initial states: \['A', 'B'\]"):
        Automaton("x", states={"A": {"initial": True}, "B": {"initial": True}}, events=[],
                  transitions=[])


def test_every_problem_is_listed_at_once():
    with pytest.raises(DeclarationError) as info:
        Automaton("x", states={"A": {"initial": True}, "A ": {"marked": "yes"}},
                  events=["e", "e"],
                  transitions=[("A", "e", "Z"), ("A", "nope", "A"), ("A", "e")])
    problems = info.value.problems
    text = str(info.value)
    assert len(problems) == 5, problems
    assert "event 'e' is declared twice" in text
    assert "undeclared states: ['Z']" in text
    assert "missing from the alphabet: ['nope']" in text
    assert "must be True or False" in text
    assert "(source, event, target)" in text


def test_wrong_types_are_refused():
    with pytest.raises(DeclarationError, match="must be a State or a non-empty str"):
        Automaton("x", states=[State("A", initial=True), 3], events=[], transitions=[])
    with pytest.raises(DeclarationError, match="unknown options \\['intial'\\]"):
        Automaton("x", states={"A": {"intial": True}}, events=[], transitions=[])
    with pytest.raises(DeclarationError, match="'controllable'\\] must be True or False"):
        Automaton("x", states={"A": {"initial": True}}, events=[Event("e", controllable=1)],
                  transitions=[])


def test_unknown_rule_and_ignored_names_are_refused():
    with pytest.raises(DeclarationError, match="rules_off names unknown rules \\['speed'\\]"):
        door(rules_off=["speed"])
    with pytest.raises(DeclarationError, match="ignored names undeclared states"):
        door(ignored={"AJAR": ["open"]})
    with pytest.raises(DeclarationError, match="complete_over names undeclared events"):
        door(complete_over=["open", "kick"])


def test_graphml_export_roundtrips(tmp_path):
    a = door()
    path = tmp_path / "door.graphml"
    text = a.to_graphml(str(path))
    assert path.read_text() == text
    g = nx.read_graphml(path)
    assert set(g.nodes) == {"CLOSED", "OPEN"}
    assert g.number_of_edges() == 3


def test_duplicate_transition_is_one_transition():
    a = door(transitions=[("CLOSED", "open", "OPEN"), ("CLOSED", "open", "OPEN"),
                          ("OPEN", "close", "CLOSED")])
    assert a.graph.number_of_edges() == 2


def test_any_state_data_key_is_an_attribute_of_the_graph_node():
    data = {"self": 1, "node_for_adding": 2, 3: "three", "label": "x"}
    a = door(states={"CLOSED": {"initial": True, "marked": True, "data": data}, "OPEN": {}})
    node = a.graph.nodes["CLOSED"]
    assert {k: node[k] for k in data} == data
    assert node["initial"] is True


def test_state_data_naming_a_flag_or_not_a_mapping_is_refused_in_one_message():
    with pytest.raises(DeclarationError, match=r"state 'OPEN': data keys \['marked'\]"):
        door(states={"CLOSED": {"initial": True}, "OPEN": {"data": {"marked": 1}}})
    with pytest.raises(DeclarationError, match=r"state 'OPEN': data must be a mapping"):
        door(states={"CLOSED": {"initial": True}, "OPEN": {"data": 5}})
