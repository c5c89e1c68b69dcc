"""Mermaid ``stateDiagram-v2`` text for automata."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from des_robot.diagram.describe import describe

if TYPE_CHECKING:
    from des_robot.core.automaton import Automaton

__all__ = ["to_mermaid"]


def _id(name: str) -> str:
    return re.sub(r"\W", "_", name)


def to_mermaid(aut: Automaton, *, fold_queries: bool = False,
               disabled: Mapping[str, Sequence[str]] | None = None) -> str:
    """The Mermaid source of ``aut``'s state diagram.

    Marked and fault states get classes; uncontrollable events are suffixed with ``(u)``
    since Mermaid state diagrams have no dashed transitions. With ``fold_queries`` the
    events that never change the state become a note beside the first state.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True}, "B-1": {}}, events=["e"],
    ...               transitions=[("A", "e", "B-1")])
    >>> print(to_mermaid(a))
    stateDiagram-v2
        state "B-1" as B_1
        [*] --> A
        A --> B_1 : e
    <BLANKLINE>
    """
    d = describe(aut, fold_queries=fold_queries, disabled=disabled)
    lines = ["stateDiagram-v2"]
    lines += [f'    state "{n.name}" as {_id(n.name)}' for n in d.nodes if _id(n.name) != n.name]
    lines += [f"    [*] --> {_id(n.name)}" for n in d.nodes if n.initial]
    for e in d.edges:
        suffix = "" if e.controllable else " (u)"
        label = ", ".join(f"{ev}{suffix}" for ev in e.events)
        lines.append(f"    {_id(e.source)} --> {_id(e.target)} : {label}")
    if d.notes and d.nodes:
        lines += [f"    note right of {_id(d.nodes[0].name)} : {n.replace(':', ' -')}"
                  for n in d.notes]
    marked = [_id(n.name) for n in d.nodes if n.marked]
    fault = [_id(n.name) for n in d.nodes if n.fault]
    if marked:
        lines.append("    classDef marked stroke-width:3px,stroke:#1b5e20")
        lines.append(f"    class {','.join(marked)} marked")
    if fault:
        lines.append("    classDef fault fill:#f9d6d5,stroke:#b3261e,color:#b3261e")
        lines.append(f"    class {','.join(fault)} fault")
    return "\n".join(lines) + "\n"
