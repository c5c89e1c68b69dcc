"""The passed/waiting exploration of a zone graph, and predicates as the explorer tests them.

:class:`Search` keeps the symbolic states found (with their parents, for witnesses), drops a
state whose zone is included in a passed one with the same discrete part, and extrapolates
every zone with the model's and the query's constants. The query kinds (:mod:`.zones`,
:mod:`.response`) drive it.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import NamedTuple

from des_robot.analysis.timed import dbm
from des_robot.analysis.timed.model import Constraint, Network, VarGuard
from des_robot.analysis.timed.query import Answer, Predicate, Query
from des_robot.analysis.timed.witness import replay, schedule
from des_robot.analysis.timed.zonegraph import Move, ZoneGraph

__all__ = ["PROGRESS_EVERY", "Node", "Progress", "Search", "Term", "constants", "initial",
           "negate", "reads_of", "terms"]

Progress = Callable[[int, int], None]
"""Told ``(symbolic states kept, waiting)`` every :data:`PROGRESS_EVERY` states."""
PROGRESS_EVERY = 10_000

MAX_CONSTANT = 1 << 40
"""The largest clock constant the checker accepts."""
_NEG = {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "!=", "!=": "=="}


class Term(NamedTuple):
    """A conjunction as the checker tests it; ``deadlock`` None when it does not matter."""

    locations: tuple[tuple[int, int, bool], ...]
    variables: tuple[VarGuard, ...]
    clocks: tuple[Constraint, ...]
    deadlock: bool | None


def terms(p: Predicate) -> list[Term]:
    """The terms of ``p`` as the explorer tests them."""
    return [Term(t.locations, t.variables, t.clocks, True if t.deadlock else None)
            for t in p.terms]


def negate(p: Predicate) -> list[Term]:
    """``not p`` as a disjunction: each term's negation is a union of its negated atoms."""
    per_term: list[list[Term]] = []
    for t in p.terms:
        alts = [Term(((a, k, not neg),), (), (), None) for a, k, neg in t.locations]
        alts += [Term((), (VarGuard(g.var, _NEG[g.op], g.value),), (), None)
                 for g in t.variables]
        # not (x_i - x_j < c) is x_j - x_i <= -c: one zone per negated clock atom
        alts += [Term((), (), (Constraint(c.j, c.i, -c.bound, not c.strict),), None)
                 for c in t.clocks]
        if t.deadlock:
            alts.append(Term((), (), (), False))
        per_term.append(alts)
    out = []
    for combo in itertools.product(*per_term):
        dead = {t.deadlock for t in combo} - {None}
        if len(dead) > 1:
            continue
        out.append(Term(tuple(x for t in combo for x in t.locations),
                         tuple(x for t in combo for x in t.variables),
                         tuple(x for t in combo for x in t.clocks),
                         dead.pop() if dead else None))
    return out


@dataclass
class Node:
    """A symbolic state, with its parent and the move from it (``-1``, ``None``: initial)."""

    locs: tuple[int, ...]
    vals: tuple[int, ...]
    pending: bool
    zone: dbm.DBM
    parent: int
    move: Move | None


def _restrict(z: dbm.DBM, clocks: Sequence[Constraint]) -> dbm.DBM | None:
    out: dbm.DBM | None = z
    for c in clocks:
        if out is None:
            return None
        out = dbm.constrain(out, c.i, c.j, dbm.bound(c.bound, c.strict))
    return out


