"""Composition, reachability, controllability and the supremal controllable sublanguage.

Everything here works on :class:`~des_robot.analysis.supervisory.arrays.Arrays`: composition
is a level-synchronous breadth-first search in which a level's successors under one event are
computed for the whole frontier at once, product states are coded as mixed-radix integers,
and :func:`supcon` is a fixed point of boolean masks over the product's states.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import reduce

import numpy as np

from des_robot.analysis.supervisory.arrays import (
    Arrays,
    BoolArray,
    IntArray,
    empty_like,
    path_to,
    reach,
    shortest_paths,
)
from des_robot.analysis.supervisory.subsets import determinise
from des_robot.core.automaton import Event
from des_robot.errors import SupervisoryError

__all__ = [
    "Composition",
    "Verdict",
    "accessible",
    "coaccessible",
    "compose",
    "controllability",
    "nonblocking",
    "supcon",
    "trim",
]

DENSE_LIMIT = 1 << 26
"""Largest product state space indexed by a dense array (beyond it: sorted codes)."""


@dataclass(frozen=True)
class Verdict:
    """The answer to a yes/no question about automata, with a witness when it is no.

    Truthy when the property holds. ``witness`` is the shortest string of events that shows
    the failure; ``event`` the event that completes it, when there is one (the
    uncontrollable event a specification disables); ``reason`` one sentence.

    Parameters
    ----------
    holds : bool
        Whether the property holds.
    witness : tuple of str, optional
        The shortest string of events that shows a failure.
    event : str, optional
        The event that completes the witness, when there is one.
    reason : str
        One sentence saying why it fails (empty when it holds).
    """

    holds: bool
    witness: tuple[str, ...] | None = None
    event: str | None = None
    reason: str = ""

    def __bool__(self) -> bool:
        return self.holds


@dataclass
class Composition:
    """A composition and how its states map to the components' states."""

    result: Arrays
    """The composed automaton (accessible part)."""
    comp: IntArray
    """``comp[x, k]``: the state of component ``k`` in composed state ``x``."""
    tables: list[IntArray]
    """Per component, its transition table over the result's events (``-1``: undefined)."""
    parts: list[Arrays]
    """The components (determinised where they were not deterministic)."""


class _Index:
    """Codes of product states to ids: a dense array, or sorted codes for huge spaces."""

    def __init__(self, total: int) -> None:
        self.dense = total <= DENSE_LIMIT
        if self.dense:
            self.ids = np.full(total, -1, dtype=np.int64)
        else:
            self.codes = np.zeros(0, dtype=np.int64)
            self.vals = np.zeros(0, dtype=np.int64)

    def lookup(self, codes: IntArray) -> IntArray:
        if self.dense:
            return self.ids[codes]
        pos = np.searchsorted(self.codes, codes)
        pos_c = np.minimum(pos, max(self.codes.size - 1, 0))
        hit = (pos < self.codes.size) & (self.codes[pos_c] == codes) if self.codes.size else (
            np.zeros(codes.size, dtype=bool))
        out = np.full(codes.size, -1, dtype=np.int64)
        out[hit] = self.vals[pos_c[hit]]
        return out

    def add(self, codes: IntArray, ids: IntArray) -> None:
        if self.dense:
            self.ids[codes] = ids
            return
        allc = np.concatenate([self.codes, codes])
        allv = np.concatenate([self.vals, ids])
        order = np.argsort(allc, kind="stable")
        self.codes, self.vals = allc[order], allv[order]


def alphabet(parts: Sequence[Arrays]) -> list[Event]:
    """The union of the alphabets in order of appearance; refuses controllability conflicts."""
    events: dict[str, tuple[Event, str]] = {}
    for p in parts:
        for e in p.events:
            if e.name not in events:
                events[e.name] = (e, p.name)
                continue
            first, owner = events[e.name]
            if first.controllable != e.controllable:
                how = ("controllable", "uncontrollable")
                raise SupervisoryError(
                    f"event {e.name!r} is {how[not first.controllable]} in {owner!r} but "
                    f"{how[not e.controllable]} in {p.name!r}")
    return [e for e, _ in events.values()]


