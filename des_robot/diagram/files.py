"""Writing diagrams and tables to files, in every format of :data:`FORMATS`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from des_robot.core.automaton import Automaton
from des_robot.core.model import Model
from des_robot.core.table import DecisionTable
from des_robot.diagram.architecture import architecture_dot
from des_robot.diagram.dot import to_dot
from des_robot.diagram.engine import have_dot, pipe
from des_robot.diagram.mermaid import to_mermaid
from des_robot.diagram.svg import robot_svg
from des_robot.diagram.tables import table_markdown
from des_robot.errors import one_of, writing
from des_robot.supervisory import Supervisor

__all__ = ["FORMATS", "draw_robot", "have_dot", "pipe", "write", "write_architecture"]

FORMATS = ("svg", "png", "pdf", "dot", "mermaid", "md")
"""Output formats: ``svg``, ``png`` and ``pdf`` need Graphviz's ``dot`` program."""

BINARY = ("svg", "png", "pdf")
SUFFIX = {"svg": ".svg", "png": ".png", "pdf": ".pdf", "dot": ".dot", "mermaid": ".mmd",
          "md": ".md"}


def write(obj: Any, out_dir: str | Path, fmt: str, *, fold_queries: bool = False
          ) -> Path | None:
    """Write one object (automaton, decision table or supervisor) in one format; return the path.

    A :class:`~des_robot.supervisory.Supervisor` is drawn as its synthesised automaton with
    a note naming the events it disables in each state.

    Returns ``None`` when the format does not apply to the object (a table has no SVG).
    With ``fold_queries`` an automaton's events that never change the state are drawn as a
    note, not as self-loops (as the paper draws its Figure 13).

    Raises
    ------
    ValueError
        If ``fmt`` is not one of :data:`FORMATS`.
    RuntimeError
        If an image format is asked for and ``dot`` is missing.
    """
    if fmt not in FORMATS:
        raise ValueError(one_of("format", fmt, FORMATS))
    out = Path(out_dir)
    disabled = None
    if isinstance(obj, Supervisor):
        disabled = {st: obj.disabled(st) for st in obj.automaton.states}
        obj = obj.automaton
    path = out / f"{obj.name}{SUFFIX[fmt]}"
    if isinstance(obj, DecisionTable):
        if fmt != "md":
            return None
        text = f"# {obj.description or obj.name}\n\n{table_markdown(obj)}"
    elif isinstance(obj, Automaton):
        if fmt == "md":
            text = (f"# {obj.description or obj.name}\n\n```mermaid\n"
                    f"{to_mermaid(obj, fold_queries=fold_queries, disabled=disabled)}```\n")
        elif fmt == "mermaid":
            text = to_mermaid(obj, fold_queries=fold_queries, disabled=disabled)
        else:
            text = to_dot(obj, fold_queries=fold_queries, disabled=disabled)
    else:
        return None
    return _write_dot_or_text(text, path, fmt)


def _write_dot_or_text(text: str, path: Path, fmt: str) -> Path:
    """Write ``text`` to ``path``: as is, or laid out by ``dot`` for an image format."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt in BINARY:
        if not have_dot():
            raise RuntimeError("Graphviz's 'dot' program is missing (install it with "
                               "'apt-get install graphviz'); DOT and Mermaid still work")
        data = pipe(text, fmt)
        with writing(path):
            path.write_bytes(data)
    else:
        with writing(path):
            path.write_text(text, encoding="utf-8")
    return path


def write_architecture(model: Model, out_dir: str | Path, fmt: str, *,
                       stem: str = "architecture") -> Path | None:
    """Write ``model``'s architecture (:func:`architecture_dot`) as ``stem`` in one format.

    Returns ``None`` for ``mermaid`` and ``md``, which it is not drawn in.

    Raises
    ------
    ValueError
        If ``fmt`` is not one of :data:`FORMATS`.
    RuntimeError
        If an image format is asked for and ``dot`` is missing.
    """
    if fmt not in FORMATS:
        raise ValueError(one_of("format", fmt, FORMATS))
    if fmt in ("mermaid", "md"):
        return None
    return _write_dot_or_text(architecture_dot(model), Path(out_dir) / f"{stem}{SUFFIX[fmt]}",
                              fmt)


def draw_robot(model: Model, path: str | Path, *, cone_length: float | None = None) -> Path:
    """Write the drawing of ``model``'s robot (:func:`robot_svg`) as the SVG file ``path``.

    Plain SVG text, needing neither Graphviz nor matplotlib, the same bytes for the same
    model. PNG and PDF are painted from the same shapes by
    :func:`des_robot.paper.robot_figure.paint_robot` (``des-robot render`` calls both).

    Raises
    ------
    ValueError
        If ``path`` does not end in ``.svg``.
    DeclarationError
        If the model declares no robot.
    """
    p = Path(path)
    if p.suffix.lower() != ".svg":
        raise ValueError(f"draw_robot writes SVG; {str(p)!r} must end in '.svg' (PNG and PDF: "
                         f"des_robot.paper.robot_figure.paint_robot)")
    text = robot_svg(model, cone_length=cone_length)
    p.parent.mkdir(parents=True, exist_ok=True)
    with writing(p):
        p.write_text(text, encoding="utf-8")
    return p
