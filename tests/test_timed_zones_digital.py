"""The zone checker against integer-time brute force on random closed timed automata.

For closed automata (no strict constraints) the integer valuations reachable with integer
delays are exactly the integer points of the states reachable in dense time (Henzinger,
Manna and Pnueli, "What Good Are Digital Clocks?", ICALP 1992), so location reachability and
``x == c`` reachability must agree with a plain search over integer clocks capped above every
constant.
"""

from __future__ import annotations

from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
from des_robot.analysis.timed.query import parse_query
from des_robot.analysis.timed.zones import check, replay

LOCS = ["a", "b", "c", "d"]
CLOCKS = ["x", "y"]
C = 3  # largest constant

atom = st.tuples(st.sampled_from(CLOCKS), st.sampled_from(["<=", ">=", "=="]),
                 st.integers(0, C))
edge = st.tuples(st.sampled_from(LOCS), st.sampled_from(LOCS), st.lists(atom, max_size=2),
                 st.lists(st.sampled_from(CLOCKS), max_size=2, unique=True))
inv = st.one_of(st.none(), st.tuples(st.sampled_from(CLOCKS), st.integers(0, C)))
automaton = st.tuples(st.lists(inv, min_size=4, max_size=4),
                      st.lists(st.booleans(), min_size=4, max_size=4),
                      st.lists(edge, min_size=1, max_size=6))


def build(spec) -> Network:
    invs, urgent, edges = spec
    locations = [Location(n, invariant="" if i is None else f"{i[0]} <= {i[1]}", urgent=u)
                 for n, i, u in zip(LOCS, invs, urgent, strict=True)]
    return Network([TimedAutomaton(
        "A", clocks=CLOCKS, initial="a", locations=locations,
        edges=[Edge(s, t, guard=" && ".join(f"{x} {op} {c}" for x, op, c in g),
                    reset=list(r), label=f"e{k}")
               for k, (s, t, g, r) in enumerate(edges)])])


def digital(net: Network) -> set[tuple[int, tuple[int, ...]]]:
    """Reachable (location, integer clocks) with clocks capped at C + 1."""
    aut = net.automata[0]

    def ok(cs, v):
        w = (0, *v)
        return all(w[c.i] - w[c.j] <= c.bound for c in cs)

    start = (aut.initial, (0,) * net.n_clocks)
    seen = {start} if ok(aut.locations[aut.initial].invariant, start[1]) else set()
    todo = list(seen)
    while todo:
        loc, v = todo.pop()
        nxt = []
        place = aut.locations[loc]
        if not place.urgent:
            d = tuple(min(x + 1, C + 1) for x in v)
            if ok(place.invariant, d):
                nxt.append((loc, d))
        for k in aut.out[loc]:
            e = aut.edges[k]
            if ok(e.guard, v):
                w = tuple(0 if i + 1 in e.resets else x for i, x in enumerate(v))
                if ok(aut.locations[e.target].invariant, w):
                    nxt.append((e.target, w))
        for s in nxt:
            if s not in seen:
                seen.add(s)
                todo.append(s)
    return seen


@settings(max_examples=60, deadline=None)
@given(automaton)
def test_zone_reachability_equals_integer_time_search(spec):
    net = build(spec)
    found = digital(net)
    aut = net.automata[0]
    for k, name in enumerate(LOCS):
        answer = check(net, parse_query(net, f"E<> A.{name}"))
        assert answer.holds == any(loc == k for loc, _ in found), name
        if answer.witness is not None:
            replay(net, answer.witness)
        for c in range(C + 1):
            want = any(loc == k and v[0] == c for loc, v in found)
            got = check(net, parse_query(net, f"E<> A.{name} && x == {c} && y >= 0"))
            assert got.holds == want, (name, c, aut.locations[k])
            if got.witness is not None:
                replay(net, got.witness)
                assert got.witness[-1].clocks[0] == c


