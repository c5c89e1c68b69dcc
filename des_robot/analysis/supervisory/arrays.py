"""Integer-indexed automata: the arrays the supervisory algorithms work on.

An :class:`Arrays` holds states ``0..n-1``, events ``0..E-1`` and the transitions as three
integer arrays; a deterministic one also has the dense table ``delta[state, event]`` (``-1``
where the event is not enabled). :class:`ArrayAutomaton` is an :class:`Automaton` backed by
such arrays: its networkx graph, :class:`State` objects and name lookups are built only when
something asks for them, so that a product of a million states costs arrays, not a graph. It
is not validated on construction (no :class:`Automaton` is); :meth:`Automaton.validate` stays
the explicit step.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from types import MappingProxyType
from typing import Any

import networkx as nx
import numpy as np

from des_robot.core.automaton import Automaton, Event, State

__all__ = ["ArrayAutomaton", "Arrays", "arrays_of", "build", "reach"]

IntArray = np.ndarray
BoolArray = np.ndarray


class Arrays:
    """An automaton as integer arrays (internal representation of the algorithms).

    Parameters
    ----------
    name : str
        Name of the automaton.
    events : sequence of Event
        The alphabet; event ``i`` is ``events[i]``.
    init : int
        Index of the initial state.
    marked : bool array of shape (n,)
        Marked states.
    src, ev, dst : int arrays of the same length
        Transitions ``src[i] --ev[i]--> dst[i]``.
    names : sequence of str or callable, optional
        State names, or a function building them all on demand (default ``"0"``, ``"1"``...).
    fault : bool array, optional
        Fault states (carried into diagrams).
    """

    def __init__(self, name: str, events: Sequence[Event], init: int, marked: BoolArray,
                 src: IntArray, ev: IntArray, dst: IntArray, *,
                 names: Sequence[str] | Callable[[], list[str]] | None = None,
                 fault: BoolArray | None = None) -> None:
        self.name = name
        self.events: tuple[Event, ...] = tuple(events)
        self.n = int(marked.shape[0])
        self.init = int(init)
        self.marked = np.asarray(marked, dtype=bool)
        self.src = np.asarray(src, dtype=np.int64)
        self.ev = np.asarray(ev, dtype=np.int64)
        self.dst = np.asarray(dst, dtype=np.int64)
        self.fault = (np.zeros(self.n, dtype=bool) if fault is None
                      else np.asarray(fault, dtype=bool))
        self._names = names
        self._delta: IntArray | None = None
        self._deterministic: bool | None = None
        self._csr: dict[str, tuple[IntArray, IntArray, IntArray]] = {}
        self.tree: tuple[IntArray, IntArray, IntArray] | None = None
        """A breadth-first tree ``(depth, parent, parent_event)`` when the builder knows it."""

    # -- alphabet ----------------------------------------------------------------------
    @property
    def n_events(self) -> int:
        """Number of events."""
        return len(self.events)

    @property
    def event_names(self) -> list[str]:
        """Event names by index."""
        return [e.name for e in self.events]

    @property
    def controllable(self) -> BoolArray:
        """Controllable flag by event index."""
        return np.array([e.controllable for e in self.events], dtype=bool)

    # -- states ------------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        self.names()  # a name-building function may not pickle: build the names
        return self.__dict__.copy()

    def names(self) -> list[str]:
        """State names by index (built on first use, unique)."""
        if callable(self._names):
            self._names = _unique(self._names())
        elif self._names is None:
            self._names = [str(i) for i in range(self.n)]
        return list(self._names)

    # -- transitions ------------------------------------------------------------------
    @property
    def deterministic(self) -> bool:
        """Whether no state has two transitions with the same event."""
        if self._deterministic is None:
            key = self.src * max(self.n_events, 1) + self.ev
            self._deterministic = bool(np.unique(key).size == key.size)
        return self._deterministic

    @property
    def delta(self) -> IntArray:
        """Dense transition table ``(n, E)``, ``-1`` where undefined (deterministic only)."""
        if self._delta is None:
            if not self.deterministic:
                raise ValueError(f"automaton {self.name!r} is nondeterministic")
            d = np.full((self.n, self.n_events), -1, dtype=np.int64)
            d[self.src, self.ev] = self.dst
            self._delta = d
        return self._delta

    def csr(self, direction: str = "forward") -> tuple[IntArray, IntArray, IntArray]:
        """Compressed rows: ``(indptr, neighbours, events)`` by source (or by target)."""
        if direction not in self._csr:
            a, b = (self.src, self.dst) if direction == "forward" else (self.dst, self.src)
            order = np.argsort(a, kind="stable")
            indptr = np.zeros(self.n + 1, dtype=np.int64)
            np.cumsum(np.bincount(a, minlength=self.n), out=indptr[1:])
            self._csr[direction] = (indptr, b[order], self.ev[order])
        return self._csr[direction]

    def restrict(self, keep: BoolArray, name: str | None = None) -> Arrays:
        """The sub-automaton on the states ``keep`` (the initial state must be kept)."""
        keep = np.asarray(keep, dtype=bool)
        new_id = np.cumsum(keep) - 1
        t = keep[self.src] & keep[self.dst]
        names = self.names()
        kept = np.flatnonzero(keep)
        out = Arrays(name or self.name, self.events, int(new_id[self.init]), self.marked[keep],
                     new_id[self.src[t]], self.ev[t], new_id[self.dst[t]],
                     names=[names[i] for i in kept], fault=self.fault[keep])
        if self._deterministic:
            out._deterministic = True
        return out


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for s in names:
        if s in seen:
            seen[s] += 1
            s = f"{s}#{seen[s]}"
        seen.setdefault(s, 0)
        out.append(s)
    return out


def empty_like(a: Arrays, name: str) -> Arrays:
    """One unmarked initial state, no transitions, ``a``'s alphabet: the empty language."""
    none = np.zeros(0, dtype=np.int64)
    out = Arrays(name, a.events, 0, np.zeros(1, dtype=bool), none, none, none, names=["0"])
    out._deterministic = True
    return out


