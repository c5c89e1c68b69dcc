"""Bounded response ``p --> q within T`` on the zone graph, by a pending flag and a clock.

The checker adds a clock ``z`` and a flag to every symbolic state: a step into a state where
``p`` holds and ``q`` does not, with nothing pending, sets the flag and resets ``z`` (as does
the initial state); a state where ``q`` holds clears it (and ``z`` is forgotten, so that
states differing only in a stale ``z`` merge). The property fails iff a reachable pending
state allows ``z > T`` or holds a deadlocked point. ``p`` and ``q`` are location/variable
predicates: since they then change only at action steps, the flag is exact.
"""

from __future__ import annotations

from des_robot.analysis.timed.model import Constraint, Network
from des_robot.analysis.timed.query import Answer, Predicate, Query
from des_robot.analysis.timed.search import Progress, Search, Term, initial
from des_robot.analysis.timed.zonegraph import Move

__all__ = ["response"]


class _Response(Search):
    def __init__(self, net: Network, query: Query, max_states: int,
                 progress: Progress | None = None) -> None:
        # the clock's name in symbolic states: time since p started waiting for q
        super().__init__(net, query, max_states, ("since_p",),
                         [(net.n_clocks + 1, query.within)], progress=progress)
        self.z = net.n_clocks + 1
        assert query.target is not None
        self.p, self.q = query.predicate, query.target

    def holds(self, pred: Predicate, locs: tuple[int, ...], vals: tuple[int, ...]) -> bool:
        return bool(pred.discrete(locs, vals, self.net.var_names))

    def starts(self, pending: bool, locs: tuple[int, ...], vals: tuple[int, ...]) -> bool:
        """The pending flag after arriving in ``(locs, vals)``."""
        if self.holds(self.q, locs, vals):
            return False
        return pending or self.holds(self.p, locs, vals)

    def mark(self, pending: bool, move: Move) -> tuple[Move, bool]:
        now = self.starts(pending, move.locs, move.vals)
        if now and not pending:
            return move._replace(resets=tuple(sorted({*move.resets, self.z}))), True
        if not now:
            return move._replace(frees=(self.z,)), False
        return move, True


def response(net: Network, query: Query, max_states: int,
             progress: Progress | None = None) -> Answer:
    """Check ``p --> q within T`` (see :func:`.zones.check`)."""
    for term in query.predicate.terms:
        if term.clocks or term.deadlock:
            raise ValueError(f"response {query.text!r}: p may hold only location and variable "
                             f"atoms here (clock atoms and 'deadlock' in p are not supported)")
    search = _Response(net, query, max_states, progress)
    locs = tuple(a.initial for a in net.automata)
    initial(search, search.starts(False, locs, net.initial_vars()))
    late = Term((), (), (Constraint(0, search.z, -query.within, True),), None)  # z > T
    stuck = Term((), (), (), True)
    while search.waiting:
        k = search.waiting.popleft()
        node = search.nodes[k]
        if node.pending:
            if search.matches(node, [late]):
                answer = Answer(query, False, notes=[
                    f"q can be missed for more than {query.within} time units after p"])
                return search.finish(answer, k, late)
            if search.matches(node, [stuck]):
                answer = Answer(query, False, notes=["a deadlock while waiting for q"])
                return search.finish(answer, k, stuck)
        for s in search.successors(k):
            search.add(s)
    return Answer(query, True, states=len(search.nodes))
