"""Matplotlib figures without pyplot: make one, save it to several files, touch no global state."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from des_robot.errors import writing

__all__ = ["new_figure", "save_figure", "save_plan"]


def new_figure(width: float, height: float, *, dpi: int = 110) -> Any:
    """A matplotlib ``Figure`` with its own Agg canvas (the user's backend is left alone)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Any, paths: Iterable[str | Path]) -> list[Path]:
    """Write ``fig`` to each path, the format from the suffix.

    SVGs carry no date and a fixed salt for their element ids (matplotlib draws a random one
    per process otherwise), so that the same run gives the same bytes. The salt is not enough
    on its own: before matplotlib 3.9 the id of a clip path that is not a rectangle hashed the
    clip object's ``id()``, which differs from one process to the next, so the package asks
    for matplotlib >= 3.9, which numbers clip paths in drawing order.
    """
    from matplotlib import rc_context

    written = []
    with rc_context({"svg.hashsalt": "des-robot"}):  # restored on exit: no global state kept
        for p in paths:
            with writing(p):
                fig.savefig(p, metadata={"Date": None} if str(p).endswith(".svg") else None)
            written.append(Path(p))
    return written


def save_plan(fig: Any, ax: Any, title: str, paths: Iterable[str | Path]) -> list[Path]:
    """Finish a plan of the world (equal axes in metres, ``title``) and write it to ``paths``."""
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    fig.tight_layout()
    return save_figure(fig, paths)
