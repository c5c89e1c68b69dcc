"""The integer-time state space of a closed network: unit ticks, action steps, deadlock.

A state is ``(locations, variables, clocks)`` with integer clocks, ``clocks[0]`` the
reference clock (always 0), each clock capped at its *cap* (its largest constant plus one):
a clock above its largest constant satisfies the same constraints whatever its value, so
values past the cap are merged (Henzinger, Manna and Pnueli, "What good are digital
clocks?", ICALP 1992). The caps are given by :mod:`.digital`, which also adds the query's
constants; the checker uses this module and nothing else needs it.

Examples
--------
>>> from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
>>> a = TimedAutomaton("A", clocks=["x"], initial="l0",
...                    locations=[Location("l0", invariant="x <= 2"), Location("l1")],
...                    edges=[Edge("l0", "l1", guard="x >= 1")])
>>> space = DigitalSpace(Network([a]), caps=(0, 3))
>>> s0 = space.initial()
>>> s0, space.tick(s0[0], s0[2]), space.actions(*s0)
(((0,), (), (0, 0)), (0, 1), [])
>>> [(m, t) for m, t in space.actions((0,), (), (0, 1))]
[(((0, 0),), ((1,), (), (0, 1)))]
>>> space.deadlock((0,), (), (0, 0)), space.deadlock((1,), (), (0, 3))
(False, True)
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import product
from typing import NamedTuple

from des_robot.analysis.timed.model import CompiledEdge, Network

__all__ = ["DigitalSpace", "Move", "State"]

State = tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]
"""``(locations, variables, clocks)``; ``clocks[0]`` is the reference clock."""
Move = tuple[tuple[int, int], ...]
"""An action step as ``(automaton, edge index)`` pairs, the sender first."""


class _Edge(NamedTuple):
    edge: int
    target: int
    guard: tuple[tuple[int, int, int], ...]
    var_guard: tuple[tuple[int, str, int], ...]
    resets: tuple[int, ...]
    updates: tuple[tuple[int, int | None, int], ...]
    target_inv: tuple[tuple[int, int], ...]


def _var_holds(op: str, v: int, c: int) -> bool:
    return (v < c if op == "<" else v <= c if op == "<=" else v > c if op == ">"
            else v >= c if op == ">=" else v == c if op == "==" else v != c)


class DigitalSpace:
    """Successors of integer-time states of ``net``, clocks capped at ``caps``.

    Parameters
    ----------
    net : Network
        A closed network (the checker refuses strict and diagonal constraints first).
    caps : sequence of int
        Per clock (index 0 the reference, cap 0), the value that stands for every larger one.
    plain_caps : sequence of int, optional
        The caps the network's own constants need (default ``caps``); ``caps`` may be larger
        for a clock whose value is asked (``sup``), and the deadlock look-ahead uses these.
    """

    def __init__(self, net: Network, caps: Sequence[int],
                 plain_caps: Sequence[int] | None = None) -> None:
        self.net = net
        self.caps = tuple(caps)
        self.plain_caps = self.caps if plain_caps is None else tuple(plain_caps)
        names = net.var_names
        self._var_index = {v: k for k, v in enumerate(names)}
        self._ranges = tuple(net.variables[v][:2] for v in names)
        self._committed = tuple(tuple(loc.committed for loc in a.locations)
                                for a in net.automata)
        self._stops = tuple(tuple(loc.urgent or loc.committed for loc in a.locations)
                            for a in net.automata)
        self._inv = tuple(tuple(tuple((c.i, c.bound) for c in loc.invariant)
                                for loc in a.locations) for a in net.automata)
        # per automaton and location: internal edges, then per channel its ! and ? edges
        self._internal: list[list[list[_Edge]]] = []
        self._send: list[list[dict[str, list[_Edge]]]] = []
        self._recv: list[list[dict[str, list[_Edge]]]] = []
        for k, a in enumerate(net.automata):
            internal: list[list[_Edge]] = [[] for _ in a.locations]
            send: list[dict[str, list[_Edge]]] = [{} for _ in a.locations]
            recv: list[dict[str, list[_Edge]]] = [{} for _ in a.locations]
            for n, e in enumerate(a.edges):
                fast = self._compile(k, n, e)
                if e.channel is None:
                    internal[e.source].append(fast)
                else:
                    table = send if e.send else recv
                    table[e.source].setdefault(e.channel, []).append(fast)
            self._internal.append(internal)
            self._send.append(send)
            self._recv.append(recv)
        self._dead: dict[State, bool] = {}

    def _compile(self, k: int, n: int, e: CompiledEdge) -> _Edge:
        return _Edge(n, e.target, tuple((c.i, c.j, c.bound) for c in e.guard),
                     tuple((self._var_index[g.var], g.op, g.value) for g in e.var_guard),
                     e.resets,
                     tuple((self._var_index[u.var],
                            None if u.source is None else self._var_index[u.source], u.offset)
                           for u in e.updates),
                     self._inv[k][e.target])

    def initial(self) -> State:
        """Every automaton in its initial location, variables initial, clocks 0."""
        return (tuple(a.initial for a in self.net.automata), self.net.initial_vars(),
                (0,) * (self.net.n_clocks + 1))

    def tick(self, locs: tuple[int, ...], clocks: tuple[int, ...]) -> tuple[int, ...] | None:
        """The clocks one time unit later, or ``None`` if time cannot pass by one unit."""
        for a, loc in enumerate(locs):
            if self._stops[a][loc]:
                return None
            for i, bound in self._inv[a][loc]:
                if clocks[i] + 1 > bound:
                    return None
        caps = self.caps
        return (0, *(v + 1 if v < caps[i] else v for i, v in enumerate(clocks) if i))

    def _enabled(self, e: _Edge, vals: tuple[int, ...], clocks: tuple[int, ...]) -> bool:
        return (all(clocks[i] - clocks[j] <= b for i, j, b in e.guard)
                and all(_var_holds(op, vals[v], c) for v, op, c in e.var_guard))

    def _apply(self, parts: list[tuple[int, _Edge]], state: State) -> State | None:
        """The state after the participants' edges, ``None`` if a target invariant fails.

        Updates run in order (sender first); one leaving its variable's range is an error.
        """
        locs, vals, clocks = list(state[0]), list(state[1]), list(state[2])
        for a, e in parts:
            locs[a] = e.target
            for i in e.resets:
                clocks[i] = 0
            for v, src, off in e.updates:
                value = (0 if src is None else vals[src]) + off
                lo, hi = self._ranges[v]
                if not lo <= value <= hi:
                    auto = self.net.automata[a]
                    env = dict(zip(self.net.var_names, state[1], strict=True))
                    raise ValueError(
                        f"variable {self.net.var_names[v]!r} would be {value}, outside its "
                        f"range [{lo}, {hi}], on edge {auto.name}: "
                        f"{auto.edges[e.edge].label} (from locations "
                        f"{list(self.names(state[0]))}, variables {env})")
                vals[v] = value
        for _, e in parts:
            if any(clocks[i] > b for i, b in e.target_inv):
                return None
        return tuple(locs), tuple(vals), tuple(clocks)

    def names(self, locs: tuple[int, ...]) -> tuple[str, ...]:
        """The location names of a location vector."""
        return tuple(a.locations[k].name for a, k in zip(self.net.automata, locs, strict=True))

    def actions(self, locs: tuple[int, ...], vals: tuple[int, ...], clocks: tuple[int, ...]
                ) -> list[tuple[Move, State]]:
        """Every action step possible now: internal, binary and broadcast, committed first."""
        state = (locs, vals, clocks)
        committed = [self._committed[a][k] for a, k in enumerate(locs)]
        urgent_commit = any(committed)
        out: list[tuple[Move, State]] = []
        n = len(locs)

        def add(parts: list[tuple[int, _Edge]]) -> None:
            if urgent_commit and not any(committed[a] for a, _ in parts):
                return
            nxt = self._apply(parts, state)
            if nxt is not None:
                out.append((tuple((a, e.edge) for a, e in parts), nxt))

        for a in range(n):
            for e in self._internal[a][locs[a]]:
                if self._enabled(e, vals, clocks):
                    add([(a, e)])
            for ch, senders in self._send[a][locs[a]].items():
                live = [e for e in senders if self._enabled(e, vals, clocks)]
                if not live:
                    continue
                receivers = [[(b, r) for r in self._recv[b][locs[b]].get(ch, ())
                              if self._enabled(r, vals, clocks)] if b != a else []
                             for b in range(n)]
                if self.net.channels[ch] == "binary":
                    for e in live:
                        for group in receivers:
                            for b, r in group:
                                add([(a, e), (b, r)])
                else:
                    taking = [g for g in receivers if g]
                    for e in live:
                        for choice in product(*taking):
                            add([(a, e), *choice])
        return out

    def deadlock(self, locs: tuple[int, ...], vals: tuple[int, ...], clocks: tuple[int, ...]
                 ) -> bool:
        """No action step now, nor after any number of unit ticks.

        A bounded look-ahead: tick while time may pass and look for an action step after
        each tick. Once every clock sits at its cap a tick changes nothing, so the look-ahead
        ends after at most ``max(caps)`` ticks; on a closed network an action step possible
        after some real delay is also possible after an integer one (its guards and target
        invariants have integer closed bounds), so this is the dense-time deadlock.
        """
        caps = self.plain_caps
        clocks = tuple(min(v, c) for v, c in zip(clocks, caps, strict=True))
        key = (locs, vals, clocks)
        known = self._dead.get(key)
        if known is not None:
            return known
        now: tuple[int, ...] | None = clocks
        dead = True
        while now is not None:
            if self.actions(locs, vals, now):
                dead = False
                break
            later = self.tick(locs, now)
            if later is not None:
                later = tuple(min(v, c) for v, c in zip(later, caps, strict=True))
            now = None if later == now else later
        self._dead[key] = dead
        return dead
