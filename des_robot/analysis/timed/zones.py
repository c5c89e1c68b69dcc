"""The zone-based checker: forward exploration of the zone graph with inclusion checking.

Symbolic states ``(locations, variables, zone)`` are explored breadth first from the initial
one (Bengtsson and Yi, "Timed Automata: Semantics, Algorithms and Tools", 2004, section 5);
a new state is dropped when its zone is included in a passed state's with the same discrete
part. Zones are extrapolated with each clock's largest constants, so the graph is finite:
``Extra+_LU`` (:func:`.dbm.extrapolate_lu`, lower and upper bounds apart, those the automata
may still compare from their current locations plus the query's) where it is exact,
``Extra_M`` (:func:`.dbm.extrapolate`, the model's and the query's largest) elsewhere. A
``sup``'s clock is read from below only, so its lower bounds are dropped and a state
differs from a passed one by how late, not how early, its clock may be. Breadth first means
the witness path is one of the shortest in steps.

``deadlock`` in a predicate is read per point, as UPPAAL does: it holds at the points of a
state's zone from which no action step is possible after any delay. They are the zone minus,
per enabled edge combination, the delay predecessors of the points that can take it
(:meth:`.zonegraph.ZoneGraph.stuck`); so a state with successors may still hold deadlocked
points (``x > 5`` when the only edge needs ``x <= 5``).

Examples
--------
>>> from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
>>> from des_robot.analysis.timed.query import parse_query
>>> a = TimedAutomaton("A", clocks=["x"], initial="l0",
...                    locations=[Location("l0", invariant="x <= 4"), Location("l1")],
...                    edges=[Edge("l0", "l1", guard="x >= 1")])
>>> net = Network([a])
>>> answer = check(net, parse_query(net, "sup{A.l0}: x"))
>>> answer.value, answer.attained, answer.symbolic
(Fraction(4, 1), True, [(('l0',), 'x<=4')])
>>> check(net, parse_query(net, "E<> A.l1 && x > 7")).holds
True
>>> check(net, parse_query(net, "A[] A.l0 || x >= 1")).holds
True
"""

from __future__ import annotations

from fractions import Fraction

from des_robot.analysis.timed import dbm
from des_robot.analysis.timed.model import Network
from des_robot.analysis.timed.query import Answer, Query
from des_robot.analysis.timed.response import response
from des_robot.analysis.timed.search import (
    Progress,
    Search,
    Term,
    constants,
    initial,
    negate,
    reads_of,
    terms,
)
from des_robot.analysis.timed.witness import replay

__all__ = ["check", "replay"]


