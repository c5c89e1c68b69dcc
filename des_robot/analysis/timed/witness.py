"""Concrete schedules for symbolic paths, and their exact replay on the network.

:func:`schedule` turns a path of the zone graph into a run with exact rational times: the
path's zones are recomputed without extrapolation, a point is chosen in the last one, and a
backward pass picks, step by step, the delay and the predecessor point that lead to it (the
standard backward construction; Bengtsson and Yi, "Timed Automata: Semantics, Algorithms and
Tools", 2004, section 5). :func:`replay` checks a schedule against the network from scratch.

Examples
--------
>>> from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
>>> from des_robot.analysis.timed.query import Step
>>> a = TimedAutomaton("A", clocks=["x"], initial="l0",
...                    locations=[Location("l0", invariant="x <= 4"), Location("l1")],
...                    edges=[Edge("l0", "l1", guard="x >= 1")])
>>> net = Network([a])
>>> replay(net, [Step(Fraction(0), (), ("l0",), (), (Fraction(0),)),
...              Step(Fraction(5), ("A: l0->l1",), ("l1",), (), (Fraction(5),))])
Traceback (most recent call last):
...
ValueError: row 1: the delay of 5 to time 5 breaks the invariant of A.l0
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from fractions import Fraction

from des_robot.analysis.timed import dbm
from des_robot.analysis.timed.model import Constraint, Network
from des_robot.analysis.timed.query import Step
from des_robot.analysis.timed.zonegraph import Move, ZoneGraph

__all__ = ["replay", "schedule"]

_Bound = tuple[Fraction, bool] | None
"""A rational bound ``(c, strict)``; ``None`` for no bound."""


def _rational(z: dbm.DBM) -> list[list[_Bound]]:
    out: list[list[_Bound]] = []
    for row in z.tolist():
        out.append([None if b >= dbm.INF else (Fraction(b >> 1), not b & 1) for b in row])
    return out


def _less(a: _Bound, b: _Bound) -> bool:
    if a is None:
        return False
    if b is None:
        return True
    return a[0] < b[0] or (a[0] == b[0] and a[1] and not b[1])


def _plus(a: _Bound, b: _Bound) -> _Bound:
    if a is None or b is None:
        return None
    return a[0] + b[0], a[1] or b[1]


def _close(m: list[list[_Bound]]) -> list[list[_Bound]] | None:
    n = len(m)
    for k in range(n):
        for i in range(n):
            for j in range(n):
                s = _plus(m[i][k], m[k][j])
                if _less(s, m[i][j]):
                    m[i][j] = s
    if any(_less(m[i][i], (Fraction(0), False)) for i in range(n)):
        return None
    return m


def _and(m: list[list[_Bound]], i: int, j: int, c: Fraction, strict: bool
         ) -> list[list[_Bound]] | None:
    m = [row[:] for row in m]
    if _less((c, strict), m[i][j]):
        m[i][j] = (c, strict)
    return _close(m)


def _choose(lo: tuple[Fraction, bool], hi: _Bound) -> Fraction:
    """A value above ``lo`` (``(c, strict)``: ``> c`` or ``>= c``) and below ``hi``."""
    if not lo[1]:
        return lo[0]
    if hi is None:
        return lo[0] + 1
    return (lo[0] + hi[0]) / 2


def _pick(m: list[list[_Bound]]) -> list[Fraction]:
    """One point of a closed non-empty rational zone, clock by clock."""
    point = [Fraction(0)]
    for k in range(1, len(m)):
        low = m[0][k]
        lo = (Fraction(0), False) if low is None else (-low[0], low[1])
        v = _choose(lo, m[k][0])
        point.append(v)
        fixed = _and(m, k, 0, v, False)
        fixed = _and(fixed, 0, k, -v, False) if fixed is not None else None
        if fixed is None:
            raise AssertionError("a point chosen within a clock's bounds left the zone")
        m = fixed
    return point


def _delay(p: dbm.DBM, v: Sequence[Fraction], may_delay: bool) -> Fraction:
    """A delay ``d >= 0`` with ``v - d`` in ``p`` (0 where time may not pass)."""
    lo: tuple[Fraction, bool] = (Fraction(0), False)
    hi: _Bound = None
    rat = _rational(p)
    for k in range(1, len(v)):
        up, low = rat[k][0], rat[0][k]
        if up is not None:  # v_k - d <= c needs d >= v_k - c (d > v_k - c if strict)
            c = v[k] - up[0]
            if c > lo[0] or (c == lo[0] and up[1]):
                lo = (c, up[1])
        if low is not None and _less((v[k] + low[0], low[1]), hi):
            hi = (v[k] + low[0], low[1])
    return Fraction(0) if not may_delay else _choose(lo, hi)


def schedule(graph: ZoneGraph, locs: tuple[int, ...], vals: tuple[int, ...],
             frees: tuple[int, ...], moves: Sequence[Move],
             final: Sequence[tuple[int, int, Fraction, bool]],
             region: Callable[[dbm.DBM], list[dbm.DBM]] = lambda z: [z]) -> list[Step]:
    """A concrete run along ``moves`` from the initial state, ending in ``final``.

    ``frees``: checker clocks forgotten in the initial state; ``region`` maps the exact
    last zone to the zones the last point may lie in (the answer's state); ``final``:
    rational constraints ``x_i - x_j < c`` (strict) or ``<= c`` on the last point.
    """
    z = graph.initial_zone()
    for x in frees:
        z = dbm.free(z, x)
    p0 = graph.invariant(locs, z)
    e0 = graph.delay(locs, p0)
    if p0 is None or e0 is None:
        raise AssertionError("the initial state of a path is empty")
    posts, delayed, states = [p0], [e0], [(locs, vals)]
    for mv in moves:
        p, e = graph.post(delayed[-1], mv)
        if p is None or e is None:
            raise AssertionError(f"step {mv.labels} of a path is empty without extrapolation")
        posts.append(p)
        delayed.append(e)
        states.append((mv.locs, mv.vals))
    m: list[list[_Bound]] | None = None
    for piece in region(delayed[-1]):
        m = _rational(piece)
        for i, j, c, strict in final:
            m = _and(m, i, j, c, strict) if m is not None else None
        if m is not None:
            break
    if m is None:
        raise AssertionError("the last zone of a path does not meet the answer's constraints")
    v = _pick(m)
    delays: list[Fraction] = [Fraction(0)] * len(states)
    arrivals: list[list[Fraction]] = [[]] * len(states)
    for i in range(len(states) - 1, -1, -1):
        d = _delay(posts[i], v, graph.delays(states[i][0]))
        delays[i] = d
        u = [Fraction(0)] + [x - d for x in v[1:]]
        arrivals[i] = u
        if i == 0:
            break
        mv = moves[i - 1]
        before: list[list[_Bound]] | None = _rational(delayed[i - 1])
        for g in mv.guard:
            before = _and(before, g.i, g.j, Fraction(g.bound), g.strict) if before else None
        changed = set(mv.resets) | set(mv.frees)
        for k in range(1, len(v)):
            if k not in changed and before is not None:
                before = _and(before, k, 0, u[k], False)
                before = _and(before, 0, k, -u[k], False) if before is not None else None
        if before is None:
            raise AssertionError(f"no predecessor point for step {mv.labels}")
        v = _pick(before)
    n = graph.net.n_clocks
    rows = []
    t = Fraction(0)
    for i, (ls, vs) in enumerate(states):
        rows.append(Step(t, moves[i - 1].labels if i else (), graph.names(ls), vs,
                         tuple(arrivals[i][1:n + 1])))
        t += delays[i]
    if delays[-1] > 0:
        ls, vs = states[-1]
        rows.append(Step(t, (), graph.names(ls), vs,
                         tuple(x + delays[-1] for x in arrivals[-1][1:n + 1])))
    return rows


def _holds(cs: Sequence[Constraint], clocks: Sequence[Fraction]) -> bool:
    v = [Fraction(0), *clocks]
    return all((v[c.i] - v[c.j] < c.bound) if c.strict else (v[c.i] - v[c.j] <= c.bound)
               for c in cs)


def replay(net: Network, steps: Sequence[Step]) -> None:
    """Check that ``steps`` is a run of ``net``, exactly; raise ``ValueError`` if not.

    Every delay (non-negative, none in an urgent or committed location, invariants kept),
    every step (edges from the current locations forming an internal step, a binary or a
    broadcast synchronisation with every able receiver, the committed rule, guards before,
    updates in order within the variables' ranges, target invariants after) and every row's
    locations, variables and clocks are recomputed. A row after the first with no edges is a
    pure delay.
    """
    graph = ZoneGraph(net)
    if not steps:
        raise ValueError("an empty schedule")
    locs = tuple(a.initial for a in net.automata)
    vals = net.initial_vars()
    clocks = [Fraction(0)] * net.n_clocks
    t = Fraction(0)

    def same(k: int, row: Step) -> None:
        got = (graph.names(locs), tuple(vals), tuple(clocks))
        if (tuple(row.locations), tuple(row.variables), tuple(row.clocks)) != got:
            raise ValueError(f"row {k}: the schedule says {row.locations}, {row.variables}, "
                             f"{row.clocks} but the network is in {got}")

    if steps[0].time != 0 or steps[0].edges:
        raise ValueError("row 0: the first row is the initial state at time 0, with no edges")
    same(0, steps[0])
    for k, row in enumerate(steps[1:], 1):
        d = row.time - t
        if d < 0:
            raise ValueError(f"row {k}: time {row.time} is before the previous row's {t}")
        if d > 0 and not graph.delays(locs):
            raise ValueError(f"row {k}: a delay of {d} in an urgent or committed location")
        clocks = [c + d for c in clocks]
        t = row.time
        for a, loc in zip(net.automata, locs, strict=True):
            if not _holds(a.locations[loc].invariant, clocks):
                raise ValueError(f"row {k}: the delay of {d} to time {t} breaks the invariant "
                                 f"of {a.name}.{a.locations[loc].name}")
        if not row.edges:
            same(k, row)
            continue
        enabled = [m for m in graph.moves(locs, vals)
                   if tuple(f"{net.automata[a].name}: {net.automata[a].edges[e].label}"
                            for a, e in m) == tuple(row.edges)]
        result = None
        for combo in enabled:
            guards = [c for a, e in combo for c in net.automata[a].edges[e].guard]
            if not _holds(guards, clocks):
                continue
            move = graph.step(locs, vals, combo)
            after = [Fraction(0) if x + 1 in move.resets else c for x, c in enumerate(clocks)]
            if not all(_holds(a.locations[loc].invariant, after)
                       for a, loc in zip(net.automata, move.locs, strict=True)):
                continue
            if (graph.names(move.locs), move.vals, tuple(after)) == (
                    tuple(row.locations), tuple(row.variables), tuple(row.clocks)):
                result = move.locs, move.vals, after
                break
        if result is None:
            raise ValueError(f"row {k}: {list(row.edges)} is not a step of the network from "
                             f"{graph.names(locs)}, variables {vals}, clocks "
                             f"{[str(c) for c in clocks]} to the row's state")
        locs, vals, clocks = result[0], result[1], list(result[2])
