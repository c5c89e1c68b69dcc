"""des_robot.supervisory: textbook examples with known answers, results as automata, bad input."""

from __future__ import annotations

import pytest

import des_robot.supervisory as sv
from des_robot import Automaton, Event
from des_robot.errors import GenFormatError, InvalidModel, SupervisoryError


def machine(i: int) -> Automaton:
    """Wonham's machine: Idle --a (start)--> Working --b (finish)--> Idle; breaks down (l),
    is repaired (m). a and m are controllable, b and l are not."""
    return Automaton(
        f"M{i}",
        states={"I": {"initial": True, "marked": True}, "W": {}, "D": {}},
        events=[f"a{i}", Event(f"b{i}", controllable=False),
                Event(f"l{i}", controllable=False), f"m{i}"],
        transitions=[("I", f"a{i}", "W"), ("W", f"b{i}", "I"), ("W", f"l{i}", "D"),
                     ("D", f"m{i}", "I")])


def buffer() -> Automaton:
    """A buffer of one slot between the machines: M1's b1 fills it, M2's a2 empties it."""
    return Automaton("BUF", states={"0": {"initial": True, "marked": True}, "1": {}},
                     events=[Event("b1", controllable=False), "a2"],
                     transitions=[("0", "b1", "1"), ("1", "a2", "0")])


def test_small_factory_supervisor_is_as_derived_by_hand() -> None:
    """Wonham's small factory, buffer spec only.

    By hand: M1 may not start while the buffer is full (b1 would overflow and cannot be
    prevented), M2 may not start while it is empty. Buffer empty: all 9 machine pairs;
    full: M1 idle and M2 in any of its 3 states. 12 states; 21 + 4 transitions.
    """
    fact = sv.parallel(machine(1), machine(2))
    assert len(fact.states) == 9
    assert len(list(fact.transitions())) == 24
    spec = sv.parallel(buffer(), Automaton("all", states={"x": {"initial": True,
                                                               "marked": True}},
                                           events=list(fact.events.values()),
                                           transitions=[]))
    assert not sv.is_controllable(fact, buffer())
    sup = sv.supcon(fact, buffer())
    assert len(sup.states) == 12
    assert len(list(sup.transitions())) == 25
    for s in sup.states:
        m1, _m2, buf = s.split("|")
        if buf == "1":
            assert m1 == "I"
            assert "a1" not in sup.enabled(s)
        if buf == "0":
            assert "a2" not in sup.enabled(s)
    assert sv.is_controllable(fact, sup)
    assert sv.is_nonblocking(sup)
    assert sv.is_trim(sup)
    assert sv.language_included(sup, fact)
    assert sv.language_equal(sv.supcon(fact, sup), sup)
    assert spec.events.keys() >= buffer().events.keys()


def test_controllability_witness_is_shortest() -> None:
    fact = sv.parallel(machine(1), machine(2))
    v = sv.is_controllable(fact, buffer())
    # shortest: M1 starts, finishes (buffer full), starts again, and b1 cannot be stopped
    assert v.witness == ("a1", "b1", "a1")
    assert v.event == "b1"
    assert "b1" in v.reason


def test_forced_cut_of_a_controllable_prefix() -> None:
    """Cassandras & Lafortune-style: a controllable 'go' is followed by an uncontrollable
    'fail' into a state the spec forbids, so 'go' must be disabled there."""
    plant = Automaton("P", states={"0": {"initial": True, "marked": True}, "1": {}, "2": {}},
                      events=["go", Event("fail", controllable=False), "back"],
                      transitions=[("0", "go", "1"), ("1", "fail", "2"), ("1", "back", "0"),
                                   ("2", "back", "0")])
    spec = Automaton("K", states={"k0": {"initial": True, "marked": True}, "k1": {}},
                     events=["go", Event("fail", controllable=False), "back"],
                     transitions=[("k0", "go", "k1"), ("k1", "back", "k0")])
    sup = sv.supcon(plant, spec)
    assert sv.is_empty(sup) is False
    assert list(sup.transitions()) == []  # only the initial state survives
    assert sup.states[sup.initial].marked


def test_empty_supervisor_is_one_unmarked_state() -> None:
    plant = Automaton("P", states={"0": {"initial": True}, "1": {"marked": True}},
                      events=[Event("u", controllable=False)], transitions=[("0", "u", "1")])
    spec = Automaton("K", states={"0": {"initial": True}}, events=[
        Event("u", controllable=False)], transitions=[])
    sup = sv.supcon(plant, spec)
    assert sv.is_empty(sup)
    assert len(sup.states) == 1
    assert not list(sup.transitions())


def test_results_are_automata_validated_only_on_request() -> None:
    a = Automaton("a", states={"0": {"initial": True, "marked": True}, "1": {}},
                  events=["x"], transitions=[("0", "x", "1")])
    p = sv.parallel(a, a)  # has a blocking state; building it must not refuse it
    assert isinstance(p, Automaton)
    assert p.step("0|0", "x") == "1|1"
    assert sorted(p.graph.nodes) == ["0|0", "1|1"]
    with pytest.raises(InvalidModel, match="blocking"):
        p.validate()
    assert not sv.is_nonblocking(p)
    assert sv.is_nonblocking(p).witness == ("x",)
    assert sv.is_trim(sv.trim(p))


