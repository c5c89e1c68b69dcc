"""An independent replay of a checker's witness: every delay, guard, invariant and
synchronisation re-checked on concrete (rational) clocks, for the timed-checker tests."""

from __future__ import annotations

from fractions import Fraction
from itertools import product

from des_robot.analysis.timed.digital import check
from des_robot.analysis.timed.model import Network
from des_robot.analysis.timed.query import Answer, Predicate

__all__ = ["answer", "holds_at", "replay"]


def holds_at(net: Network, pred: Predicate, locs: list[int], vals: list[int],
             clocks: list[Fraction]) -> bool:
    """``pred`` at a concrete state, ignoring the deadlock atom (checked elsewhere)."""
    v = [Fraction(0), *clocks]
    env = dict(zip(net.var_names, vals, strict=True))
    return any(all((locs[a] == k) != neg for a, k, neg in t.locations)
               and all(g.holds(env[g.var]) for g in t.variables)
               and all((v[c.i] - v[c.j] < c.bound) if c.strict else (v[c.i] - v[c.j] <= c.bound)
                       for c in t.clocks)
               for t in pred.terms)


def _sat(constraints: tuple, clocks: list[Fraction]) -> bool:
    v = [Fraction(0), *clocks]
    return all((v[c.i] - v[c.j] < c.bound) if c.strict else (v[c.i] - v[c.j] <= c.bound)
               for c in constraints)


def replay(net: Network, answer: Answer) -> tuple[list[int], list[int], list[Fraction]]:
    """Re-run ``answer.witness`` on ``net`` from the initial state, checking each delay
    (no urgent or committed location, invariants at its end), each edge set (a legal
    synchronisation, guards before, committed rule, updates in range, target invariants)
    and the recorded state after it; the final state."""
    steps = answer.witness
    assert steps is not None
    assert steps[0].edges == ()
    assert steps[0].time == 0
    autos = net.automata
    locs = [a.initial for a in autos]
    vals = list(net.initial_vars())
    clocks = [Fraction(0)] * net.n_clocks
    time = Fraction(0)
    for step in steps:
        d = step.time - time
        assert d >= 0
        if d:
            assert not any(a.locations[k].urgent or a.locations[k].committed
                           for a, k in zip(autos, locs, strict=True))
            clocks = [c + d for c in clocks]
            for a, k in zip(autos, locs, strict=True):
                assert _sat(a.locations[k].invariant, clocks)
        time = step.time
        if step.edges:
            locs, vals, clocks = _take(net, step.edges, locs, vals, clocks)
        assert tuple(a.locations[k].name for a, k in zip(autos, locs, strict=True)) \
            == step.locations
        assert tuple(vals) == step.variables
        assert tuple(clocks) == step.clocks
    return locs, vals, clocks


def _take(net: Network, names: tuple[str, ...], locs: list[int], vals: list[int],
          clocks: list[Fraction]) -> tuple[list[int], list[int], list[Fraction]]:
    autos = net.automata
    env = dict(zip(net.var_names, vals, strict=True))
    parts = []
    for name in names:
        who, label = name.split(": ", 1)
        a = [x.name for x in autos].index(who)
        parts.append([(a, e) for e in autos[a].edges
                      if e.source == locs[a] and e.label == label])
    for choice in product(*parts):
        edges = [e for _, e in choice]
        if not all(_sat(e.guard, clocks) and all(g.holds(env[g.var]) for g in e.var_guard)
                   for e in edges):
            continue
        if len({a for a, _ in choice}) != len(choice):
            continue
        chans = {e.channel for e in edges}
        if (len(choice) == 1 and edges[0].channel is not None
                and net.channels[edges[0].channel] == "binary"):
            continue
        if edges[0].channel is not None:
            if len(chans) != 1 or not edges[0].send or any(e.send for e in edges[1:]):
                continue
            ch = edges[0].channel
            if net.channels[ch] == "binary" and len(edges) != 2:
                continue
            if net.channels[ch] == "broadcast":
                # every other automaton with an enabled receiver takes part
                inside = {a for a, _ in choice}
                if any(b not in inside and any(
                        e.source == locs[b] and e.channel == ch and not e.send
                        and all(g.holds(env[g.var]) for g in e.var_guard)
                        for e in autos[b].edges) for b in range(len(autos))):
                    continue
        elif len(choice) != 1:
            continue
        committed = [autos[a].locations[locs[a]].committed for a in range(len(autos))]
        if any(committed) and not any(committed[a] for a, _ in choice):
            continue
        new_locs, new_vals, new_clocks = list(locs), list(vals), list(clocks)
        for a, e in choice:
            new_locs[a] = e.target
            for i in e.resets:
                new_clocks[i - 1] = Fraction(0)
            for u in e.updates:
                k = net.var_names.index(u.var)
                base = 0 if u.source is None else new_vals[net.var_names.index(u.source)]
                new_vals[k] = base + u.offset
                lo, hi, _ = net.variables[u.var]
                assert lo <= new_vals[k] <= hi
        if all(_sat(autos[a].locations[e.target].invariant, new_clocks) for a, e in choice):
            return new_locs, new_vals, new_clocks
    raise AssertionError(f"no legal step {names} from {locs}, {vals}, {clocks}")


def answer(net: Network, text: str, **kw: int) -> Answer:
    """The digital checker's answer, its witness (if any) replayed, its final state checked."""
    ans = check(net, text, **kw)
    q = ans.query
    if ans.witness is not None:
        locs, vals, clocks = replay(net, ans)
        dead = any(t.deadlock for t in q.predicate.terms)
        if q.kind == "reach" and not dead:
            assert holds_at(net, q.predicate, locs, vals, clocks)
        if q.kind == "invariant" and not dead:
            assert not holds_at(net, q.predicate, locs, vals, clocks)
        if q.kind == "sup" and ans.value is not None:
            assert clocks[q.clock - 1] == ans.value
    return ans
