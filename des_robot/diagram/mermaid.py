"""Mermaid ``stateDiagram-v2`` text for automata."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from des_robot.diagram.describe import describe

if TYPE_CHECKING:
    from des_robot.core.automaton import Automaton

__all__ = ["to_mermaid"]


def _id(name: str) -> str:
    return re.sub(r"\W", "_", name)


def to_mermaid(aut: Automaton) -> str:
    """The Mermaid source of ``aut``'s state diagram.

    Marked and fault states get classes; uncontrollable events are suffixed with ``(u)``
    since Mermaid state diagrams have no dashed transitions.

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
    d = describe(aut)
    lines = ["stateDiagram-v2"]
    lines += [f'    state "{n.name}" as {_id(n.name)}' for n in d.nodes if _id(n.name) != n.name]
    lines += [f"    [*] --> {_id(n.name)}" for n in d.nodes if n.initial]
    for e in d.edges:
        suffix = "" if e.controllable else " (u)"
        label = ", ".join(f"{ev}{suffix}" for ev in e.events)
        lines.append(f"    {_id(e.source)} --> {_id(e.target)} : {label}")
    marked = [_id(n.name) for n in d.nodes if n.marked]
    fault = [_id(n.name) for n in d.nodes if n.fault]
    if marked:
        lines.append("    classDef marked stroke-width:3px,stroke:#1b5e20")
        lines.append(f"    class {','.join(marked)} marked")
    if fault:
        lines.append("    classDef fault fill:#f9d6d5,stroke:#b3261e,color:#b3261e")
        lines.append(f"    class {','.join(fault)} fault")
    return "\n".join(lines) + "\n"