def check(net: Network, query: Query, *, max_states: int = 1_000_000,
          sup_bound: int = 10**9, extrapolation: str = "lu",
          progress: Progress | None = None) -> Answer:
    """Answer ``query`` on ``net`` by exploring its zone graph.

    Parameters
    ----------
    net : Network
        The model.
    query : Query
        From :func:`~des_robot.analysis.timed.query.parse_query`.
    max_states : int
        Symbolic states kept at most; more raise ``ValueError``.
    sup_bound : int
        For ``sup``: the asked clock's extrapolation constant ``B``. Values up to ``B`` are
        exact; a state where the clock can exceed ``B`` gives ``holds=True, value=None``
        (unbounded, or at least beyond ``B``: a note says which bound). ``holds=False,
        value=None`` means no reachable state satisfies ``p``.
    extrapolation : str
        ``"lu"`` (default): ``Extra+_LU`` (:func:`.dbm.extrapolate_lu`) wherever it is
        exact, that is for reachability, invariants and ``sup`` on a network and query
        without diagonal atoms, whose predicates do not ask for ``deadlock``; ``Extra_M``
        elsewhere. ``"m"``: ``Extra_M`` always (the cross-check's reference).
    progress : callable, optional
        ``progress(states, waiting)`` every :data:`.search.PROGRESS_EVERY` symbolic states
        kept (a long search's front end shows it).

    Returns
    -------
    Answer
        ``symbolic`` and ``witness`` lead to the state the answer rests on: the reached state
        (reach), the violating one (invariant, response), the supremum's (sup); both are
        ``None`` when there is no such state (unreachable, invariant holds, response holds).
        The witness's last row has no edges when it only delays to the point that shows the
        answer. Every witness has passed :func:`replay`.

    Raises
    ------
    ValueError
        A variable update leaves its range on a reachable step (named); too many states;
        a response whose ``p`` holds clock atoms or ``deadlock`` (refused: ``p`` and ``q``
        must be location/variable predicates).

    Notes
    -----
    Response ``p --> q within T`` adds a clock ``z`` (extrapolation constant ``T``) and a
    pending flag: a step into a state where ``p`` holds and ``q`` does not, with nothing
    pending (or the initial state), sets pending and resets ``z``; reaching ``q`` clears it.
    The property fails iff a reachable pending state allows ``z > T`` or holds a deadlocked
    point (see ``deadlock`` above: no action step after any delay, a time-lock included).
    Zeno cycles (steps forever without time passing) while pending are not detected.
    """
    if extrapolation not in ("lu", "m"):
        raise ValueError(f"extrapolation must be 'lu' or 'm', got {extrapolation!r}")
    lu = extrapolation == "lu"
    if query.kind == "reach":
        return _reach(net, query, terms(query.predicate), max_states, reach=True, lu=lu,
                      progress=progress)
    if query.kind == "invariant":
        return _reach(net, query, negate(query.predicate), max_states, reach=False, lu=lu,
                      progress=progress)
    if query.kind == "sup":
        return _sup(net, query, max_states, sup_bound, lu, progress)
    if query.kind == "response":
        return response(net, query, max_states, progress)
    raise ValueError(f"query kind {query.kind!r} is not one of reach, invariant, sup, response")


def _lu_exact(lu: bool, wanted: list[Term]) -> bool:
    """Whether ``Extra+_LU`` may be used: not where a term asks for ``deadlock``.

    A point the abstraction adds may be stuck where the point simulating it is not.
    """
    return lu and not any(t.deadlock for t in wanted)


def _reach(net: Network, query: Query, terms: list[Term], max_states: int, reach: bool,
           lu: bool, progress: Progress | None) -> Answer:
    search = Search(net, query, max_states, (), constants(query.predicate), reads_of(terms),
                    lu=_lu_exact(lu, terms), progress=progress)
    initial(search)
    while search.waiting:
        k = search.waiting.popleft()
        hit = search.matches(search.nodes[k], terms)
        if hit:
            return search.finish(Answer(query, reach), k, hit[0][0])
        for s in search.successors(k):
            search.add(s)
    return Answer(query, not reach, states=len(search.nodes))


def _sup(net: Network, query: Query, max_states: int, sup_bound: int, lu: bool,
         progress: Progress | None) -> Answer:
    x = query.clock
    wanted = terms(query.predicate)
    search = Search(net, query, max_states, (), constants(query.predicate),
                    reads_of(wanted, x), lower=[(x, sup_bound)],
                    lu=_lu_exact(lu, wanted), progress=progress)
    initial(search)
    best: tuple[int, int, Term] | None = None
    while search.waiting:
        k = search.waiting.popleft()
        for t, z in search.matches(search.nodes[k], wanted):
            b = int(z[x, 0])
            if best is None or b > best[0]:
                best = (b, k, t)
        if best is not None and best[0] >= dbm.INF:
            break
        for s in search.successors(k):
            search.add(s)
    if best is None:
        return Answer(query, False, states=len(search.nodes))
    b, k, t = best
    decoded = dbm.decode(b)
    if decoded is None:
        answer = Answer(query, True, notes=[
            f"clock {net.clock_names[x - 1]!r} exceeds sup_bound={sup_bound} in a state "
            f"satisfying the predicate: unbounded, or beyond the bound"])
        return search.finish(answer, k, t, [(0, x, Fraction(-sup_bound), True)])
    c, strict = decoded
    answer = Answer(query, True, value=Fraction(c), attained=not strict)
    # the point of the supremum, or one within 1/1000 below it when it is not attained
    low = -Fraction(c) + (Fraction(1, 1000) if strict else 0)
    return search.finish(answer, k, t, [(0, x, low, False)])