def compose(parts: Sequence[Arrays], *, shared_only: bool = False,
            name: str | None = None) -> Composition:
    """Synchronous composition (``shared_only=False``) or product of deterministic automata.

    Shared events synchronise, private ones interleave (parallel), or only events of every
    alphabet occur (product). A composed state is marked when every component's is.
    Nondeterministic components are determinised first (same languages).
    """
    if not parts:
        raise SupervisoryError("nothing to compose: give at least one automaton")
    parts = [p if p.deterministic else determinise(p) for p in parts]
    events = alphabet(parts)
    if shared_only:
        common = reduce(set.intersection, (set(p.event_names) for p in parts))
        events = [e for e in events if e.name in common]
    where = {e.name: i for i, e in enumerate(events)}
    n_ev = len(events)
    tables = []
    for p in parts:
        t = np.full((p.n, n_ev), -1, dtype=np.int64)
        if not shared_only:
            t[:, :] = np.arange(p.n)[:, None]
            mine = [where[e] for e in p.event_names]
            t[:, mine] = -1
        lidx = [i for i, e in enumerate(p.event_names) if e in where]
        gidx = [where[p.event_names[i]] for i in lidx]
        if lidx:
            t[:, gidx] = p.delta[:, lidx]
        tables.append(t)
    k = len(parts)
    sizes = [p.n for p in parts]
    total = 1
    for s in sizes:
        total *= s
    if total >= 1 << 62:
        raise SupervisoryError(f"composition of {[p.name for p in parts]!r} has too many "
                               f"potential states ({total}) to index")
    strides = np.array([int(np.prod(sizes[j + 1:], dtype=object)) for j in range(k)],
                       dtype=np.int64)
    index = _Index(total)
    init = np.array([[p.init for p in parts]], dtype=np.int64)
    index.add(init @ strides, np.array([0], dtype=np.int64))
    comps = [init]
    n_found = 1
    depth, parent, pev = [np.array([0])], [np.array([-1])], [np.array([-1])]
    frontier_ids = np.array([0], dtype=np.int64)
    frontier = init
    srcs, evs, dsts = [], [], []
    level = 0
    while frontier_ids.size:
        level += 1
        c_src, c_ev, c_code, c_comp = [], [], [], []
        for e in range(n_ev):
            nxt = np.empty_like(frontier)
            ok = np.ones(frontier.shape[0], dtype=bool)
            for j, t in enumerate(tables):
                col = t[frontier[:, j], e]
                ok &= col >= 0
                nxt[:, j] = col
            rows = np.flatnonzero(ok)
            if rows.size == 0:
                continue
            nxt = nxt[rows]
            c_src.append(frontier_ids[rows])
            c_ev.append(np.full(rows.size, e, dtype=np.int64))
            c_code.append(nxt @ strides)
            c_comp.append(nxt)
        if not c_src:
            break
        s_all = np.concatenate(c_src)
        e_all = np.concatenate(c_ev)
        code = np.concatenate(c_code)
        ids = index.lookup(code)
        new = ids < 0
        if new.any():
            new_codes, first = np.unique(code[new], return_index=True)
            new_ids = np.arange(n_found, n_found + new_codes.size, dtype=np.int64)
            n_found += new_codes.size
            index.add(new_codes, new_ids)
            new_pos = np.flatnonzero(new)[first]
            frontier = np.concatenate(c_comp)[new_pos]
            comps.append(frontier)
            depth.append(np.full(new_ids.size, level))
            parent.append(s_all[new_pos])
            pev.append(e_all[new_pos])
            ids = index.lookup(code)
            frontier_ids = new_ids
        else:
            frontier_ids = np.zeros(0, dtype=np.int64)
        srcs.append(s_all)
        evs.append(e_all)
        dsts.append(ids)
    comp = np.concatenate(comps)
    marked = np.ones(n_found, dtype=bool)
    fault = np.zeros(n_found, dtype=bool)
    for j, p in enumerate(parts):
        marked &= p.marked[comp[:, j]]
        fault |= p.fault[comp[:, j]]
    part_names = [p.names() for p in parts]

    def names() -> list[str]:
        if k == 1:
            return [part_names[0][i] for i in comp[:, 0].tolist()]
        cols = [[part_names[j][i] for i in comp[:, j].tolist()] for j in range(k)]
        return ["|".join(t) for t in zip(*cols, strict=True)]

    none = np.zeros(0, dtype=np.int64)
    label = name or ("||".join(p.name for p in parts) if not shared_only
                     else "x".join(p.name for p in parts))
    result = Arrays(label, events, 0, marked,
                    np.concatenate(srcs) if srcs else none,
                    np.concatenate(evs) if evs else none,
                    np.concatenate(dsts) if dsts else none, names=names, fault=fault)
    result._deterministic = True
    result.tree = (np.concatenate(depth), np.concatenate(parent), np.concatenate(pev))
    return Composition(result, comp, tables, parts)


# -- reachability ---------------------------------------------------------------------------
def accessible_mask(a: Arrays) -> BoolArray:
    """States reachable from the initial state."""
    seeds = np.zeros(a.n, dtype=bool)
    seeds[a.init] = True
    return reach(a, seeds)


def coaccessible_mask(a: Arrays) -> BoolArray:
    """States from which a marked state is reachable."""
    return reach(a, a.marked, direction="backward")


def _keep(a: Arrays, keep: BoolArray, name: str) -> Arrays:
    if not keep[a.init]:
        return empty_like(a, name)
    return a.restrict(keep, name)


