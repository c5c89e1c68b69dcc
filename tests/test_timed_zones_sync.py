"""Two automata with channels and a variable: the zone checker against integer-time search.

The brute force below implements the synchronisation rules of the common semantics on its own
(binary: one sender and one receiver in another automaton; broadcast: the sender and, in every
other automaton, one enabled receiver if it has any; committed locations take part in every
step while one is occupied; updates sender first) with integer clocks capped above every
constant. On closed automata the reachable integer points agree with dense time (Henzinger,
Manna and Pnueli, ICALP 1992).
"""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
from des_robot.analysis.timed.query import parse_query
from des_robot.analysis.timed.zones import check, replay

LOCS = ["p", "q", "r"]
C = 2
SYNCS = [None, "c!", "c?", "b!", "b?", "b!", "b?"]

kind = st.sampled_from(["plain", "plain", "plain", "urgent", "committed"])


def edges_of(clock: str):
    # sources drawn mostly from p and q, so that edges are reachable and meet
    return st.lists(st.tuples(
        st.sampled_from(["p", "p", "q", "r"]), st.sampled_from(LOCS), st.sampled_from(SYNCS),
        st.one_of(st.none(), st.tuples(st.sampled_from(["<=", ">=", "=="]), st.integers(0, C))),
        st.one_of(st.none(), st.none(), st.integers(0, 2)),   # var guard v == k
        st.one_of(st.none(), st.integers(0, 2)),   # update v = k
        st.booleans()), min_size=3, max_size=7)


network = st.tuples(st.lists(kind, min_size=3, max_size=3), st.lists(kind, min_size=3, max_size=3),
                    st.lists(st.one_of(st.none(), st.none(), st.integers(0, C)), min_size=6,
                             max_size=6),
                    edges_of("x"), edges_of("y"))


def build(spec) -> Network:
    kinds_a, kinds_b, invs, edges_a, edges_b = spec
    autos = []
    for name, clock, kinds, inv, edges in (("A", "x", kinds_a, invs[:3], edges_a),
                                           ("B", "y", kinds_b, invs[3:], edges_b)):
        locations = [Location(n, invariant="" if i is None else f"{clock} <= {i}",
                              urgent=k == "urgent", committed=k == "committed")
                     for n, k, i in zip(LOCS, kinds, inv, strict=True)]
        out = []
        for k, (s, t, sync, cg, vg, up, reset) in enumerate(edges):
            guard = []
            if cg is not None and sync != "b?":  # broadcast receivers have no clock guard
                guard.append(f"{clock} {cg[0]} {cg[1]}")
            if vg is not None:
                guard.append(f"v == {vg}")
            out.append(Edge(s, t, guard=" && ".join(guard), sync=sync,
                            reset=[clock] if reset else [],
                            update="" if up is None else f"v = {up}", label=f"e{k}"))
        autos.append(TimedAutomaton(name, clocks=[clock], initial="p", locations=locations,
                                    edges=out))
    return Network(autos, channels={"c": "binary", "b": "broadcast"},
                   variables={"v": (0, 2, 0)})


def digital(net: Network) -> set[tuple[tuple[int, ...], int, tuple[int, ...]]]:
    auts = net.automata

    def ok(cs, clocks):
        w = (0, *clocks)
        return all(w[c.i] - w[c.j] <= c.bound for c in cs)

    def var_ok(e, v):
        return all(g.holds(v) for g in e.var_guard)

    def invariants(locs, clocks):
        return all(ok(a.locations[k].invariant, clocks) for a, k in zip(auts, locs, strict=True))

    def steps(locs, v):
        out = []
        for a, aut in enumerate(auts):
            for k in aut.out[locs[a]]:
                e = aut.edges[k]
                if not var_ok(e, v) or (e.channel and not e.send):
                    continue
                if e.channel is None:
                    out.append([(a, e)])
                    continue
                others = []
                for b, other in enumerate(auts):
                    if b != a:
                        rec = [other.edges[j] for j in other.out[locs[b]]
                               if other.edges[j].channel == e.channel
                               and not other.edges[j].send and var_ok(other.edges[j], v)]
                        others.append([(b, r) for r in rec])
                if net.channels[e.channel] == "binary":
                    out += [[(a, e), r] for rec in others for r in rec]
                else:
                    out += [[(a, e), *combo]
                            for combo in itertools.product(*[r for r in others if r])]
        if any(aut.locations[k].committed for aut, k in zip(auts, locs, strict=True)):
            out = [s for s in out if any(auts[a].locations[locs[a]].committed for a, _ in s)]
        return out

    start = ((0, 0), 0, (0, 0))
    seen = {start} if invariants(start[0], start[2]) else set()
    todo = list(seen)
    while todo:
        locs, v, clocks = todo.pop()
        nxt = []
        if not any(a.locations[k].urgent or a.locations[k].committed
                   for a, k in zip(auts, locs, strict=True)):
            d = tuple(min(c + 1, C + 1) for c in clocks)
            if invariants(locs, d):
                nxt.append((locs, v, d))
        for s in steps(locs, v):
            if not all(ok(e.guard, clocks) for _, e in s):
                continue
            new_locs, new_v, new_c = list(locs), v, list(clocks)
            for a, e in s:
                new_locs[a] = e.target
                for u in e.updates:
                    new_v = u.offset if u.source is None else new_v + u.offset
                for r in e.resets:
                    new_c[r - 1] = 0
            if invariants(new_locs, new_c):
                nxt.append((tuple(new_locs), new_v, tuple(new_c)))
        for st_ in nxt:
            if st_ not in seen:
                seen.add(st_)
                todo.append(st_)
    return seen


@settings(max_examples=150, deadline=None)
@given(network)
def test_zone_checker_agrees_with_integer_search_on_synchronised_pairs(spec):
    net = build(spec)
    found = digital(net)
    for i, j, k in itertools.product(range(3), range(3), range(3)):
        want = any(locs == (i, j) and v == k for locs, v, _ in found)
        text = f"E<> A.{LOCS[i]} && B.{LOCS[j]} && v == {k}"
        answer = check(net, parse_query(net, text))
        assert answer.holds == want, text
        if answer.witness is not None:
            replay(net, answer.witness)
            assert answer.witness[-1].locations == (LOCS[i], LOCS[j])
            assert answer.witness[-1].variables == (k,)
    for c in range(C + 2):
        want = any(v == 2 and clocks[1] == c for _, v, clocks in found)
        text = f"E<> v == 2 && y == {c}"
        assert check(net, parse_query(net, text)).holds == want, text
