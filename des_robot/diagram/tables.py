"""Markdown and HTML renderings of decision tables, in the paper's wide layout when declared."""

from __future__ import annotations

import html
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from des_robot.core.table import DecisionTable

__all__ = ["table_html", "table_markdown"]


def _grid(t: DecisionTable) -> tuple[list[str], list[list[str]]]:
    """Header and body cells; the ``layout`` column's values become output columns."""
    from des_robot.core.table import cell_text

    if t.layout is None:
        header = [*t.columns, "output"]
        body = [[cell_text(v) for v in r.values] + [str(r.output)] for r in t.rows]
        return header, body
    k = t.columns.index(t.layout)
    rest = [c for c in t.columns if c != t.layout]
    header = rest + list(t.domains[t.layout])
    groups: dict[tuple[str, ...], dict[str, str]] = {}
    for r in t.rows:
        key = tuple(cell_text(v) for i, v in enumerate(r.values) if i != k)
        split = r.values[k]
        targets = t.domains[t.layout] if split is not None and cell_text(split) == "*" else (
            sorted(split) if isinstance(split, frozenset) else [split])
        for s in targets:
            groups.setdefault(key, {}).setdefault(s, str(r.output))
    body = [list(key) + [outs.get(v, "") for v in t.domains[t.layout]]
            for key, outs in groups.items()]
    return header, body


def table_markdown(t: DecisionTable) -> str:
    """The table as GitHub Markdown.

    Examples
    --------
    >>> from des_robot import Command, DecisionTable, NO_COMMAND
    >>> t = DecisionTable("t", inputs={"d": ("c", "f")},
    ...                   rows=[(("c",), Command("STOP")), (("f",), NO_COMMAND)])
    >>> print(table_markdown(t))
    | d | output |
    |---|---|
    | c | STOP |
    | f | — |
    <BLANKLINE>
    """
    header, body = _grid(t)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(lines) + "\n"


def table_html(t: DecisionTable) -> str:
    """The table as an HTML ``<table>`` with a caption."""
    header, body = _grid(t)
    caption = html.escape(t.description or t.name)
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    rows = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                   for r in body)
    return (f"<table><caption>{caption}</caption><thead><tr>{head}</tr></thead>"
            f"<tbody>{rows}</tbody></table>")