def accessible(a: Arrays) -> Arrays:
    """The accessible part."""
    return _keep(a, accessible_mask(a), a.name)


def coaccessible(a: Arrays) -> Arrays:
    """The coaccessible part (the empty automaton when the initial state is not)."""
    return _keep(a, coaccessible_mask(a), a.name)


def trim(a: Arrays) -> Arrays:
    """The accessible and coaccessible part."""
    return _keep(a, accessible_mask(a) & coaccessible_mask(a), a.name)


def _tree(a: Arrays) -> tuple[IntArray, IntArray, IntArray]:
    tree = getattr(a, "tree", None)
    return tree if tree is not None else shortest_paths(a)


def nonblocking(a: Arrays) -> Verdict:
    """Whether every accessible state can reach a marked state; else the shortest string."""
    acc = accessible_mask(a)
    bad = acc & ~coaccessible_mask(a)
    if not bad.any():
        return Verdict(True)
    tree = _tree(a)
    depth = np.where(bad, tree[0], np.iinfo(np.int64).max)
    x = int(np.argmin(depth))
    w = tuple(path_to(a, tree, x))
    return Verdict(False, w, reason=f"after {_show(w)} no marked state of {a.name!r} can be "
                                    f"reached")


def _show(w: Sequence[str]) -> str:
    return " ".join(w) if w else "the empty string"


# -- controllability and synthesis -----------------------------------------------------------
def _plant_spec(plant: Arrays, spec: Arrays, *, name: str | None = None) -> Composition:
    extra = sorted(set(spec.event_names) - set(plant.event_names))
    if extra:
        raise SupervisoryError(f"specification {spec.name!r} uses events the plant "
                               f"{plant.name!r} lacks: {extra!r}")
    return compose([plant, spec], name=name)


def _plant_uncontrollable(c: Composition) -> tuple[IntArray, BoolArray]:
    """Uncontrollable event indices, and where the plant enables each in the composition."""
    h = c.result
    unc = np.flatnonzero(~h.controllable)
    plant_enabled = c.tables[0][c.comp[:, 0]][:, unc] >= 0
    return unc, plant_enabled


def controllability(plant: Arrays, spec: Arrays) -> Verdict:
    """Whether the spec's closed language is controllable w.r.t. the plant's (IsControllable).

    The spec may leave out plant events (they are then unconstrained, self-looped). When it
    is not controllable, the witness is the shortest string of the closed behaviour after
    which the plant can do an uncontrollable event the spec does not allow.
    """
    c = _plant_spec(plant, spec)
    h = c.result
    unc, plant_enabled = _plant_uncontrollable(c)
    disabled = plant_enabled & (h.delta[:, unc] < 0)
    bad = disabled.any(axis=1)
    if not bad.any():
        return Verdict(True)
    tree = _tree(h)
    depth = np.where(bad, tree[0], np.iinfo(np.int64).max)
    x = int(np.argmin(depth))
    u = h.event_names[int(unc[np.flatnonzero(disabled[x])[0]])]
    w = tuple(path_to(h, tree, x))
    return Verdict(False, w, u, f"after {_show(w)} the plant {plant.name!r} can do the "
                                f"uncontrollable {u!r}, which {spec.name!r} disables")


def supcon(plant: Arrays, spec: Arrays, *, name: str | None = None) -> Arrays:
    """The supremal controllable and nonblocking sublanguage of ``Lm(plant) ∩ Lm(spec)``.

    Computed on the composition's states as a fixed point: remove the states where the
    plant can do an uncontrollable event that leads out of the remaining set (and those an
    uncontrollable string leads to them), keep the coaccessible and accessible part, and
    repeat until nothing changes. The result is trim; an empty language gives the
    automaton with one unmarked initial state and no transitions.
    """
    label = name or f"supcon({plant.name},{spec.name})"
    c = _plant_spec(plant, spec, name=label)
    h = c.result
    unc, plant_enabled = _plant_uncontrollable(c)
    delta_u = h.delta[:, unc]
    unc_mask = ~h.controllable
    alive = np.ones(h.n, dtype=bool)
    seeds = np.zeros(h.n, dtype=bool)
    seeds[h.init] = True
    while True:
        leaves = plant_enabled & ((delta_u < 0) | ~alive[np.maximum(delta_u, 0)])
        bad0 = alive & leaves.any(axis=1)
        now = alive.copy()
        if bad0.any():
            bad = reach(h, bad0, direction="backward", allowed=now, events=unc_mask)
            now &= ~bad
        now &= reach(h, h.marked, direction="backward", allowed=now)
        now &= reach(h, seeds, allowed=now)
        if not now[h.init]:
            return empty_like(h, label)
        if np.array_equal(now, alive):
            break
        alive = now
    return h.restrict(alive, label)
