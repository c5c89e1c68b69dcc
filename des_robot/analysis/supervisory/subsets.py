"""Subset construction: determinisation and natural projection."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from des_robot.analysis.supervisory.arrays import Arrays
from des_robot.errors import SupervisoryError

__all__ = ["determinise", "projection"]


def determinise(a: Arrays, *, keep: Iterable[str] | None = None, name: str | None = None
                ) -> Arrays:
    """Subset construction over the events ``keep`` (all by default), erasing the others.

    A subset is marked when one of its states is. Subsets are numbered in breadth-first
    order from the initial one; when every subset is a single state the names are kept.
    """
    names = a.event_names
    kept = set(names) if keep is None else set(keep)
    erased = {i for i, e in enumerate(names) if e not in kept}
    new_events = [e for e in a.events if e.name in kept]
    new_index = {e.name: i for i, e in enumerate(new_events)}
    to_new = [new_index.get(e, -1) for e in names]
    succ: list[list[tuple[int, int]]] = [[] for _ in range(a.n)]
    for s, e, d in zip(a.src.tolist(), a.ev.tolist(), a.dst.tolist(), strict=True):
        succ[s].append((e, d))

    def closure(states: Iterable[int]) -> tuple[int, ...]:
        out = set(states)
        stack = list(out)
        while stack:
            x = stack.pop()
            for e, d in succ[x]:
                if e in erased and d not in out:
                    out.add(d)
                    stack.append(d)
        return tuple(sorted(out))

    start = closure([a.init])
    ids = {start: 0}
    order = [start]
    src: list[int] = []
    ev: list[int] = []
    dst: list[int] = []
    i = 0
    while i < len(order):
        subset = order[i]
        moves: dict[int, set[int]] = {}
        for x in subset:
            for e, d in succ[x]:
                if e not in erased:
                    moves.setdefault(to_new[e], set()).add(d)
        for e in sorted(moves):
            target = closure(moves[e])
            j = ids.get(target)
            if j is None:
                j = ids[target] = len(order)
                order.append(target)
            src.append(i)
            ev.append(e)
            dst.append(j)
        i += 1
    marked = np.array([bool(a.marked[list(s)].any()) for s in order], dtype=bool)
    fault = np.array([bool(a.fault[list(s)].any()) for s in order], dtype=bool)
    old = a.names()
    if all(len(s) == 1 for s in order):
        state_names = [old[s[0]] for s in order]
    else:
        state_names = ["{" + ",".join(old[x] for x in s) + "}" for s in order]
    out = Arrays(name or a.name, new_events, 0, marked, np.array(src, dtype=np.int64),
                 np.array(ev, dtype=np.int64), np.array(dst, dtype=np.int64),
                 names=state_names, fault=fault)
    out._deterministic = True
    return out


def projection(a: Arrays, events: Iterable[str], *, name: str | None = None) -> Arrays:
    """Natural projection onto ``events`` (which must be events of ``a``), determinised."""
    events = list(events)
    unknown = sorted(set(events) - set(a.event_names))
    if unknown:
        raise SupervisoryError(f"projection of {a.name!r} onto events it lacks: {unknown!r}")
    return determinise(a, keep=events, name=name or f"P({a.name})")