@settings(max_examples=60, deadline=None)
@given(automaton)
def test_zone_sup_equals_integer_time_maximum(spec):
    net = build(spec)
    found = digital(net)
    for k, name in enumerate(LOCS):
        values = [v[0] for loc, v in found if loc == k]
        # sup_bound C + 1: above it the zone checker says unbounded, the cap says C + 1
        answer = check(net, parse_query(net, f"sup{{A.{name}}}: x"), sup_bound=C + 1)
        if not values:
            assert (answer.holds, answer.value) == (False, None)
            continue
        assert answer.holds
        if answer.value is None or answer.value == C + 1:
            assert max(values) == C + 1
        else:
            # closed zones: the supremum is a maximum, at an integer point
            assert (answer.value, answer.attained) == (max(values), True)
        replay(net, answer.witness)


strict_atom = st.tuples(st.sampled_from(CLOCKS), st.sampled_from(["<", ">", "<=", ">="]),
                        st.integers(0, C))
strict_edge = st.tuples(st.sampled_from(LOCS), st.sampled_from(LOCS),
                        st.lists(strict_atom, max_size=2),
                        st.lists(st.sampled_from(CLOCKS), max_size=2, unique=True))
strict_automaton = st.tuples(st.lists(inv, min_size=4, max_size=4),
                             st.lists(st.booleans(), min_size=4, max_size=4),
                             st.lists(strict_edge, min_size=1, max_size=6))


@settings(max_examples=60, deadline=None)
@given(strict_automaton, st.sampled_from(LOCS), st.integers(0, C))
def test_witnesses_with_strict_bounds_replay_and_end_where_asked(spec, name, c):
    # dense time, open bounds: no integer oracle here, but every witness must be a run
    # (replay re-checks it exactly) ending in a point of the asked state
    net = build(spec)
    reach = check(net, parse_query(net, f"E<> A.{name} && x > {c} && y < {c + 1}"))
    if reach.witness is not None:
        replay(net, reach.witness)
        last = reach.witness[-1]
        assert last.locations == (name,)
        assert last.clocks[0] > c
        assert last.clocks[1] < c + 1
    dead = check(net, parse_query(net, f"E<> A.{name} && deadlock"))
    if dead.witness is not None:
        replay(net, dead.witness)
        assert not can_step_later(net, LOCS.index(name), dead.witness[-1].clocks)
    sup = check(net, parse_query(net, f"sup{{A.{name} && y > {c}}}: x"), sup_bound=10)
    if sup.witness is not None:
        replay(net, sup.witness)
        x, y = sup.witness[-1].clocks
        assert y > c
        if sup.value is not None:
            if sup.attained:
                assert x == sup.value
            else:
                assert 0 < sup.value - x <= Fraction(1, 1000)


def digital_stuck(net: Network, state: tuple[int, tuple[int, ...]]) -> bool:
    """No action step from ``state`` now nor after any integer delay (clocks capped)."""
    aut = net.automata[0]
    loc, v = state
    place = aut.locations[loc]

    def ok(cs, w):
        w = (0, *w)
        return all(w[c.i] - w[c.j] <= c.bound for c in cs)

    while True:
        for k in aut.out[loc]:
            e = aut.edges[k]
            after = tuple(0 if i + 1 in e.resets else x for i, x in enumerate(v))
            if ok(e.guard, v) and ok(aut.locations[e.target].invariant, after):
                return False
        nxt = tuple(min(x + 1, C + 1) for x in v)
        if place.urgent or nxt == v or not ok(place.invariant, nxt):
            return True
        v = nxt


@settings(max_examples=60, deadline=None)
@given(automaton)
def test_zone_deadlock_covers_integer_deadlock_and_its_witness_is_stuck(spec):
    # Deadlock is not closed: entering an urgent location at x == 2.5 between guards x <= 2
    # and x >= 3 is stuck, which integer time never sees. The other way holds: an integer
    # point stuck for integer delays is stuck for all (closed integer guards enable closed
    # integer intervals of delays). So integer deadlock implies zone deadlock, and every zone
    # deadlock witness must end at a point that is exactly stuck.
    net = build(spec)
    found = digital(net)
    for k, name in enumerate(LOCS):
        want = any(loc == k and digital_stuck(net, (loc, v)) for loc, v in found)
        answer = check(net, parse_query(net, f"E<> A.{name} && deadlock"))
        if want:
            assert answer.holds, name
        if answer.witness is not None:
            replay(net, answer.witness)
            last = answer.witness[-1]
            assert last.locations == (name,)
            assert not can_step_later(net, k, last.clocks)


