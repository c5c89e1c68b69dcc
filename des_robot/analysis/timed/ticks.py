"""The most unit ticks a path can take from an entry node to a target node of a graph.

The digital checker's supremum of a clock past its largest constant: there the clock no
longer changes what can happen, so the states with that clock capped form a finite graph
whose tick edges weigh 1 and action edges 0, and the clock's supremum is its value on
entry plus the heaviest path from an entry to a state satisfying the predicate; a cycle
through a tick on such a path makes it unbounded. Strongly connected components by
Tarjan's algorithm (Tarjan, "Depth-first search and linear graph algorithms", SIAM J.
Computing 1, 1972), then the longest path over their acyclic condensation.

Examples
--------
>>> graph = {"a": [("b", 1)], "b": [("c", 0), ("d", 1)], "c": [("a", 0)], "d": []}
>>> longest_ticks(graph, entries=["a"], targets=["d"]) is None   # a -> b -> c -> a ticks
True
>>> longest_ticks({"a": [("b", 1)], "b": [("c", 1)], "c": []}, ["a"], ["b", "c"])
2
>>> longest_ticks({"a": [], "b": []}, ["a"], ["b"]) == -1        # b cannot be reached
True
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping, Sequence
from typing import TypeVar

__all__ = ["longest_ticks", "strong_components"]

N = TypeVar("N", bound=Hashable)


def strong_components(graph: Mapping[N, Sequence[tuple[N, int]]]) -> dict[N, int]:
    """Each node's strongly connected component, numbered in reverse topological order.

    Iterative Tarjan: a component gets its number when its root is finished, so every edge
    leads to a component of the same or a smaller number.
    """
    index: dict[N, int] = {}
    low: dict[N, int] = {}
    comp: dict[N, int] = {}
    stack: list[N] = []
    on: set[N] = set()
    count = 0
    for root in graph:
        if root in index:
            continue
        work: list[tuple[N, int]] = [(root, 0)]
        index[root] = low[root] = len(index)
        stack.append(root)
        on.add(root)
        while work:
            node, k = work[-1]
            out = graph[node]
            if k < len(out):
                work[-1] = (node, k + 1)
                nxt = out[k][0]
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on.add(nxt)
                    work.append((nxt, 0))
                elif nxt in on:
                    low[node] = min(low[node], index[nxt])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                while True:
                    member = stack.pop()
                    on.discard(member)
                    comp[member] = count
                    if member == node:
                        break
                count += 1
    return comp


def longest_ticks(graph: Mapping[N, Sequence[tuple[N, int]]], entries: Iterable[N],
                  targets: Iterable[N]) -> int | None:
    """The heaviest path weight from an entry to a target (edge weights 0 or 1).

    ``graph`` maps every node to its ``(successor, weight)`` pairs (successors outside the
    graph are ignored). ``None`` if a cycle with a weight-1 edge lies on some entry-to-target
    path (the weight is then unbounded); -1 if no target can be reached.
    """
    graph = {u: [(v, w) for v, w in out if v in graph] for u, out in graph.items()}
    start = set(entries) & set(graph)
    goal = set(targets) & set(graph)
    forward = _closure(graph, start)
    back: dict[N, list[tuple[N, int]]] = {u: [] for u in graph}
    for u, out in graph.items():
        for v, w in out:
            back[v].append((u, w))
    backward = _closure(back, goal)
    keep = forward & backward
    sub = {u: [(v, w) for v, w in graph[u] if v in keep] for u in keep}
    comp = strong_components(sub)
    for u, out in sub.items():
        if any(w and comp[v] == comp[u] for v, w in out):
            return None
    # components in topological order: from the largest number down
    order = sorted(sub, key=lambda u: -comp[u])
    best: dict[int, int] = {}
    for u in order:
        if u in start:
            best[comp[u]] = max(best.get(comp[u], 0), 0)
    result = -1
    for u in order:
        here = best.get(comp[u])
        if here is None:
            continue
        if u in goal:
            result = max(result, here)
        for v, w in sub[u]:
            c = comp[v]
            if c != comp[u] or w:
                best[c] = max(best.get(c, -1), here + w)
    return result


def _closure(graph: Mapping[N, Sequence[tuple[N, int]]], seeds: set[N]) -> set[N]:
    seen = set(seeds)
    todo = list(seeds)
    while todo:
        u = todo.pop()
        for v, _ in graph[u]:
            if v not in seen:
                seen.add(v)
                todo.append(v)
    return seen