class Search:
    """The passed/waiting exploration shared by every query kind."""

    def __init__(self, net: Network, query: Query, max_states: int, extra: Sequence[str],
                 constants: Sequence[tuple[int, int]],
                 reads: Mapping[int, Sequence[Term]] | None = None, *,
                 lower: Sequence[tuple[int, int]] = (), lu: bool = False,
                 progress: Progress | None = None) -> None:
        self.net, self.query, self.max_states = net, query, max_states
        self.progress = progress
        self.graph = ZoneGraph(net, extra)
        m = [*net.max_constants(), *([0] * len(extra))]
        for k, c in [*constants, *lower]:
            m[k] = max(m[k], c)
        if max(m) > MAX_CONSTANT:  # the bound encoding's sums must stay far from INF
            raise ValueError(f"a clock constant {max(m)} (model, query or sup_bound) is above "
                             f"{MAX_CONSTANT}, more than the zone encoding holds exactly")
        self.m = m
        # Extra+_LU where it is exact (no diagonal atom, no extra clock, see the caller), with
        # the automata's bounds at each state's locations; ``lower`` clocks are read from
        # below only (a sup's clock). ``self.lu`` holds the query's own bounds.
        self.lu: tuple[list[int], list[int]] | None = None
        self._lu_at: dict[tuple[int, ...], tuple[list[int], list[int]]] = {}
        if lu and not extra and net.diagonal_free() \
                and all(i == 0 or j == 0 for i, j in _pairs(query)):
            low, high = [-1] * len(m), [-1] * len(m)
            for k, c in constants:
                low[k], high[k] = max(low[k], c), max(high[k], c)
            for k, c in lower:
                low[k] = max(low[k], c)
            self.lu = (low, high)
        # the query's clocks: read where the terms that read them may hold (``reads``, per
        # clock), or everywhere when that is not given
        self.keep = frozenset(k for k, _ in [*constants, *lower] if 0 < k <= net.n_clocks)
        self.query_active = {x: _query_active(net, x, reads.get(x, ()))
                             for x in self.keep} if reads is not None else None
        self._forgets: dict[tuple[int, ...], tuple[int, ...]] = {}
        self.nodes: list[Node] = []
        self.passed: dict[tuple[tuple[int, ...], tuple[int, ...], bool], list[int]] = {}
        self.waiting: deque[int] = deque()

    def add(self, node: Node) -> None:
        """Forget inactive clocks, extrapolate, and keep ``node`` unless a passed state includes it.

        Both abstractions keep the states' futures as they are (see
        :meth:`.zonegraph.ZoneGraph.inactive` and :func:`.dbm.extrapolate`); a witness is
        rebuilt from the moves, not from these zones.
        """
        z = node.zone
        for x in self.forgotten(node.locs):
            z = dbm.free(z, x)
        node.zone = dbm.extrapolate(z, self.m) if self.lu is None else \
            dbm.extrapolate_lu(z, *self.lu_at(node.locs))
        key = (node.locs, node.vals, node.pending)
        same = self.passed.setdefault(key, [])
        if any(dbm.includes(self.nodes[k].zone, node.zone) for k in same):
            return
        if len(self.nodes) >= self.max_states:
            raise ValueError(f"the zone graph of {self.query.text!r} has more than max_states="
                             f"{self.max_states} symbolic states; raise max_states")
        same[:] = [k for k in same if not dbm.includes(node.zone, self.nodes[k].zone)]
        same.append(len(self.nodes))
        self.waiting.append(len(self.nodes))
        self.nodes.append(node)
        if self.progress is not None and len(self.nodes) % PROGRESS_EVERY == 0:
            self.progress(len(self.nodes), len(self.waiting))

    def lu_at(self, locs: tuple[int, ...]) -> tuple[list[int], list[int]]:
        """``L`` and ``U`` at ``locs``: the automata's there, and the query's everywhere."""
        out = self._lu_at.get(locs)
        if out is None:
            assert self.lu is not None
            low, high = self.graph.lu_bounds(locs)
            out = ([max(a, b) for a, b in zip(low, self.lu[0], strict=True)],
                   [max(a, b) for a, b in zip(high, self.lu[1], strict=True)])
            self._lu_at[locs] = out
        return out

    def forgotten(self, locs: tuple[int, ...]) -> tuple[int, ...]:
        """The clocks neither the automata nor the query can read before a reset, at ``locs``.

        A query's clock is read where a term reading it holds; per automaton, that needs its
        location to be one the term allows, or one from which its edges reach such a
        location without resetting the clock. One automaton outside that set is enough:
        the clock is reset before the query reads it.
        """
        out = self._forgets.get(locs)
        if out is None:
            if self.query_active is None:
                out = self.graph.inactive(locs, self.keep)
            else:
                table = self.query_active
                out = tuple(x for x in self.graph.inactive(locs)
                            if x not in table
                            or any(k not in where for k, where in zip(locs, table[x],
                                                                     strict=True)))
            self._forgets[locs] = out
        return out

    def successors(self, k: int) -> list[Node]:
        """The successors of state ``k`` (not yet extrapolated nor added)."""
        node = self.nodes[k]
        out = []
        for combo in self.graph.moves(node.locs, node.vals):
            if self.graph.guarded(node.zone, self._discrete(node, combo)) is None:
                continue
            move = self.graph.step(node.locs, node.vals, combo)
            move, pending = self.mark(node.pending, move)
            _, z = self.graph.post(node.zone, move)
            if z is not None:
                out.append(Node(move.locs, move.vals, pending, z, k, move))
        return out

    def _discrete(self, node: Node, combo: tuple[tuple[int, int], ...]) -> Move:
        guard = tuple(c for a, e in combo for c in self.net.automata[a].edges[e].guard)
        return Move(combo, (), guard, (), (), node.locs, node.vals)

    def mark(self, pending: bool, move: Move) -> tuple[Move, bool]:
        """The response checker's bookkeeping on a step (none for other queries)."""
        return move, pending

    def term_zones(self, locs: tuple[int, ...], vals: tuple[int, ...], z: dbm.DBM, t: Term
                   ) -> list[dbm.DBM]:
        """The parts of ``z`` where ``t`` holds (none if its discrete atoms fail)."""
        env = dict(zip(self.net.var_names, vals, strict=True))
        if not all((locs[a] == k) != neg for a, k, neg in t.locations):
            return []
        if not all(g.holds(env[g.var]) for g in t.variables):
            return []
        if t.deadlock is None:
            r = _restrict(z, t.clocks)
            return [] if r is None else [r]
        # a point is deadlocked by what it can do after delays in the whole zone, so the
        # clock atoms restrict the deadlocked points, not the zone they may delay in
        pieces = self.graph.stuck(locs, vals, z) if t.deadlock else \
            self.graph.enabled(locs, vals, z)
        return [r for p in pieces if (r := _restrict(p, t.clocks)) is not None]

    def matches(self, node: Node, terms: Sequence[Term]) -> list[tuple[Term, dbm.DBM]]:
        """The zones where each term holds in ``node``."""
        return [(t, z) for t in terms
                for z in self.term_zones(node.locs, node.vals, node.zone, t)]

    def path(self, k: int) -> list[Node]:
        """The states from the initial one to ``k``."""
        out = []
        while k >= 0:
            out.append(self.nodes[k])
            k = self.nodes[k].parent
        return out[::-1]

    def finish(self, answer: Answer, k: int, term: Term,
               final: Sequence[tuple[int, int, Fraction, bool]] = ()) -> Answer:
        """Attach the symbolic path to node ``k`` and a replayed concrete schedule.

        The schedule ends in a point where ``term`` holds and that meets ``final``, rational
        constraints ``(i, j, c, strict)``.
        """
        path = self.path(k)
        names = self.graph.clock_names()
        answer.symbolic = [(self.graph.names(n.locs), dbm.to_string(n.zone, names))
                           for n in path]
        first, last = path[0], path[-1]
        frees = tuple(range(self.net.n_clocks + 1, self.graph.n + 1)) if not first.pending \
            else ()
        answer.witness = schedule(
            self.graph, first.locs, first.vals, frees,
            [n.move for n in path[1:] if n.move is not None], final,
            lambda z: self.term_zones(last.locs, last.vals, z, term))
        replay(self.net, answer.witness)
        answer.states = len(self.nodes)
        return answer