def can_step_later(net: Network, loc: int, v: tuple[Fraction, ...]) -> bool:
    """Whether some edge from ``loc`` can be taken at ``v`` after a rational delay."""
    aut = net.automata[0]
    place = aut.locations[loc]
    for e in (aut.edges[k] for k in aut.out[loc]):
        lo, lo_strict, hi, hi_strict, fine = Fraction(0), False, None, False, True
        cons = [(c, False) for c in (*e.guard, *place.invariant)]
        cons += [(c, c.i in e.resets) for c in aut.locations[e.target].invariant]
        w = (Fraction(0), *v)
        for c, reset in cons:
            if reset:
                fine &= c.bound > 0 if c.strict else c.bound >= 0
            elif c.i and c.j:
                d = w[c.i] - w[c.j]
                fine &= d < c.bound if c.strict else d <= c.bound
            elif c.i:  # w_i + d < c
                b = c.bound - w[c.i]
                if hi is None or b < hi or (b == hi and c.strict):
                    hi, hi_strict = b, c.strict
            else:  # -(w_j + d) < c, so d > -c - w_j
                b = -c.bound - w[c.j]
                if b > lo or (b == lo and c.strict):
                    lo, lo_strict = b, c.strict
        if place.urgent and (hi is None or hi > 0):  # no delay: d <= 0 as well
            hi, hi_strict = Fraction(0), False
        if fine and (hi is None or lo < hi or (lo == hi and not lo_strict and not hi_strict)):
            return True
    return False


def digital_response(net: Network, p: set[int], q: set[int], t: int) -> bool:
    """Whether ``p --> q within t`` fails with integer time: late or stuck while pending."""
    aut = net.automata[0]

    def ok(cs, w):
        w = (0, *w)
        return all(w[c.i] - w[c.j] <= c.bound for c in cs)

    def arrive(loc, pending, z):
        if loc in q:
            return False, 0
        if loc in p and not pending:
            return True, 0
        return pending, z

    start = (aut.initial, (0,) * net.n_clocks, *arrive(aut.initial, False, 0))
    seen = {start} if ok(aut.locations[aut.initial].invariant, start[1]) else set()
    todo = list(seen)
    while todo:
        loc, v, pending, z = todo.pop()
        if pending and (z > t or digital_stuck(net, (loc, v))):
            return True
        nxt = []
        place = aut.locations[loc]
        if not place.urgent:
            d = tuple(min(x + 1, C + 1) for x in v)
            if ok(place.invariant, d):
                nxt.append((loc, d, pending, min(z + 1, t + 1) if pending else 0))
        for k in aut.out[loc]:
            e = aut.edges[k]
            w = tuple(0 if i + 1 in e.resets else x for i, x in enumerate(v))
            if ok(e.guard, v) and ok(aut.locations[e.target].invariant, w):
                nxt.append((e.target, w, *arrive(e.target, pending, z)))
        for s in nxt:
            if s not in seen:
                seen.add(s)
                todo.append(s)
    return False


@settings(max_examples=60, deadline=None)
@given(automaton, st.sets(st.integers(0, 3), min_size=1), st.sets(st.integers(0, 3)),
       st.integers(0, 4))
def test_zone_response_agrees_with_integer_time(spec, p, q, t):
    # late (z > T) is closed-exact; a stuck point may be open (see the deadlock test), so
    # an integer failure must be a zone failure, and a zone failure for lateness an integer one
    net = build(spec)
    text = (" || ".join(f"A.{LOCS[k]}" for k in sorted(p)) + " --> "
            + (" || ".join(f"A.{LOCS[k]}" for k in sorted(q)) or "false") + f" within {t}")
    answer = check(net, parse_query(net, text))
    fails = digital_response(net, p, q, t)
    if fails:
        assert not answer.holds, text
    if not answer.holds:
        replay(net, answer.witness)
        if "time units" in answer.notes[0]:
            assert fails, text
