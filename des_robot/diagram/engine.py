"""Graphviz's ``dot`` program: whether it is there, and running it.

The only place the ``graphviz`` package is imported (lazily: it is optional).
"""

from __future__ import annotations

import shutil

__all__ = ["have_dot", "pipe"]


def have_dot() -> bool:
    """Whether Graphviz's ``dot`` program is on the PATH."""
    return shutil.which("dot") is not None


def pipe(dot_source: str, fmt: str) -> bytes:
    """Run ``dot`` on ``dot_source`` and return the rendered bytes."""
    import graphviz  # heavy and optional: imported only when drawing

    return bytes(graphviz.Source(dot_source).pipe(format=fmt))