def reach(a: Arrays, seeds: BoolArray, *, direction: str = "forward",
          allowed: BoolArray | None = None, events: BoolArray | None = None) -> BoolArray:
    """States reachable from ``seeds`` (or co-reachable, ``direction="backward"``).

    Level-synchronous breadth-first search on compressed rows: every level is a handful of
    numpy operations. ``allowed`` restricts the states walked through and ``events`` the
    events followed (both boolean masks); seeds outside ``allowed`` are dropped.
    """
    seen = np.asarray(seeds, dtype=bool).copy()
    if allowed is not None:
        seen &= allowed
    indptr, nbr, evs = a.csr(direction)
    frontier = np.flatnonzero(seen)
    while frontier.size:
        pos, _ = _out_edges(indptr, frontier)
        if not pos.size:
            break
        nb = nbr[pos]
        if events is not None:
            nb = nb[events[evs[pos]]]
        ok = ~seen[nb]
        if allowed is not None:
            ok &= allowed[nb]
        nb = np.unique(nb[ok])
        seen[nb] = True
        frontier = nb
    return seen


def _out_edges(indptr: IntArray, frontier: IntArray) -> tuple[IntArray, IntArray]:
    """Positions in the CSR arrays of every edge leaving ``frontier``, and each state's count."""
    starts = indptr[frontier]
    counts = indptr[frontier + 1] - starts
    total = int(counts.sum())
    pos = np.repeat(starts - np.cumsum(counts) + counts, counts) + np.arange(total)
    return pos, counts


def shortest_paths(a: Arrays) -> tuple[IntArray, IntArray, IntArray]:
    """Breadth-first tree from the initial state: ``(depth, parent, parent_event)``.

    ``depth`` is ``-1`` for unreachable states; the tree edges are the first found at each
    level, so the path to a state is a shortest one.
    """
    depth = np.full(a.n, -1, dtype=np.int64)
    parent = np.full(a.n, -1, dtype=np.int64)
    pev = np.full(a.n, -1, dtype=np.int64)
    depth[a.init] = 0
    indptr, nbr, evs = a.csr("forward")
    frontier = np.array([a.init], dtype=np.int64)
    level = 0
    while frontier.size:
        pos, counts = _out_edges(indptr, frontier)
        if not pos.size:
            break
        srcs = np.repeat(frontier, counts)
        nb = nbr[pos]
        ok = depth[nb] < 0
        nb, srcs, e = nb[ok], srcs[ok], evs[pos][ok]
        first, idx = np.unique(nb, return_index=True)
        level += 1
        depth[first] = level
        parent[first] = srcs[idx]
        pev[first] = e[idx]
        frontier = first
    return depth, parent, pev


