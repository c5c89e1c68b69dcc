"""Declaring timed networks and their queries: what compiles, and every problem named."""

from __future__ import annotations

import pytest

from des_robot.analysis.timed import Edge, Location, Network, TimedAutomaton, parse_query
from des_robot.analysis.timed.model import Constraint, Update, VarGuard
from des_robot.errors import DeclarationError


def _lamp(**extra: object) -> Network:
    lamp = TimedAutomaton(
        "lamp", clocks=["x"], initial="off",
        locations=[Location("off"), Location("on", invariant="x <= N")],
        edges=[Edge("off", "on", sync="press?", reset=["x"], update="n += 1"),
               Edge("on", "off", guard="x >= 2 && n < 3", sync="press?"),
               Edge("on", "off", guard="x == N", update="n = 0")])
    user = TimedAutomaton("user", clocks=["x"], initial="idle",
                          locations=[Location("idle"), Location("go", committed=True)],
                          edges=[Edge("idle", "go", guard="x > 1", reset=["x"]),
                                 Edge("go", "idle", sync="press!")])
    return Network([lamp, user], channels={"press": "binary"}, variables={"n": (0, 3, 0)},
                   constants={"N": 10}, **extra)  # type: ignore[arg-type]


def test_clocks_of_two_automata_with_one_name_are_qualified() -> None:
    net = _lamp()
    assert net.clock_names == ("lamp.x", "user.x")
    assert net.clock("user.x") == 2


def test_guards_compile_to_difference_bounds_and_variable_atoms() -> None:
    lamp = _lamp().automaton("lamp")
    assert lamp.locations[1].invariant == (Constraint(1, 0, 10, False),)
    on_off = lamp.edges[1]
    assert on_off.guard == (Constraint(0, 1, -2, False),)
    assert on_off.var_guard == (VarGuard("n", "<", 3),)
    # x == N is two bounds, and a constant stands for its value
    assert lamp.edges[2].guard == (Constraint(1, 0, 10, False), Constraint(0, 1, -10, False))
    assert lamp.edges[2].updates == (Update("n", None, 0),)
    assert lamp.edges[0].updates == (Update("n", "n", 1),)
    assert lamp.edges[0].resets == (1,)
    assert lamp.out == ((0,), (1, 2))
    user = _lamp().automaton("user")
    assert user.edges[0].guard == (Constraint(0, 2, -1, True),)
    assert user.locations[1].committed


def test_a_clock_set_to_zero_in_an_update_is_a_reset() -> None:
    a = TimedAutomaton("a", clocks=["x", "y"], initial="l",
                       locations=[Location("l")], edges=[Edge("l", "l", update="y = 0")])
    assert Network([a]).automata[0].edges[0].resets == (2,)


def test_max_constants_per_clock() -> None:
    assert _lamp().max_constants() == (0, 10, 1)


def test_every_problem_of_a_declaration_is_named() -> None:
    bad = TimedAutomaton(
        "bad", clocks=["x"], initial="a",
        locations=[Location("a", invariant="x >= 2"), Location("a"),
                   Location("b", urgent=True, committed=True)],
        edges=[Edge("a", "b", guard="x != 1", sync="ping!"),
               Edge("b", "a", update="x = 3, m = 1"),
               Edge("b", "a", sync="bc?", guard="x < 1"),
               Edge("b", "a", guard="x <= K"),
               Edge("a", "b", sync="oops")])
    with pytest.raises(DeclarationError) as err:
        Network([bad], channels={"bc": "broadcast", "z": "multicast"},
                variables={"v": (0, 2, 5)})
    problems = err.value.problems
    expected = [
        "channel 'z': kind 'multicast' must be one of ['binary', 'broadcast']",
        "variable 'v': initial 5 is outside [0, 2]",
        "automaton 'bad': two locations are named 'a'",
        "only upper bounds on single clocks",
        "is both urgent and committed",
        "a clock cannot be compared with '!='",
        "channel 'ping' is not declared",
        "clock 'x' can only be reset to 0",
        "'m' is not a declared variable",
        "a broadcast receiver may not have a clock guard",
        "'K' is not an integer or a declared constant",
        "sync 'oops' must be 'channel!' or 'channel?'",
    ]
    for text in expected:
        assert any(text in p for p in problems), (text, problems)
    assert len(problems) == len(expected)


def test_an_empty_network_and_two_automata_of_one_name_are_refused() -> None:
    with pytest.raises(DeclarationError, match="at least one automaton"):
        Network([])
    a = TimedAutomaton("a", locations=[Location("l")], initial="l")
    with pytest.raises(DeclarationError, match="two automata are named 'a'"):
        Network([a, a])


def test_queries_of_every_kind_parse() -> None:
    net = _lamp()
    q = parse_query(net, "sup{lamp.on && n >= 1}: lamp.x")
    assert (q.kind, q.clock) == ("sup", 1)
    term = q.predicate.terms[0]
    assert term.locations == ((0, 1, False),)
    assert term.variables == (VarGuard("n", ">=", 1),)
    q = parse_query(net, "lamp.on --> lamp.off within N")
    assert (q.kind, q.within) == ("response", 10)
    assert q.target is not None
    assert q.target.terms[0].locations == ((0, 0, False),)
    q = parse_query(net, "A[] !lamp.on || lamp.x - user.x <= 3")
    assert q.kind == "invariant"
    assert [t.locations for t in q.predicate.terms] == [((0, 1, True),), ()]
    assert q.predicate.terms[1].clocks == (Constraint(1, 2, 3, False),)
    assert parse_query(net, "E<> deadlock").predicate.terms[0].deadlock
    assert parse_query(net, "E<> false").predicate.terms == ()


@pytest.mark.parametrize(("text", "message"), [
    ("E<> lamp.dim", "location 'dim' must be one of \\['off', 'on'\\]"),
    ("E<> lump.on", "no automaton 'lump'"),
    ("sup{lamp.on}: y", "'y' is not a clock"),
    ("lamp.on --> lamp.off", "a response needs 'within T'"),
    ("lamp.on --> lamp.x > 2 within 3", "target of '-->' may hold only location"),
    ("E<> q > 2", "'q' is neither a clock nor a variable"),
    ("E[] lamp.on", "a query starts with"),
    ("E<> lamp.x != 2", "cannot be compared with '!='"),
])
def test_a_query_that_cannot_be_read_is_named(text: str, message: str) -> None:
    with pytest.raises(DeclarationError, match=message):
        parse_query(_lamp(), text)


def test_a_discrete_predicate_selects_terms_by_locations_and_variables() -> None:
    net = _lamp()
    pred = parse_query(net, "E<> lamp.on && n == 1 || user.go").predicate
    assert len(pred.discrete((1, 0), (1,), net.var_names)) == 1
    assert pred.discrete((1, 0), (2,), net.var_names) == []
    assert len(pred.discrete((1, 1), (1,), net.var_names)) == 2
