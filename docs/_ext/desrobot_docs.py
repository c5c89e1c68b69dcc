"""Sphinx directives of the des-robot site: the package's exports, listed by the layer that documents them.

``.. desrobot-exports::`` lists every name of ``des_robot.__all__`` with a link to the layer
page whose ``__all__`` exports the same object (so each object is documented once), and
documents in place the few names that only the package exports. The list is computed from the
package at build time, so it cannot fall behind ``__all__``.
"""

from __future__ import annotations

import importlib
from typing import Any

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective

# the layer modules that the API pages document with ``automodule``, in the order searched
LAYERS = [
    "des_robot.core", "des_robot.errors", "des_robot.analysis", "des_robot.analysis.supervisory",
    "des_robot.analysis.tolerance", "des_robot.diagram", "des_robot.geometry", "des_robot.trace",
    "des_robot.runtime", "des_robot.experiments", "des_robot.studies.timing",
    "des_robot.studies.requests", "des_robot.studies.mapping", "des_robot.paper",
]


def documented_at(name: str, obj: Any) -> str | None:
    """The first layer module whose ``__all__`` exports ``obj`` as ``name``, if any."""
    for layer in LAYERS:
        mod = importlib.import_module(layer)
        if name in getattr(mod, "__all__", ()) and getattr(mod, name, None) is obj:
            return layer
    return None


class Exports(SphinxDirective):
    """List ``des_robot.__all__``: a link per name to its layer, the rest documented here."""

    def run(self) -> list[nodes.Node]:
        """Parse the generated reStructuredText into this page."""
        pkg = importlib.import_module("des_robot")
        rows, here = [], []
        for name in sorted(pkg.__all__, key=str.lower):
            if name.startswith("__"):
                continue
            layer = documented_at(name, getattr(pkg, name))
            if layer is None:
                here.append(name)
            else:
                rows.append(f"   * - :py:obj:`{name} <{layer}.{name}>`\n     - ``{layer}``")
        text = [".. list-table::", "   :header-rows: 1", "", "   * - name", "     - layer", ""]
        text += [line for row in rows for line in row.split("\n")]
        if here:
            text += ["", "Exported by the package only (documented here):", ""]
            for name in here:
                kind = "autoclass" if isinstance(getattr(pkg, name), type) else "autofunction"
                text += [f".. {kind}:: des_robot.{name}", ""]
        node = nodes.section()
        node.document = self.state.document
        self.state.nested_parse(StringList(text, source="desrobot-exports"),
                                self.content_offset, node)
        return node.children


def module_sections_as_rubrics(app: Sphinx, what: str, name: str, obj: Any, options: Any,
                               lines: list[str]) -> None:
    """Turn a module docstring's numpydoc headings (``Examples`` over dashes) into rubrics.

    numpydoc leaves module docstrings alone, so their headings would become sections of the
    page, and two modules with an ``Examples`` heading on one page would share an anchor.
    """
    if what != "module":
        return
    out: list[str] = []
    i = 0
    while i < len(lines):
        title = lines[i].strip()
        under = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if title and len(under) == len(title) and set(under) == {"-"}:
            out += [f".. rubric:: {title}", ""]
            i += 2
            continue
        out.append(lines[i])
        i += 1
    lines[:] = out


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the directive and the module-docstring hook."""
    app.add_directive("desrobot-exports", Exports)
    app.connect("autodoc-process-docstring", module_sections_as_rubrics)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
