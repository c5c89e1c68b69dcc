"""The digital-clock checker over the random closed networks of tests/timed_family.py:
witnesses replay, A[] and E<> are dual, sup bounds what runs reach, response is monotone in
T; and the longest-tick-path helper against walk enumeration."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.analysis.timed.digital import check
from des_robot.analysis.timed.model import Network
from des_robot.analysis.timed.query import parse_query
from des_robot.analysis.timed.ticks import longest_ticks
from tests.timed_family import Case, cases, discrete_atoms, negate, networks
from tests.timed_replay import answer


@settings(max_examples=150, deadline=None)
@given(cases())
def test_family_witnesses_replay(case: Case) -> None:
    ans = answer(case.net, case.text)
    if case.kind in ("reach", "invariant", "response"):
        # a witness exactly when the answer rests on a reached state
        assert (ans.witness is not None) == (ans.holds == (case.kind == "reach"))
    assert ans.states >= 1


def _atoms(draw: st.DrawFn, net: Network) -> list[str]:
    return discrete_atoms(draw, net)


@settings(max_examples=100, deadline=None)
@given(st.data(), networks())
def test_family_invariant_is_dual_of_reach(data: st.DataObject, net: Network) -> None:
    atoms = data.draw(st.composite(_atoms)(net))
    p = " && ".join(atoms)
    assert check(net, f"A[] {p}").holds == (not check(net, f"E<> {negate(atoms)}").holds)


@settings(max_examples=100, deadline=None)
@given(cases())
def test_family_sup_bounds_reach_witness(case: Case) -> None:
    net = case.net
    pred = parse_query(net, case.text).predicate.text if case.kind != "response" else "true"
    reach = answer(net, f"E<> {pred}")
    for x in net.clock_names:
        sup = check(net, f"sup{{{pred}}}: {x}")
        # sup holds (some state) exactly when E<> p holds
        assert sup.holds == reach.holds
        if reach.witness is not None and sup.value is not None:
            assert sup.value >= reach.witness[-1].clocks[net.clock(x) - 1]
        every = check(net, f"sup{{true}}: {x}")
        if reach.witness is not None and every.value is not None:
            assert every.value >= max(s.clocks[net.clock(x) - 1] for s in reach.witness)


@settings(max_examples=100, deadline=None)
@given(cases(kinds=("sup",)))
def test_family_sup_is_the_largest_reachable_value(case: Case) -> None:
    net = case.net
    q = parse_query(net, case.text)
    x = net.clock_names[q.clock - 1]
    p = q.predicate.text
    sup = answer(net, case.text)
    # reach queries carry their constant into the clock caps, so they check the sup on
    # their own: v reachable and v + 1 not, or (unbounded) far past every constant
    if sup.value is not None:
        v = int(sup.value)
        assert check(net, f"E<> {_and(p, f'{x} >= {v}')}").holds
        assert not check(net, f"E<> {_and(p, f'{x} >= {v + 1}')}").holds
    elif sup.holds:
        assert check(net, f"E<> {_and(p, f'{x} >= 50')}").holds
    else:
        assert not check(net, f"E<> {p}").holds


def _and(p: str, atom: str) -> str:
    """``p && atom`` for a predicate ``p`` of ``||`` terms, distributed over the terms."""
    return " || ".join(f"{term.strip()} && {atom}" for term in p.split("||"))


@settings(max_examples=80, deadline=None)
@given(cases(kinds=("response",)))
def test_family_response_monotone_in_t(case: Case) -> None:
    q = parse_query(case.net, case.text)
    p = q.predicate.text
    assert q.target is not None
    tighter = check(case.net, case.text)
    looser = check(case.net, f"{p} --> {q.target.text} within {q.within + 1}")
    # holding within T implies holding within T + 1; failing needs p reachable
    assert not tighter.holds or looser.holds
    if not tighter.holds:
        assert check(case.net, f"E<> {p}").holds


def _walks(graph: dict[int, list[tuple[int, int]]], entries: list[int], targets: list[int],
           length: int) -> int:
    """The heaviest walk of at most ``length`` edges from an entry to a target (-1: none)."""
    best = dict.fromkeys(entries, 0)
    result = max((best[u] for u in targets if u in best), default=-1)
    for _ in range(length):
        nxt = dict(best)
        for u, w0 in best.items():
            for v, w in graph[u]:
                nxt[v] = max(nxt.get(v, -1), w0 + w)
        best = nxt
        result = max([result, *(best[u] for u in targets if u in best)])
    return result


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 6).flatmap(lambda n: st.tuples(
    st.just(n),
    st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1), st.integers(0, 1)),
             max_size=3 * n),
    st.lists(st.integers(0, n - 1), min_size=1, max_size=2),
    st.lists(st.integers(0, n - 1), min_size=1, max_size=2))))
def test_longest_ticks_matches_walk_enumeration(
        spec: tuple[int, list[tuple[int, int, int]], list[int], list[int]]) -> None:
    n, arcs, entries, targets = spec
    graph: dict[int, list[tuple[int, int]]] = {u: [] for u in range(n)}
    for u, v, w in arcs:
        graph[u].append((v, w))
    # without a ticking cycle a heaviest walk drops its (weightless) cycles: a path of < n
    # edges; with one, n + 1 rounds of it beat every path (weight < n), in < 4 n^2 edges
    short, long = _walks(graph, entries, targets, n - 1), _walks(graph, entries, targets,
                                                                 4 * n * n)
    got = longest_ticks(graph, entries, targets)
    assert got == (None if long > short else short)