def path_to(a: Arrays, tree: tuple[IntArray, IntArray, IntArray], state: int) -> list[str]:
    """Event names along the tree path from the initial state to ``state``."""
    _, parent, pev = tree
    names = a.event_names
    out = []
    while state != a.init:
        out.append(names[int(pev[state])])
        state = int(parent[state])
    return out[::-1]


def build(a: Arrays) -> ArrayAutomaton:
    """Wrap arrays as an :class:`Automaton` (no graph is built until asked for)."""
    return ArrayAutomaton(a)


def arrays_of(aut: Automaton) -> Arrays:
    """The arrays of an automaton (shared, not copied, for an :class:`ArrayAutomaton`)."""
    if isinstance(aut, ArrayAutomaton):
        return aut.arrays
    names = list(aut.states)
    index = {s: i for i, s in enumerate(names)}
    events = list(aut.events.values())
    eindex = {e.name: i for i, e in enumerate(events)}
    trans = list(aut.transitions())
    src = np.fromiter((index[s] for s, _, _ in trans), dtype=np.int64, count=len(trans))
    ev = np.fromiter((eindex[e] for _, e, _ in trans), dtype=np.int64, count=len(trans))
    dst = np.fromiter((index[d] for _, _, d in trans), dtype=np.int64, count=len(trans))
    marked = np.array([aut.states[s].marked for s in names], dtype=bool)
    fault = np.array([aut.states[s].fault for s in names], dtype=bool)
    return Arrays(aut.name, events, index[aut.initial], marked, src, ev, dst, names=names,
                  fault=fault)


class ArrayAutomaton(Automaton):
    """An :class:`Automaton` backed by :class:`Arrays`, as the supervisory functions return.

    It behaves as any automaton (``states``, ``transitions()``, ``step``, ``graph``,
    ``validate()``), but builds its name tables and networkx graph on first use.

    Parameters
    ----------
    arrays : Arrays
        The automaton's integer arrays.
    description : str
        One line for documentation.
    """

    derived = True
    """A computed automaton: ``des-robot check`` does not run the structural rules on it
    (a product may have blocking states); ``validate()`` still does, when called."""

    def __init__(self, arrays: Arrays, *, description: str = "") -> None:
        # deliberately not Automaton.__init__: that builds the graph eagerly
        self.arrays = arrays
        """The integer-indexed representation."""
        self.name = arrays.name
        self.description = description
        self._events = {e.name: e for e in arrays.events}
        self.complete_over = None
        self.ignored = MappingProxyType({})
        self.rules_off = frozenset()

    def __getattr__(self, attr: str) -> Any:
        # the lazily built tables of Automaton; called only when not yet set
        if attr == "initial":
            value: Any = self.arrays.names()[self.arrays.init]
        elif attr == "_states":
            a = self.arrays
            names = a.names()
            value = {s: State(s, initial=(i == a.init), marked=bool(a.marked[i]),
                                   fault=bool(a.fault[i]))
                          for i, s in enumerate(names)}
        elif attr == "_delta":
            a = self.arrays
            names, enames = a.names(), a.event_names
            delta: dict[tuple[str, str], list[str]] = {}
            for s, e, d in zip(a.src.tolist(), a.ev.tolist(), a.dst.tolist(), strict=True):
                delta.setdefault((names[s], enames[e]), []).append(names[d])
            value = {k: tuple(v) for k, v in delta.items()}
        elif attr == "_graph":
            value = nx.freeze(_graph(self))
        else:
            raise AttributeError(attr)
        object.__setattr__(self, attr, value)
        return value


def _graph(aut: ArrayAutomaton) -> nx.MultiDiGraph:
    a = aut.arrays
    g = nx.MultiDiGraph(name=a.name)
    names, events = a.names(), a.events
    for i, s in enumerate(names):
        g.add_node(s, initial=(i == a.init), marked=bool(a.marked[i]), fault=bool(a.fault[i]),
                   terminal=False)
    for s, e, d in zip(a.src.tolist(), a.ev.tolist(), a.dst.tolist(), strict=True):
        ev = events[e]
        g.add_edge(names[s], names[d], key=ev.name, event=ev.name,
                   controllable=ev.controllable, observable=ev.observable)
    return g
