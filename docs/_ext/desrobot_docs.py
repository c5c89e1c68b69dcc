"""The des-robot site's Sphinx extension: the package's exports, each linked to its layer.

``.. desrobot-exports::`` lists every name of ``des_robot.__all__`` with a link to the layer
page whose ``__all__`` exports the same object (so each object is documented once), and
documents in place the few names that only the package exports. The list is computed from the
package at build time, so it cannot fall behind ``__all__``.
"""

from __future__ import annotations

import importlib
import inspect
import re
import types
from collections.abc import Callable
from typing import Any, ClassVar

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.environment import BuildEnvironment
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

LOGGER = logging.getLogger(__name__)

# documented on another page on purpose: the checks module re-exports core's Check
ELSEWHERE = {"des_robot.analysis.checks.Check", "des_robot.analysis.checks.CheckResult"}

# the layer modules that the API pages document with ``automodule``, in the order searched
LAYERS = [
    "des_robot.core", "des_robot.errors", "des_robot.analysis", "des_robot.analysis.supervisory",
    "des_robot.analysis.tolerance", "des_robot.diagram", "des_robot.geometry", "des_robot.trace",
    "des_robot.runtime", "des_robot.experiments", "des_robot.studies.timing",
    "des_robot.studies.requests", "des_robot.studies.mapping", "des_robot.paper",
]


def parse_rst(directive: SphinxDirective, text: list[str]) -> list[nodes.Node]:
    """Parse reStructuredText lines in place of ``directive``, used on a MyST page.

    MyST's nested parse reads Markdown, so the lines go through its ``eval-rst`` block, which
    parses them as reStructuredText with the page's Sphinx environment (autodoc included).
    """
    fence = ["```{eval-rst}", *text, "```"]
    node = nodes.section()
    node.document = directive.state.document
    directive.state.nested_parse(StringList(fence, source=directive.name),
                                 directive.content_offset, node)
    return node.children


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
        text = [".. list-table::", "   :header-rows: 1", "", "   * - name", "     - layer"]
        text += [line for row in rows for line in row.split("\n")]
        text.append("")
        if here:
            text += ["", "Exported by the package only (documented here):", ""]
            for name in here:
                kind = "autoclass" if isinstance(getattr(pkg, name), type) else "autofunction"
                text += [f".. {kind}:: des_robot.{name}", ""]
        return parse_rst(self, text)


def imported_data(module: str) -> list[str]:
    """Names of ``module.__all__`` bound to imported values that are no class or function.

    autodoc's ``automodule`` leaves out such constants (``ANY``, ``FORMATS``, a type alias),
    whose docstring lives where they are defined; they are listed with ``autodata``.
    """
    mod = importlib.import_module(module)
    source = inspect.getsource(mod)
    names = []
    for name in getattr(mod, "__all__", ()):
        obj = getattr(mod, name)
        if inspect.isclass(obj) or callable(obj) or isinstance(obj, types.ModuleType):
            continue
        if re.search(rf"^{re.escape(name)}\s*[:=]", source, re.MULTILINE):
            continue  # defined here: automodule documents it
        names.append(name)
    return names


class Layer(SphinxDirective):
    """``automodule`` of a layer, with the imported constants of its ``__all__`` too."""

    required_arguments = 1
    option_spec: ClassVar[dict[str, Callable[[str], Any]]] = {
        "exclude-members": lambda text: text}

    def run(self) -> list[nodes.Node]:
        """Parse the generated reStructuredText into this page."""
        module = self.arguments[0]
        text = [f".. automodule:: {module}"]
        if "exclude-members" in self.options:
            text.append(f"   :exclude-members: {self.options['exclude-members']}")
        text.append("")
        mod = importlib.import_module(module)
        subs = [n for n in getattr(mod, "__all__", ())
                if isinstance(getattr(mod, n), types.ModuleType)]
        if subs:
            text += ["Modules exported as names: " + ", ".join(
                f"``{module}.{n}`` (:py:mod:`{getattr(mod, n).__name__}`)" for n in subs), ""]
        text += [line for name in imported_data(module)
                 for line in (f".. autodata:: {module}.{name}", "")]
        return parse_rst(self, text)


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


def every_export_documented(app: Sphinx, env: BuildEnvironment) -> None:
    """Warn (an error under ``-W``) for a name of a documented ``__all__`` with no entry.

    Every module an API page shows with ``desrobot-layer`` must have each name of its
    ``__all__`` (but the modules it exports) in the reference, so that a name added to an
    ``__all__`` cannot be left out of the site.
    """
    documented = set(env.domains["py"].objects)
    modules = [name[len("module-"):] for name in documented if name.startswith("module-")]
    modules += [name for name, entry in env.domains["py"].objects.items()
                if entry.objtype == "module"]
    for module in sorted(set(modules)):
        mod = importlib.import_module(module)
        for name in getattr(mod, "__all__", ()):
            full = f"{module}.{name}"
            if (full in documented or full in ELSEWHERE
                    or isinstance(getattr(mod, name), types.ModuleType)):
                continue
            LOGGER.warning("API reference: %s is exported by %s.__all__ but not documented",
                           full, module)


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the directive and the module-docstring hook."""
    app.add_directive("desrobot-exports", Exports)
    app.add_directive("desrobot-layer", Layer)
    app.connect("autodoc-process-docstring", module_sections_as_rubrics)
    app.connect("env-check-consistency", every_export_documented)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
