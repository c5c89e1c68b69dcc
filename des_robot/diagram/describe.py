"""The intermediate description of a state diagram: nodes and merged, styled edges."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from des_robot.core.automaton import Automaton

__all__ = ["Diagram", "EdgeSpec", "NodeSpec", "describe", "query_events"]


@dataclass(frozen=True)
class NodeSpec:
    """One state as drawn."""

    name: str
    initial: bool
    marked: bool
    fault: bool


@dataclass(frozen=True)
class EdgeSpec:
    """All transitions between two states with the same controllability, merged into one."""

    source: str
    target: str
    events: tuple[str, ...]
    controllable: bool

    @property
    def label(self) -> str:
        """The events, one per line."""
        return "\n".join(self.events)


@dataclass(frozen=True)
class Diagram:
    """What a renderer needs to draw an automaton."""

    name: str
    title: str
    nodes: tuple[NodeSpec, ...]
    edges: tuple[EdgeSpec, ...]
    notes: tuple[str, ...] = ()
    """Text drawn beside the diagram (the folded queries, one line each)."""


def query_events(aut: Automaton) -> tuple[str, ...]:
    """The events that never change the state: every transition they label is a self-loop.

    These are the queries (the LABMATE's READ-SONAR and GET-POSITION), which the paper
    leaves out of its Figure 13 "since [they] can be executed at any state".

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True}, "B": {}}, events=["go", "ask"],
    ...               transitions=[("A", "go", "B"), ("B", "go", "B"), ("A", "ask", "A"),
    ...                            ("B", "ask", "B")])
    >>> query_events(a)
    ('ask',)
    """
    loops: dict[str, bool] = {}
    for src, ev, dst in aut.transitions():
        loops[ev] = loops.get(ev, True) and src == dst
    return tuple(ev for ev, only in loops.items() if only)


def _note(aut: Automaton, queries: tuple[str, ...]) -> str:
    """One line saying where the folded queries are accepted."""
    where: dict[str, list[str]] = {}
    for src, ev, _ in aut.transitions():
        if ev in queries and src not in where.setdefault(ev, []):
            where[ev].append(src)
    states = list(aut.states)
    groups: dict[tuple[str, ...], list[str]] = {}
    for ev in queries:
        groups.setdefault(tuple(where.get(ev, [])), []).append(ev)
    parts = []
    for at, evs in groups.items():
        scope = "every state" if set(at) == set(states) else ", ".join(at)
        parts.append(f"{', '.join(evs)}: accepted in {scope}, the state unchanged")
    return "; ".join(parts) + " (self-loops not drawn)"


def describe(aut: Automaton, *, fold_queries: bool = False,
             disabled: Mapping[str, Sequence[str]] | None = None) -> Diagram:
    """Describe ``aut`` for drawing: parallel edges merged, in declaration order.

    With ``fold_queries`` the events that never change the state (:func:`query_events`) are
    left out of the edges and named in a note instead, as the paper draws its Figure 13.
    ``disabled`` (state -> events, a supervisor's disablements) is drawn as a note too.
    """
    nodes = tuple(NodeSpec(s.name, s.initial, s.marked, s.fault) for s in aut.states.values())
    queries = query_events(aut) if fold_queries else ()
    merged: dict[tuple[str, str, bool], list[str]] = {}
    for src, ev, dst in aut.transitions():
        if ev in queries:
            continue
        key = (src, dst, aut.events[ev].controllable)
        merged.setdefault(key, [])
        if ev not in merged[key]:
            merged[key].append(ev)
    edges = tuple(EdgeSpec(s, d, tuple(evs), c) for (s, d, c), evs in merged.items())
    notes: tuple[str, ...] = (_note(aut, queries),) if queries else ()
    off = [f"{st}: {', '.join(evs)}" for st, evs in (disabled or {}).items() if evs]
    if off:
        notes += ("disabled by the supervisor in " + "; ".join(off),)
    return Diagram(aut.name, aut.description or aut.name, nodes, edges, notes)
