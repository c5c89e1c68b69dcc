"""Writing diagrams and tables to files; the only place the ``graphviz`` package is imported."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

__all__ = ["FORMATS", "have_dot", "pipe", "write"]

FORMATS = ("svg", "png", "pdf", "dot", "mermaid", "md")
"""Output formats: ``svg``, ``png`` and ``pdf`` need Graphviz's ``dot`` program."""

BINARY = ("svg", "png", "pdf")
SUFFIX = {"svg": ".svg", "png": ".png", "pdf": ".pdf", "dot": ".dot", "mermaid": ".mmd",
          "md": ".md"}


def have_dot() -> bool:
    """Whether Graphviz's ``dot`` program is on the PATH."""
    return shutil.which("dot") is not None


def pipe(dot_source: str, fmt: str) -> bytes:
    """Run ``dot`` on ``dot_source`` and return the rendered bytes."""
    import graphviz  # heavy and optional: imported only when drawing

    return bytes(graphviz.Source(dot_source).pipe(format=fmt))


def write(obj: Any, out_dir: str | Path, fmt: str) -> Path | None:
    """Write one object (automaton or decision table) in one format; return the path.

    Returns ``None`` when the format does not apply to the object (a table has no SVG).

    Raises
    ------
    ValueError
        If ``fmt`` is not one of :data:`FORMATS`.
    RuntimeError
        If an image format is asked for and ``dot`` is missing.
    """
    from des_robot.core.automaton import Automaton
    from des_robot.core.table import DecisionTable
    from des_robot.diagram.dot import to_dot
    from des_robot.diagram.mermaid import to_mermaid
    from des_robot.diagram.tables import table_markdown

    if fmt not in FORMATS:
        raise ValueError(f"format {fmt!r} must be one of {list(FORMATS)!r}")
    out = Path(out_dir)
    path = out / f"{obj.name}{SUFFIX[fmt]}"
    if isinstance(obj, DecisionTable):
        if fmt != "md":
            return None
        text = f"# {obj.description or obj.name}\n\n{table_markdown(obj)}"
    elif isinstance(obj, Automaton):
        if fmt == "md":
            text = f"# {obj.description or obj.name}\n\n```mermaid\n{to_mermaid(obj)}```\n"
        elif fmt == "mermaid":
            text = to_mermaid(obj)
        else:
            text = to_dot(obj)
    else:
        return None
    out.mkdir(parents=True, exist_ok=True)
    if fmt in BINARY:
        if not have_dot():
            raise RuntimeError("Graphviz's 'dot' program is missing (install it with "
                               "'apt-get install graphviz'); DOT and Mermaid still work")
        path.write_bytes(pipe(text, fmt))
    else:
        path.write_text(text, encoding="utf-8")
    return path
