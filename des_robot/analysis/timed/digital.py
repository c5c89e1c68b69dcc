"""The digital-clock checker: breadth-first search over integer-time states of a closed network.

Time advances in unit ticks and every clock is capped at its largest constant plus one
(:mod:`.digital_space`). On a *closed* network (no strict clock constraint) the integer-time
runs reach exactly the integer points of the dense-time reachable states, and those suffice
for reachability, invariants, suprema and bounded response (Henzinger, Manna and Pnueli,
"What good are digital clocks?", ICALP 1992): the reachable zones have closed integer
bounds, so each meets a closed predicate in an integer point and reaches its maximum on
one. The checker therefore refuses an open network (or query) rather than answer it
inexactly; it is the independent second opinion on the zone checker, on small networks.

One limit is not lifted by closedness: a *deadlock* or *time-lock* is a property of a state
that is not closed (no step after any delay), and one reached only at fractional times is
missed. Entering a location with ``y <= 1`` at ``x = 0.75`` (``y`` reset) and waiting to
``y = 1`` strands a run whose ways out need ``x <= 1`` or ``x >= 2``; no integer run gets
there. So ``deadlock`` atoms, and the time-lock half of a bounded response, are exact only
at integer states: a ``deadlock`` found is real, one not found may exist in dense time
(each such answer carries a note saying so).

Examples
--------
>>> from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
>>> a = TimedAutomaton("A", clocks=["x"], initial="l0",
...                    locations=[Location("l0", invariant="x <= 4"), Location("l1")],
...                    edges=[Edge("l0", "l1", guard="x >= 1", reset=["x"])])
>>> net = Network([a])
>>> print(check(net, "sup{A.l0}: x"))
sup{A.l0}: x: max = 4
>>> ans = check(net, "E<> A.l1 && x >= 2")
>>> ans.holds, [(int(s.time), s.edges, s.locations) for s in ans.witness]
(True, [(0, (), ('l0',)), (1, ('A: l0->l1',), ('l1',)), (3, (), ('l1',))])
>>> print(check(net, "A.l0 --> A.l1 within 3"))
A.l0 --> A.l1 within 3: does not hold
>>> try:
...     check(net, "E<> x > 2")
... except ValueError as exc:
...     print(str(exc).split(": ", 1)[1])
the query 'E<> x > 2' has the strict constraint x > 2; use the zone checker
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from fractions import Fraction

from des_robot.analysis.timed.digital_space import DigitalSpace, Move, State
from des_robot.analysis.timed.model import Constraint, Network
from des_robot.analysis.timed.query import Answer, Predicate, Query, Step, parse_query
from des_robot.analysis.timed.ticks import longest_ticks

__all__ = ["check"]

Key = tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...], int]
"""A search state: locations, variables, clocks, and the response clock ``z`` (-1: not
pending; always -1 outside a response query)."""
Successors = Callable[[Key], list[tuple[Move | None, Key]]]


def _render(c: Constraint, names: tuple[str, ...]) -> str:
    op = "<" if c.strict else "<="
    if c.j == 0:
        return f"{names[c.i]} {op} {c.bound}"
    if c.i == 0:
        return f"{names[c.j]} {'>' if c.strict else '>='} {-c.bound}"
    return f"{names[c.i]} - {names[c.j]} {op} {c.bound}"


def _constraints(net: Network, query: Query) -> Iterator[tuple[str, Constraint]]:
    """Every clock constraint of the network and the query, with where it is written."""
    for a, declared in zip(net.automata, net.declared, strict=True):
        who = f"automaton {a.name!r}"
        for loc, dloc in zip(a.locations, declared.locations, strict=True):
            for c in loc.invariant:
                yield f"{who}: location {loc.name!r}: invariant {dloc.invariant!r}", c
        for e, de in zip(a.edges, declared.edges, strict=True):
            for c in e.guard:
                yield f"{who}: edge {e.label}: guard {de.guard!r}", c
    for pred in (query.predicate, query.target):
        for term in pred.terms if pred is not None else ():
            for c in term.clocks:
                yield f"the query {query.text!r}", c


def _refuse_open(net: Network, query: Query) -> None:
    names = ("0", *net.clock_names)
    for where, c in _constraints(net, query):
        if c.strict:
            raise ValueError(
                f"the digital-clock checker is exact only on closed networks and queries (no "
                f"strict clock constraint): {where} has the strict constraint "
                f"{_render(c, names)}; use the zone checker")
        if c.i and c.j:
            # capped clocks lose their difference, so a diagonal would be read wrongly
            raise ValueError(
                f"the digital-clock checker does not handle clock differences: {where} has "
                f"the diagonal constraint {_render(c, names)}; use the zone checker")


def _caps(net: Network, query: Query) -> list[int]:
    m = list(net.max_constants())
    for _, c in _constraints(net, query):
        for k in (c.i, c.j):
            if k:
                m[k] = max(m[k], abs(c.bound))
    return [0] + [v + 1 for v in m[1:]]


class _Pred:
    """A predicate evaluated on integer states (the deadlock atom through the space)."""

    def __init__(self, pred: Predicate, net: Network, space: DigitalSpace) -> None:
        index = {v: k for k, v in enumerate(net.var_names)}
        self.terms = [(t.locations, [(index[g.var], g) for g in t.variables],
                       [(c.i, c.j, c.bound) for c in t.clocks], t.deadlock)
                      for t in pred.terms]
        self.space = space

    def __call__(self, locs: tuple[int, ...], vals: tuple[int, ...],
                 clocks: tuple[int, ...]) -> bool:
        for where, var, clk, dead in self.terms:
            if (all((locs[a] == k) != neg for a, k, neg in where)
                    and all(g.holds(vals[v]) for v, g in var)
                    and all(clocks[i] - clocks[j] <= b for i, j, b in clk)
                    and (not dead or self.space.deadlock(locs, vals, clocks))):
                return True
        return False


class _Search:
    """Breadth-first search over keys, parents kept for the witness."""

    def __init__(self, net: Network, space: DigitalSpace, max_states: int) -> None:
        self.net, self.space, self.max_states = net, space, max_states
        s0 = space.initial()
        self.start: Key = (s0[0], s0[1], s0[2], -1)
        self.parent: dict[Key, tuple[Key, Move | None] | None] = {}

    def run(self, start: Key, successors: Successors,
            stop: Callable[[Key, list[tuple[Move | None, Key]]], bool]) -> Key | None:
        """Visit every state reachable from ``start``; the first where ``stop`` holds."""
        self.start = start
        self.parent = {start: None}
        queue = deque([start])
        while queue:
            key = queue.popleft()
            nxt = successors(key)
            if stop(key, nxt):
                return key
            for move, k in nxt:
                if k not in self.parent:
                    if len(self.parent) >= self.max_states:
                        raise ValueError(
                            f"the digital state space has more than max_states="
                            f"{self.max_states} states ({len(self.parent)} explored, "
                            f"{len(queue)} waiting); raise max_states or use the zone checker")
                    self.parent[k] = (key, move)
                    queue.append(k)
        return None

    def witness(self, key: Key) -> list[Step]:
        """The schedule to ``key`` with true (uncapped) clock values and integer times.

        Ticks are folded into the next action step's time; a run ending with a delay ends
        with a row whose ``edges`` are empty.
        """
        moves: list[Move | None] = []
        k = key
        while (p := self.parent[k]) is not None:
            k, move = p
            moves.append(move)
        moves.reverse()
        net = self.net
        locs, vals, _ = self.space.initial()
        loc, val = list(locs), list(vals)
        clocks = [0] * (net.n_clocks + 1)
        time = 0

        def row(edges: tuple[str, ...]) -> Step:
            return Step(Fraction(time), edges, self.space.names(tuple(loc)), tuple(val),
                        tuple(Fraction(v) for v in clocks[1:]))

        steps = [row(())]
        delayed = False
        for move in moves:
            if move is None:
                time += 1
                clocks = [0] + [v + 1 for v in clocks[1:]]
                delayed = True
                continue
            for a, n in move:
                e = net.automata[a].edges[n]
                loc[a] = e.target
                for i in e.resets:
                    clocks[i] = 0
                for u in e.updates:
                    pos = net.var_names.index(u.var)
                    base = 0 if u.source is None else val[net.var_names.index(u.source)]
                    val[pos] = base + u.offset
            steps.append(row(tuple(f"{net.automata[a].name}: {net.automata[a].edges[n].label}"
                                   for a, n in move)))
            delayed = False
        if delayed:
            steps.append(row(()))
        return steps


def check(net: Network, query: Query | str, *, max_states: int = 2_000_000,
          sup_bound: int = 10_000) -> Answer:
    """Answer ``query`` on the closed network ``net`` by integer-time state search.

    Parameters
    ----------
    net : Network
        A closed network: no strict clock constraint (``<``, ``>``) anywhere.
    query : Query or str
        ``E<> p``, ``A[] p``, ``sup{p}: x`` or ``p --> q within T`` (:mod:`.query`).
    max_states : int
        The most states the search may store before it gives up.
    sup_bound : int
        For ``sup``: a maximum past this value is reported as unbounded (with a note), as
        is a clock that can grow for ever in ``p``-states. The cost does not grow with it:
        the clock is capped at its largest constant plus one and the rest found as a longest
        path of ticks (see ``_sup``), then followed exactly only up to the maximum found.

    Returns
    -------
    Answer
        As the zone checker's: ``holds``; ``value`` and ``attained`` for ``sup`` (on a
        closed network a finite supremum is a maximum); ``witness`` a schedule with integer
        times to the state the answer rests on; ``states`` the states stored.

    Notes
    -----
    ``p --> q within T`` runs an observer beside the network: a pending flag and a clock
    ``z`` (capped at ``T + 1``). A step, tick or the initial state that enters a state where
    ``p`` holds and ``q`` does not, while nothing is pending, sets pending and ``z = 0``; a
    state where ``q`` holds clears it. The property fails iff a reachable pending state has
    ``z > T`` or has no successor at all (no action step and no tick: a deadlock with time
    stopped, or a time-lock). The ``deadlock`` atom and the time-lock are exact at integer
    states only (see the module docstring).

    Raises
    ------
    ValueError
        A strict or diagonal clock constraint in the network or the query (naming the first
        one), an update leaving a variable's range (naming the variable, value, range and
        edge), or more than ``max_states`` states.
    """
    q = parse_query(net, query) if isinstance(query, str) else query
    ans = _check(net, q, max_states, sup_bound)
    if q.kind == "response" or any(t.deadlock for t in q.predicate.terms):
        ans.notes.append("deadlocks and time-locks are seen at integer times only: one that "
                         "dense time reaches only at fractional times is missed")
    return ans


def _check(net: Network, q: Query, max_states: int, sup_bound: int) -> Answer:
    if max_states < 1:
        raise ValueError(f"max_states must be >= 1, got {max_states}")
    if sup_bound < 0:
        raise ValueError(f"sup_bound must be >= 0, got {sup_bound}")
    _refuse_open(net, q)
    plain = _caps(net, q)
    space = DigitalSpace(net, plain)
    search = _Search(net, space, max_states)
    p = _Pred(q.predicate, net, space)
    successors = _successors(space)
    start = search.start
    if q.kind in ("reach", "invariant"):
        want = q.kind == "reach"
        found = search.run(start, successors, lambda k, _: p(k[0], k[1], k[2]) == want)
        holds = (found is not None) == want
        return Answer(q, holds, witness=None if found is None else search.witness(found),
                      states=len(search.parent))
    if q.kind == "sup":
        return _sup(q, net, plain, search, p, sup_bound)
    return _response(q, net, space, search, successors, p)



def _successors(space: DigitalSpace) -> Successors:
    def successors(key: Key) -> list[tuple[Move | None, Key]]:
        locs, vals, clocks, z = key
        out: list[tuple[Move | None, Key]] = []
        later = space.tick(locs, clocks)
        if later is not None:
            out.append((None, (locs, vals, later, z)))
        for move, (l2, v2, c2) in space.actions(locs, vals, clocks):
            out.append((move, (l2, v2, c2, z)))
        return out
    return successors


def _sup(q: Query, net: Network, plain: list[int], search: _Search, p: _Pred,
         sup_bound: int) -> Answer:
    """The supremum of clock ``x`` over the ``p``-states.

    Up to its largest constant ``M`` the clock's value is in the state. Past it (capped at
    ``M + 1``) the value no longer matters to the network or ``p``, so it is ``M + 1`` plus
    the most ticks a run can take from the tick that passed ``M`` to a ``p``-state, without a
    reset of ``x`` (:func:`.ticks.longest_ticks`; unbounded on a cycle through a tick). A
    second search with ``x`` followed exactly up to that value finds the witness.
    """
    x, cap = q.clock, plain[q.clock]
    successors = _successors(search.space)
    low: list[Key] = []
    high: list[Key] = []

    def visit(key: Key, _: object) -> bool:
        if p(key[0], key[1], key[2]):
            if key[2][x] == cap:
                high.append(key)
            elif not low or key[2][x] > low[0][2][x]:
                low[:] = [key]
        return False

    search.run(search.start, successors, visit)
    states = len(search.parent)
    if not high:
        if not low:
            return Answer(q, False, states=states)
        return Answer(q, True, value=Fraction(low[0][2][x]), attained=True,
                      witness=search.witness(low[0]), states=states)
    graph = {u: [(v, 1 if m is None else 0) for m, v in successors(u) if v[2][x] == cap]
             for u in search.parent if u[2][x] == cap}
    entries = [v for u in search.parent if u[2][x] == cap - 1
               for m, v in successors(u) if m is None and v[2][x] == cap]
    ticks = longest_ticks(graph, entries, high)
    if ticks is None or cap + ticks > sup_bound:
        why = ("a run can let it grow for ever" if ticks is None
               else f"its maximum {cap + ticks} is past sup_bound={sup_bound}")
        return Answer(q, True, witness=search.witness(high[0]), states=states,
                      notes=[f"the clock is unbounded over the states satisfying the "
                             f"predicate: {why}"])
    value = cap + ticks
    exact = list(plain)
    exact[x] = value
    again = _Search(net, DigitalSpace(net, exact, plain), search.max_states)
    top = again.run(again.start, _successors(again.space),
                    lambda k, _: k[2][x] == value and p(k[0], k[1], k[2]))
    assert top is not None, "the longest tick path has a run"
    return Answer(q, True, value=Fraction(value), attained=True, witness=again.witness(top),
                  states=states + len(again.parent))


def _response(q: Query, net: Network, space: DigitalSpace, search: _Search,
              successors: Successors, p: _Pred) -> Answer:
    assert q.target is not None
    target = _Pred(q.target, net, space)
    limit = q.within + 1

    def observe(state: State, z: int) -> int:
        if z >= 0 and target(*state):
            return -1
        if z < 0 and p(*state) and not target(*state):
            return 0
        return z

    def watched(key: Key) -> list[tuple[Move | None, Key]]:
        out: list[tuple[Move | None, Key]] = []
        for move, (l2, v2, c2, z) in successors(key):
            if move is None and z >= 0:
                z = min(z + 1, limit)
            out.append((move, (l2, v2, c2, observe((l2, v2, c2), z))))
        return out

    def stuck(key: Key, nxt: list[tuple[Move | None, Key]]) -> bool:
        return key[3] >= 0 and (key[3] > q.within or not nxt)

    s0 = search.start
    start = (s0[0], s0[1], s0[2], observe((s0[0], s0[1], s0[2]), -1))
    bad = search.run(start, watched, stuck)
    return Answer(q, bad is None, witness=None if bad is None else search.witness(bad),
                  states=len(search.parent))
