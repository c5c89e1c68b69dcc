"""examples/tour.ipynb runs from top to bottom in a fresh kernel and shows what it promises.

Executed with nbclient (the test extra), in the notebook's own folder, with this checkout
first on the kernel's path. It must draw the automaton inline (SVG, or the Mermaid fallback
without Graphviz), the table as HTML, the robot as SVG, and plot the run (PNG).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "tour.ipynb"


def test_the_tour_runs_and_draws_inline(monkeypatch):
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    assert not any(c.get("outputs") for c in nb.cells if c.cell_type == "code"), \
        "the notebook is stored without outputs"
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    kinds = [set(o.get("data", {})) for o in outputs]
    automaton = kinds[0]
    assert "image/svg+xml" in automaton or "text/markdown" in automaton
    assert any("text/html" in k for k in kinds)          # the decision table
    assert sum("image/png" in k for k in kinds) >= 2     # the trajectory and the sonar plot
    assert sum("image/svg+xml" in k for k in kinds) >= 1  # the robot drawing
    checks_out = outputs[1]["data"]["text/plain"]
    assert checks_out.count("True") == 3
    assert "False" not in checks_out
