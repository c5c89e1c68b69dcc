"""Graphviz DOT text for automata (always available) and SVG through the ``dot`` program."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from des_robot.diagram.describe import describe
from des_robot.diagram.engine import have_dot, pipe

if TYPE_CHECKING:
    from des_robot.core.automaton import Automaton

__all__ = ["render_svg", "to_dot"]

FAULT_STYLE = 'style=filled, fillcolor="#f9d6d5", color="#b3261e", fontcolor="#b3261e"'


def _q(text: str) -> str:
    """A DOT double-quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(aut: Automaton, *, fold_queries: bool = False,
           disabled: Mapping[str, Sequence[str]] | None = None) -> str:
    """The DOT source of ``aut``'s state diagram.

    The initial state gets an arrow from a point, marked states are double circles, fault
    states are filled red, uncontrollable events are dashed, and parallel transitions are
    merged into one edge labelled with every event. With ``fold_queries`` the events that
    never change the state are drawn as a note instead of self-loops (the paper's Figure 13).

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True, "marked": True}}, events=["e"],
    ...               transitions=[("A", "e", "A")])
    >>> for line in to_dot(a).splitlines()[-4:]:
    ...     print(line)
      "__start__" -> "A";
      "A" [shape=doublecircle];
      "A" -> "A" [label="e"];
    }
    """
    d = describe(aut, fold_queries=fold_queries, disabled=disabled)
    lines = [
        f"digraph {_q(d.name)} {{",
        f"  label={_q(d.title)}; labelloc=t; fontname=Helvetica;",
        "  rankdir=LR; nodesep=0.5; ranksep=0.9;",
        "  node [shape=circle, fontname=Helvetica, fontsize=11, width=1.1, fixedsize=true];",
        "  edge [fontname=Helvetica, fontsize=9];",
        '  "__start__" [shape=point, width=0.12, label=""];',
    ]
    lines += [f'  "__start__" -> {_q(n.name)};' for n in d.nodes if n.initial]
    for n in d.nodes:
        attrs = []
        if n.marked:
            attrs.append("shape=doublecircle")
        if n.fault:
            attrs.append(FAULT_STYLE)
        if len(n.name) > 10:  # a long name (a product state) grows its circle to fit
            attrs.append("fixedsize=false")
        lines.append(f"  {_q(n.name)}" + (f" [{', '.join(attrs)}];" if attrs else ";"))
    for e in d.edges:
        attrs = [f"label={_q(e.label)}"]
        if not e.controllable:
            attrs.append("style=dashed")
        lines.append(f"  {_q(e.source)} -> {_q(e.target)} [{', '.join(attrs)}];")
    for i, note in enumerate(d.notes):
        lines.append(f'  "__note{i}__" [shape=note, fixedsize=false, fontsize=9, '
                     f'label={_q(note)}];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_svg(aut: Automaton, *, fold_queries: bool = False) -> str | None:
    """SVG text of the diagram, or ``None`` when Graphviz's ``dot`` program is missing."""
    if not have_dot():
        return None
    return pipe(to_dot(aut, fold_queries=fold_queries), "svg").decode()