def test_project_and_minimize_small_cases() -> None:
    a = Automaton("a", states={"0": {"initial": True}, "1": {}, "2": {"marked": True}},
                  events=["x", "y", Event("t", observable=False)],
                  transitions=[("0", "t", "1"), ("0", "x", "2"), ("1", "y", "2")])
    p = sv.project(a, ["x", "y"])
    assert sorted(p.events) == ["x", "y"]
    assert len(p.states) == 2  # {0,1} --x,y--> {2}
    two = Automaton("two", states={"0": {"initial": True, "marked": True},
                                   "1": {"marked": True}},
                    events=["x"], transitions=[("0", "x", "1"), ("1", "x", "0")])
    assert len(sv.minimize(two).states) == 1


def test_language_inclusion_witness() -> None:
    a = Automaton("a", states={"0": {"initial": True}, "1": {"marked": True}},
                  events=["x", "y"], transitions=[("0", "x", "1"), ("1", "y", "1")])
    b = Automaton("b", states={"0": {"initial": True}, "1": {"marked": True}, "2": {}},
                  events=["x", "y"], transitions=[("0", "x", "1"), ("1", "y", "2")])
    v = sv.language_included(a, b)
    assert not v
    assert v.witness == ("x", "y")
    assert sv.language_included(b, a, closed=True)
    assert not sv.language_equal(a, b)


# -- bad input ------------------------------------------------------------------------------
def test_controllability_conflict_names_event_and_automata() -> None:
    a = Automaton("A", states={"s": {"initial": True}}, events=["e"], transitions=[])
    b = Automaton("B", states={"t": {"initial": True}},
                  events=[Event("e", controllable=False)], transitions=[])
    with pytest.raises(SupervisoryError, match="'e' is controllable in 'A' but "
                                               "uncontrollable in 'B'"):
        sv.parallel(a, b)


def test_spec_over_events_the_plant_lacks() -> None:
    plant = Automaton("P", states={"s": {"initial": True}}, events=["e"], transitions=[])
    spec = Automaton("K", states={"t": {"initial": True}}, events=["e", "z"], transitions=[])
    with pytest.raises(SupervisoryError, match=r"'K' uses events the plant 'P' lacks: \['z'\]"):
        sv.supcon(plant, spec)
    with pytest.raises(SupervisoryError, match="lacks"):
        sv.is_controllable(plant, spec)


@pytest.mark.parametrize(("text", "message"), [
    ("<Alphabet>", r"x.gen:1: expected <Generator>"),
    ('<Generator name="g">\n<Alphabet> a </Alphabet>\n<States> s </States>\n'
     '<TransRel>\ns a t\n</TransRel>\n<InitStates> s </InitStates>\n<MarkedStates/>\n'
     '</Generator>', r"x.gen:5: a transition names undeclared state 't'"),
    ('<Generator name="g">\n<Alphabet> a </Alphabet>\n<States> s </States>\n'
     '<TransRel>\ns b s\n</TransRel>\n', r"x.gen:5: a transition names event 'b' missing"),
    ('<Generator name="g">\n<Alphabet> a </Alphabet>\n<States> s </States>\n'
     '<TransRel>\ns a\n</TransRel>\n', r"x.gen:5: TransRel: transitions must be triples"),
    ('<Generator name="g">\n<Alphabet>\na +Q+\n</Alphabet>\n', r"x.gen:3: unknown event flags"),
    ('<Generator name="g">\n<Alphabet> a </Alphabet>\n', r"x.gen:2: unexpected end of file"),
])
def test_malformed_gen_names_file_and_line(tmp_path, text: str, message: str) -> None:
    path = tmp_path / "x.gen"
    path.write_text(text)
    with pytest.raises(GenFormatError, match=message):
        sv.from_gen(path)


def test_missing_gen_file(tmp_path) -> None:
    with pytest.raises(GenFormatError, match="no such file"):
        sv.from_gen(tmp_path / "none.gen")


def test_gen_round_trip_keeps_everything() -> None:
    a = Automaton("plant", states={"IDLE": {"initial": True, "marked": True}, "RUN": {}},
                  events=["go", Event("done", controllable=False),
                          Event("tick", observable=False)],
                  transitions=[("IDLE", "go", "RUN"), ("RUN", "done", "IDLE"),
                               ("RUN", "tick", "RUN")])
    b = sv.from_gen(sv.to_gen(a))
    assert b.name == "plant"
    assert list(b.states) == ["IDLE", "RUN"]
    assert {e: (v.controllable, v.observable) for e, v in b.events.items()} == {
        "go": (True, True), "done": (False, True), "tick": (True, False)}
    assert sorted(b.transitions()) == sorted(a.transitions())


def test_the_examples_of_docs_supervisory_run() -> None:
    import doctest
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "docs" / "supervisory.md"
    result = doctest.testfile(str(path), module_relative=False, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 15
    assert result.failed == 0


def test_huge_state_spaces_use_sorted_codes_with_the_same_result(monkeypatch) -> None:
    from des_robot.analysis.supervisory import compose

    fact = [machine(1), machine(2), buffer()]
    dense = sv.parallel(*fact)
    monkeypatch.setattr(compose, "DENSE_LIMIT", 4)  # 3 * 3 * 2 codes: beyond it
    sparse = sv.parallel(*fact)
    assert sorted(sparse.transitions()) == sorted(dense.transitions())
    assert sv.supcon(sv.parallel(*fact[:2]), buffer()).arrays.n == 12


def test_names_are_built_only_when_asked() -> None:
    p = sv.parallel(machine(1), machine(2))
    assert callable(p.arrays._names)  # nothing has asked for a name yet
    assert p.initial == "I|I"
    assert not callable(p.arrays._names)
