"""``des-robot paper``: regenerate the paper's figures and tables, and what it promised.

:func:`build` writes ``DIR/index.html`` and its Markdown twin ``DIR/index.md``; each entry names
the section of the paper it answers. ``entries`` makes the entries (the model's figures, the
experiments' runs, the timing sweep), ``page`` writes them, ``figures`` draws the paper's
own figures from the model, ``inputs`` finds the model and scenarios, installed or in a
checkout. Everything is called through the Python API of the layers below.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from des_robot.errors import writing
from des_robot.paper.another_robot import another_robot_entries
from des_robot.paper.entries import Entry, model_entries, optional_entries, run_entries
from des_robot.paper.page import to_html, to_markdown
from des_robot.paper.seeds import seed_entries
from des_robot.paper.supervisors import supervisor_entries

__all__ = ["Entry", "build"]


def build(out: str | Path, *, seed: int = 0,
          progress: Callable[[str], None] = lambda step: None) -> Path:
    """Regenerate everything into ``out``; return the path of ``index.html``."""
    start = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    entries: list[Entry] = []
    progress("model, figures 13-16, tolerance")
    entries += model_entries(folder)
    entries += run_entries(folder, seed, progress)
    entries += seed_entries(progress, trajectory_seed=seed)
    entries += optional_entries(folder, seed, progress)
    entries += another_robot_entries(folder, seed, progress)
    entries += supervisor_entries(folder, seed)
    elapsed = time.perf_counter() - start
    with writing(folder / "index.md"):
        (folder / "index.md").write_text(to_markdown(entries, elapsed), encoding="utf-8")
    index = folder / "index.html"
    with writing(index):
        index.write_text(to_html(entries, elapsed), encoding="utf-8")
    return index