def _pairs(query: Query) -> list[tuple[int, int]]:
    """The clock pairs of the query's clock atoms (``(i, 0)`` or ``(0, j)`` unless diagonal)."""
    preds = [p for p in (query.predicate, query.target) if p is not None]
    return [(c.i, c.j) for p in preds for t in p.terms for c in t.clocks]


def _query_active(net: Network, x: int, reads: Sequence[Term]) -> list[frozenset[int]]:
    """Per automaton, where a term of ``reads`` may come to hold before ``x`` is reset.

    See :meth:`Search.forgotten`.
    """
    out = []
    for a, aut in enumerate(net.automata):
        need = {k for k in range(len(aut.locations))
                if any(all((k == m) != neg for b, m, neg in t.locations if b == a)
                       for t in reads)}
        changed = True
        while changed:
            changed = False
            for e in aut.edges:
                if e.target in need and e.source not in need and x not in e.resets:
                    need.add(e.source)
                    changed = True
        out.append(frozenset(need))
    return out


def reads_of(wanted: Sequence[Term], clock: int | None = None) -> dict[int, list[Term]]:
    """Per clock, the terms of ``wanted`` that read it.

    Those with an atom on it, and every term for ``clock`` (a ``sup``'s clock, read wherever
    its predicate holds).
    """
    out: dict[int, list[Term]] = {}
    for t in wanted:
        for c in t.clocks:
            for k in {c.i, c.j} - {0}:
                out.setdefault(k, []).append(t)
    if clock is not None:
        out[clock] = list(wanted)
    return out


def constants(*preds: Predicate | None) -> list[tuple[int, int]]:
    """``(clock, |c|)`` per clock atom of the predicates, for extrapolation."""
    out = []
    for p in preds:
        for t in (p.terms if p is not None else ()):
            for c in t.clocks:
                out += [(c.i, abs(c.bound)), (c.j, abs(c.bound))]
    return [(k, c) for k, c in out if k]


def initial(search: Search, pending: bool = False) -> None:
    """Add the initial state (checker clocks forgotten unless ``pending``)."""
    g = search.graph
    locs = tuple(a.initial for a in search.net.automata)
    z = g.initial_zone()
    if not pending:
        for x in range(search.net.n_clocks + 1, g.n + 1):
            z = dbm.free(z, x)
    z1 = g.delay(locs, z)
    if z1 is not None:
        search.add(Node(locs, search.net.initial_vars(), pending, z1, -1, None))


