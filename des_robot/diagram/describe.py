"""The intermediate description of a state diagram: nodes and merged, styled edges."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from des_robot.core.automaton import Automaton

__all__ = ["Diagram", "EdgeSpec", "NodeSpec", "describe"]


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


def describe(aut: Automaton) -> Diagram:
    """Describe ``aut`` for drawing: parallel edges merged, in declaration order."""
    nodes = tuple(NodeSpec(s.name, s.initial, s.marked, s.fault) for s in aut.states.values())
    merged: dict[tuple[str, str, bool], list[str]] = {}
    for src, ev, dst in aut.transitions():
        key = (src, dst, aut.events[ev].controllable)
        merged.setdefault(key, [])
        if ev not in merged[key]:
            merged[key].append(ev)
    edges = tuple(EdgeSpec(s, d, tuple(evs), c) for (s, d, c), evs in merged.items())
    return Diagram(aut.name, aut.description or aut.name, nodes, edges)
