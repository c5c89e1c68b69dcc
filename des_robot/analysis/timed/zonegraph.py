"""The zone graph of a network: symbolic states and their successors (UPPAAL's semantics).

A symbolic state is ``(locations, variables, zone)``; its zone is already *delayed* (closed
under time passing as far as the invariants allow, unless a location is urgent or committed).
:class:`ZoneGraph` computes the initial state and the successors of one, and records per step
what the witness pass needs to replay it exactly (:class:`Move`). The checker that explores
the graph is :mod:`.zones`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import NamedTuple

from des_robot.analysis.timed import dbm
from des_robot.analysis.timed.model import CompiledAutomaton, CompiledEdge, Constraint, Network

__all__ = ["Move", "ZoneGraph"]


class Move(NamedTuple):
    """One action step of the network: the edges, their clock effect, the target."""

    edges: tuple[tuple[int, int], ...]
    """``(automaton, edge index)``, the sender (or the internal edge) first."""
    labels: tuple[str, ...]
    guard: tuple[Constraint, ...]
    resets: tuple[int, ...]
    frees: tuple[int, ...]
    """Clocks forgotten (the response checker's clock, when nothing is pending)."""
    locs: tuple[int, ...]
    vals: tuple[int, ...]


class ZoneGraph:
    """Successor computation on a network whose clock space may have ``extra`` clocks added.

    The extra clocks (named, indices after the network's) belong to the checker, not the
    model.
    """

    def __init__(self, net: Network, extra: Sequence[str] = ()) -> None:
        self.net = net
        self.extra = tuple(extra)
        self.n = net.n_clocks + len(self.extra)
        self.ranges = [net.variables[v][:2] for v in net.var_names]
        self.var_index = {v: k for k, v in enumerate(net.var_names)}
        self._bounds = [_clock_bounds(a) for a in net.automata]
        self._active = [[frozenset(b) for b in per] for per in self._bounds]
        self._inactive: dict[tuple[tuple[int, ...], frozenset[int]], tuple[int, ...]] = {}

    def inactive(self, locs: tuple[int, ...], keep: frozenset[int] = frozenset()
                 ) -> tuple[int, ...]:
        """The network's clocks no automaton can read before resetting it, from ``locs``.

        A clock is *active* for an automaton at a location when some path of its edges from
        there compares the clock (an invariant or a guard) before one of its own edges resets
        it. A clock active for no automaton at its current location is reset before any read
        (another automaton's reset comes first at best), so its value is irrelevant and the
        checker forgets it: states that differ only there become one (Daws and Yovine,
        "Reducing the number of clock variables of timed automata", RTSS 1996; UPPAAL's
        active-clock reduction). ``keep`` (the query's clocks) is never forgotten.
        """
        out = self._inactive.get((locs, keep))
        if out is None:
            used: set[int] = set(keep)
            for table, k in zip(self._active, locs, strict=True):
                used |= table[k]
            out = tuple(x for x in range(1, self.net.n_clocks + 1) if x not in used)
            self._inactive[locs, keep] = out
        return out

    def lu_bounds(self, locs: tuple[int, ...]) -> tuple[list[int], list[int]]:
        """The location-based ``L`` and ``U`` of every clock at ``locs`` (index 0 the reference).

        Per clock, the largest over the automata of their bounds at their current location
        (:func:`_clock_bounds`); ``-1`` where none may compare it before a reset. Sound for
        ``Extra+_LU`` with the bounds taken at the state's own locations (Behrmann, Bouyer,
        Larsen and Pelanek, STTT 2006, who state their abstractions for location-based
        bounds).
        """
        low, high = [-1] * (self.n + 1), [-1] * (self.n + 1)
        low[0] = high[0] = 0
        for per, k in zip(self._bounds, locs, strict=True):
            for x, (lo, hi) in per[k].items():
                low[x], high[x] = max(low[x], lo), max(high[x], hi)
        return low, high

    def names(self, locs: Sequence[int]) -> tuple[str, ...]:
        """The location names of a location vector."""
        return tuple(a.locations[k].name for a, k in zip(self.net.automata, locs, strict=True))

    def clock_names(self) -> list[str]:
        """Clock names for zone strings, the checker's extra clocks last."""
        return [*self.net.clock_names, *self.extra]

    def delays(self, locs: Sequence[int]) -> bool:
        """Whether time may pass in this location vector."""
        return not any(a.locations[k].urgent or a.locations[k].committed
                       for a, k in zip(self.net.automata, locs, strict=True))

    def invariant(self, locs: Sequence[int], z: dbm.DBM | None) -> dbm.DBM | None:
        """``z`` restricted to the invariants of ``locs``."""
        for a, k in zip(self.net.automata, locs, strict=True):
            for c in a.locations[k].invariant:
                if z is None:
                    return None
                z = dbm.constrain(z, c.i, c.j, dbm.bound(c.bound, c.strict))
        return z

    def delay(self, locs: Sequence[int], z: dbm.DBM | None) -> dbm.DBM | None:
        """The invariant-respecting time successors of ``z`` (none in urgent/committed)."""
        z = self.invariant(locs, z)
        if z is None or not self.delays(locs):
            return z
        return self.invariant(locs, dbm.up(z))

    def initial_zone(self) -> dbm.DBM:
        """All clocks 0 (before the initial invariants and delay)."""
        return dbm.zero(self.n)

    def _var_ok(self, e: CompiledEdge, vals: Sequence[int]) -> bool:
        return all(g.holds(vals[self.var_index[g.var]]) for g in e.var_guard)

    def moves(self, locs: tuple[int, ...], vals: tuple[int, ...]
              ) -> list[tuple[tuple[int, int], ...]]:
        """The edge combinations enabled by locations and variables (clocks not looked at)."""
        net = self.net
        out: list[tuple[tuple[int, int], ...]] = []
        for a, aut in enumerate(net.automata):
            for ei in aut.out[locs[a]]:
                e = aut.edges[ei]
                if not self._var_ok(e, vals) or (e.channel is not None and not e.send):
                    continue
                if e.channel is None:
                    out.append(((a, ei),))
                    continue
                options = []
                for b, other in enumerate(net.automata):
                    if b == a:
                        continue
                    mine = [(b, ej) for ej in other.out[locs[b]]
                            if other.edges[ej].channel == e.channel
                            and not other.edges[ej].send
                            and self._var_ok(other.edges[ej], vals)]
                    options.append(mine)
                if net.channels[e.channel] == "binary":
                    out += [((a, ei), r) for mine in options for r in mine]
                else:  # every automaton that can receive takes part
                    present = [mine for mine in options if mine]
                    out += [((a, ei), *combo) for combo in itertools.product(*present)]
        if any(aut.locations[locs[a]].committed for a, aut in enumerate(net.automata)):
            out = [m for m in out
                   if any(net.automata[a].locations[locs[a]].committed for a, _ in m)]
        return out

    def step(self, locs: tuple[int, ...], vals: tuple[int, ...], combo: tuple[tuple[int, int], ...]
             ) -> Move:
        """The discrete effect of an edge combination (ValueError if a variable overflows)."""
        net = self.net
        new_locs = list(locs)
        new_vals = list(vals)
        guard: list[Constraint] = []
        resets: set[int] = set()
        labels = []
        for a, ei in combo:
            aut = net.automata[a]
            e = aut.edges[ei]
            guard += e.guard
            resets.update(e.resets)
            new_locs[a] = e.target
            labels.append(f"{aut.name}: {e.label}")
            for u in e.updates:
                k = self.var_index[u.var]
                v = (new_vals[self.var_index[u.source]] if u.source else 0) + u.offset
                lo, hi = self.ranges[k]
                if not lo <= v <= hi:
                    state = ", ".join(f"{n}={x}" for n, x in zip(net.var_names, vals,
                                                                   strict=True))
                    raise ValueError(f"variable {u.var!r} would become {v}, outside its range "
                                     f"[{lo}, {hi}], on edge {aut.name}: {e.label} (locations "
                                     f"{list(self.names(locs))}, variables {state})")
                new_vals[k] = v
        return Move(tuple(combo), tuple(labels), tuple(guard), tuple(sorted(resets)), (),
                    tuple(new_locs), tuple(new_vals))

    def guarded(self, z: dbm.DBM, move: Move) -> dbm.DBM | None:
        """``z`` restricted to the move's clock guards."""
        out: dbm.DBM | None = z
        for c in move.guard:
            if out is None:
                return None
            out = dbm.constrain(out, c.i, c.j, dbm.bound(c.bound, c.strict))
        return out

    def enabled(self, locs: tuple[int, ...], vals: tuple[int, ...], z: dbm.DBM
                ) -> list[dbm.DBM]:
        """Per enabled edge combination, the points of ``z`` that can take it after a delay.

        A point can take a step when the guards hold and, after the resets, the target
        invariants do; waiting first keeps it in ``z`` (a delayed zone), hence ``down``.
        """
        out = []
        wait = self.delays(locs)
        for combo in self.moves(locs, vals):
            new = list(locs)
            resets: set[int] = set()
            guard: list[Constraint] = []
            for a, ei in combo:
                e = self.net.automata[a].edges[ei]
                new[a] = e.target
                resets.update(e.resets)
                guard += e.guard
            for aut, k in zip(self.net.automata, new, strict=True):
                for c in aut.locations[k].invariant:
                    if c.i not in resets:
                        guard.append(c)
                    elif c.bound < 0 or (c.bound == 0 and c.strict):
                        guard.append(Constraint(0, 0, -1, False))  # 0 breaks it: never
            g: dbm.DBM | None = z
            for c in guard:
                g = dbm.constrain(g, c.i, c.j, dbm.bound(c.bound, c.strict)) \
                    if g is not None else None
            if g is not None and wait:
                g = dbm.intersect(dbm.down(g), z)
            if g is not None:
                out.append(g)
        return out

    def stuck(self, locs: tuple[int, ...], vals: tuple[int, ...], z: dbm.DBM
              ) -> list[dbm.DBM]:
        """The points of ``z`` with no action step after any delay, as disjoint zones."""
        pieces = [z]
        for e in self.enabled(locs, vals, z):
            pieces = [p for q in pieces for p in dbm.subtract(q, e)]
        return pieces

    def post(self, z: dbm.DBM, move: Move) -> tuple[dbm.DBM | None, dbm.DBM | None]:
        """``(after the step, after the following delay)``; ``None`` where empty."""
        g = self.guarded(z, move)
        if g is None:
            return None, None
        g = dbm.reset(g, move.resets)
        for x in move.frees:
            g = dbm.free(g, x)
        g = self.invariant(move.locs, g)
        if g is None:
            return None, None
        return g, self.delay(move.locs, g)


def _clock_bounds(a: CompiledAutomaton) -> list[dict[int, tuple[int, int]]]:
    """Per location of ``a``, per clock it may read before a reset: its largest ``L`` and ``U``.

    ``L`` and ``U`` are the largest constants it may compare the clock with from below and
    from above (``-1``: never): the location-based bounds of static guard analysis
    (Behrmann, Bouyer, Fleury and Larsen, "Static Guard Analysis in Timed Automata
    Verification", TACAS 2003). What the location's invariant and its edges' guards
    compare, and what the targets' bounds hold for the clocks an edge does not reset, to a
    fixed point. A diagonal atom counts ``|c|`` both ways for both clocks (the checker uses
    the bounds only on diagonal-free networks, :meth:`.model.Network.diagonal_free`).
    """
    out: list[dict[int, tuple[int, int]]] = [{} for _ in a.locations]

    def note(k: int, atoms: Sequence[Constraint]) -> None:
        for atom in atoms:
            if atom.i and atom.j:
                pairs = [(atom.i, abs(atom.bound), abs(atom.bound)),
                         (atom.j, abs(atom.bound), abs(atom.bound))]
            elif atom.i:
                pairs = [(atom.i, -1, max(atom.bound, 0))]
            elif atom.j:
                pairs = [(atom.j, max(-atom.bound, 0), -1)]
            else:
                pairs = []
            for x, lo, hi in pairs:
                old = out[k].get(x, (-1, -1))
                out[k][x] = (max(old[0], lo), max(old[1], hi))

    for k, loc in enumerate(a.locations):
        note(k, loc.invariant)
    for e in a.edges:
        note(e.source, e.guard)
    changed = True
    while changed:  # a fixed point: what the target reads and the edge does not reset
        changed = False
        for e in a.edges:
            src = out[e.source]
            for x, (lo, hi) in out[e.target].items():
                if x in e.resets:
                    continue
                old = src.get(x, (-1, -1))
                if lo > old[0] or hi > old[1]:
                    src[x] = (max(old[0], lo), max(old[1], hi))
                    changed = True
    return out
