"""The drawings behind the core's Jupyter representations, lent by the diagram layer.

An automaton or a table draws itself in a notebook (``_repr_svg_``, ``_repr_markdown_``,
``_repr_html_``) with functions of the diagram layer, which sits above the core. So that the
core imports nothing above it, the diagram layer registers those functions here when it is
imported (:func:`register`), and the representations ask for them by name (:func:`view`).
When nothing is registered yet, :func:`view` loads the diagram layer by name first, as a
plugin, so a notebook that only imported the core still gets its pictures.

Examples
--------
>>> from des_robot.core.automaton import Automaton
>>> door = Automaton("door", states={"CLOSED": {"initial": True}, "OPEN": {}},
...                  events=["open"], transitions=[("CLOSED", "open", "OPEN")])
>>> view("automaton-mermaid", door).splitlines()[0]
'stateDiagram-v2'
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from des_robot.errors import one_of

__all__ = ["KINDS", "PROVIDER", "register", "view"]

KINDS = ("automaton-svg", "automaton-mermaid", "table-markdown", "table-html")
"""The drawings a representation can ask for."""
PROVIDER = "des_robot.diagram"
"""The module that registers every kind when it is imported."""

_VIEWS: dict[str, Callable[[Any], str | None]] = {}


def register(kind: str, draw: Callable[[Any], str | None]) -> None:
    """Make ``draw(obj)`` the drawing of ``kind`` (one of :data:`KINDS`).

    Raises
    ------
    ValueError
        When ``kind`` is not one of :data:`KINDS`.
    """
    if kind not in KINDS:
        raise ValueError(one_of("kind", kind, KINDS))
    _VIEWS[kind] = draw


def view(kind: str, obj: Any) -> str | None:
    """Return the drawing of ``kind`` for ``obj``, loading :data:`PROVIDER` if need be.

    Raises
    ------
    ValueError
        When ``kind`` is not one of :data:`KINDS`.
    LookupError
        When the provider, once loaded, registered no drawing of ``kind``.
    """
    if kind not in KINDS:
        raise ValueError(one_of("kind", kind, KINDS))
    if kind not in _VIEWS:
        importlib.import_module(PROVIDER)
    try:
        draw = _VIEWS[kind]
    except KeyError:
        raise LookupError(f"{PROVIDER} registered no {kind!r} drawing") from None
    return draw(obj)
