"""Minimisation (Hopcroft) and language comparison with witness strings."""

from __future__ import annotations

from collections import deque

import numpy as np

from des_robot.analysis.supervisory.arrays import Arrays
from des_robot.analysis.supervisory.compose import Verdict, accessible
from des_robot.analysis.supervisory.subsets import determinise

__all__ = ["included", "minimal"]


def minimal(a: Arrays, *, name: str | None = None) -> Arrays:
    """The minimal deterministic automaton with the same closed and marked languages.

    The accessible part of the determinised input is completed with a sink state (the
    strings outside the closed language), the states are split by Hopcroft's algorithm from
    the partition {marked, unmarked, sink}, and the sink's class is dropped again. A class is
    named after its first state.
    """
    d0 = accessible(a if a.deterministic else determinise(a))
    n, n_ev = d0.n, d0.n_events
    sink = n
    delta = np.full((n + 1, n_ev), sink, dtype=np.int64)
    tbl = d0.delta
    delta[:n] = np.where(tbl < 0, sink, tbl)
    inv: list[list[list[int]]] = [[[] for _ in range(n + 1)] for _ in range(n_ev)]
    for e in range(n_ev):
        col = delta[:, e].tolist()
        inv_e = inv[e]
        for x, y in enumerate(col):
            inv_e[y].append(x)
    marked = [*d0.marked.tolist(), False]
    first = [{x for x in range(n) if marked[x]}, {x for x in range(n) if not marked[x]}, {sink}]
    blocks = [blk for blk in first if blk]
    block_of = [0] * (n + 1)
    for i, blk in enumerate(blocks):
        for x in blk:
            block_of[x] = i
    work = {(i, e) for i in range(len(blocks)) for e in range(n_ev)}
    stack = sorted(work)
    while stack:
        b, e = stack.pop()
        work.discard((b, e))
        touched: dict[int, list[int]] = {}
        inv_e = inv[e]
        for y in blocks[b]:
            for x in inv_e[y]:
                touched.setdefault(block_of[x], []).append(x)
        for big, members in sorted(touched.items()):
            if len(members) == len(blocks[big]):
                continue
            part = set(members)
            blocks[big] -= part
            new = len(blocks)
            blocks.append(part)
            for x in part:
                block_of[x] = new
            smaller = new if len(part) <= len(blocks[big]) else big
            for e2 in range(n_ev):
                pick = new if (big, e2) in work else smaller
                if (pick, e2) not in work:
                    work.add((pick, e2))
                    stack.append((pick, e2))
    # number the classes breadth-first from the initial one; drop the sink's class
    rep = [min(blk) for blk in blocks]
    cls = {block_of[d0.init]: 0}
    order = [block_of[d0.init]]
    src: list[int] = []
    ev: list[int] = []
    dst: list[int] = []
    i = 0
    while i < len(order):
        r = rep[order[i]]
        for e in range(n_ev):
            y = int(delta[r, e])
            if y == sink:
                continue
            c = block_of[y]
            if c not in cls:
                cls[c] = len(order)
                order.append(c)
            src.append(i)
            ev.append(e)
            dst.append(cls[c])
        i += 1
    names = d0.names()
    out = Arrays(name or d0.name, d0.events, 0,
                 np.array([marked[rep[c]] for c in order], dtype=bool),
                 np.array(src, dtype=np.int64), np.array(ev, dtype=np.int64),
                 np.array(dst, dtype=np.int64), names=[names[rep[c]] for c in order],
                 fault=np.array([bool(d0.fault[rep[c]]) for c in order], dtype=bool))
    out._deterministic = True
    return out


def included(a: Arrays, b: Arrays, *, closed: bool = False) -> Verdict:
    """Whether ``Lm(a) ⊆ Lm(b)`` (``L(a) ⊆ L(b)`` with ``closed``); else a shortest witness.

    The witness is a shortest string of ``a``'s language that ``b``'s lacks.
    """
    da = a if a.deterministic else determinise(a)
    db = b if b.deterministic else determinise(b)
    ta, tb = da.delta, db.delta
    b_index = {e: i for i, e in enumerate(db.event_names)}
    a_names = da.event_names
    to_b = [b_index.get(e, -1) for e in a_names]
    ma, mb = da.marked, db.marked
    out = -1

    def bad(x: int, y: int) -> bool:
        if closed:
            return y == out
        return bool(ma[x]) and (y == out or not mb[y])

    start = (da.init, db.init)
    parent: dict[tuple[int, int], tuple[tuple[int, int], int] | None] = {start: None}
    queue = deque([start])
    found = start if bad(*start) else None
    while queue and found is None:
        x, y = pair = queue.popleft()
        for e in range(da.n_events):
            x2 = int(ta[x, e])
            if x2 < 0:
                continue
            eb = to_b[e]
            y2 = out if y == out or eb < 0 else int(tb[y, eb])
            nxt = (x2, y2)
            if nxt in parent:
                continue
            parent[nxt] = (pair, e)
            if bad(*nxt):
                found = nxt
                break
            queue.append(nxt)
    if found is None:
        return Verdict(True)
    word: list[str] = []
    node = parent[found]
    while node is not None:
        prev, e = node
        word.append(a_names[e])
        node = parent[prev]
    w = tuple(reversed(word))
    which = "closed" if closed else "marked"
    shown = " ".join(w) if w else "the empty string"
    return Verdict(False, w, reason=f"{shown} is in the {which} language of {a.name!r} but not "
                                    f"in that of {b.name!r}")
