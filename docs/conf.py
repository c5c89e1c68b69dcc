"""Sphinx configuration of the des-robot documentation site (``make docs``).

The Markdown pages of ``docs/`` are read by MyST, the API reference (``docs/api/``) is built
by autodoc from the package's numpydoc docstrings, and the tutorial's commands are run by
``sphinxcontrib-programoutput`` while the site is built, so their output is never pasted.

Intersphinx without a network
-----------------------------
A build may not reach the web (this project's machines reach only the package registries),
so the remote ``objects.inv`` of Python, SimPy, networkx, shapely and numpy cannot be fetched
while building. Each project is therefore linked from a *local* inventory when one is on the
machine, and left out otherwise, with one line saying so, instead of a failed download
(which ``-W`` would turn into an error):

- Python: ``/usr/share/doc/python3.11/html/objects.inv`` (Debian's ``python3.11-doc``, which
  ``make docs`` installs when it runs as root, like the Makefile's other Debian packages);
- SimPy: ``/usr/share/doc/python-simpy3-doc/html/objects.inv`` (Debian's
  ``python-simpy3-doc``: SimPy 3's names, linked to SimPy's current pages; the classes our
  docstrings name, ``Environment``, ``Event``, ``Resource``, ``Store``, did not move);
- numpy, networkx, shapely: no package on PyPI or Debian ships their inventory, so they are
  linked only where ``DES_ROBOT_INTERSPHINX`` names a folder holding ``numpy.inv``,
  ``networkx.inv`` or ``shapely.inv`` (downloaded elsewhere from the projects' sites).

A folder named by ``DES_ROBOT_INTERSPHINX`` is looked in first for every project
(``python.inv``, ``simpy.inv``, ...). The pages link to each project's site either way; an
unlinked name is shown as code, never as a broken link (``nitpicky`` is off).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE / "_ext"))

import des_robot  # noqa: E402

project = "des-robot"
author = "the des-robot authors"
copyright = "the des-robot authors"
release = des_robot.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "numpydoc",
    "sphinx.ext.intersphinx",
    "sphinx.ext.viewcode",
    "sphinxcontrib.programoutput",
    "desrobot_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "tutorial/*.md", "**/.ipynb_checkpoints"]
templates_path: list[str] = []

# -- MyST: the existing pages link each other by file name and heading anchor ------------------
myst_heading_anchors = 4
myst_enable_extensions = ["colon_fence", "deflist"]

# -- autodoc + numpydoc -------------------------------------------------------------------------
# undoc-members: a public name without a docstring is listed all the same (the imported
# constants of an __all__ are listed by the desrobot-layer directive, docs/_ext)
autodoc_default_options = {"members": True, "undoc-members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpydoc sections say the types; signatures stay readable
numpydoc_show_class_members = False  # autodoc lists the members; no second autosummary table
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()  # the suite counts the sections (docstring test)

# -- the tutorial's commands run in docs/tutorial, with the tree's package on the path ---------
programoutput_use_ansi = False
os.environ["PYTHONPATH"] = os.pathsep.join(
    [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])
# ``des-robot`` is the entry point installed beside the Python that builds the site
os.environ["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), os.environ["PATH"]])
os.environ.setdefault("COLUMNS", "100")
os.environ["NO_COLOR"] = "1"

# -- intersphinx from local inventories only (see the module docstring) ------------------------
_SITES = {
    "python": ("https://docs.python.org/3", "/usr/share/doc/python3.11/html/objects.inv"),
    "simpy": ("https://simpy.readthedocs.io/en/latest",
              "/usr/share/doc/python-simpy3-doc/html/objects.inv"),
    "numpy": ("https://numpy.org/doc/stable", None),
    "networkx": ("https://networkx.org/documentation/stable", None),
    "shapely": ("https://shapely.readthedocs.io/en/stable", None),
}


def _inventories() -> dict[str, tuple[str, str]]:
    """Each project's site and the local inventory found for it; projects without one left out."""
    folder = os.environ.get("DES_ROBOT_INTERSPHINX")
    mapping: dict[str, tuple[str, str]] = {}
    for name, (site, system) in _SITES.items():
        candidates = [Path(folder) / f"{name}.inv"] if folder else []
        candidates += [Path(system)] if system else []
        found = next((c for c in candidates if c.is_file()), None)
        if found is None:
            print(f"intersphinx: no local inventory for {name}; its names are not linked")
            continue
        mapping[name] = (site, str(found))
    return mapping


intersphinx_mapping = _inventories()
intersphinx_timeout = 2

# -- HTML ---------------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"des-robot {release}"
html_static_path: list[str] = []
